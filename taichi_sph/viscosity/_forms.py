"""The two pair forms every model may use, and the one time-step rule.

mu form (Monaghan & Gingold 1983, JCP 52, 374, eq. 4.1; Monaghan 1992, ARA&A 30,
543, eq. 4.2), for approaching pairs (vx = v_ab . x_ab < 0):
    mu_ab = h_ab vx / (r^2 + eps h_ab^2),   Pi_ab = (-alpha c_ab mu_ab + beta_mu mu_ab^2) / rho_ab
signal-velocity form (Monaghan 1997, JCP 136, 298, eqs. 4.6-4.7), for w_ab < 0:
    v_sig = c_a + c_b - beta w_ab,          Pi_ab = -alpha v_sig w_ab / (2 rho_ab)
alpha and beta may be per-pair values (e.g. means of per-particle alphas).  A
model picks its form at compile time with the option `pair_form` ("mu" or
"signal"; `pair_form_param`), the same name in every model; beta_mu is the
quadratic coefficient of the mu form (beta for constant-alpha models, beta alpha_ab
for switched ones, the beta = 2 alpha rule of Morris & Monaghan 1997).

Time step (one rule for every model and both forms): each pair reports the
viscous signal speed
    v_visc,ab = alpha_ab (c_a + c_b - beta min(0, w_ab))
(Monaghan 1997 eq. 4.6 scaled by the pair's own alpha_ab and with the model's own
beta, w_ab the jump the viscosity acts on), and the force pass takes
v_sig,a = max_b max(c_a + c_b - beta_sig min(0, w_ab), v_visc,ab) (`forces.py`,
`integrator.py`).  It does not depend on the form, so at equal alpha, beta and CFL
the mu and signal forms take the same Courant step; doubling alpha halves it where
the viscosity dominates (the signal form's Pi_ab is v_visc,ab |w_ab| / (2 rho_ab):
the step keeps the viscous update explicit-stable).
"""
import taichi as ti

from ..config import LIMITERS, PAIR_FORMS, Param, pair_form_param  # noqa: F401 (re-exported)

@ti.func
def viscous_speed(s: ti.template(), i, j, w, alpha, beta):
    """v_visc,ab = alpha_ab (c_a + c_b - beta min(0, w_ab)): the time-step rule."""
    return alpha * (s.c[i] + s.c[j] - beta * ti.min(w, 0.0))


@ti.func
def mu_pi(s: ti.template(), i, j, vx, r, alpha, beta_mu, eps):
    """Pi_ab of the mu form; call only for vx < 0."""
    h_ab = 0.5 * (s.h[i] + s.h[j])
    c_ab = 0.5 * (s.c[i] + s.c[j])
    rho_ab = 0.5 * (s.rho[i] + s.rho[j])
    mu = h_ab * vx / (r * r + eps * h_ab * h_ab)
    return (-alpha * c_ab * mu + beta_mu * mu * mu) / rho_ab


@ti.func
def particle_mu(s: ti.template(), i, j, vx, r, eps):
    """(mu_a, mu_b), each particle at its own h: mu_a = h_a vx / (r^2 + eps h_a^2), for
    models whose viscous pressure is per particle (Rosswog 2020, MNRAS 498, 4230, eq. 8;
    Sandnes et al. 2025, eq. 40); call only for vx < 0."""
    hi = s.h[i]
    hj = s.h[j]
    return hi * vx / (r * r + eps * hi * hi), hj * vx / (r * r + eps * hj * hj)


@ti.func
def signal_pi(s: ti.template(), i, j, w, alpha, beta):
    """Pi_ab of the signal-velocity form; 0 for receding pairs."""
    pi_ab = 0.0 * w
    if w < 0.0:
        v_sig = s.c[i] + s.c[j] - beta * w
        pi_ab = -alpha * v_sig * w / (s.rho[i] + s.rho[j])     # 2 rho_ab = rho_a + rho_b
    return pi_ab


@ti.func
def form_pair(s: ti.template(), form: ti.template(), i, j, vx, r, alpha, beta, beta_mu, eps):
    """(Pi_ab, v_visc,ab) of the pair in `form` ("mu" / "signal"), vx = v_ab . x_ab."""
    w = vx / r
    pi_ab = 0.0 * w
    if ti.static(form == "mu"):
        if vx < 0.0:
            pi_ab = mu_pi(s, i, j, vx, r, alpha, beta_mu, eps)
    else:
        pi_ab = signal_pi(s, i, j, w, alpha, beta)
    return pi_ab, viscous_speed(s, i, j, w, alpha, beta)


class Reconstruction:
    """Slope-limited reconstruction of the pair velocity jump, shared by the
    models that apply their viscosity to it (`rosswog15`, `recon_cd`).

    Rosswog (2020, MNRAS 498, 4230, eqs. 17, 21-23); Frontiere, Raskin & Owen
    (2017, JCP 332, 160, eq. 51).  With (grad v)_a the linearly exact gradient
    and x_ab = x_a - x_b,
        A_ab = x_ab.(grad v)_a.x_ab / x_ab.(grad v)_b.x_ab,
    and, applied to the mean slope as 1/2 Phi (s_a + s_b) with s = x_ab.(grad v).x_ab,
        van_leer:    Phi = min(1, 4A/(1+A)^2)   -> 1/2 Phi (s_a + s_b) = 2 s_a s_b/(s_a + s_b)
                     (the harmonic mean: the van Leer limiter),
        minmod:      Phi = 2 min(A, 1)/(1 + A)  -> 1/2 Phi (s_a + s_b) = min(s_a, s_b)
                     (the minmod limiter),
        minmod_half: Phi = min(A, 1/A)          -> 1/2 Phi (s_a + s_b) = min(s_a, s_b)(1 + A')/2,
                     A' = min(A, 1/A): between 1/2 and 1 times minmod, more diffusive than
                     minmod (this code's `minmod` before the correction; kept for
                     comparison with earlier runs),
    all 0 for A <= 0 (slopes of opposite sign) and symmetric in A <-> 1/A (Pi_ab = Pi_ba),
    times exp(-[(eta_ab - eta_crit)/eta_fold]^2) for eta_ab = min(r/h_a, r/h_b) <
    eta_crit = 1/eta (eq. 23), and the reconstructed jump is
        v^R_ab = v_ab - 1/2 Phi_ab [(grad v)_a + (grad v)_b] . x_ab.
    The host class needs the options `opt_limiter`, `opt_eta_damping`, the 0-d
    tunable `eta_fold` and calls `allocate_reconstruction()`.
    """
    LIMITERS = LIMITERS

    def allocate_reconstruction(self) -> None:
        # eta_crit = mean spacing / h = 1 / eta: a property of the set-up, not a tunable
        self.eta_crit = self.s.scalar(value=1.0 / self.physics.eta_value)

    @ti.func
    def limited_slopes(self, i, j, dx, r):
        """(Phi_ab, (grad v)_a . x_ab, (grad v)_b . x_ab) of the pair i, j: the limiter of
        MAGMA2 eqs. 21-23 and the two projections it is made of, which the jump reuses."""
        ua = self.s.grad_v[i] @ dx
        ub = self.s.grad_v[j] @ dx
        return self._limiter(i, j, r, dx.dot(ua), dx.dot(ub)), ua, ub

    @ti.func
    def _limiter(self, i, j, r, sa, sb):
        """Slope limiter Phi_ab of the pair i, j (MAGMA2 eqs. 21-23) from the slopes
        s_a = x_ab.(grad v)_a.x_ab and s_b (eq. 22).  With A = s_a / s_b > 0 each limiter
        is written with a single division:
            van_leer:    4A/(1+A)^2          = 4 s_a s_b / (s_a + s_b)^2   (<= 1 always),
            minmod:      2 min(A,1)/(1+A)    = 2 min(|s_a|,|s_b|) / (|s_a| + |s_b|),
            minmod_half: min(A, 1/A)         = min(|s_a|,|s_b|) / max(|s_a|,|s_b|)."""
        phi = 0.0 * sa
        # opposite or vanishing slopes: A <= 0, no reconstruction (raw jump)
        if sa * sb > 0.0:
            if ti.static(self.opt_limiter == "van_leer"):
                t = sa + sb
                phi = 4.0 * sa * sb / (t * t)                                   # eq. 21
            else:
                aa = ti.abs(sa)
                ab = ti.abs(sb)
                if ti.static(self.opt_limiter == "minmod"):
                    phi = 2.0 * ti.min(aa, ab) / (aa + ab)
                else:                                            # minmod_half
                    phi = ti.min(aa, ab) / ti.max(aa, ab)
        if ti.static(self.opt_eta_damping):
            # eta_ab = min(r/h_a, r/h_b) = r / max(h_a, h_b) < eta_crit (eqs. 21, 23);
            # the test is made before the division, which most pairs then skip
            h_ab = ti.max(self.s.h[i], self.s.h[j])
            if r < self.eta_crit[None] * h_ab:
                q = (r / h_ab - self.eta_crit[None]) / self.eta_fold[None]
                phi *= ti.exp(-q * q)
        return phi

    @ti.func
    def reconstructed_jump(self, i, j, dx, r, dv):
        """(v^R_a - v^R_b at the pair midpoint (MAGMA2 eq. 17, linear part), Phi_ab)."""
        phi, ua, ub = self.limited_slopes(i, j, dx, r)
        return dv - 0.5 * phi * (ua + ub), phi
