"""recon_ws: a switched viscosity on the reconstructed velocity jump, woken by a
detector blind to uniform compression and by approach -- this code's second
proposal (docs/proposed.md, "Round two"; the first, `recon_cd`, is kept).

Papers it builds on, and what each contributes:
  * Rosswog (2015, MNRAS 448, 3628, sec. 2.3; 2020, MNRAS 498, 4230, eqs. 17,
    21-23) and Frontiere, Raskin & Owen (2017, JCP 332, 160, eq. 51): the pair
    term acts on the jump left after both velocities are extrapolated linearly
    to the pair midpoint, so a linear velocity field (sound, shear, uniform
    compression) is not dissipated (`_forms.Reconstruction`, as in `rosswog15`);
  * Wadsley, Keller & Quinn (2017, MNRAS 471, 2357; the Gasoline2 detector of
    `wadsley17`, inherited): alpha_a rises with -dD_a/dt, D_a blind to uniform
    compression, and decays towards its local value at the rate l c_a / h_a;
  * Cullen & Dehnen (2010, MNRAS 408, 669, eq. 17): the limiter R_a and the
    signal speed v_sig,a that the detector uses, gathered in the density pass;
  * Monaghan (1997, JCP 136, 298, eqs. 4.6-4.7): the signal-velocity pair form,
    whose quadratic term alpha beta w^2 carries alpha (beta tied to alpha;
    with `pair_form=mu` the Monaghan & Gingold 1983 form with beta alpha_ab,
    the beta = 2 alpha rule of Morris & Monaghan 1997);
  * Balsara (1995, JCP 121, 357, eq. 4.1): the shear weight of the pair term
    (Sandnes et al. 2025, REMIX, weight their reconstruction-based viscosity against
    shear; the weight here is Balsara's own, REMIX's equations not checked).

What is new here is the approach trigger.  A switch that starts at alpha = 0 and
waits for d(div v)/dt lets two cold streams overlap before it wakes (`cd10` pairs
at Mach 10 and 100 in the stability matrix).  In the density pass, for each
neighbour b of a (previous step's gradient (grad v)_a, x_hat = x_ab / r):
    w_ab      = v_ab . x_hat,                 w_lin,ab = r x_hat.(grad v)_a.x_hat,
    q_a       = max_b max(0, w_lin,ab - w_ab) / ((c_a + c_b)/2 + |w_lin,ab|),
the approach speed that the particle's own linear velocity field does not
predict, in units of the sound speed plus the linear part.  It vanishes in any
linear flow (uniform compression included, as D_a does), is second order in r/L
in a smooth curved flow (Noh's converging pre-shock gas: q ~ h/r), and is
~2 Mach when a stream first meets another (the old gradient knows nothing of it):
    alpha_app,a = alpha_max q_a^2 / (q_a^2 + q_0^2),
    alpha_a    -> max(alpha_a, alpha_app,a)     after the Gasoline2 update.
So alpha is up in the step in which the streams enter each other's kernels,
one kernel radius before they would pair.  Measured, that is not enough in the
signal form (docs/proposed.md, "The stability matrix checked at every step"):
at Mach 10 the first particles have alpha = 1.65 from the second step and still
pass through each other (min r/h 4e-4), since the signal-form pair force falls
with grad W as r -> 0; `initial=alpha_max` or `pair_form=mu` keep them apart.
The pair term, for w^R_ab < 0:
    v^R_ab   = v_ab - 1/2 Phi_ab [(grad v)_a + (grad v)_b] . x_ab      (MAGMA2 eq. 17)
    alpha_ab = (alpha_a + alpha_b)/2 (B_a + B_b)/2,
    B_a      = |div v|_a / (|div v|_a + |curl v|_a + 1e-4 c_a / h_a)   (Balsara eq. 4.1)
    Pi_ab    = -alpha_ab (c_a + c_b - beta w^R_ab) w^R_ab / (rho_a + rho_b)
with div v and curl v of B_a taken from the same linearly exact (grad v)_a (trace
and antisymmetric part), so the model needs no other derivative product.  Time
step: the common rule of `_forms.py` with this alpha_ab and w^R.

Defaults, tuned on the round-two tuning set of docs/proposed.md (Sod n = 200,
thesis tube n = 100, Noh 2D n = 20, colliding flows Mach 30, Gresho n = 24,
mcnally_kh n = 20; media/proposed_round2.md): alpha_min = 0.1, l_decay = 0.05
(alpha decays over ~ 1/l = 20 h / c behind a shock), q_0 = 1, alpha_max = 2,
beta = 2, van Leer limiter with the close-pair factor of `rosswog15`,
pair_form = signal.  All pair quantities are symmetric in a <-> b, so
momentum and energy are conserved pair by pair.
"""

import taichi as ti

from ..config import LIMITERS, Param
from .balsara import balsara_from_gradient
from ._forms import Reconstruction, form_pair, pair_form_param
from .wadsley17 import Wadsley2017


@ti.data_oriented
class ReconstructedWadsley(Reconstruction, Wadsley2017):
    name = "recon_ws"
    summary = ("proposed (round two): reconstructed jump, Gasoline2 detector plus an "
               "approach trigger, Balsara weight")
    reference = ("this code (docs/proposed.md, round two), after Rosswog 2020, MNRAS 498, "
                 "4230; Wadsley+ 2017, MNRAS 471, 2357; Balsara 1995, JCP 121, 357")
    proposed = True
    params = {
        **Wadsley2017.params,
        "alpha_min": Param(0.1, "floor on alpha_a (tuned: 0.1)", lo=0.0, hi=10.0),
        "beta": Param(2.0, "beta in v_sig = c_a + c_b - beta w^R (quadratic term alpha beta)",
                      lo=0.0, hi=20.0),
        "l_decay": Param(0.05, "decay rate l in d alpha/dt = -(alpha - alpha_loc) l c / h "
                               "(tuned: 0.05; Gasoline2: 0.2)",
                         lo=1e-4, hi=10.0),
        "q0": Param(1.0, "approach threshold q_0 of alpha_app = alpha_max q^2/(q^2 + q_0^2)",
                    lo=1e-3, hi=100.0),
        "eta_fold": Param(0.2, "width of the close-pair factor (CRKSPH eq. 51)",
                          lo=1e-3, hi=10.0),
        "limiter": Param("van_leer", "slope limiter Phi(A_ab)", choices=LIMITERS),
        "eta_damping": Param(True, "close-pair factor of MAGMA2 eq. 23 on Phi_ab"),
        "pair_form": pair_form_param("signal"),
        # round two was tuned and reported with the strain-axis normal
        "normal": Param("strain", "shock normal n of the Gasoline2 D: the principal "
                        "compression axis of S (round two) or along grad P (Gasoline2)",
                        choices=("pressure", "strain")),
    }

    # the approach ratio reads (grad v)_a of the previous step in the density pass
    previous_products = frozenset({"grad_v"})

    @classmethod
    def layout(cls, values: dict) -> tuple[frozenset, int]:
        needs, n = super().layout(values)
        return needs, n + 2                      # + approach ratio q_a, Balsara B_a

    def allocate(self) -> None:
        Wadsley2017.allocate(self)
        # after the detector's slots: numerator and denominator of the largest q so far
        self.q_slot = self.density_slots
        self.density_slots += 2
        self.allocate_reconstruction()
        self.q_i = self.s.add("recon_ws_q", restart=False)
        self.B_i = self.s.add("recon_ws_balsara", snapshot="BalsaraSwitch", restart=False)

    def initialise(self) -> None:
        Wadsley2017.initialise(self)
        self.s.set("recon_ws_q", 0.0)
        self.s.set("recon_ws_balsara", 1.0)

    # ---- density pass: CD10's R_a and v_sig,a, and the approach ratio q_a ----
    @ti.func
    def density_pair(self, i, j, dx, r, ir, dv, f, df, acc: ti.template()):
        Wadsley2017.density_pair(self, i, j, dx, r, ir, dv, f, df, acc)
        b = ti.static(self.hook_base + self.q_slot)
        if r > 0.0:
            # r w_ab and r w_lin,ab: q = max(0, w_lin - w) / (c_ab + |w_lin|) with both
            # sides times r
            rw = dv.dot(dx)
            # (grad v)_a of the previous step: only this thread writes it, after the pass
            rw_lin = dx.dot(self.s.grad_v[i] @ dx)
            c_ab = 0.5 * (self.s.c[i] + self.s.c[j])     # c is set before the pass's loop
            num = ti.max(0.0, rw_lin - rw)
            den = r * c_ab + ti.abs(rw_lin)
            # keep the pair of largest num / den, compared by cross-multiplication (both
            # den > 0): no division per pair; the first pair with den > 0 seeds it
            take = den > 0.0 and (num * acc.hk[b + 1] > acc.hk[b] * den
                                  or acc.hk[b + 1] == 0.0)
            acc.hk[b] = ti.select(take, num, acc.hk[b])
            acc.hk[b + 1] = ti.select(take, den, acc.hk[b + 1])

    @ti.func
    def density_store(self, i, acc):
        Wadsley2017.density_store(self, i, acc)
        b = ti.static(self.hook_base + self.q_slot)
        q = 0.0 * acc.hk[b]
        if acc.hk[b + 1] > 0.0:
            q = acc.hk[b] / acc.hk[b + 1]
        self.q_i[i] = q

    # ---- per particle: Gasoline2 update, then the approach trigger and B_a ----
    @ti.func
    def update(self, i, dt):
        Wadsley2017.update(self, i, dt)
        self.B_i[i] = balsara_from_gradient(self.s, i)
        if dt > 0.0:
            q = self.q_i[i] / self.q0[None]
            a_app = self.alpha_max[None] * q * q / (1.0 + q * q)
            self.alpha_i[i] = ti.max(self.alpha_i[i], a_app)

    # ---- pair term: the reconstructed jump in the chosen form, Balsara-weighted alpha ----
    @ti.func
    def pair(self, i, j, dx, r, dv):
        dv_r, _phi = self.reconstructed_jump(i, j, dx, r, dv)
        alpha_ab = 0.25 * (self.alpha_i[i] + self.alpha_i[j]) * (self.B_i[i] + self.B_i[j])
        beta = self.beta[None]
        return form_pair(self.s, self.opt_pair_form, i, j, dv_r.dot(dx), r, alpha_ab,
                         beta, beta * alpha_ab, self.eps[None])


MODEL = ReconstructedWadsley
