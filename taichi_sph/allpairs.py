"""The box both neighbour searches share (periodic axes, minimum images), and the
all-pairs reference search, O(N^2): every j is visited for every i, so it checks the
cell grid (`neighbours.Grid`) in the tests.
"""

import numpy as np
import taichi as ti


@ti.data_oriented
class Box:
    """The box [0, box_k] with per-axis periodicity, shared by both searches."""

    def __init__(self, state, box, periodic):
        self.s = state
        self.dim = state.dim
        self.n = state.n
        self.box_np = np.asarray(box, dtype=np.float64)[: self.dim]
        self.periodic = tuple(bool(p) for p in periodic)[: self.dim]
        self.box = state.scalar(shape=(self.dim,), value=self.box_np.tolist())
        self.reach = float("inf")

    def check_periodic(self, reach: float) -> None:
        for k in range(self.dim):
            if self.periodic[k] and self.box_np[k] < 2.0 * reach:
                raise ValueError(
                    f"periodic axis {k} of length {self.box_np[k]:g} is shorter than twice "
                    f"the kernel support ({reach:g}); use a wider box or more particles")

    @ti.func
    def min_image(self, dx):
        for k in ti.static(range(self.dim)):
            if ti.static(self.periodic[k]):
                L = self.box[None][k]
                dx[k] -= L * ti.round(dx[k] / L)
        return dx


@ti.data_oriented
class AllPairs(Box):
    """Reference search: every pair, O(N^2).  Same interface as `Grid`."""

    def __init__(self, state, box, periodic, max_cells: int | None = None):
        super().__init__(state, box, periodic)
        self.h_all = state.scalar()
        self.bad_cell = state.scalar(ti.i32)

    def configure(self, cell: float) -> None:
        pass

    def configure_auto(self, scale: float) -> None:
        pass

    def build(self, reorder: bool = True) -> None:
        pass

    def reorder(self) -> None:
        pass

    def set_zeta(self, zeta: float) -> None:
        pass

    def update_cell_h(self, zeta: float = 1.0) -> None:
        self._update_cell_h()

    @ti.func
    def build_body(self):
        pass

    @ti.kernel
    def _update_cell_h(self):
        self.cell_h_body()

    @ti.func
    def cell_h_body(self):
        self.h_all[None] = 0.0
        ti.loop_config(serialize=self.s.serial)
        for j in range(self.s.count()):
            ti.atomic_max(self.h_all[None], self.s.h[j])

    # the inner loops over every particle read n at run time in serial and parallel runs
    # alike: they are never a parallel task, and a constant trip count is what makes LLVM
    # unroll and vectorise them (`State.upto`)
    @ti.func
    def for_each_pair_neighbour(self, i, zeta, pair_fn: ti.template(), acc: ti.template()):
        self.for_each_later_pair_neighbour(i, -1, zeta, pair_fn, acc)

    @ti.func
    def particle_at(self, slot):
        return slot

    @ti.func
    def for_each_later_pair_neighbour(self, i, slot, zeta, pair_fn: ti.template(),
                                      acc: ti.template()):
        """`for_each_pair_neighbour` over the particles after `slot` only (slot = i, or
        -1 for all of them)."""
        xi = self.s.x[i]
        hi = self.s.h[i]
        for j in range(slot + 1, self.s.n_rt[None]):
            dx = self.min_image(xi - self.s.x[j])
            r2 = dx.dot(dx)
            rc = zeta * ti.max(hi, self.s.h[j])
            if r2 < rc * rc:
                pair_fn(i, j, dx, r2, acc)

    @ti.func
    def for_each_neighbour(self, i, rmax, pair_fn: ti.template(), acc: ti.template()):
        xi = self.s.x[i]
        rmax2 = rmax * rmax
        for j in range(self.s.n_rt[None]):
            dx = self.min_image(xi - self.s.x[j])
            r2 = dx.dot(dx)
            if r2 < rmax2:
                pair_fn(i, j, dx, r2, acc)
