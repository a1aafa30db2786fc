"""REMIX artificial viscosity: Sandnes, Eke, Kegerreis et al. (2025, MNRAS;
arXiv:2407.18587), eqs. 34 and 36-41, read alongside SWIFT's REMIX port
(src/hydro/REMIX/hydro_visc_difn.h), whose comments cite the same equations
(the numbers are those of that port; not checked against the journal text).

A constant alpha, beta viscosity on velocities reconstructed to the pair
midpoint, where the Balsara factor chooses the treatment per particle: in
compression (B_a -> 1) the raw jump and the full viscosity (shock capturing), in
shear (B_a -> 0) the reconstructed jump and 2/3 of it (noise smoothing).  With
x_ab = x_a - x_b, (grad v)_a the linearly exact gradient of this code and
    B_a   = |div v|_a / (|div v|_a + |curl v|_a + 1e-4 c_a / h_a)       (eq. 34; 0 where
            div v = 0), div v and curl v from the same (grad v)_a,
    A_ab  = x_ab.(grad v)_a.x_ab / x_ab.(grad v)_b.x_ab,
    Phi   = max(0, min(1, 4A/(1+A)^2)) exp(-[(eta_ab - eta_crit)/0.2]^2 for eta_ab <
            eta_crit)                                                   (eq. 37; the van
            Leer limiter and close-pair factor of `rosswog15`, eta_crit = 1/eta),
    v~_a  = v_a - 1/2 (1 - B_a) Phi (grad v)_a . x_ab,
    v~_b  = v_b + 1/2 (1 - B_b) Phi (grad v)_b . x_ab                    (eq. 36),
    mu_a  = min(0, h_a (v~_a - v~_b).x_ab / (r^2 + eps h_a^2))          (eq. 40; eps = 0.1^2),
    Q_a   = (a + b B_a) rho_a / 2 (-alpha c_a mu_a + beta mu_a^2)       (eq. 41),
    Pi_ab = (Q_a + Q_b) / (rho_a rho_b),
with alpha = 1.5, beta = 3, a = 2/3, b = 1/3 (REMIX's defaults).  In pure
compression of equal particles (B = 1) Pi_ab is the Monaghan & Gingold (1983) mu
form with alpha = 1.5, beta = 3 on the raw jump.  `pair_form=signal` puts the same
jump and the mean weight in the Monaghan (1997) form instead:
    Pi_ab = -alpha (a + b (B_a + B_b)/2) (c_a + c_b - beta w~) w~ / (rho_a + rho_b),
w~ = (v~_a - v~_b).x_ab / r < 0.

What differs from REMIX as a whole: REMIX evolves its density, takes every gradient
with linear-order reproducing kernels (its eqs. 30-35) and adds artificial
diffusion of u and rho (eqs. 42-47); here the density is this code's summation
density, (grad v)_a the engine's gradient, and diffusion of u is
`conductivity=price08`.  REMIX heats each particle with its own Q_a (du_a/dt gets
m_b Q_a/(rho_a rho_b) v_ab.gradW); the engine's force pass splits Pi_ab evenly
between the two, which conserves the same total energy.  Time-step signal speed:
the common rule of `_forms.py` with alpha (a + b (B_a + B_b)/2) and w~.
"""

import taichi as ti

from ..config import Param
from .base import ViscosityModel
from .balsara import balsara_from_gradient
from ._forms import Reconstruction, pair_form_param, particle_mu, signal_pi, viscous_speed


@ti.data_oriented
class Remix2025(Reconstruction, ViscosityModel):
    name = "remix25"
    summary = "REMIX (Sandnes+ 2025): Balsara-chosen raw or reconstructed jump, constant alpha"
    reference = "Sandnes et al. 2025, MNRAS (arXiv:2407.18587), eqs. 34, 36-41 (REMIX viscosity)"
    params = {
        "alpha": Param(1.5, "linear coefficient (REMIX: 1.5)", lo=0.0, hi=10.0),
        "beta": Param(3.0, "quadratic coefficient (REMIX: 3)", lo=0.0, hi=20.0),
        "eps": Param(0.01, "singularity guard eps in r^2 + eps h^2 (REMIX: 0.1^2)",
                     lo=1e-6, hi=1.0),
        "a_visc": Param(2.0 / 3.0, "weight a in Q_a = (a + b B_a) ... (REMIX: 2/3)",
                        lo=0.0, hi=10.0),
        "b_visc": Param(1.0 / 3.0, "weight b in Q_a = (a + b B_a) ... (REMIX: 1/3)",
                        lo=0.0, hi=10.0),
        "eta_fold": Param(0.2, "width of the close-pair factor (REMIX: sqrt(0.04))",
                          lo=1e-3, hi=10.0),
        "pair_form": pair_form_param("mu"),
    }
    needs = frozenset({"grad_v"})
    n_fields = 1                                  # B_a
    has_update = True
    # the reconstruction of `_forms.Reconstruction` with REMIX's limiter, always damped
    opt_limiter = "van_leer"
    opt_eta_damping = True

    def allocate(self) -> None:
        self.allocate_reconstruction()
        self.B_i = self.s.add("remix_balsara", snapshot="BalsaraSwitch", restart=False)

    def initialise(self) -> None:
        self.s.set("remix_balsara", 1.0)

    @ti.func
    def update(self, i, dt):
        self.B_i[i] = balsara_from_gradient(self.s, i)                     # eq. 34

    @ti.func
    def pair(self, i, j, dx, r, dv):
        phi, ua, ub = self.limited_slopes(i, j, dx, r)                       # eq. 37
        Bi = self.B_i[i]
        Bj = self.B_i[j]
        dv_r = dv - 0.5 * phi * ((1.0 - Bi) * ua + (1.0 - Bj) * ub)         # eq. 36
        vx = dv_r.dot(dx)
        w = vx / r
        alpha = self.alpha[None]
        beta = self.beta[None]
        a = self.a_visc[None]
        b = self.b_visc[None]
        w_i = a + b * Bi
        w_j = a + b * Bj
        alpha_ab = alpha * 0.5 * (w_i + w_j)
        pi_ab = 0.0 * vx
        if ti.static(self.opt_pair_form == "mu"):
            if vx < 0.0:
                mu_i, mu_j = particle_mu(self.s, i, j, vx, r, self.eps[None])  # eq. 40
                # (Q_a + Q_b) / (rho_a rho_b), Q_a = w_a rho_a / 2 q_a      (eq. 41)
                q_i = -alpha * self.s.c[i] * mu_i + beta * mu_i * mu_i
                q_j = -alpha * self.s.c[j] * mu_j + beta * mu_j * mu_j
                pi_ab = 0.5 * (w_i * q_i / self.s.rho[j] + w_j * q_j / self.s.rho[i])
        else:
            pi_ab = signal_pi(self.s, i, j, w, alpha_ab, beta)
        return pi_ab, viscous_speed(self.s, i, j, w, alpha_ab, beta)


MODEL = Remix2025
