"""Particle state: structure-of-arrays Taichi fields, allocated once per run.

A field exists only if the physics asks for it.  The core set is what every
run needs (positions, velocities, masses, internal energy, density, h); models
add their own per-particle fields with `State.add`, naming the snapshot dataset
they go to and whether they must survive a restart.

All registered fields are permuted together when the neighbour grid reorders
particles by cell, so models never have to care about ordering.

Every Taichi field of a run -- particle fields, grid arrays, 0-d tunables --
is allocated through its `State` into one SNode tree (`ti.FieldsBuilder`),
finalised once the run is assembled and freed by `destroy()`.  One tree per
run keeps any number of runs possible in one process.
"""

from dataclasses import dataclass

import numpy as np
import taichi as ti


@dataclass
class FieldInfo:
    name: str
    field: object
    shape: tuple             # per-particle shape: () scalar, (d,) vector, (d, d) tensor
    dtype: object
    snapshot: str | None     # SWIFT dataset name (None: written as Restart_<name>)
    # True where a step reads the field before writing it (positions, velocities, the
    # accelerations and heating rates of the first half kick, h as the solve's first
    # guess, the models' values carried from step to step): the state a run continues
    # from, and what the run guard's last good copy keeps (`guard.Guard`); False for
    # what every step rebuilds before it reads it
    restart: bool


@ti.data_oriented
class State:
    """Per-particle fields for `n` particles in `dim` dimensions.

    Core fields (shapes [n] or [n, dim]; code units):
      x, v (position, velocity), vh, uh (half-step values of the leapfrog),
      a (acceleration), m, u (specific internal energy), du (du/dt), h, rho,
      P, c (pressure, sound speed), vsig (max signal speed over neighbours),
      pid (particle ID).
    Optional: omega (grad-h term; adaptive h only), frozen (boundary flag;
    only when the scene has frozen particles).
    """

    def __init__(self, n: int, dim: int, real, *, adaptive_h: bool, has_frozen: bool,
                 serial: bool = False):
        if n < 1:
            raise ValueError(f"a run needs at least one particle, got n={n}")
        self.n = n
        # run every particle loop in the calling thread (compile-time choice): below a
        # few thousand particles waking the CPU thread pool costs more than the loop
        self.serial = bool(serial)
        self.dim = dim
        self.real = real
        self.adaptive_h = adaptive_h
        self.has_frozen = has_frozen
        self.fields: dict[str, FieldInfo] = {}
        self._tmp: dict = {}     # scratch buffers for the reordering, one per (shape, dtype)
        self._pairs = None
        self._fb = ti.FieldsBuilder()
        self._inits = []         # (field, value) written once the tree exists
        self._tree = None
        self._extra_bytes = 0    # per-particle bytes of unregistered arrays (grid, guard)
        vec = lambda name, snap=None, restart=True: self.add(name, shape=(dim,), snapshot=snap,
                                                             restart=restart)
        sca = lambda name, snap=None, restart=True, dtype=None: self.add(
            name, snapshot=snap, restart=restart, dtype=dtype)
        self.x = vec("x", "Coordinates")
        self.v = vec("v", "Velocities")
        self.vh = vec("vh", None, restart=False)
        self.a = vec("a", "Accelerations")
        self.m = sca("m", "Masses")
        self.u = sca("u", "InternalEnergies")
        self.uh = sca("uh", None, restart=False)
        self.du = sca("du", None)
        self.h = sca("h", "SmoothingLengths")
        self.rho = sca("rho", "Densities", restart=False)
        self.P = sca("P", "Pressures", restart=False)
        self.c = sca("c", None, restart=False)
        self.vsig = sca("vsig", None, restart=False)
        self.pid = sca("pid", "ParticleIDs", dtype=ti.i32)
        self.omega = sca("omega", None, restart=False) if adaptive_h else None
        self.frozen = sca("frozen", "Frozen", dtype=ti.i32) if has_frozen else None
        self.n_rt = self.scalar(ti.i32, n)

    @ti.func
    def upto(self, n: ti.template(), n_rt: ti.template()):
        """The bound of a particle (or cell) loop: the constant `n` in a parallel loop,
        read from the 0-d field `n_rt` (holding n) in a serial one.  A serial loop whose
        trip count is known when the kernel compiles is unrolled and vectorised by LLVM,
        which for a light loop (a kick, a copy, a count) multiplies its compile time
        (a copy of 25 fields as 50 serial loops: 4.2 s against 0.5 s with the bound read
        at run time) and saves nothing measurable when it runs."""
        m = n
        if ti.static(self.serial):
            m = n_rt[None]
        return m

    @ti.func
    def count(self):
        """The particle count as a loop bound (`upto`)."""
        return self.upto(self.n, self.n_rt)

    # ---- allocation: everything goes into this run's one tree ----
    def _make(self, shape, dtype, n):
        if self._tree is not None:
            raise RuntimeError("all fields of a run must be allocated before it starts")
        shape = tuple(shape)
        if len(shape) == 0:
            f = ti.field(dtype)
        elif len(shape) == 1:
            f = ti.Vector.field(shape[0], dtype)
        else:
            f = ti.Matrix.field(shape[0], shape[1], dtype)
        if n is None:
            self._fb.place(f)
        else:
            self._fb.dense(ti.i, n).place(f)
        return f

    def scalar(self, dtype=None, value=None, shape: tuple = ()):
        """A 0-d field (a run-time tunable or a reduction result), set to `value` at start."""
        f = self._make(shape, dtype or self.real, None)
        if value is not None:
            self._inits.append((f, value))
        return f

    def array(self, length: int, dtype=None, shape: tuple = (), per_particle: float = 0.0):
        """An unregistered 1-d field of `length` elements (grid cells, guard copies).

        per_particle: its bytes per particle, for the memory report."""
        f = self._make(shape, dtype or self.real, int(length))
        self._extra_bytes += per_particle
        return f

    def finalize(self) -> None:
        """Build the tree and write the initial values (idempotent)."""
        if self._tree is None:
            self._tree = self._fb.finalize()
            self.freeze_fields()
            for f, value in self._inits:
                f[None] = value
            self._inits = []

    def destroy(self) -> None:
        """Free every field of this run."""
        if self._tree is not None:
            self._tree.destroy()
            self._tree = None
            self._fb = None

    def add(self, name: str, *, shape: tuple = (), snapshot: str | None = None,
            restart: bool = True, dtype=None):
        """Allocate and register a per-particle field of element `shape`; returns it."""
        if name in self.fields:
            raise ValueError(f"particle field {name!r} is already registered")
        dtype = dtype or self.real
        f = self._make(shape, dtype, self.n)
        self.fields[name] = FieldInfo(name, f, tuple(shape), dtype, snapshot, restart)
        key = (tuple(shape), dtype)
        if key not in self._tmp:
            self._tmp[key] = self._make(shape, dtype, self.n)
        return f

    def has(self, name: str) -> bool:
        return name in self.fields

    # ---- host access ----
    def get(self, name: str) -> np.ndarray:
        """Copy field `name` to numpy ([n] or [n, dim])."""
        self.finalize()
        return self.fields[name].field.to_numpy()

    def set(self, name: str, values) -> None:
        self.finalize()
        info = self.fields[name]
        arr = np.asarray(values)
        shape = (self.n,) + info.shape
        if arr.shape != shape:
            arr = np.broadcast_to(arr, shape)
        np_dtype = np.int32 if info.dtype == ti.i32 else (
            np.float32 if info.dtype == ti.f32 else np.float64)
        info.field.from_numpy(np.ascontiguousarray(arr, dtype=np_dtype))

    def nbytes(self) -> int:
        """Bytes of particle fields, scratch buffers and per-particle arrays (grid, guard)."""
        def size(shape, dtype):
            return (4 if dtype in (ti.f32, ti.i32) else 8) * int(np.prod(shape, dtype=int))
        total = sum(size(f.shape, f.dtype) for f in self.fields.values())
        total += sum(size(shape, dtype) for shape, dtype in self._tmp)
        return int(self.n * (total + self._extra_bytes))

    # ---- reordering ----
    def permute(self, perm) -> None:
        """Reorder every registered field so that new[k] = old[perm[k]]."""
        # one launch for all fields
        self.freeze_fields()
        self._gather_all(perm)

    def freeze_fields(self) -> None:
        """Fix the list of fields that `permute` moves (once every field exists)."""
        if self._pairs is None:
            self._pairs = [(f.field, self._tmp[(f.shape, f.dtype)]) for f in self.fields.values()]

    @ti.kernel
    def _gather_all(self, perm: ti.template()):
        self.permute_body(perm)

    @ti.func
    def permute_body(self, perm: ti.template()):
        """`permute` inside another kernel (`freeze_fields` first)."""
        if ti.static(self.serial):
            # one thread: look first whether anything moves (in a 1D tube the cell order
            # stays the ID order, and the permutation is the identity build after build)
            moved = False
            ti.loop_config(serialize=True)
            for k in range(self.count()):
                if perm[k] != k:
                    moved = True
                    break
            if moved:
                self._move_all(perm)
        else:
            self._move_all(perm)

    @ti.func
    def _move_all(self, perm: ti.template()):
        for q in ti.static(range(len(self._pairs))):
            f, tmp = ti.static(self._pairs[q])
            ti.loop_config(serialize=self.serial)
            for k in range(self.count()):
                tmp[k] = f[perm[k]]
            ti.loop_config(serialize=self.serial)
            for k in range(self.count()):
                f[k] = tmp[k]

    @ti.func
    def is_active(self, i):
        """True for particles the integrator moves (not frozen boundary particles)."""
        res = True
        if ti.static(self.has_frozen):
            res = self.frozen[i] == 0
        return res
