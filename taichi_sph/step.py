"""The device side of a step: the launches that `Simulation.step` issues.

A step is one launch and one scalar read:
    run(dt):  [last-good copy] -> first half kick + drift -> cell sort
              -> density / h (+ the models' neighbour sums) -> cell h -> model
              updates -> forces -> second half kick + next dt -> guard checks
    read:     the next dt, or -1 where an error count is not zero (`Status`).
Every REORDER_EVERY builds the step starts with two more launches that move the fields
into the cell order of the previous step's sort (`Grid.reorder`).  Within a cell the sort
orders particles by ID, so every neighbour sum is the same wherever the fields sit.
A run whose particle loops are serial (small runs on the CPU, `State.serial`) launches
`run_many` past its first `Simulation.many_after` steps: many steps, the reorders among
them, in one launch, with the next dt and the stop conditions on the device
(`Simulation.advance`).
Each pass is a Taichi function (`*_body`) of its own module; the launches here only
put them in order, so every top-level loop of a pass stays one parallel task (or one
serial loop, `State.serial`) and the passes keep their own kernels for the timed,
one-launch-per-phase path (`Simulation.phases`).
"""
import taichi as ti

# the slots of `FusedStep.run_many`'s io array (float64)
T, TARGET, N_MAX, BUILDS, EVERY, COLLAPSE, EPS, STEPS, LAST_DT, DT_MIN, REASON, \
    DT_NEXT = range(12)
STEP_IO = 12
# why a launch of `run_many` stopped
MAX_STEPS, REACHED, FAILED, COLLAPSED = range(4)


@ti.data_oriented
class Status:
    """The next dt, or -1 where an error count is not zero: the one scalar a step
    reads from the device (the counts themselves are read only then)."""

    def __init__(self, state, integrator, guard, density, search):
        self.integrator = integrator
        self.guard = guard
        self.has_guard = guard is not None
        self.density = density
        self.search = search
        self.value = state.scalar(ti.f64)

    @ti.kernel
    def _gather(self, check: ti.template()):
        self.gather_body(check)

    @ti.func
    def gather_body(self, check: ti.template()):
        # the guard's checks (one parallel loop), then one serial task
        if ti.static(check and self.has_guard):
            self.guard.flag_all()
        bad = self.density.stats[0] + self.search.bad_cell[None]
        if ti.static(self.has_guard):
            bad += self.guard.count[None]
        self.value[None] = ti.cast(self.integrator.dt_min[None], ti.f64)
        if bad > 0:
            self.value[None] = -1.0

    def read(self, check: bool = True) -> tuple[float, int, int, int]:
        """(next dt, guard failures, capped h, bad cell layout); `check` runs the
        guard's checks first, in the same launch."""
        self._gather(check)
        return self.decode()

    def decode(self) -> tuple[float, int, int, int]:
        """`read` without the launch: after a fused step wrote `value`."""
        dt = float(self.value[None])
        if dt >= 0.0 or dt != dt:
            return dt, 0, 0, 0
        n_bad = int(self.guard.count[None]) if self.has_guard else 0
        return dt, n_bad, int(self.density.stats[0]), int(self.search.bad_cell[None])


@ti.data_oriented
class ModelHooks:
    """Per-particle model updates after the density pass (what the models need from
    neighbours is gathered in the density pass itself, `DensityPass` hooks)."""

    def __init__(self, state, viscosity, balsara, search):
        self.s = state
        self.visc = viscosity
        self.balsara = balsara
        self.has_balsara = balsara is not None
        self.search = search
        self.active = viscosity.has_update or balsara is not None

    @ti.kernel
    def _update(self, dt_in: ti.f64):
        self.update_body(dt_in)

    @ti.func
    def update_body(self, dt_in):
        dt = ti.cast(dt_in, self.s.real)
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            if self.s.is_active(i):
                if ti.static(self.has_balsara):
                    self.balsara.update(i)
                if ti.static(self.visc.has_update):
                    self.visc.update(i, dt)

    def run(self, dt: float) -> None:
        if self.active:
            self._update(dt)


@ti.data_oriented
class FusedStep:
    """The launch of a step (module docstring)."""

    def __init__(self, state, integrator, search, density, models, forces, guard, status):
        self.s = state
        self.integrator = integrator
        self.search = search
        self.density = density
        self.models = models
        self.forces = forces
        self.guard = guard
        self.status = status
        self.save = guard is not None and guard.keep_last_good

    @ti.func
    def step_body(self, dt_in):
        if ti.static(self.save):
            self.guard.copy_body(False)
        self.integrator.kick_drift_body(dt_in)
        self.search.build_body()
        self.density.solve_body(dt_in)
        self.search.cell_h_body()
        if ti.static(self.models.active):
            self.models.update_body(dt_in)
        self.forces.forces_body()
        self.integrator.kick_body(dt_in)
        self.status.gather_body(True)

    @ti.kernel
    def run(self, dt_in: ti.f64):
        self.step_body(dt_in)

    @ti.kernel
    def run_many(self, io: ti.types.ndarray(dtype=ti.f64, ndim=1)):
        """Up to io[N_MAX] steps in one launch, for runs whose loops are serial: the loop
        over steps is itself a serial loop, so every pass inside it runs as it would in a
        launch of its own.  io (`STEP_IO`) carries t, the cap and the options in and t,
        the steps taken and why they stopped out; nothing else is read back."""
        io[STEPS] = 0.0
        io[DT_MIN] = 1e300
        self.status.value[None] = io[DT_NEXT]  # the host's dt_next (a resumed run's too)
        io[REASON] = float(MAX_STEPS)
        ti.loop_config(serialize=True)
        for _ in range(ti.cast(io[N_MAX], ti.i32)):
            # the stable dt, capped at the target
            dt_next = self.status.value[None]
            if not dt_next >= io[COLLAPSE] or not dt_next > 0.0:
                io[REASON] = float(COLLAPSED)
                break
            dt = ti.min(dt_next, io[TARGET] - io[T])
            if not dt > 0.0:
                io[REASON] = float(COLLAPSED)
                break
            builds = ti.cast(io[BUILDS], ti.i32)
            if builds > 0 and (builds - 1) % ti.cast(io[EVERY], ti.i32) == 0:
                # the fields into the cell order of the last sort (`Grid.reorder`)
                self.s.permute_body(self.search.perm)
                self.search.in_order_body()
            io[BUILDS] += 1.0
            self.step_body(dt)
            io[T] += dt
            io[STEPS] += 1.0
            io[LAST_DT] = dt
            io[DT_MIN] = ti.min(io[DT_MIN], dt)
            if not self.status.value[None] >= 0.0:
                io[REASON] = float(FAILED)
                break
            if io[TARGET] - io[T] <= io[EPS]:
                io[REASON] = float(REACHED)
                break
