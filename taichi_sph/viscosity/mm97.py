"""Morris & Monaghan (1997), J. Comput. Phys. 136, 41: a per-particle alpha_a,

    d alpha_a/dt = -(alpha_a - alpha_min)/tau_a + S_a,    tau_a = h_a / (C c_a),

C = `decay` (0.1; the paper's range 0.1-0.2), with the source
    "mm97":      S_a = f max(-div v_a, 0)
    "rosswog00": S_a = f (alpha_max - alpha_a) max(-div v_a, 0)   (Rosswog et al. 2000,
                 A&A 360, 171), f = `source_factor` (1).
Pair term (MM97 used Monaghan 1992, ARA&A 30, 543, eq. 4.2 with beta = 2 alpha):
    alpha_ab = (alpha_a + alpha_b)/2, beta_ab = beta alpha_ab,
    Pi_ab = (-alpha_ab c_ab mu_ab + beta_ab mu_ab^2)/rho_ab,  mu_ab = h_ab v_ab.x_ab/(r^2 + eps h_ab^2);
pair_form = "signal" uses Monaghan (1997, JCP 136, 298) instead: -alpha_ab v_sig w_ab/(2 rho_ab),
v_sig = c_a + c_b - beta w_ab.  Time-step signal speed: the common rule of `_forms.py`.

With the source frozen over a step the equation is linear, d alpha/dt = A - k alpha, and
is advanced exactly, so alpha moves monotonically toward A/k for any dt/tau (A/k is in
[alpha_min, alpha_max] for rosswog00; mm97 is capped at alpha_max).  Initial alpha is
alpha_min (`initial`): the switch must find shocks itself and quiet gas stays at alpha_min.
"""

import taichi as ti

from ..config import Param
from .base import ViscosityModel
from ._forms import form_pair, pair_form_param

SOURCES = ("mm97", "rosswog00")


@ti.data_oriented
class MorrisMonaghan1997(ViscosityModel):
    name = "mm97"
    summary = "Morris & Monaghan 1997: per-particle alpha, decays to alpha_min, driven by -div v"
    reference = ("Morris & Monaghan 1997, JCP 136, 41; Rosswog et al. 2000, A&A 360, 171; "
                 "Monaghan 1992, ARA&A 30, 543, eq. 4.2")
    params = {
        "alpha_min": Param(0.1, "floor alpha* that alpha decays to", lo=0.0, hi=10.0),
        "alpha_max": Param(1.5, "ceiling of alpha (rosswog00 target, mm97 cap)", lo=0.0, hi=10.0),
        "decay": Param(0.1, "C in the decay time tau = h / (C c)", lo=1e-4, hi=10.0),
        "source_factor": Param(1.0, "factor f on the source term", lo=0.0, hi=100.0),
        "beta": Param(2.0, "quadratic coefficient per unit alpha: beta_ab = beta alpha_ab "
                           "(mu form); v_sig = c_a + c_b - beta w_ab (signal form)",
                      lo=0.0, hi=20.0),
        "eps": Param(0.01, "singularity guard eps in r^2 + eps h^2 (mu form)", lo=1e-6, hi=1.0),
        "source": Param("mm97", "source term S_a", choices=SOURCES),
        "pair_form": pair_form_param("mu"),
        "initial": Param("alpha_min", "initial alpha of every particle",
                         choices=("alpha_min", "alpha_max")),
    }
    needs = frozenset({"div_v"})
    has_update = True
    alpha_field = True
    n_fields = 1               # alpha
    n_state_fields = 1

    def allocate(self) -> None:
        self.alpha_i = self.s.add("alpha", snapshot="ViscosityParameters", restart=True)

    def initialise(self) -> None:
        self.s.set("alpha", float(self.values[self.opt_initial]))

    # ---- Taichi hooks ----
    @ti.func
    def update(self, i, dt):
        a_min = self.alpha_min[None]
        a_max = self.alpha_max[None]
        f = self.source_factor[None]
        inv_tau = self.decay[None] * self.s.c[i] / self.s.h[i]      # 1/tau_a = C c_a / h_a
        conv = ti.max(-self.s.div_v[i], 0.0)
        # d alpha/dt = A - k alpha with the source frozen over the step
        k = inv_tau
        A = a_min * inv_tau
        if ti.static(self.opt_source == "rosswog00"):
            k += f * conv                                            # -f conv alpha
            A += f * conv * a_max                                    # +f conv alpha_max
        else:
            A += f * conv                                            # MM97: S = f conv
        a = self.alpha_i[i]
        x = k * dt
        phi = 1.0 - 0.5 * x          # (1 - e^-x)/x, series below 1e-6
        if x > 1e-6:
            phi = (1.0 - ti.exp(-x)) / x
        a += (A - k * a) * dt * phi                                  # exact over dt
        self.alpha_i[i] = ti.min(ti.max(a, a_min), a_max)

    @ti.func
    def pair(self, i, j, dx, r, dv):
        alpha_ab = 0.5 * (self.alpha_i[i] + self.alpha_i[j])
        beta = self.beta[None]                         # MM97: beta = 2 alpha (M92 eq. 4.2)
        return form_pair(self.s, self.opt_pair_form, i, j, dv.dot(dx), r, alpha_ab,
                         beta, beta * alpha_ab, self.eps[None])


MODEL = MorrisMonaghan1997
