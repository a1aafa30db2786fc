"""Accelerations and heating: the force pass.

grad-h SPH (Springel & Hernquist 2002, MNRAS 333, 649, eqs. 7, 9; Price 2012,
JCP 231, 759, eqs. 35, 37):
  dv_a/dt = -sum_b m_b [P_a/(Omega_a rho_a^2) grad_a W_ab(h_a) + P_b/(Omega_b rho_b^2) grad_a W_ab(h_b)]
  du_a/dt =  P_a/(Omega_a rho_a^2) sum_b m_b v_ab . grad_a W_ab(h_a)
plus the artificial viscosity Pi_ab of the chosen model with the mean gradient
gradW_ab = (grad W(h_a) + grad W(h_b)) / 2 (Monaghan 1992, ARA&A 30, 543, eq. 4.1):
  dv_a/dt -= sum_b m_b Pi_ab gradW_ab,      du_a/dt += 1/2 sum_b m_b Pi_ab v_ab . gradW_ab
(the last kept apart as the AV heating rate), the conductivity term, and the
signal speed v_sig,a = max_b max(c_a + c_b - beta_sig min(0, w_ab), v_visc,ab) for the
time step (Monaghan 1997, JCP 136, 298, eq. 2.8), v_visc,ab the viscous signal speed
each model's `pair` reports by the common rule of `viscosity/_forms.py`.
Every pair term is symmetric or antisymmetric in a <-> b (Pi_ab = Pi_ba for every
model, tests/test_pair_symmetry.py; the conduction flux q_ab = -q_ba), so a pair's
share of b follows from a's: runs with serial loops evaluate each pair once and add it
to both (`forces_body`), which conserves momentum pair by pair.
"""

import taichi as ti

from .kernels import ipow


@ti.data_oriented
class ForcePass:
    def __init__(self, state, search, kernel, physics, viscosity, balsara, conductivity):
        self.s = state
        self.search = search
        self.kernel = kernel
        self.visc = viscosity
        self.balsara = balsara
        self.cond = conductivity
        self.dim = state.dim
        self.adaptive = physics.h_mode == "adaptive"
        self.has_visc = viscosity.name != "none"
        self.has_cond = conductivity.name != "none"
        self.has_balsara = balsara is not None
        real = state.real
        if self.has_visc:
            # read by the next step's first half kick (the AV heat)
            state.du_av = state.add("du_av", snapshot="ViscousHeatingRates")
        self.beta_sig = state.scalar(value=physics.beta_sig)
        self.Acc = ti.types.struct(a=ti.types.vector(self.dim, real), du=real, du_av=real,
                                   vsig=real, pterm=real, hi=real, ihi=real, gi=real,
                                   ci=real, mi=real)
        # serial loops: each pair once, its share added to both particles
        # (`forces_body`)
        self.half = state.serial

    @ti.func
    def _pair_body(self, i, j, dx, r2, acc: ti.template(), half: ti.template()):
        # Every kernel gradient of a pair lies along e_ab = x_ab / r: grad_a W(h) =
        # F(h) e_ab with the scalar F = dW/dr, so the pair's terms are summed as scalars
        # and enter the acceleration as one vector update (fewer operations than one
        # vector term per gradient).  With `half`, the pair's share of particle j is
        # added to j's fields here (each pair is visited once, `forces_body`).
        hj = self.s.h[j]
        rc = self.kernel.zeta * ti.max(acc.hi, hj)
        if r2 > 0.0 and r2 < rc * rc:
            r = ti.sqrt(r2)
            ir = 1.0 / r
            ihj = 1.0 / hj
            # dW/dr(h) = sigma / h^(d+1) f'(r/h); the factor of h_i is per particle
            fi = acc.gi * self.kernel.df(r * acc.ihi)
            fj = self.kernel.sigma * ipow(ihj, self.dim + 1) * self.kernel.df(r * ihj)
            mj = self.s.m[j]
            dv = self.s.v[i] - self.s.v[j]
            w = dv.dot(dx) * ir                               # v_ab . e_ab
            pterm_j = self.s.pterm[j]
            coef = acc.pterm * fi + pterm_j * fj              # -(dv_a/dt) . e_ab / m_b
            du_i = acc.pterm * fi * w                         # per unit mass of the other
            du_j = pterm_j * fj * w
            du_av = 0.0 * w
            vs = acc.ci + self.s.c[j] - self.beta_sig[None] * ti.min(0.0, w)
            if ti.static(self.has_visc or self.has_cond):
                fbar = 0.5 * (fi + fj)                        # mean gradient, along e_ab
                if ti.static(self.has_visc):
                    pi_ab, vs_visc = self.visc.pair(i, j, dx, r, dv)
                    if ti.static(self.has_balsara):
                        pi_ab *= self.balsara.factor(i, j)
                    coef += pi_ab * fbar
                    du_av = 0.5 * pi_ab * fbar * w
                    vs = ti.max(vs, vs_visc)
                if ti.static(self.has_cond):
                    q = self.cond.pair(i, j, dx, r, dv, fbar)  # antisymmetric
                    du_i += q
                    du_j -= q
            acc.du += mj * du_i
            acc.du_av += mj * du_av
            acc.a -= (mj * coef * ir) * dx
            acc.vsig = ti.max(acc.vsig, vs)
            if ti.static(half):
                if self.s.is_active(j):
                    self.s.a[j] += (acc.mi * coef * ir) * dx
                    self.s.du[j] += acc.mi * (du_j + du_av)
                    self.s.vsig[j] = ti.max(self.s.vsig[j], vs)
                    if ti.static(self.has_visc):
                        self.s.du_av[j] += acc.mi * du_av

    @ti.func
    def _pair(self, i, j, dx, r2, acc: ti.template()):
        self._pair_body(i, j, dx, r2, acc, False)

    @ti.func
    def _pair_half(self, i, j, dx, r2, acc: ti.template()):
        self._pair_body(i, j, dx, r2, acc, True)

    @ti.func
    def _acc(self, i):
        hi = self.s.h[i]
        ihi = 1.0 / hi
        return self.Acc(a=ti.Vector.zero(self.s.real, self.dim), du=0.0, du_av=0.0,
                        vsig=2.0 * self.s.c[i], pterm=self.s.pterm[i], hi=hi, ihi=ihi,
                        gi=self.kernel.sigma * ipow(ihi, self.dim + 1), ci=self.s.c[i],
                        mi=self.s.m[i])

    @ti.func
    def _clear(self, i):
        self.s.a[i] = ti.Vector.zero(self.s.real, self.dim)
        self.s.du[i] = 0.0
        self.s.vsig[i] = 2.0 * self.s.c[i]
        if ti.static(self.has_visc):
            self.s.du_av[i] = 0.0

    @ti.kernel
    def _forces(self):
        self.forces_body()

    @ti.func
    def forces_body(self):
        """Accelerations, du/dt and signal speeds of every particle.  Parallel loops
        gather: each particle sums all its pairs (one loop, no two threads write the
        same particle).  Serial loops visit each pair once and add its terms to both
        particles, antisymmetric ones with opposite signs (Newton's third law; half the
        pair evaluations): a loop clears the sums, then one runs over the slots of the
        cell order, each slot's particle taking its pairs with the later slots.  The
        two agree to round-off (the order of the sums differs), and each is the same
        bits from run to run."""
        if ti.static(self.half):
            ti.loop_config(serialize=True)
            for i in range(self.s.count()):
                self._clear(i)
            ti.loop_config(serialize=True)
            for slot in range(self.s.count()):
                i = self.search.particle_at(slot)
                acc = self._acc(i)
                self.search.for_each_later_pair_neighbour(i, slot, self.kernel.zeta,
                                                          self._pair_half, acc)
                if self.s.is_active(i):
                    self.s.a[i] += acc.a
                    self.s.du[i] += acc.du + acc.du_av
                    self.s.vsig[i] = ti.max(self.s.vsig[i], acc.vsig)
                    if ti.static(self.has_visc):
                        self.s.du_av[i] += acc.du_av
        else:
            ti.loop_config(serialize=self.s.serial)
            for i in range(self.s.count()):
                if self.s.is_active(i):
                    acc = self._acc(i)
                    self.search.for_each_pair_neighbour(i, self.kernel.zeta, self._pair, acc)
                    self.s.a[i] = acc.a
                    self.s.du[i] = acc.du + acc.du_av
                    self.s.vsig[i] = acc.vsig
                    if ti.static(self.has_visc):
                        self.s.du_av[i] = acc.du_av
                else:
                    self._clear(i)

    def run(self) -> None:
        self._forces()
