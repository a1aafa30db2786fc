"""MAGMA2: Rosswog (2020a), MNRAS 498, 4230 ("The Lagrangian hydrodynamics code
MAGMA2", arXiv 1911.13093), its artificial viscosity on slope-limited
reconstructed velocities, with the per-particle alpha_a of the entropy-based
dissipation trigger of Rosswog (2020b), ApJ 898, 60 (arXiv 1912.01095).  The
ApJ equation numbers and constants below follow a published transcription of
that paper and agree with PySPH's implementation of the same trigger (its
gas-dynamics MAGMA2 scheme); they were not checked against the paper's text here.

Reconstruction (inherited from `rosswog15`, MAGMA2 eqs. 17, 21-23; ApJ eqs.
10-13 in its linear part): v^R_ab = v_ab - 1/2 Phi_ab [(grad v)_a + (grad v)_b] . x_ab,
Phi_ab the van Leer limiter times the close-pair factor.  The viscosity it enters
(ApJ eqs. 7-8, MAGMA2 eq. 15), for v^R_ab . x_ab < 0, per particle:
    mu_a = h_a v^R_ab . x_ab / (r^2 + eps h_a^2)          (eps = 0.1^2),
    Q_a  = alpha_a rho_a (-c_a mu_a + beta mu_a^2)          (beta = 2),
    Pi_ab = Q_a / rho_a^2 + Q_b / rho_b^2
(`form=magma2`, the default).  `form=mg83` applies alpha_ab = (alpha_a + alpha_b)/2
in the pair-mean mu form of Monaghan & Gingold (1983, eq. 4.1) with quadratic
coefficient beta alpha_ab; `pair_form=signal` the Monaghan (1997) signal form with
alpha_ab (with form=mg83 only: the per-particle pressures are a mu-form variant).
Time-step signal speed: the common rule of `_forms.py` with alpha_ab.

Trigger (ApJ 898, 60, eqs. 15-20), once per step after the density pass:
    s_a   = P_a / rho_a^gamma                                               (15)
    epsdot_a = |s_a^n - s_a^(n-1)| / s_a^(n-1) * tau_a / dt,   tau_a = h_a / c_a   (16)
    d alpha_a/dt = -(alpha_a - alpha_0) / (30 tau_a)                        (17)
    alpha_des,a = alpha_max S(x),   S(x) = 6 x^5 - 15 x^4 + 10 x^3          (18, 19)
    x = min(max((ln epsdot_a - l_0) / (l_1 - l_0), 0), 1),
    l_0 = ln 1e-4, l_1 = ln 5e-2                                            (20)
alpha_max = 1, alpha_0 = 0 (the paper's values).  alpha_a jumps up to alpha_des at
once and otherwise decays by eq. 17, integrated exactly over the step, never below
alpha_des; clipped to [alpha_min, alpha_max] (alpha_min is alpha_0).  An ideal
fluid conserves s exactly, so any change of s flags a "troubled" particle: one
passing a shock, or one whose motion has become noisy -- the same measure is the
paper's shock and noise trigger (no second, separate noise trigger is used here).

Conventions of this code:
  * h in tau_a is the paper's (footnote 2: the kernel reaches 2 h), i.e. half the
    support radius: tau_a = zeta h_a / (2 c_a); the thresholds l_0, l_1 were set
    with it.  mu_a uses this code's h_a, as `rosswog15` does.
  * gamma in eq. 15 is the equation of state's own, read per particle as
    rho_a c_a^2 / P_a (c^2 = gamma P / rho), so it follows the run-time tunable.
  * s^(n-1) is the value at the previous update, one step dt earlier; a dt = 0
    call (start) only seeds it when unset.  Particles with P = 0 (cold gas)
    carry no entropy signal: epsdot = 0 there.
  * A step shorter than half the last measured interval (one cut short to land
    on an output time) is not measured alone: it is merged with the steps after
    it until the interval reaches that half, and eq. 16 is taken over the whole
    interval (alpha decays by eq. 17 every step).  Measured alone, the error of
    the smoothing-length solve (not proportional to dt) divided by a tiny dt
    reads as an entropy rate: on Sod (n = 200, f64) one step of 1e-3 of the
    Courant step lifted alpha in the undisturbed gas from 1e-4 to 1.
  * The trigger needs an adiabatic gas: eos=isothermal is refused (`physics.py`);
    eps_low <= eps_high is required (`registry.check_across`); with eps_low =
    eps_high eq. 20 is a step at that rate.
  * MAGMA2's quadratic reconstruction, its matrix-inversion gradients and its
    artificial conductivity are not part of this model (conductivity=price08 runs
    beside it).
"""

import taichi as ti

from ..config import Param
from ..kernels import Kernel
from ._forms import form_pair, particle_mu, viscous_speed
from .rosswog15 import Rosswog2015

_UNSET = -1.0          # marks an unseeded s^(n-1) (an entropy is never negative)


@ti.data_oriented
class Magma2(Rosswog2015):
    name = "magma2"
    summary = ("MAGMA2 (Rosswog 2020): reconstructed-jump AV, alpha from the entropy "
               "trigger")
    reference = ("Rosswog 2020, MNRAS 498, 4230, eqs. 15-17, 21-23; Rosswog 2020, ApJ 898, "
                 "60, eqs. 7-8, 15-20")
    params = {
        "alpha_max": Param(1.0, "alpha_max of alpha_des (ApJ eq. 18: 1)", lo=0.0, hi=10.0),
        "alpha_min": Param(0.0, "floor alpha_0 that alpha decays to (ApJ eq. 17: 0)",
                           lo=0.0, hi=10.0),
        "beta": Param(2.0, "quadratic coefficient per unit alpha (ApJ eq. 7: 2)",
                      lo=0.0, hi=20.0),
        "eps": Rosswog2015.params["eps"],
        "eps_low": Param(1e-4, "epsdot below which the trigger is off: l_0 = ln eps_low "
                               "(ApJ eq. 20)", lo=1e-12, hi=1.0),
        "eps_high": Param(5e-2, "epsdot at which alpha_des = alpha_max: l_1 = ln eps_high "
                                "(ApJ eq. 20)", lo=1e-10, hi=100.0),
        "decay": Param(30.0, "decay time in units of tau = h / c (ApJ eq. 17: 30)",
                       lo=1e-3, hi=1e4),
        "eta_fold": Rosswog2015.params["eta_fold"],
        "limiter": Rosswog2015.params["limiter"],
        "eta_damping": Rosswog2015.params["eta_damping"],
        "form": Param("magma2", "viscosity the reconstructed jump enters: magma2 "
                                "(per-particle Q_a, ApJ eq. 7) or mg83 (pair mean)",
                      choices=("magma2", "mg83")),
        "initial": Param("alpha_min", "initial alpha of every particle",
                         choices=("alpha_min", "alpha_max")),
        "pair_form": Rosswog2015.params["pair_form"],
    }
    exclusions = Rosswog2015.exclusions
    needs = frozenset({"grad_v"})
    has_update = True
    alpha_field = True
    n_fields = 4               # alpha, s^(n-1), its age, the last measured interval
    n_state_fields = 4         # all four

    def allocate(self) -> None:
        self.allocate_reconstruction()
        self.zeta = Kernel(self.physics.kernel, self.dim).zeta
        self.alpha_i = self.s.add("alpha", snapshot="ViscosityParameters", restart=True)
        self.s_prev = self.s.add("magma2_s_prev", restart=True)
        # time since s_prev was taken, and the interval of the last measurement
        self.dt_span = self.s.add("magma2_dt_span", restart=True)
        self.dt_last = self.s.add("magma2_dt_last", restart=True)

    def initialise(self) -> None:
        self.s.set("alpha", float(self.values[self.opt_initial]))
        self.s.set("magma2_s_prev", _UNSET)
        self.s.set("magma2_dt_span", 0.0)
        self.s.set("magma2_dt_last", 0.0)

    # ---- the trigger: ApJ eqs. 15-20 ----
    @ti.func
    def entropy(self, i):
        """s_a = P_a / rho_a^gamma (eq. 15), gamma = rho_a c_a^2 / P_a; 0 for P_a <= 0."""
        P = self.s.P[i]
        rho = self.s.rho[i]
        s = 0.0 * P
        if P > 0.0:
            c = self.s.c[i]
            s = P * ti.exp(-(rho * c * c / P) * ti.log(rho))
        return s

    @ti.func
    def desired_alpha(self, epsdot):
        """alpha_max S(x) of eqs. 18-20."""
        x = 0.0 * epsdot
        if epsdot > 0.0:
            l0 = ti.log(self.eps_low[None])
            width = ti.max(ti.log(self.eps_high[None]) - l0, 1e-12)
            x = ti.min(ti.max((ti.log(epsdot) - l0) / width, 0.0), 1.0)
        return self.alpha_max[None] * x * x * x * ((6.0 * x - 15.0) * x + 10.0)

    @ti.func
    def update(self, i, dt):
        s_new = self.entropy(i)
        prev = self.s_prev[i]
        if dt > 0.0 and prev >= 0.0:
            tau = 0.5 * self.zeta * self.s.h[i] / ti.max(self.s.c[i], 1e-30)
            a_min = self.alpha_min[None]
            alpha = a_min + (self.alpha_i[i] - a_min) * ti.exp(-dt / (self.decay[None] * tau))
            span = self.dt_span[i] + dt
            if span >= 0.5 * self.dt_last[i]:
                # a full step (or a short one merged with those after it): eq. 16 over it
                epsdot = 0.0 * dt
                if prev > 0.0:
                    epsdot = ti.abs(s_new - prev) / prev * tau / span           # eq. 16
                alpha = ti.max(alpha, self.desired_alpha(epsdot))               # instant up
                self.s_prev[i] = s_new
                self.dt_last[i] = span
                span = 0.0
            self.dt_span[i] = span
            self.alpha_i[i] = ti.min(ti.max(alpha, a_min), self.alpha_max[None])
        elif prev < 0.0:                                   # seed s^(n-1) (dt = 0 calls)
            self.s_prev[i] = s_new

    # ---- pair term: ApJ eqs. 7-8 on the reconstructed jump ----
    @ti.func
    def pair(self, i, j, dx, r, dv):
        dv_r, _phi = self.reconstructed_jump(i, j, dx, r, dv)
        vx = dv_r.dot(dx)
        a_i = self.alpha_i[i]
        a_j = self.alpha_i[j]
        alpha_ab = 0.5 * (a_i + a_j)
        beta = self.beta[None]
        pi_ab = 0.0 * vx
        vsig = 0.0 * vx
        if ti.static(self.opt_form == "mg83" or self.opt_pair_form == "signal"):
            pi_ab, vsig = form_pair(self.s, self.opt_pair_form, i, j, vx, r, alpha_ab, beta,
                                    beta * alpha_ab, self.eps[None])
        else:
            vsig = viscous_speed(self.s, i, j, vx / r, alpha_ab, beta)
            if vx < 0.0:
                mu_i, mu_j = particle_mu(self.s, i, j, vx, r, self.eps[None])  # eq. 8
                # Q_a / rho_a^2 = alpha_a (-c_a mu_a + beta mu_a^2) / rho_a   (eq. 7)
                pi_ab = (a_i * (-self.s.c[i] * mu_i + beta * mu_i * mu_i) / self.s.rho[i]
                         + a_j * (-self.s.c[j] * mu_j + beta * mu_j * mu_j) / self.s.rho[j])
        return pi_ab, vsig


MODEL = Magma2
