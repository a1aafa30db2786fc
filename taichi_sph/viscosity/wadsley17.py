"""Gasoline2 shock detector: Wadsley, Keller & Quinn (2017), MNRAS 471, 2357,
its gradient-based shock detection, read from SWIFT's Gasoline-2 port, which follows
the paper (equation numbers not checked against the paper text; its abstract states
the defining property: no viscosity in non-shocking compressive flows).

A Cullen & Dehnen (2010, MNRAS 408, 669) style alpha_a, driven not by d(div v)/dt
but by the rate of change of a shock indicator D_a that vanishes in uniform
(isotropic) compression:
    D_a = 3/2 [ n.(grad v)_a.n + max(-(div v)_a / 3, 0) ]          (3D)
with n the shock normal.  In a planar shock n.(grad v).n = div v and D = div v;
in uniform compression n.(grad v).n = div v / 3 and D = 0: Gasoline2's viscosity
stays off in non-shocking compressive flows.  Generalised to d >= 2 dimensions as
    D_a = d/(d-1) [ n.S_a.n + max(-(div v)_a / d, 0) ],
with the same two properties (d = 1: D = div v, every compression is planar).
    A_a         = 2 H_a^2 xi_a max(-dD_a/dt, 0),   xi_a = ((1 - R_a)/2)^4,
    alpha_loc,a = alpha_max A_a / (A_a + v_sig,a^2),
    alpha_a -> alpha_loc,a if alpha_a < alpha_loc,a, else decays towards it as
               d alpha/dt = -(alpha - alpha_loc) l c_a / h_a (l = 0.2, Gasoline2),
               integrated exactly over the step,
clipped to [alpha_min, alpha_max]; dD/dt is the difference of D over the last step.
R_a (CD10 eq. 17), v_sig,a and H_a = zeta h_a are those of `cd10`: this class
inherits them, and their neighbour sums, gathered in the density pass.

The shock normal n (`normal`):
  "pressure" (default, Gasoline2's reading; SWIFT's port of it gathers the same
      sum): n along the smoothed pressure gradient, gathered in the density pass,
          grad P_a  ~  sum_b m_b u_b grad_a W_ab(h_a)     (ideal gas, times gamma - 1;
                                                            isothermal: u_b -> 1),
      of which only the direction enters D.  In a planar shock n is the shock
      normal and n.(grad v).n = div v.  Where the sum vanishes (a uniform gas: no
      direction) n.(grad v).n is replaced by its mean over directions, div v / d,
      so D = 0 in compression there.  In Noh's pre-shock gas (v = -r_hat, P
      rising inwards) n is radial, n.(grad v).n = 0, D = 1/r grows as the gas
      falls in, and the exact D raises no alarm.  Measured on Noh 2D (n = 20,
      t = 0.3, 1.6 r_s < r < 0.4) alpha still averages 1.6 there: in gas this
      cold (P0 = 1e-6) v_sig is set by the flow, ~0.15, and alpha_loc ~ 1 needs
      only -dD/dt ~ v_sig^2 / (2 H^2), a change of D of ~0.2 % of 1/r per step,
      below the step-to-step noise of D (D r = 0.88 +- 0.1: n follows the
      lattice noise of grad P, later the noise of the viscous heating in u).
  "strain": n the principal compression axis of the symmetric gradient S_a,
      n.S.n = lambda_min(S_a), needing no pressure gradient.  It agrees with the
      above in a planar shock and in uniform compression, but in Noh's
      converging gas it takes the azimuthal axis (n.S.n = -1/r), D is smaller,
      and the same noise fires it ahead of the shock (alpha 1.4 there).  Kept
      because round two of docs/proposed.md (`recon_ws`) was tuned and reported
      with it.
In both, uniform compression gives D = 0 exactly, along every axis.

Pair term: the Monaghan (1997) signal-velocity form with alpha_ab = (alpha_a +
alpha_b)/2 and beta = 3 (SWIFT's Gasoline-2 value); `pair_form=mu` gives the
Monaghan & Gingold (1983) form with quadratic coefficient beta alpha_ab.  Time-step
signal speed: the common rule of `_forms.py`.  (The paper's geometric-density force
and turbulent diffusion are not part of this model.)
"""

import taichi as ti

from ..config import Param
from ._forms import pair_form_param
from .cd10 import _UNSET, CullenDehnen2010


@ti.data_oriented
class Wadsley2017(CullenDehnen2010):
    name = "wadsley17"
    summary = "Gasoline2 (Wadsley+ 2017): alpha from dD/dt, D blind to uniform compression"
    reference = "Wadsley, Keller & Quinn 2017, MNRAS 471, 2357 (Gasoline2 shock detector)"
    params = {
        "alpha_max": Param(2.0, "alpha_max of alpha_loc (Gasoline2: 2)", lo=0.0, hi=10.0),
        "alpha_min": Param(0.0, "floor on alpha_a (Gasoline2: 0)", lo=0.0, hi=10.0),
        "beta": Param(3.0, "beta in v_sig = c_a + c_b - beta w_ab", lo=0.0, hi=20.0),
        "l_decay": Param(0.2, "decay rate l in d alpha/dt = -(alpha - alpha_loc) l c / h "
                              "(Gasoline2: 0.2)", lo=1e-4, hi=10.0),
        "eps": Param(0.01, "singularity guard eps in r^2 + eps h^2 (mu form)", lo=1e-6, hi=1.0),
        "initial": Param("alpha_min", "initial alpha of every particle",
                         choices=("alpha_min", "alpha_max")),
        "pair_form": pair_form_param("signal"),
        "normal": Param("pressure", "shock normal n of D: along the smoothed pressure "
                        "gradient (Gasoline2) or the principal compression axis of S",
                        choices=("pressure", "strain")),
    }
    needs = frozenset({"grad_v"})
    # CD10's carried values, and D^(n-1)
    n_state_fields = CullenDehnen2010.n_state_fields + 1

    @classmethod
    def layout(cls, values: dict) -> tuple[frozenset, int]:
        # CD10's fields without div a (its "fd" layout), D^(n-1); + D of this step with n
        # along grad P (computed in the density pass)
        needs, n = CullenDehnen2010.layout({"form": "fd"})
        extra = int(values.get("normal", cls.params["normal"].default) == "pressure")
        return needs, n + 1 + extra

    def allocate(self) -> None:
        CullenDehnen2010.allocate(self)
        self.D_prev = self.s.add("wadsley_D_prev", restart=True)
        # n along grad P: d more slots of the density-pass sum (d >= 2; in 1D D = div v)
        self.by_pressure = self.opt_normal == "pressure"
        self.gradp_slot = CullenDehnen2010.density_slots
        self.density_slots = CullenDehnen2010.density_slots
        if self.by_pressure:
            self.D_now = self.s.add("wadsley_D", restart=False)
            if self.dim > 1:
                self.density_slots += self.dim

    def initialise(self) -> None:
        CullenDehnen2010.initialise(self)
        self.s.set("wadsley_D_prev", _UNSET)

    @ti.func
    def _lambda_min(self, S):
        """Smallest eigenvalue of the symmetric d x d matrix S."""
        lam = S[0, 0]
        if ti.static(self.dim == 2):
            m = 0.5 * (S[0, 0] + S[1, 1])
            q = 0.5 * (S[0, 0] - S[1, 1])
            lam = m - ti.sqrt(q * q + S[0, 1] * S[0, 1])
        elif ti.static(self.dim == 3):
            ev, _ = ti.sym_eig(S)
            lam = ti.min(ev[0], ti.min(ev[1], ev[2]))
        return lam

    # ---- density pass: CD10's R_a and v_sig,a, and (normal=pressure) grad P_a ----
    @ti.func
    def density_pair(self, i, j, dx, r, ir, dv, f, df, acc: ti.template()):
        CullenDehnen2010.density_pair(self, i, j, dx, r, ir, dv, f, df, acc)
        if ti.static(self.by_pressure and self.dim > 1):
            b = ti.static(self.hook_base + self.gradp_slot)
            w = self.s.m[j] * df * ir                  # 0 for the particle itself
            if ti.static(self.physics.eos == "ideal"):
                w *= self.s.u[j]
            for k in ti.static(range(self.dim)):
                acc.hk[b + k] += w * dx[k]

    @ti.func
    def density_store(self, i, acc):
        CullenDehnen2010.density_store(self, i, acc)
        if ti.static(self.by_pressure):
            D = self.s.grad_v[i].trace()
            if ti.static(self.dim > 1):
                b = ti.static(self.hook_base + self.gradp_slot)
                # (only the direction of the sum enters, so its positive
                # normalisation sigma (gamma - 1) / h^(d+1) is left out)
                g = ti.Vector([acc.hk[b + k] for k in ti.static(range(self.dim))])
                D = self._indicator_along(self.s.grad_v[i], g)
            self.D_now[i] = D

    @ti.func
    def _detector(self, ngn, div):
        """D = d/(d-1) [n.G.n + max(-div v/d, 0)] from n.G.n along the chosen normal."""
        d = ti.static(self.dim)
        return (d / (d - 1.0)) * (ngn + ti.max(-div / d, 0.0))

    @ti.func
    def _indicator_along(self, G, g):
        """D with n = g/|g| (n.G.n -> div v / d, its mean over directions, where g = 0)."""
        div = G.trace()
        g2 = g.dot(g)
        ngn = div / self.dim
        if g2 > 0.0:
            ngn = g.dot(G @ g) / g2
        return self._detector(ngn, div)

    @ti.func
    def indicator(self, i):
        """D_a: d/(d-1) [n.S_a.n + max(-div v/d, 0)] (d = 1: div v); n along grad P
        (from the density pass) or the principal compression axis of S_a."""
        d = ti.static(self.dim)
        G = self.s.grad_v[i]
        div = G.trace()
        D = div
        if ti.static(self.by_pressure):
            D = self.D_now[i]
        elif ti.static(d > 1):
            S = 0.5 * (G + G.transpose())
            D = self._detector(self._lambda_min(S), div)
        return D

    @ti.func
    def update(self, i, dt):
        D = self.indicator(i)
        prev = self.D_prev[i]
        if dt > 0.0:
            dD = 0.0
            if prev < 0.5 * _UNSET:
                dD = (D - prev) / dt
            xi = 0.5 * (1.0 - self.R_i[i])
            xi = xi * xi
            xi = xi * xi                                         # ((1 - R)/2)^4
            H = self.zeta * self.s.h[i]
            A = 2.0 * H * H * xi * ti.max(-dD, 0.0)
            vs = self.vsig_i[i]
            a_loc = 0.0
            if A > 0.0:
                a_loc = self.alpha_max[None] * A / (A + vs * vs)
            alpha = self.alpha_i[i]
            if alpha < a_loc:
                alpha = a_loc
            else:
                rate = self.l_decay[None] * self.s.c[i] / self.s.h[i]
                alpha = a_loc + (alpha - a_loc) * ti.exp(-dt * rate)
            self.alpha_i[i] = ti.min(ti.max(alpha, self.alpha_min[None]), self.alpha_max[None])
        if dt > 0.0 or prev > 0.5 * _UNSET:
            self.D_prev[i] = D
        self.keep_divv(i, self.s.grad_v[i].trace(), dt)     # R_a's input (CD10 eq. 17)

    # pair term: CD10's (signal form by default, alpha_ab the mean of the alphas)


MODEL = Wadsley2017
