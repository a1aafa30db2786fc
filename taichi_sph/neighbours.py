"""Neighbour search: a uniform cell grid with a counting sort, and the all-pairs reference.

Grid hashing (Hockney & Eastwood 1988, ch. 8 "chaining mesh"; as used by
SWIFT and the Taichi SPH examples):
  0. the cell layout: cells CELL_FACTOR x the kernel support of the mean h wide,
     chosen on the device from an order-free sum of h (nothing read back);
  1. cell index of every particle (cells numbered with the shortest axis fastest and
     the longest slowest, `Grid.order`; x fastest where the axes are equal);
  2. atomic counts per cell, a parallel exclusive prefix sum (two levels: block
     sums, then every block offsets and scans its own slice; Blelloch 1990,
     "Prefix sums and their applications", sec. 1.4) -> cell start offsets;
  3. scatter into cell order, then sort each cell by particle ID so the order
     (and therefore every floating-point sum) does not depend on thread timing;
     `perm` maps each slot of that order to a particle;
  4. on request (every few builds), move all particle fields into that order for
     memory locality; in between, the loops reach particles through `perm`, which
     visits the same neighbours in the same order, so the results are the same bits;
  5. a pair loop over rows of cells (fixed y, z): the cells of a row that the
     search sphere's chord covers hold one contiguous run of slots, so a row costs
     one range and no per-cell work.  For the symmetric force pairs the radius is
     zeta max(h_i, h_near), h_near being the largest h of the cells around i's cell
     (a max filter over cells), so one sparse region never widens the search of a
     dense one far from it.
Steps 0-3 and the in-cell sort are one Taichi function, `build_body`: one launch on
its own (`build`) or inside the step's first launch (`step.FusedStep`).
Periodic axes wrap cells and take minimum-image separations.

The neighbour loop is written once, `_loop`, with two entry points:
  for_each_neighbour(i, rmax, pair_fn, acc)     every j with |x_ij| < rmax (gather);
  for_each_pair_neighbour(i, zeta, pair_fn, acc) every j with |x_ij| < zeta max(h_i, h_j)
      (the symmetric pairs of the force pass: pair_fn sees every j within
      zeta max(h_i, h_near), a superset, and keeps the pairs its condition asks for);
  for_each_later_pair_neighbour(i, slot, zeta, pair_fn, acc) the same j in the slots
      after i's own (`particle_at(slot)` = i): over every slot, each pair once.
Passes supply `pair_fn(i, j, dx, r2, acc)`, called with dx = x_i - x_j (minimum
image) and r2 = |dx|^2, for j = i too.
"""

import numpy as np
import taichi as ti

from .allpairs import AllPairs, Box

CELLS_PER_PARTICLE_INV = 2      # at most one cell per this many particles


@ti.data_oriented
class Grid(Box):
    """Cell grid over the box [0, box_k] for `state`; `periodic` per axis."""

    def __init__(self, state, box, periodic, max_cells: int | None = None):
        super().__init__(state, box, periodic)
        # a cell is about one kernel support wide, so it holds >= 2 particles in 1D
        # (>= 4 in 2D, >= 10 in 3D) where h is near its mean: N/2 cells are enough,
        # and a finer layout is coarsened (`_build`)
        self.max_cells = int(max_cells or max(64, self.n // CELLS_PER_PARTICLE_INV))
        # the axes in the order of the cell numbering, fastest first: the longest axis
        # slowest, so that the slabs of cells across it, each one contiguous run of
        # slots, are as many as the box allows (`forces.py` takes each pair once per
        # slab); equal lengths keep x fastest
        self.order = tuple(sorted(range(self.dim), key=lambda k: (self.box_np[k], k)))
        self.slab_axis = self.order[-1]
        real = state.real
        self.cell_size = state.scalar(shape=(self.dim,), value=self.box_np.tolist())
        self.ncell = state.scalar(ti.i32, shape=(self.dim,), value=[1] * self.dim)
        per_cell = self.max_cells / self.n
        self.cell_id = state.array(self.n, ti.i32, per_particle=4)
        self.perm = state.array(self.n, ti.i32, per_particle=4)
        self.count = state.array(self.max_cells, ti.i32, per_particle=4 * per_cell)
        self.start = state.array(self.max_cells + 1, ti.i32, per_particle=4 * per_cell)
        rsize = 4 if real == ti.f32 else 8
        self.cell_h = state.array(self.max_cells, per_particle=rsize * per_cell)  # largest h
        # largest h of the cells whose symmetric reach touches each cell
        self.h_near = state.array(self.max_cells, per_particle=rsize * per_cell)
        self.h_tmp = state.array(self.max_cells, per_particle=rsize * per_cell)
        self.h_all = state.scalar()                                          # of all
        self.zeta_near = state.scalar()
        # buffers of the separable max filter: the last axis writes h_near
        bufs = (self.h_near, self.h_tmp) if self.dim % 2 else (self.h_tmp, self.h_near)
        self._chain = [self.cell_h] + [bufs[k % 2] for k in range(self.dim)]
        # the layout is chosen on the device at every build: cell_req wide, or else
        # cell_scale x the mean h
        self.cell_req = state.scalar(ti.f64)
        self.cell_scale = state.scalar(ti.f64)
        self.bad_cell = state.scalar(ti.i32)    # set when the mean h is not finite
        self.box_f64 = tuple(float(b) for b in self.box_np)
        # h in units of L / 2^53 / n: exact integer sums in f64
        self.h_quant = float(2.0 ** 53 / (self.n * max(self.box_f64)))
        # two-level blocks (about sqrt of the length each) for the scan and the h sum
        self.blk_c = max(32, int(np.ceil(np.sqrt(self.max_cells))))
        self.nblk_c = -(-self.max_cells // self.blk_c)
        self.blk_p = max(32, int(np.ceil(np.sqrt(self.n))))
        self.nblk_p = -(-self.n // self.blk_p)
        # the loop bounds again, read at run time by serial loops (`State.upto`)
        self.max_cells_rt = state.scalar(ti.i32, self.max_cells)
        self.nblk_c_rt = state.scalar(ti.i32, self.nblk_c)
        self.nblk_p_rt = state.scalar(ti.i32, self.nblk_p)
        self.blk_c_sum = state.array(self.nblk_c, ti.i32)
        self.blk_h = state.array(self.nblk_p, ti.f64)
        self._configured = None
        self._zeta_near = None

    # ---- host side ----
    def configure(self, cell: float) -> None:
        """Use cells about `cell` wide, fixed (tests, diagnostics)."""
        if not cell > 0.0 or not np.isfinite(cell):
            raise FloatingPointError(f"neighbour cell size must be positive and finite, "
                                     f"got {cell!r} (smoothing lengths are not finite?)")
        self._set_mode(float(cell), 0.0)

    def configure_auto(self, scale: float) -> None:
        """Let every build choose cells `scale` times the mean h wide, on the device."""
        if not scale > 0.0 or not np.isfinite(scale):
            raise ValueError(f"cell scale must be positive and finite, got {scale!r}")
        self._set_mode(0.0, float(scale))

    def _set_mode(self, cell: float, scale: float) -> None:
        if self._configured == (cell, scale):
            return                       # unchanged: no writes to the device
        self._configured = (cell, scale)
        self.cell_req[None] = cell
        self.cell_scale[None] = scale

    def build(self, reorder: bool = True) -> None:
        """Sort particles into cells; with `reorder`, also move every particle field into
        that order (for memory locality).  Without it the fields stay where they are and
        the loops reach particles through `perm` (slot -> particle); the neighbour order,
        and so every sum, is the same either way.  One launch, nothing read back."""
        if self._configured is None:
            raise RuntimeError("Grid.build before configure / configure_auto")
        self._build()
        if reorder:
            self.reorder()

    def reorder(self) -> None:
        """Move every particle field into the order of the last build."""
        self.s.permute(self.perm)
        self._in_order()

    # ---- kernels ----
    @ti.func
    def cell_of(self, x):
        c = ti.Vector([0] * self.dim)
        for k in ti.static(range(self.dim)):
            ck = ti.cast(ti.floor(x[k] / self.cell_size[None][k]), ti.i32)
            c[k] = ti.min(ti.max(ck, 0), self.ncell[None][k] - 1)
        return c

    @ti.func
    def linear(self, c):
        idx = c[self.order[self.dim - 1]]
        for p in ti.static(range(self.dim - 2, -1, -1)):
            idx = idx * self.ncell[None][self.order[p]] + c[self.order[p]]
        return idx

    @ti.func
    def _stride(self, pos: ti.template()):
        """The step in the cell index between neighbouring cells along the axis at
        numbering position `pos` (0: fastest)."""
        stride = 1
        for p in ti.static(range(pos)):
            stride *= self.ncell[None][self.order[p]]
        return stride

    @ti.func
    def layer_stride(self):
        """Cells per layer across the slowest axis of the numbering (`slab_axis`): cell c
        lies in layer c // layer_stride."""
        return self._stride(self.dim - 1)

    @ti.func
    def _ncells(self):
        ncells = 1
        for k in ti.static(range(self.dim)):
            ncells *= self.ncell[None][k]
        return ncells

    @ti.kernel
    def _build(self):
        self.build_body()

    @ti.func
    def build_body(self):
        # Each top-level loop is one parallel task, run in order: cell size from the
        # mean h, counts, a two-level exclusive scan, scatter, sort within cells.
        # 1. mean h, order-free: h is rounded to an integer multiple of 2^53 / (n L) so
        #    the block sums are exact in f64 and do not depend on thread timing or on the
        #    storage order (a resumed run chooses the same cells)
        ti.loop_config(serialize=self.s.serial)
        for b in range(self.s.upto(self.nblk_p, self.nblk_p_rt)):
            s = ti.f64(0.0)
            for i in range(b * self.blk_p, ti.min(self.n, (b + 1) * self.blk_p)):
                s += ti.floor(ti.cast(self.s.h[i], ti.f64) * self.h_quant)
            self.blk_h[b] = s
        if self.cell_scale[None] >= 0.0:
            # (a run-time `if`, always true: its loops run in one thread, not as
            # parallel tasks) the blocks (about sqrt(N) of them), then the cell layout
            tot = ti.f64(0.0)
            for b in range(self.nblk_p_rt[None]):
                tot += self.blk_h[b]
            cell = ti.cast(self.cell_req[None], ti.f64)
            if self.cell_scale[None] > 0.0:
                cell = self.cell_scale[None] * tot / (self.h_quant * self.n)
            if cell > 0.0 and cell < 1e300:           # false for NaN too
                nc = ti.Vector([1] * self.dim)
                prod = ti.f64(1.0)
                for k in ti.static(range(self.dim)):
                    q = ti.min(ti.floor(self.box_f64[k] / cell), float(self.max_cells))
                    nc[k] = ti.max(1, ti.cast(q, ti.i32))
                    prod *= nc[k]
                while prod > self.max_cells:
                    prod = 1.0
                    for k in ti.static(range(self.dim)):
                        nc[k] = ti.max(1, nc[k] // 2)
                        prod *= nc[k]
                for k in ti.static(range(self.dim)):
                    self.ncell[None][k] = nc[k]
                    self.cell_size[None][k] = ti.cast(self.box_f64[k] / nc[k], self.s.real)
            else:
                self.bad_cell[None] = 1                 # keep the last layout; host reports
        ti.loop_config(serialize=self.s.serial)
        for c in range(self.s.upto(self.max_cells, self.max_cells_rt)):
            self.count[c] = 0
        # 2. cell of every particle and the counts
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            cid = self.linear(self.cell_of(self.s.x[i]))
            self.cell_id[i] = cid
            ti.atomic_add(self.count[cid], 1)
        # 3. exclusive scan of count[0 .. max_cells) into start[0 .. max_cells]: block
        #    sums, then each block adds the sums of the blocks before it (about sqrt of
        #    the cells each) and scans its own slice
        ti.loop_config(serialize=self.s.serial)
        for b in range(self.s.upto(self.nblk_c, self.nblk_c_rt)):
            s = 0
            for c in range(b * self.blk_c, ti.min(self.max_cells, (b + 1) * self.blk_c)):
                s += self.count[c]
            self.blk_c_sum[b] = s
        ti.loop_config(serialize=self.s.serial)
        for b in range(self.s.upto(self.nblk_c, self.nblk_c_rt)):
            off = 0
            for q in range(b):
                off += self.blk_c_sum[q]
            for c in range(b * self.blk_c, ti.min(self.max_cells, (b + 1) * self.blk_c)):
                self.start[c] = off
                off += self.count[c]
            if b == self.nblk_c - 1:
                self.start[self.max_cells] = off
        ti.loop_config(serialize=self.s.serial)
        for c in range(self.s.upto(self.max_cells, self.max_cells_rt)):
            self.count[c] = 0
        # 4. scatter (slot order within a cell depends on timing: fixed by step 5)
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            cid = self.cell_id[i]
            slot = ti.atomic_add(self.count[cid], 1)
            self.perm[self.start[cid] + slot] = i
        # 5. insertion sort of each cell's slice by particle ID: a deterministic order
        ti.loop_config(serialize=self.s.serial)
        for c in range(self._ncells()):
            lo = self.start[c]
            hi = self.start[c + 1]
            for a in range(lo + 1, hi):
                p = self.perm[a]
                key = self.s.pid[p]
                b = a - 1
                while b >= lo and self.s.pid[self.perm[b]] > key:
                    self.perm[b + 1] = self.perm[b]
                    b -= 1
                self.perm[b + 1] = p

    @ti.kernel
    def _in_order(self):
        self.in_order_body()

    @ti.func
    def in_order_body(self):
        # after the reorder slot a holds particle a, of cell c
        ti.loop_config(serialize=self.s.serial)
        for c in range(self._ncells()):
            for a in range(self.start[c], self.start[c + 1]):
                self.perm[a] = a
                self.cell_id[a] = c

    def update_cell_h(self, zeta: float = 1.0) -> None:
        """Largest h per cell and overall (after the density pass changed h), and per
        cell an upper bound of the h of any particle that a symmetric search of reach
        zeta max(h_a, h_b) must meet from there; `zeta` is the one
        `for_each_pair_neighbour` is called with.  One launch."""
        self.set_zeta(zeta)
        self._cell_h_all()

    def set_zeta(self, zeta: float) -> None:
        """The reach that `cell_h_body` prepares for (written only when it changes)."""
        if self._zeta_near != zeta:           # host copy: no device read per step
            self._zeta_near = zeta
            self.zeta_near[None] = zeta

    @ti.kernel
    def _cell_h_all(self):
        self.cell_h_body()

    @ti.func
    def cell_h_body(self):
        self.h_all[None] = 0.0
        ti.loop_config(serialize=self.s.serial)
        for c in range(self._ncells()):
            hm = 0.0 * self.cell_h[c]
            for a in range(self.start[c], self.start[c + 1]):
                hm = ti.max(hm, self.s.h[self.perm[a]])
            self.cell_h[c] = hm
            ti.atomic_max(self.h_all[None], hm)
        # h_near = max of cell_h over the cells within w_k = ceil(zeta h_all / cs_k) on
        # every axis: a pair (a, b) with |x_ab| < zeta h_b <= zeta h_all has b's cell
        # within w_k cells of a's, so a search from a's cell with radius
        # zeta max(h_a, h_near) meets b.  A separable max filter, one axis per task;
        # max is order-free, so the result does not depend on thread timing.
        for k in ti.static(range(self.dim)):
            self._max_filter(self._chain[k], self._chain[k + 1], k)

    @ti.func
    def _max_filter(self, src: ti.template(), dst: ti.template(), axis: ti.template()):
        nk = self.ncell[None][axis]
        w = ti.cast(ti.ceil(self.zeta_near[None] * self.h_all[None]
                            / self.cell_size[None][axis]), ti.i32)
        stride = self._stride(ti.static(self.order.index(axis)))
        ti.loop_config(serialize=self.s.serial)
        for c in range(self._ncells()):
            ck = (c // stride) % nk
            base = c - ck * stride
            lo = ck - w
            hi = ck + w
            if ti.static(self.periodic[axis]):
                if hi - lo + 1 >= nk:
                    lo = 0
                    hi = nk - 1
            else:
                lo = ti.max(lo, 0)
                hi = ti.min(hi, nk - 1)
            hm = src[c]
            for q in range(lo, hi + 1):
                qq = q
                if ti.static(self.periodic[axis]):
                    if qq < 0:
                        qq += nk
                    elif qq >= nk:
                        qq -= nk
                hm = ti.max(hm, src[base + qq * stride])
            dst[c] = hm

    @ti.func
    def for_each_neighbour(self, i, rmax, pair_fn: ti.template(), acc: ti.template()):
        self._loop(i, rmax, 0.0, pair_fn, acc, False, 0)

    @ti.func
    def for_each_pair_neighbour(self, i, zeta, pair_fn: ti.template(), acc: ti.template()):
        self.for_each_later_pair_neighbour(i, -1, zeta, pair_fn, acc)

    @ti.func
    def particle_at(self, slot):
        """The particle in `slot` of the cell order (`perm`)."""
        return self.perm[slot]

    @ti.func
    def for_each_later_pair_neighbour(self, i, slot, zeta, pair_fn: ti.template(),
                                      acc: ti.template()):
        """`for_each_pair_neighbour` restricted to the slots after `slot` (i's own; -1
        for every slot): a loop over every slot in order visits each pair once
        (`forces.py`, serial runs)."""
        # cell_id[i] is particle i's cell at the last build (positions do not move
        # between the build and the passes)
        self._loop(i, zeta * ti.max(self.s.h[i], self.h_near[self.cell_id[i]]), zeta, pair_fn,
                   acc, True, slot + 1)

    @ti.func
    def _range(self, k: ti.template(), xk, w):
        """Cells [lo, hi] of axis k that the interval [xk - w, xk + w] touches (unwrapped
        on periodic axes; full = 1 when it spans the whole axis)."""
        nk = self.ncell[None][k]
        cs = self.cell_size[None][k]
        lo = ti.cast(ti.floor((xk - w) / cs), ti.i32)
        hi = ti.cast(ti.floor((xk + w) / cs), ti.i32)
        full = 0
        if ti.static(self.periodic[k]):
            if hi - lo + 1 >= nk:
                lo = 0
                hi = nk - 1
                full = 1
        else:
            lo = ti.min(ti.max(lo, 0), nk - 1)
            hi = ti.min(ti.max(hi, 0), nk - 1)
        return lo, hi, full

    @ti.func
    def _row_cell(self, k: ti.template(), c, xk, full):
        """For cell c (unwrapped) of axis k: its wrapped index, the shift of x_i into the
        frame of that periodic image, and the distance from x_i to the cell's slab."""
        nk = self.ncell[None][k]
        cs = self.cell_size[None][k]
        gap = ti.max(0.0, ti.max(c * cs - xk, xk - (c + 1) * cs))
        cj = c
        shift = 0.0 * cs
        if ti.static(self.periodic[k]):
            if full == 1:
                gap = 0.0                 # a wrapped image may be nearer
            elif c < 0:
                cj = c + nk
                shift = self.box[None][k]
            elif c >= nk:
                cj = c - nk
                shift = -self.box[None][k]
        else:
            if c == 0 or c == nk - 1:
                gap = 0.0                 # edge cells also hold clamped particles
        return cj, shift, gap

    @ti.func
    def _loop(self, i, rmax, zeta, pair_fn: ti.template(), acc: ti.template(),
              symmetric: ti.template(), first):
        # The cells of one row (fixed coordinates on every axis but the fastest of the
        # numbering, `order[0]`) that the search sphere touches hold one contiguous run
        # of particle slots: the loop walks rows (pruned by their distance across the
        # row) and, per row, the run of cells that the sphere's chord at that row covers
        # -- no per-cell overhead, and the chord keeps the candidates close to the
        # sphere.  A periodic wrap along the row splits a run in two (parts 0 and 2 are
        # the images across the two ends).  Slots before `first` are skipped.
        # Vectors below are indexed by physical axis; `p` counts numbering positions.
        xi = self.s.x[i]
        rmax2 = rmax * rmax
        d = ti.static(self.dim)
        a0 = ti.static(self.order[0])
        nx = self.ncell[None][a0]
        lo = ti.Vector([0] * d)
        hi = ti.Vector([0] * d)
        full = ti.Vector([0] * d)
        for p in ti.static(range(1, d)):
            k = ti.static(self.order[p])
            lk, hk, fk = self._range(k, xi[k], rmax)
            lo[k] = lk
            hi[k] = hk
            full[k] = fk
        # rows: one in 1D; each in increasing unwrapped order of the numbering
        n_rows = 1
        for p in ti.static(range(1, d)):
            k = ti.static(self.order[p])
            n_rows *= hi[k] - lo[k] + 1
        for row in range(n_rows):
            xs = xi
            base = 0
            g2 = 0.0 * rmax
            rest = row
            stride = nx
            for p in ti.static(range(1, d)):
                k = ti.static(self.order[p])
                span = hi[k] - lo[k] + 1
                ck = lo[k] + rest
                if ti.static(p < d - 1):
                    ck = lo[k] + rest % span
                    rest = rest // span
                cj, shift, gap = self._row_cell(k, ck, xi[k], full[k])
                xs[k] += shift
                g2 += gap * gap
                base += cj * stride
                stride *= self.ncell[None][k]
            if g2 < rmax2:
                # the chord's half-length: rmax itself in 1D (sqrt(rmax^2) is rmax, bit
                # for bit, in binary floating point), without the square root
                chord = rmax
                if ti.static(d > 1):
                    chord = ti.sqrt(rmax2 - g2)
                lo0, hi0, full0 = self._range(a0, xi[a0], chord)
                full[a0] = full0
                for part in range(3):
                    a = 0
                    b = -1
                    x0 = xi[a0]
                    if part == 0:
                        if lo0 < 0:
                            a = lo0 + nx
                            b = nx - 1
                            x0 += self.box[None][a0]
                    elif part == 1:
                        a = ti.max(lo0, 0)
                        b = ti.min(hi0, nx - 1)
                    else:
                        if hi0 >= nx:
                            a = 0
                            b = hi0 - nx
                            x0 -= self.box[None][a0]
                    if a <= b:
                        xs[a0] = x0
                        for slot in range(ti.max(first, self.start[base + a]),
                                          self.start[base + b + 1]):
                            j = self.perm[slot]
                            dx = xs - self.s.x[j]
                            for k in ti.static(range(d)):
                                if ti.static(self.periodic[k]):
                                    if full[k] == 1:
                                        L = self.box[None][k]
                                        dx[k] -= L * ti.round(dx[k] / L)
                            r2 = dx.dot(dx)
                            if r2 < rmax2:
                                pair_fn(i, j, dx, r2, acc)


SEARCHES = {"grid": Grid, "allpairs": AllPairs}
