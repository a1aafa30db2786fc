"""SPHENIX viscosity switch: Borrow, Schaller, Bower & Schaye (2022), MNRAS 511,
2367 (its artificial-viscosity switch; equation numbers not checked against the
paper text), as implemented in SWIFT's SPHENIX scheme,
which is the reading taken here:

    S_a         = H_a^2 max(0, -d(div v)_a/dt)   if (div v)_a < 0, else 0
    alpha_loc,a = alpha_max S_a / (c_a^2 + S_a)
    alpha_a    -> alpha_loc,a                           if alpha_a < alpha_loc,a
    alpha_a    -> alpha_loc,a + (alpha_a - alpha_loc,a) exp(-dt / tau_a)  otherwise,
    tau_a       = H_a / (l c_a),  l = 0.05 (SWIFT's `viscosity_length` for SPHENIX),
    alpha_a     = max(alpha_a, alpha_min),
with H_a = zeta h_a the kernel support radius and d(div v)/dt the difference of
div v over the last step (SPHENIX: "calculated explicitly, using the value from
the previous step"; CD10 sec. 3 with the simple time derivative).

Decay time: we take SWIFT's tau = H/(l c) with the sound speed c_a, not Cullen &
Dehnen's tau = H/(2 l v_sig) (CD10 eq. 16); the exponential is the exact solution
of d alpha/dt = -(alpha - alpha_loc)/tau over dt (SWIFT uses the implicit Euler
step of the same equation), so it is stable for any dt.

Pair term (SPHENIX, after Price 2012, JCP 231, 759, eq. 103): the signal-velocity
form with beta = 3 and the Balsara (1995, JCP 121, 357) factor folded into alpha,
    alpha_ab = (alpha_a + alpha_b)/2 (B_a + B_b)/2,
    B_a = |div v|_a / (|div v|_a + |curl v|_a + 1e-4 c_a/h_a),
    Pi_ab = -alpha_ab (c_a + c_b - beta w_ab) w_ab / (rho_a + rho_b)    (w_ab < 0).
`pair_form=mu` applies alpha_ab in the Monaghan & Gingold (1983) form with the
quadratic coefficient beta alpha_ab; `balsara_factor=false` drops the B factor.
Time-step signal speed: the common rule of `_forms.py`.

SPHENIX's thermal diffusion (its artificial conduction, with the viscosity-based
diffusion limiter) is not part of this model: run `conductivity=price08` for the
switchable conductivity of Price (2008) beside it.
"""

import taichi as ti

from ..config import Param
from ..kernels import Kernel
from .balsara import balsara_value
from .base import ViscosityModel
from ._forms import form_pair, pair_form_param

_UNSET = 1e30          # marks an unseeded (div v)^(n-1); representable in f32


@ti.data_oriented
class Sphenix2022(ViscosityModel):
    name = "sphenix22"
    summary = "SPHENIX (Borrow+ 2022): alpha from d(div v)/dt, Balsara factor, beta = 3"
    reference = "Borrow, Schaller, Bower & Schaye 2022, MNRAS 511, 2367 (SWIFT SPHENIX)"
    params = {
        "alpha_max": Param(2.0, "alpha_max of alpha_loc (SPHENIX: 2)", lo=0.0, hi=10.0),
        "alpha_min": Param(0.0, "floor on alpha_a (SPHENIX: 0)", lo=0.0, hi=10.0),
        "beta": Param(3.0, "beta in v_sig = c_a + c_b - beta w_ab (SPHENIX: 3)",
                      lo=0.0, hi=20.0),
        "l_decay": Param(0.05, "decay length l in tau = H / (l c) (SWIFT SPHENIX: 0.05)",
                         lo=1e-4, hi=10.0),
        "eps": Param(0.01, "singularity guard eps in r^2 + eps h^2 (mu form)", lo=1e-6, hi=1.0),
        "balsara_factor": Param(True, "Balsara factor (B_a + B_b)/2 on alpha_ab (SPHENIX: on)"),
        "initial": Param("alpha_min", "initial alpha of every particle",
                         choices=("alpha_min", "alpha_max")),
        "pair_form": pair_form_param("signal"),
    }
    needs = frozenset({"div_v", "curl_v"})
    has_update = True
    alpha_field = True
    n_fields = 3               # alpha, (div v)^(n-1), Balsara factor
    n_state_fields = 2         # alpha, (div v)^(n-1)

    @classmethod
    def layout(cls, values: dict) -> tuple[frozenset, int]:
        if values.get("balsara_factor", True):
            return frozenset(cls.needs), 3
        return frozenset({"div_v"}), 2

    def allocate(self) -> None:
        s = self.s
        self.needs = self.layout(self.values)[0]
        self.zeta = Kernel(self.physics.kernel, self.dim).zeta
        self.alpha_i = s.add("alpha", snapshot="ViscosityParameters", restart=True)
        self.divv_prev = s.add("sphenix_divv_prev", restart=True)
        self.B_i = None
        if self.opt_balsara_factor:
            self.B_i = s.add("sphenix_balsara", restart=False)

    def initialise(self) -> None:
        self.s.set("alpha", float(self.values[self.opt_initial]))
        self.s.set("sphenix_divv_prev", _UNSET)
        if self.B_i is not None:
            self.s.set("sphenix_balsara", 1.0)

    @ti.func
    def update(self, i, dt):
        div = self.s.div_v[i]
        c = self.s.c[i]
        if ti.static(self.opt_balsara_factor):
            self.B_i[i] = balsara_value(self.s, i, ti.abs(div), self.s.curl_v[i])
        prev = self.divv_prev[i]
        if dt > 0.0:
            ddiv = 0.0
            if prev < 0.5 * _UNSET:
                ddiv = (div - prev) / dt
            H = self.zeta * self.s.h[i]
            S = 0.0
            if div < 0.0:
                S = H * H * ti.max(0.0, -ddiv)
            a_loc = 0.0
            if S > 0.0:
                a_loc = self.alpha_max[None] * S / (c * c + S)
            alpha = self.alpha_i[i]
            if alpha < a_loc:
                alpha = a_loc
            else:
                alpha = a_loc + (alpha - a_loc) * ti.exp(-dt * self.l_decay[None] * c / H)
            self.alpha_i[i] = ti.max(alpha, self.alpha_min[None])
        if dt > 0.0 or prev > 0.5 * _UNSET:
            self.divv_prev[i] = div

    @ti.func
    def pair(self, i, j, dx, r, dv):
        alpha_ab = 0.5 * (self.alpha_i[i] + self.alpha_i[j])
        if ti.static(self.opt_balsara_factor):
            alpha_ab *= 0.5 * (self.B_i[i] + self.B_i[j])
        beta = self.beta[None]
        return form_pair(self.s, self.opt_pair_form, i, j, dv.dot(dx), r, alpha_ab,
                         beta, beta * alpha_ab, self.eps[None])


MODEL = Sphenix2022
