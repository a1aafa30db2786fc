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


def _elem_bytes(shape, dtype) -> int:
    """Bytes per particle of a field of element `shape` and `dtype`."""
    return (4 if dtype in (ti.f32, ti.i32) else 8) * int(np.prod(shape, dtype=int))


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
            self._inits.append((f, value, dtype or self.real, tuple(shape)))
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
            self._write_inits()

    def _write_inits(self) -> None:
        # the 0-d fields' initial values in one launch (a write from the host per field
        # compiles a kernel per field); matrices, which no run sets at its start, one by one
        flat, vals = [], []
        for f, value, dtype, shape in self._inits:
            if len(shape) > 1:
                f[None] = value
                continue
            v = np.ravel(np.asarray(value, dtype=np.float64))
            if v.size != (shape[0] if shape else 1):
                raise ValueError(f"initial value {value!r} does not fit a 0-d field of "
                                 f"shape {shape}")
            flat.append((f, dtype, shape[0] if shape else 0, len(vals)))
            vals.extend(v.tolist())
        self._init_list = flat
        if flat:
            self._set_inits(np.array(vals, dtype=np.float64))
        self._inits = []
        self._init_list = []

    @ti.kernel
    def _set_inits(self, vals: ti.types.ndarray()):
        for q in ti.static(range(len(self._init_list))):
            f, dtype, k, o = ti.static(self._init_list[q])
            if ti.static(k == 0):
                f[None] = ti.cast(vals[o], dtype)
            else:
                for c in ti.static(range(k)):
                    f[None][c] = ti.cast(vals[o + c], dtype)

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
    # Every transfer of per-particle fields goes through one pair of kernels per run
    # (`_transfer`), which move any subset of the registered fields in one launch:
    # Taichi's own to_numpy / from_numpy compile a kernel per field, which made the
    # start and the first snapshot of a small run spend seconds compiling copies.
    TRANSFER_BYTES = 1 << 28         # at most this much host buffer per launch

    def get(self, name: str) -> np.ndarray:
        """Copy field `name` to numpy ([n], [n, d] or [n, d, d])."""
        return self.get_many([name])[name]

    def get_many(self, names) -> dict:
        """Copy the fields `names` to numpy, {name: array}, a launch per buffer's worth."""
        self.finalize()
        names = list(dict.fromkeys(names))
        for name in names:
            self._info(name)
        out = {}
        for chunk in self._chunks(names):
            real, ints, off = self._buffers(chunk)
            self._transfer(real, ints, off, True)
            for name in chunk:
                cols = self._columns(name, real, ints, off)
                out[name] = np.array(cols.reshape((self.n,) + self.fields[name].shape))
        return out

    def set(self, name: str, values) -> None:
        self.set_many({name: values})

    def set_many(self, values: dict) -> None:
        """Write {name: array} (each broadcast to its field's [n, ...] shape) in as few
        launches as the buffer size allows."""
        self.finalize()
        arrays = {}
        for name, v in values.items():
            info = self._info(name)
            shape = (self.n,) + info.shape
            arr = np.asarray(v)
            if arr.shape != shape:
                try:
                    arr = np.broadcast_to(arr, shape)
                except ValueError:
                    raise ValueError(f"field {name!r} takes values of shape {shape}, "
                                     f"got {np.shape(v)}") from None
            arrays[name] = arr
        for chunk in self._chunks(list(arrays)):
            real, ints, off = self._buffers(chunk)
            for name in chunk:
                cols = self._columns(name, real, ints, off)
                cols[...] = arrays[name].reshape(cols.shape)
            self._transfer(real, ints, off, False)

    def _info(self, name: str) -> FieldInfo:
        info = self.fields.get(name)
        if info is None:
            raise KeyError(f"no particle field {name!r}; this run has: "
                           f"{', '.join(sorted(self.fields))}")
        return info

    def _ncols(self, name: str) -> int:
        """Host buffer columns of field `name` (its elements per particle)."""
        return int(np.prod(self.fields[name].shape, dtype=int))

    def _columns(self, name: str, real, ints, off):
        """The [n, columns] view of `_buffers`' real or int buffer that holds `name`."""
        o = int(off[self._index[name]])
        buf = ints if self.fields[name].dtype == ti.i32 else real
        return buf[:, o:o + self._ncols(name)]

    def _np_real(self):
        return np.float32 if self.real == ti.f32 else np.float64

    def _chunks(self, names):
        """`names` in groups whose host buffers stay under TRANSFER_BYTES (one field at
        least per group)."""
        groups, cur, size = [], [], 0
        for name in names:
            b = self.n * _elem_bytes(self.fields[name].shape, self.fields[name].dtype)
            if cur and size + b > self.TRANSFER_BYTES:
                groups.append(cur)
                cur, size = [], 0
            cur.append(name)
            size += b
        if cur:
            groups.append(cur)
        return groups

    def _buffers(self, names):
        """Host buffers for one launch of `_transfer`: the real and the int columns of
        `names` and every field's first column (-1: not moved)."""
        off = np.full(len(self._xfer), -1, dtype=np.int32)
        n_real = n_int = 0
        for name in names:
            k = self._ncols(name)
            if self.fields[name].dtype == ti.i32:
                off[self._index[name]] = n_int
                n_int += k
            else:
                off[self._index[name]] = n_real
                n_real += k
        # a buffer with no column is never read: one element keeps its type
        real = np.zeros((self.n if n_real else 1, max(n_real, 1)), dtype=self._np_real())
        ints = np.zeros((self.n if n_int else 1, max(n_int, 1)), dtype=np.int32)
        return real, ints, off

    @ti.kernel
    def _transfer(self, real: ti.types.ndarray(), ints: ti.types.ndarray(),
                  off: ti.types.ndarray(), to_host: ti.template()):
        ti.loop_config(serialize=self.serial)
        for i in range(self.count()):
            for q in ti.static(range(len(self._xfer))):
                f, shape, is_int = ti.static(self._xfer[q])
                o = off[q]
                if o >= 0:
                    if ti.static(is_int):
                        if ti.static(to_host):
                            ints[i, o] = f[i]
                        else:
                            f[i] = ints[i, o]
                    elif ti.static(len(shape) == 0):
                        if ti.static(to_host):
                            real[i, o] = f[i]
                        else:
                            f[i] = real[i, o]
                    elif ti.static(len(shape) == 1):
                        for c in ti.static(range(shape[0])):
                            if ti.static(to_host):
                                real[i, o + c] = f[i][c]
                            else:
                                f[i][c] = real[i, o + c]
                    else:
                        for a in ti.static(range(shape[0])):
                            for b in ti.static(range(shape[1])):
                                if ti.static(to_host):
                                    real[i, o + a * shape[1] + b] = f[i][a, b]
                                else:
                                    f[i][a, b] = real[i, o + a * shape[1] + b]

    def nbytes(self) -> int:
        """Bytes of particle fields, scratch buffers and per-particle arrays (grid, guard)."""
        total = sum(_elem_bytes(f.shape, f.dtype) for f in self.fields.values())
        total += sum(_elem_bytes(shape, dtype) for shape, dtype in self._tmp)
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
            self._xfer = [(f.field, f.shape, f.dtype == ti.i32) for f in self.fields.values()]
            self._index = {name: q for q, name in enumerate(self.fields)}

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
