"""Artificial conductivity of Price (2008), J. Comput. Phys. 227, 10040, eqs. 28 and 30
(signal speeds: eq. 43, pressure; Wadsley et al. 2008 / Price et al. 2018 PASA 35,
e031, eq. 43 for the velocity form used with gravity):

    du_a/dt += sum_b (m_b / rho_ab) alpha_u v_sig^u (u_a - u_b) rhat_ab . gradW_ab
    v_sig^u = sqrt(|P_a - P_b| / rho_ab)       (signal = "pressure")
    v_sig^u = |v_ab . rhat_ab|                 (signal = "velocity")

rhat . gradW_ab is negative, so heat flows from hot to cold; the sum is
antisymmetric, so total energy is conserved pair by pair.
"""

import taichi as ti

from ..config import Param
from .base import ConductivityModel


@ti.data_oriented
class Price2008(ConductivityModel):
    name = "price08"
    summary = "Price 2008 artificial conductivity (thermal energy diffusion)"
    reference = "Price 2008, JCP 227, 10040, eq. 28"
    params = {
        "alpha_u": Param(1.0, "conductivity coefficient alpha_u", lo=0.0, hi=10.0),
        "signal": Param("pressure", "signal speed v_sig^u", choices=("pressure", "velocity")),
    }

    @ti.func
    def pair(self, i, j, dx, r, dv, dwdr_bar):
        # dwdr_bar: the pair's mean kernel gradient along e_ab (rhat_ab . gradW_ab)
        rho_ab = 0.5 * (self.s.rho[i] + self.s.rho[j])
        vsig_u = 0.0
        if ti.static(self.opt_signal == "pressure"):
            vsig_u = ti.sqrt(ti.abs(self.s.P[i] - self.s.P[j]) / rho_ab)
        else:
            vsig_u = ti.abs(dv.dot(dx)) / r
        # per unit mass of the neighbour: du_a/dt += m_b q_ab (the force pass)
        return self.alpha_u[None] * vsig_u * (self.s.u[i] - self.s.u[j]) * dwdr_bar / rho_ab


MODEL = Price2008
