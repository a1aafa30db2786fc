"""Run guard: after every step, look for non-finite values, rho <= 0, u < 0,
h out of bounds and particles that left a closed box.  A failure stops the
run with a message naming the step, the time, particle IDs and the offending
quantities; the runner then writes the failing state and the last good one.

The last good state is a device-side copy, taken at the start of each step, of
the fields that step reads before it writes them (`restart=True`: positions,
velocities, accelerations, u and du/dt, h, the AV heat and its rate, the models'
carried values) and of the density and pressure, which the written file shows
beside them.  Put back, it continues the run exactly as the step before the
failure left it.  Not copied: what never changes within a run (masses, IDs, the
frozen flag) and what every step rebuilds before reading it (half-step values,
sound and signal speeds, gradients, the models' per-step sums), so the copy is
a fraction of the state.
"""
import numpy as np
import taichi as ti

CHECKS = ("non-finite value", "density <= 0", "internal energy < 0", "smoothing length out of bounds",
          "outside the domain")
# fields no step writes: the copy need not hold them (a reorder moves them, but only
# before the copy of its step is taken)
UNCHANGED = ("m", "pid", "frozen")
# rebuilt by every step, kept so that the last good file shows them
FOR_THE_FILE = ("rho", "P")


def kept_fields(state) -> list:
    """The `FieldInfo`s that the last good copy holds (module docstring)."""
    return [f for f in state.fields.values()
            if (f.restart or f.name in FOR_THE_FILE) and f.name not in UNCHANGED]


class RunGuardError(FloatingPointError):
    """The guard found a bad state; `.report` holds the details."""

    def __init__(self, message: str, report: dict):
        super().__init__(message)
        self.report = report


@ti.data_oriented
class Guard:
    def __init__(self, state, box, periodic, h_cap: float, evolves_u: bool, keep_last_good=True):
        self.s = state
        self.dim = state.dim
        self.periodic = tuple(periodic[: self.dim])
        self.evolves_u = evolves_u
        self.box = state.scalar(shape=(self.dim,),
                                value=list(np.asarray(box, dtype=np.float64)[: self.dim]))
        self.h_cap = state.scalar(value=h_cap)
        self.flags = state.array(state.n, ti.i32, per_particle=4)
        self.count = state.scalar(ti.i32)
        self.keep_last_good = keep_last_good
        self._copies = None
        self.kept = ()
        if keep_last_good:        # the copy, allocated now (one tree per run)
            fields = kept_fields(state)
            self.kept = tuple(f.name for f in fields)
            self._copies = [(f.field, state.array(
                state.n, f.dtype, f.shape,
                per_particle=(4 if f.dtype in (ti.f32, ti.i32) else 8) * int(np.prod(f.shape))))
                for f in fields]

    @ti.kernel
    def _check(self):
        self.flag_all()

    @ti.func
    def flag_all(self):
        """Flag and count bad particles (a parallel loop; callable from other kernels)."""
        self.count[None] = 0
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            bad = 0
            x = self.s.x[i]
            v = self.s.v[i]
            vals = ti.Vector([self.s.rho[i], self.s.u[i], self.s.h[i]])
            finite = True
            for k in ti.static(range(self.dim)):
                if not (ti.abs(x[k]) < 1e30 and ti.abs(v[k]) < 1e30):
                    finite = False
            for k in ti.static(range(3)):
                if not ti.abs(vals[k]) < 1e30:
                    finite = False
            if not finite:
                bad |= 1
            if not self.s.rho[i] > 0.0:
                bad |= 2
            if ti.static(self.evolves_u):
                if self.s.u[i] < 0.0:
                    bad |= 4
            if not (self.s.h[i] > 0.0 and self.s.h[i] <= self.h_cap[None]):
                bad |= 8
            for k in ti.static(range(self.dim)):
                if ti.static(not self.periodic[k]):
                    if x[k] < 0.0 or x[k] > self.box[None][k]:
                        bad |= 16
            self.flags[i] = bad
            if bad != 0:
                ti.atomic_add(self.count[None], 1)

    def check(self, step: int, t: float) -> None:
        """Raise RunGuardError if any particle is in a bad state."""
        self._check()
        n_bad = int(self.count[None])
        if n_bad:
            self.raise_report(n_bad, step, t)

    def check_device(self) -> None:
        """Flag bad particles and count them into `count`, on the device; the engine
        reads the count with the next dt (one read per step)."""
        self._check()

    def raise_report(self, n_bad: int, step: int, t: float) -> None:
        """Raise RunGuardError naming the flagged particles (after `_check`)."""
        flags = self.flags.to_numpy()
        idx = np.nonzero(flags)[0]
        ids = self.s.get("pid")[idx]
        order = np.argsort(ids)[:8]
        what = sorted({CHECKS[b] for f in flags[idx] for b in range(len(CHECKS)) if f >> b & 1})
        rows = []
        for k in order:
            i = idx[k]
            rows.append({"id": int(ids[k]), "x": self.s.get("x")[i].tolist(),
                         "rho": float(self.s.get("rho")[i]), "u": float(self.s.get("u")[i]),
                         "h": float(self.s.get("h")[i]),
                         "problems": [CHECKS[b] for b in range(len(CHECKS)) if flags[i] >> b & 1]})
        shown = "; ".join(f"id {r['id']}: {', '.join(r['problems'])} (rho={r['rho']:.4g}, "
                          f"u={r['u']:.4g}, h={r['h']:.4g})" for r in rows[:4])
        raise RunGuardError(
            f"run guard: step {step}, t={t:.6g}: {n_bad} particle(s) with "
            f"{', '.join(what)} -- {shown}",
            {"step": step, "t": t, "n_bad": n_bad, "problems": what, "particles": rows})

    # ---- last good state ----
    def save(self) -> None:
        if self._copies is not None:
            self._copy_all(False)

    def restored_fields(self) -> list[str]:
        """The fields that hold the last good state after `restore` (the copied ones and
        those no step changes); the others hold the failing step's values."""
        return [name for name in self.s.fields if name in self.kept or name in UNCHANGED]

    def restore(self) -> bool:
        """Put the last good state back; False if none was kept."""
        if self._copies is None:
            return False
        self._copy_all(True)
        return True

    @ti.kernel
    def _copy_all(self, back: ti.template()):
        self.copy_body(back)

    @ti.func
    def copy_body(self, back: ti.template()):
        # one parallel loop over particles for all fields (one task, not one per field)
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            for q in ti.static(range(len(self._copies))):
                f, c = ti.static(self._copies[q])
                if ti.static(back):
                    f[i] = c[i]
                else:
                    c[i] = f[i]
