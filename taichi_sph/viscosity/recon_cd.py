"""recon_cd: a Cullen-Dehnen switched viscosity acting on slope-limited
reconstructed velocities -- the model this code proposes (docs/proposed.md).

Two published remedies attack the two unwanted effects of artificial viscosity
from different sides, and each leaves the other effect in place:
  * a time-dependent alpha_a switched on by the shock detector of Cullen &
    Dehnen (2010, MNRAS 408, 669, eqs. 13-18, B11) -- alpha falls to zero in
    smooth flow and is limited in shear (no spurious heating there), but
    behind a shock it decays over ~1/l smoothing lengths while the raw pair
    jump v_ab still counts every particle-scale velocity difference, so the
    post-shock ringing is damped only as long as alpha stays up;
  * the slope-limited reconstruction of Rosswog (2015, MNRAS 448, 3628, sec.
    2.3; 2020, MNRAS 498, 4230, eqs. 17, 21-23) and Frontiere, Raskin & Owen
    (2017, JCP 332, 160, eq. 51) -- the viscosity sees only the jump left
    after both velocities are extrapolated linearly to the pair midpoint, zero
    in any linear velocity field (no dissipation of sound or shear), the whole
    jump where neighbouring slopes disagree (shocks, particle noise) -- but
    with a constant alpha = 1 it dissipates every disagreement at full
    strength, in a converging flow as much as at a shock.
recon_cd applies the viscosity to the reconstructed jump and scales it by the
switched alpha:
    w^R_ab   = v^R_ab . x_ab / r_ab,  v^R_ab = v_ab - 1/2 Phi_ab [(grad v)_a + (grad v)_b] . x_ab
    Pi_ab    = -alpha_ab v_sig,ab w^R_ab / (rho_a + rho_b)    for w^R_ab < 0,
    v_sig,ab = c_a + c_b - beta w^R_ab                        (Monaghan 1997, JCP 136, 298)
with alpha_a evolved exactly as in `cd10` (same detector, limiter, decay and
parameters: this class inherits them), and
    alpha_ab = max(alpha_a, alpha_b)       (pairing "max", default) or their mean ("mean").
The maximum lets a pair dissipate as soon as either particle sees the shock,
so the front is caught one particle earlier than with the mean; the
reconstruction then keeps the pair term from acting on the smooth part of
the flow on either side of it.  A noise floor alpha_noise (default 0.1) acts
only where the reconstruction gives up (Phi_ab = 0: slopes of opposite sign,
i.e. particle-scale noise such as post-shock ringing):
    alpha_ab = max(alpha_ab, alpha_noise (1 - Phi_ab)),
so ringing behind a shock keeps being damped after alpha_a has decayed,
while linear flows (Phi = 1) see no floor at all.

All pair quantities are symmetric in a <-> b (Phi_ab is, by the symmetric
limiters), so momentum and energy stay conserved pair by pair.
"""

import taichi as ti

from ..config import Param
from ._forms import Reconstruction, mu_form, signal_form
from .cd10 import CullenDehnen2010


@ti.data_oriented
class ReconstructedCD(Reconstruction, CullenDehnen2010):
    name = "recon_cd"
    summary = ("proposed: Cullen-Dehnen switched alpha on slope-limited reconstructed "
               "velocities, with a noise floor")
    reference = ("this code (docs/proposed.md), after Cullen & Dehnen 2010, MNRAS 408, 669 "
                 "and Rosswog 2020, MNRAS 498, 4230")
    # defaults: the tuning of docs/proposed.md (Sod n = 200, thesis tube n = 100)
    params = {
        **CullenDehnen2010.params,
        "alpha_min": Param(1.0, "floor on alpha_a (tuned: 1; CD10 itself uses 0)",
                           lo=0.0, hi=10.0),
        "alpha_noise": Param(1.0, "alpha floor where the reconstruction gives up "
                                  "(times 1 - Phi_ab)", lo=0.0, hi=10.0),
        "eta_fold": Param(0.2, "width of the close-pair factor (CRKSPH eq. 51)",
                          lo=1e-3, hi=10.0),
        "limiter": Param("minmod", "slope limiter Phi(A_ab)", choices=("van_leer", "minmod")),
        "eta_damping": Param(True, "close-pair factor of MAGMA2 eq. 23 on Phi_ab"),
        "pairing": Param("max", "alpha_ab from alpha_a, alpha_b", choices=("max", "mean")),
        "form": Param("mu", "pair form: mu (MG83, beta mu^2 at constant beta) or signal "
                            "(Monaghan 1997, beta term scaled by alpha)",
                      choices=("mu", "signal")),
        "eps": Param(0.01, "singularity guard eps in r^2 + eps h^2 (mu form)", lo=1e-6, hi=1.0),
    }

    def allocate(self) -> None:
        CullenDehnen2010.allocate(self)
        self.allocate_reconstruction()

    @ti.func
    def pair(self, i, j, dx, r, dv):
        dv_r, phi = self.reconstructed_jump(i, j, dx, r, dv)
        w = dv_r.dot(dx) / r
        a_i = self.alpha_i[i]
        a_j = self.alpha_i[j]
        alpha_ab = 0.5 * (a_i + a_j)
        if ti.static(self.opt_pairing == "max"):
            alpha_ab = ti.max(a_i, a_j)
        alpha_ab = ti.max(alpha_ab, self.alpha_noise[None] * (1.0 - phi))
        pi_ab = 0.0 * w
        vsig = self.s.c[i] + self.s.c[j]
        if ti.static(self.opt_form == "signal"):
            pi_ab, vsig = signal_form(self.s, i, j, w, alpha_ab, self.beta[None])
        elif w < 0.0:
            pi_ab, vsig = mu_form(self.s, i, j, w * r, r, alpha_ab, self.beta[None],
                                  self.eps[None])
        return pi_ab, vsig


MODEL = ReconstructedCD
