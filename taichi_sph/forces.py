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
to both (`forces_body`), which conserves momentum pair by pair.  Parallel runs on the
CPU do the same slab by slab (`ForcePass.slabs`), with the same bits as a serial run;
on GPUs each particle gathers all its pairs.
"""
import os

import taichi as ti

from .kernels import ipow

# parallel CPU runs take each pair once, slab by slab (`ForcePass.slabs`); 0 in the
# environment makes them gather instead (each pair evaluated twice), for comparisons
SLABS = os.environ.get("TAICHI_SPH_FORCE_SLABS", "1") != "0"
# the slab loops run over about this many iterations, the first of each slab's doing
# its work (`_slab_pairs`)
SPREAD_ITEMS = 32768
# the most slabs: more (thinner) slabs have more pairs across them, each evaluated twice
SLABS_MAX = int(os.environ.get("TAICHI_SPH_SLABS_MAX", "64"))
# how `_pair_body` treats the other particle j of a pair
GATHER, HALF, HALF_IN_SLAB = 0, 1, 2


@ti.data_oriented
class ForcePass:
    def __init__(self, state, search, kernel, physics, viscosity, balsara, conductivity,
                 slabs: bool = False):
        """`slabs`: parallel loops take each pair once, slab by slab (CPU runs with the
        cell grid; `forces_body`); ignored where the loops are serial."""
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
                                   ci=real, mi=real, cend=ti.i32)
        # serial loops: each pair once, its share added to both particles
        # (`forces_body`)
        self.half = state.serial
        self.slabs = bool(slabs) and not self.half
        if self.slabs:
            # layers per slab, slabs, the task stride of the slab loops and their
            # iterations per slab (`_slab_layout`)
            self.slab = state.scalar(ti.i32, shape=(4,))

    @ti.func
    def _pair_body(self, i, j, dx, r2, acc: ti.template(), mode: ti.template()):
        # Every kernel gradient of a pair lies along e_ab = x_ab / r: grad_a W(h) =
        # F(h) e_ab with the scalar F = dW/dr, so the pair's terms are summed as scalars
        # and enter the acceleration as one vector update (fewer operations than one
        # vector term per gradient).  With `mode` HALF the pair's share of particle j
        # is added to j's fields here (each pair is visited once, `forces_body`); with
        # HALF_IN_SLAB only where j lies in i's slab (cells below acc.cend).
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
            if ti.static(mode != GATHER):
                add = self.s.is_active(j)
                if ti.static(mode == HALF_IN_SLAB):
                    add = add and self.search.cell_id[j] < acc.cend
                if add:
                    # plain read-modify-writes, not atomics: no other thread writes j
                    # (`forces_body`)
                    self.s.a[j] = self.s.a[j] + (acc.mi * coef * ir) * dx
                    self.s.du[j] = self.s.du[j] + acc.mi * (du_j + du_av)
                    self.s.vsig[j] = ti.max(self.s.vsig[j], vs)
                    if ti.static(self.has_visc):
                        self.s.du_av[j] = self.s.du_av[j] + acc.mi * du_av

    @ti.func
    def _pair(self, i, j, dx, r2, acc: ti.template()):
        self._pair_body(i, j, dx, r2, acc, GATHER)

    @ti.func
    def _pair_half(self, i, j, dx, r2, acc: ti.template()):
        self._pair_body(i, j, dx, r2, acc, HALF)

    @ti.func
    def _pair_in_slab(self, i, j, dx, r2, acc: ti.template()):
        self._pair_body(i, j, dx, r2, acc, HALF_IN_SLAB)

    @ti.func
    def _acc(self, i):
        hi = self.s.h[i]
        ihi = 1.0 / hi
        return self.Acc(a=ti.Vector.zero(self.s.real, self.dim), du=0.0, du_av=0.0,
                        vsig=2.0 * self.s.c[i], pterm=self.s.pterm[i], hi=hi, ihi=ihi,
                        gi=self.kernel.sigma * ipow(ihi, self.dim + 1), ci=self.s.c[i],
                        mi=self.s.m[i], cend=0)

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
        """Accelerations, du/dt and signal speeds of every particle.  Serial loops visit
        each pair once and add its terms to both particles, antisymmetric ones with
        opposite signs (Newton's third law; half the pair evaluations): a loop clears
        the sums, then one runs over the slots of the cell order, each slot's particle
        taking its pairs with the later slots.  Parallel loops on the CPU (`slabs`) do
        the same slab by slab, in the serial order, so they give the same bits
        (`_slab_pairs`).  Elsewhere (GPUs) each particle gathers all its pairs (one
        loop, no two threads write the same particle), which agrees with the others to
        round-off (the order of the sums differs).  Each is the same bits from run to
        run."""
        if ti.static(self.half):
            ti.loop_config(serialize=True)
            for i in range(self.s.count()):
                self._clear(i)
            ti.loop_config(serialize=True)
            for slot in range(self.s.count()):
                self._later_pairs(slot, 0, HALF)           # (HALF reads no cend)
        elif ti.static(self.slabs):
            self._slab_pairs()
        else:
            self._gather()

    @ti.func
    def _gather(self):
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

    @ti.func
    def _later_pairs(self, slot, cend, mode: ti.template()):
        """The pairs of the particle in `slot` with the later slots; its own share is
        added to its fields, the other's as `mode` says (`_pair_body`)."""
        i = self.search.particle_at(slot)
        acc = self._acc(i)
        acc.cend = cend
        if ti.static(mode == HALF):
            self.search.for_each_later_pair_neighbour(i, slot, self.kernel.zeta,
                                                      self._pair_half, acc)
        else:
            self.search.for_each_later_pair_neighbour(i, slot, self.kernel.zeta,
                                                      self._pair_in_slab, acc)
        if self.s.is_active(i):
            self.s.a[i] = self.s.a[i] + acc.a
            self.s.du[i] = self.s.du[i] + (acc.du + acc.du_av)
            self.s.vsig[i] = ti.max(self.s.vsig[i], acc.vsig)
            if ti.static(self.has_visc):
                self.s.du_av[i] = self.s.du_av[i] + acc.du_av

    # ---- each pair once with parallel loops: slabs of cell layers ----
    # The cells are numbered with `search.slab_axis` slowest, so a slab of whole cell
    # layers across it is one run of slots, and a slab at least the largest search
    # radius thick (zeta h_all) pairs only with the slabs next to it: a particle's
    # pairs with later slots lie in its own slab or the next one (on a periodic slab
    # axis also: slab 0 with the last).  Two parallel loops over slabs:
    #   1. every slab's pairs with the next slab add only the later particle's share
    #      (each slab is written by one task; on a periodic axis the task of the last
    #      slab but one takes, before its own, slab 0's pairs with the last slab across
    #      the wrap, which come first in the serial order);
    #   2. every slab's serial loop over its slots: each particle's own share of all
    #      its later pairs, the other's only within the slab.
    # Every particle's sums then take their terms in the order of the serial loop
    # (the earlier slabs' first, in slot order), so a parallel run gives the bits of a
    # serial one; a pair across two slabs is evaluated twice, every other once.
    @ti.func
    def _slab_layout(self):
        g = self.search
        ax = ti.static(g.slab_axis)
        nz = g.ncell[None][ax]
        cs = g.cell_size[None][ax]
        # a slab of t layers is at least the largest search radius thick, with room
        # for the rounding of positions into layers (a few ulps of nz cells)
        reach = self.kernel.zeta * g.h_all[None] * (1.0 + self._slack(nz))
        t = nz
        if reach < nz * cs:                     # false for NaN too
            t = ti.max(1, ti.cast(ti.ceil(reach / cs), ti.i32))
        # no more than SLABS_MAX slabs: thicker ones have fewer pairs across them
        t = ti.max(t, (nz + SLABS_MAX - 1) // SLABS_MAX)
        ns = ti.max(1, nz // t)                 # the last slab takes the extra layers
        self.slab[None][0] = t
        self.slab[None][1] = ns
        self.slab[None][2] = self._coprime_step(ns)
        # loop iterations per slab: enough for Taichi to split the loop among threads
        self.slab[None][3] = ti.max(1, (SPREAD_ITEMS + ns - 1) // ns)

    @ti.func
    def _slack(self, nz):
        """Relative room for the rounding of positions into nz layers."""
        eps = ti.static(1.2e-7 if self.s.real == ti.f32 else 2.3e-16)
        return 1e-4 + 8.0 * eps * nz

    @ti.func
    def _coprime_step(self, n):
        """A step coprime with n near 0.618 n: task q takes slab (q step) mod n, so that
        the contiguous blocks of tasks that Taichi's CPU threads take each spread over
        the whole box (slabs can hold very different numbers of particles)."""
        p = ti.max(1, ti.cast(0.618 * n, ti.i32))
        done = n <= 1
        while not done:
            a = p
            b = n
            while b != 0:
                a, b = b, a % b
            if a == 1:
                done = True
            else:
                p += 1
        return p

    @ti.func
    def _slab_cells(self, k):
        """The first cell of slab k and the first past it."""
        g = self.search
        t = self.slab[None][0]
        stride = g.layer_stride()
        hi = (k + 1) * t
        if k == self.slab[None][1] - 1:
            hi = g.ncell[None][g.slab_axis]
        return k * t * stride, hi * stride

    @ti.func
    def _cross_pairs(self, k):
        """Slab k's pairs with the next slab (the task of the last slab but one: first
        slab 0's pairs across the periodic wrap), adding only the later particle's
        share."""
        g = self.search
        ax = ti.static(g.slab_axis)
        ns = self.slab[None][1]
        cs = g.cell_size[None][ax]
        jobs = 1
        if ti.static(g.periodic[ax]):
            if ns >= 3 and k == ns - 2:
                jobs = 2
        for job in range(jobs):
            wrap = jobs == 2 and job == 0
            src = k
            if wrap:
                src = 0
            c_lo, c_hi = self._slab_cells(src)
            # the pairs with slots from `first` on, the other's share below cell `cend`
            first = g.start[c_hi]
            _, cend = self._slab_cells(k + 1)
            if wrap:
                last_lo, _ = self._slab_cells(ns - 1)
                first = g.start[last_lo]
                cend = g.max_cells + 1
            # only particles within their search radius of the next slab (or, across
            # the wrap, of the box's start) can pair with it; the margin covers the
            # rounding of positions into layers
            margin = (0.01 + self._slack(g.ncell[None][ax])) * cs
            top = (c_hi // g.layer_stride()) * cs - margin
            for slot in range(g.start[c_lo], g.start[c_hi]):
                i = g.particle_at(slot)
                z = self.s.x[i][ax]
                rmax = self.kernel.zeta * ti.max(self.s.h[i], g.h_near[g.cell_id[i]])
                near = z + rmax >= top
                if wrap:
                    near = z - rmax < margin
                if near:
                    acc = self._acc(i)
                    acc.cend = cend
                    g.for_each_later_pair_neighbour(i, first - 1, self.kernel.zeta,
                                                    self._pair_in_slab, acc)

    @ti.func
    def _slab_pairs(self):
        self._slab_layout()
        for i in range(self.s.count()):
            self._clear(i)
        # a loop over a few dozen slabs would run as one task on Taichi's CPU backend
        # (a short range is not split among threads): each slab gets `sp` iterations
        # (SPREAD_ITEMS in all), the first of which does its work
        ns = self.slab[None][1]
        sp = self.slab[None][3]
        for q in range(ns * sp):
            if q % sp == 0:
                k = (q // sp) * self.slab[None][2] % ns
                if k < ns - 1:                  # the last slab has no next one
                    self._cross_pairs(k)
        for q in range(ns * sp):
            if q % sp == 0:
                c_lo, c_hi = self._slab_cells((q // sp) * self.slab[None][2] % ns)
                for slot in range(self.search.start[c_lo], self.search.start[c_hi]):
                    self._later_pairs(slot, c_hi, HALF_IN_SLAB)

    def run(self) -> None:
        self._forces()
