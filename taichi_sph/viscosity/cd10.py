"""Cullen & Dehnen (2010), MNRAS 408, 669 ("Inviscid SPH"): a per-particle alpha_a
driven by the rate of change of the velocity divergence, with a shear limiter.

Pair term: the signal-velocity viscosity of Monaghan (1997, JCP 136, 298; per
pair as in Price 2012, JCP 231, 759, eqs. 101-103) with the mean of the alphas,
    w_ab = v_ab . x_ab / r_ab,   v_sig,ab = c_a + c_b - beta w_ab,
    Pi_ab = -alpha_ab v_sig,ab w_ab / (2 rho_ab)   for w_ab < 0 (0 otherwise),
    alpha_ab = (alpha_a + alpha_b) / 2,   rho_ab = (rho_a + rho_b) / 2.
Its quadratic part alpha_ab beta w_ab^2 / (2 rho_ab) scales with alpha, as the
beta = 2 alpha rule of alpha-switch schemes does in the Monaghan & Gingold form,
so beta itself stays a constant: 2, the Monaghan 1997 value.  `pair_form=mu`
applies alpha_ab in the Monaghan & Gingold (1983, eq. 4.1) mu form instead, with
the quadratic coefficient beta alpha_ab (the beta = 2 alpha rule).  Time-step
signal speed: the common rule of `_forms.py`, alpha_ab (c_a + c_b - beta min(0, w_ab)).

Switch, once per step after the density pass (CD10 sec. 3 and appendix B):
    d(div v)_a/dt : "fd"  ((div v)_a^n - (div v)_a^(n-1)) / dt   (cheap form),
                    "b11" div a_a - tr(V_a V_a),  V = grad v    (eq. B11; a is that
                          of the previous force pass, the newest available)
    A_a      = xi_a max(-d(div v)_a/dt, 0)                                  (eq. 13)
    alpha_loc,a = alpha_max H_a^2 A_a / (v_sig,a^2 + H_a^2 A_a)                 (eq. 14)
    alpha_a -> alpha_loc,a          if alpha_a < alpha_loc,a                     (eq. 15)
    alpha_a -> alpha_loc,a + (alpha_a - alpha_loc,a) exp(-dt / tau_a)  otherwise,
    tau_a    = H_a / (2 l v_sig,a),  l = 0.05                                  (eq. 16)
    R_a      = (1 / rho_a) sum_b sign((div v)_b) m_b W_ab(h_a)                    (eq. 17)
    xi_a     = |2 (1 - R_a)^4 (div v)_a|^2 / (|2 (1 - R_a)^4 (div v)_a|^2 + tr(S_a S_a^T))
                                                                              (eq. 18)
with S_a the traceless symmetric part of V_a.  The exponential solves CD10's
d alpha/dt = (alpha_loc - alpha)/tau exactly over dt: stable for any dt.
Conventions here:
  * CD10's h is the kernel support radius: H_a = zeta h_a (2 h_a, cubic spline).
  * v_sig,a = max_b [(c_a + c_b)/2 - min(0, w_ab)] over |x_ab| < H_a (not the
    time-step s.vsig), and the sum of R_a, are gathered in the density pass, one
    neighbour loop for both (as Phantom and SWIFT do): sgn((div v)_b) is the
    neighbour's value of the previous step, since the pass is writing the current
    one, and each particle keeps m_b sgn((div v)_b) beside (div v)_b for it (one
    read per neighbour; m_b sgn is exact, so the sum has the bits of sgn m_b f);
    c_b is current (density.py sets c from u before its neighbour loop), as are a
    particle's own rho_a, h_a.
  * div v and V are the linearly exact gradient of density.py (CD10 app. B).
  * R_a = -1 in uniform compression, +1 in expansion; xi_a = 1 when numerator
    and tr(S S^T) both vanish (no shear, nothing to limit).
  * alpha starts at alpha_min (`initial`).  dt = 0 calls (start, restart) leave
    alpha alone and only seed the "fd" history, never overwrite it.
"""

import taichi as ti

from ..config import Param
from ..kernels import Kernel, ipow
from .base import ViscosityModel
from ._forms import form_pair, pair_form_param

_UNSET = 1e30          # marks an unseeded (div v)^(n-1); representable in f32


@ti.data_oriented
class CullenDehnen2010(ViscosityModel):
    name = "cd10"
    summary = "Cullen & Dehnen 2010: alpha_a from d(div v)/dt with a shear limiter"
    reference = "Cullen & Dehnen 2010, MNRAS 408, 669, eqs. 13-18, B11"
    params = {
        "alpha_max": Param(2.0, "alpha_max of alpha_loc (CD10 eq. 14)", lo=0.0, hi=10.0),
        "alpha_min": Param(0.0, "floor on alpha_a (CD10: 0)", lo=0.0, hi=10.0),
        "beta": Param(2.0, "beta in v_sig,ab = c_a + c_b - beta w_ab (Monaghan 1997)",
                      lo=0.0, hi=20.0),
        "l_decay": Param(0.05, "decay length l in tau = H / (2 l v_sig) (CD10 eq. 16)",
                         lo=1e-4, hi=10.0),
        "form": Param("b11", "d(div v)/dt: fd (difference of steps) or b11 (CD10 eq. B11)",
                      choices=("fd", "b11")),
        "initial": Param("alpha_min", "initial alpha of every particle",
                         choices=("alpha_min", "alpha_max")),
        "pair_form": pair_form_param("signal"),
        "eps": Param(0.01, "singularity guard eps in r^2 + eps h^2 (mu form)", lo=1e-6, hi=1.0),
    }
    has_update = True
    alpha_field = True

    needs = frozenset({"grad_v", "div_a"})     # "fd" drops div_a (set per instance)
    n_state_fields = 3                         # alpha, (div v)^(n-1), m sgn((div v)^(n-1))

    @classmethod
    def layout(cls, values: dict) -> tuple[frozenset, int]:
        # the carried fields (CD10's own count, whatever class asks) and R, v_sig, which
        # every density pass rebuilds; "fd" needs no div a
        n = CullenDehnen2010.n_state_fields + 2
        if values.get("form") == "fd":
            return frozenset({"grad_v"}), n
        return frozenset(cls.needs), n

    def allocate(self) -> None:
        s = self.s
        self.needs = self.layout(self.values)[0]
        self.kernel = Kernel(self.physics.kernel, self.dim)
        self.zeta = self.kernel.zeta
        self.alpha_i = s.add("alpha", snapshot="ViscosityParameters", restart=True)
        self.R_i = s.add("cd10_R", restart=False)              # limiter, eq. 17
        self.vsig_i = s.add("cd10_vsig", restart=False)        # v_sig,a of eqs. 14, 16
        # (div v)^(n-1): the "fd" history and the neighbours' sgn(div v) of eq. 17 (a
        # restart field: a resumed run reads it in its first step)
        self.divv_prev = s.add("cd10_divv_prev", restart=True)
        # m_a sgn((div v)_a^(n-1)), the neighbours' term of eq. 17 (0 while unseeded; a
        # restart field so that the run guard's last good copy holds it with the other)
        self.msgn = s.add("cd10_msgn", restart=True)

    def initialise(self) -> None:
        self.s.set("alpha", float(self.values[self.opt_initial]))
        self.s.set("cd10_divv_prev", _UNSET)

    # ---- neighbour sums, gathered in the density pass: R_a (eq. 17) and v_sig,a ----
    density_slots = 2                                        # sum for R, max for v_sig

    @ti.func
    def density_pair(self, i, j, dx, r, ir, dv, f, df, acc: ti.template()):
        # sum of sgn m_b f(q) (the normalisation sigma / h_a^d of W is applied in store);
        # neighbours' div v is that of the previous step: this step's is being written
        # by the same pass
        b = ti.static(self.hook_base)
        acc.hk[b] += self.msgn[j] * f
        # the particle itself (ir = 0) adds c_a / 2, which `density_store`'s max with
        # c_a already covers: no branch
        w = dv.dot(dx) * ir
        acc.hk[b + 1] = ti.max(acc.hk[b + 1], 0.5 * self.s.c[j] - ti.min(0.0, w))

    @ti.func
    def density_store(self, i, acc):
        b = ti.static(self.hook_base)
        w = self.kernel.sigma * ipow(acc.ih, self.dim)
        self.R_i[i] = w * acc.hk[b] / self.s.rho[i]
        c = self.s.c[i]
        self.vsig_i[i] = ti.max(c, 0.5 * c + acc.hk[b + 1])

    # ---- per-particle switch: eqs. 13-16, 18, B11 ----
    @ti.func
    def _xi(self, i, G):
        d = ti.static(self.dim)
        div = G.trace()
        S = 0.5 * (G + G.transpose()) - (div / d) * ti.Matrix.identity(self.s.real, d)
        tr_ss = (S * S).sum()                                  # tr(S S^T)
        q = 2.0 * ipow(1.0 - self.R_i[i], 4) * div
        num = q * q
        xi = 1.0
        if num + tr_ss > 0.0:
            xi = num / (num + tr_ss)                           # eq. 18
        return xi

    @ti.func
    def update(self, i, dt):
        G = self.s.grad_v[i]
        div = G.trace()
        if dt > 0.0:
            ddiv = 0.0
            if ti.static(self.opt_form == "fd"):
                prev = self.divv_prev[i]
                if prev < 0.5 * _UNSET:
                    ddiv = (div - prev) / dt
            else:
                ddiv = self.s.div_a[i] - (G * G.transpose()).sum()   # eq. B11: tr(V V)
            A = self._xi(i, G) * ti.max(-ddiv, 0.0)                  # eq. 13
            H = self.zeta * self.s.h[i]
            vs = self.vsig_i[i]
            den = vs * vs + H * H * A
            a_loc = 0.0
            if den > 0.0:                                            # 0 only for cold, still gas
                a_loc = self.alpha_max[None] * H * H * A / den       # eq. 14
            a_loc = ti.max(a_loc, self.alpha_min[None])
            alpha = self.alpha_i[i]
            if alpha < a_loc:
                alpha = a_loc                                        # eq. 15: jump up
            else:
                dt_tau = dt * 2.0 * self.l_decay[None] * vs / H      # dt / tau, eq. 16
                alpha = a_loc + (alpha - a_loc) * ti.exp(-dt_tau)
            self.alpha_i[i] = alpha
        self.keep_divv(i, div, dt)

    @ti.func
    def keep_divv(self, i, div, dt):
        """(div v)_a for the "fd" history and the neighbours' sgn(div v) of eq. 17 in the
        next density pass (dt = 0 calls only seed it)."""
        if dt > 0.0 or self.divv_prev[i] > 0.5 * _UNSET:
            self.divv_prev[i] = div
        # m_a sgn((div v)_a^(n-1)) from the value kept, at every call: a run resumed from a
        # file without it has it right after the start's first pass, which does not use it
        prev = self.divv_prev[i]
        sgn = ti.select(prev > 0.0, 1.0, 0.0) - ti.select(prev < 0.0, 1.0, 0.0)
        self.msgn[i] = ti.select(prev < 0.5 * _UNSET, sgn, 0.0) * self.s.m[i]

    # ---- pair term: Monaghan 1997 signal-velocity form (or the mu form) with alpha_ab ----
    @ti.func
    def pair(self, i, j, dx, r, dv):
        alpha_ab = 0.5 * (self.alpha_i[i] + self.alpha_i[j])
        beta = self.beta[None]
        return form_pair(self.s, self.opt_pair_form, i, j, dv.dot(dx), r, alpha_ab,
                         beta, beta * alpha_ab, self.eps[None])


MODEL = CullenDehnen2010
