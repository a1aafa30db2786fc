"""`Simulation`: composes state, neighbour search, passes and integrator for one run.

It owns the order of a step and nothing else:
    kick + drift -> cell sort -> density/h (+ the models' neighbour sums)
    -> model updates -> forces -> kick -> next dt and error counts (one read).
A step is one kernel launch (`step.FusedStep`) and one scalar read; with
`phases = True` it is one synchronised launch per phase instead, timed by phase
(the benchmark's split), with the same results bit for bit.  Small runs on the CPU
run their loops serially (`serial_loops`), and `advance` (the runner's way to step)
then takes every step past the first `many_after` many to a launch, the next dt and the
stop conditions on the device.
Which passes and fields exist is decided here, once, from the `Physics`.
"""

import os
import time

import numpy as np
import taichi as ti

from .conduction import conductivity_class
from .config import ConfigError
from .density import DensityPass
from .eos import EquationOfState
from . import forces
from .forces import ForcePass
from .guard import Guard
from .integrator import Leapfrog
from .kernel_table import support_neighbours
from .kernels import Kernel
from .memory import check_fits
from .neighbours import SEARCHES, Grid
from .particles import Particles  # noqa: F401 (re-exported: engine.Particles)
from .state import State
from . import step as step_io
from .step import FusedStep, ModelHooks, Status
from .timing import TIMINGS
from .viscosity import viscosity_class
from .viscosity.balsara import BalsaraSwitch

# cell width over the kernel support of the mean h (taichi-sph bench measured the choice)
CELL_FACTOR = 1.0
# particle fields are moved into cell order every this many neighbour builds; in between
# the loops reach them through the sort's permutation (same sums, bit for bit)
REORDER_EVERY = 10
# below this many pair interactions per step (particles x neighbours in the kernel
# support) the particle loops run in the calling thread on the CPU backend: waking the
# thread pool costs tens of microseconds per loop on a small machine, more than a short
# loop itself.  Measured on 2 cores with `taichi-sph bench --loops serial,parallel`
# (docs/speed.md): serial is 3.6x faster at N = 999 in 1D and 1.5x at 2,000 in 2D;
# the two meet near 6,000 particles in 2D (1.1e5 pairs); in 3D parallel is ahead from
# 4,608 (2.7e5 pairs); in 1D they stay within 20 % of each other up to 3e5 particles.
SERIAL_PAIRS = int(os.environ.get("TAICHI_SPH_SERIAL_PAIRS", "100000"))
# a run with serial loops takes its first MANY_AFTER steps one launch each and the rest
# many to a launch (`Simulation.advance`).  The many-steps kernel is the whole step in
# one serial loop, a single task: it saves about a quarter of a small step's time (Sod
# n = 800: 0.19 against 0.25 ms) but compiles about twice as long as the one-step
# launch, and even from the offline cache it costs 0.5-2.4 s more to load (docs/speed.md), so
# only runs long enough to repay that build it.
MANY_AFTER = int(os.environ.get("TAICHI_SPH_MANY_AFTER", "10000"))
# engine tunables whose 0-d field carries another name than the key
_FIELD = {"cs_iso": "cs"}


def runtime_precision() -> str:
    """The default float type the Taichi runtime was started with ("f32"/"f64")."""
    fp = ti.lang.impl.get_runtime().default_fp
    return "f64" if fp == ti.f64 else "f32"


def on_cpu() -> bool:
    """Whether the Taichi runtime runs on the CPU backend.  Only there are loops run
    serially: a GPU backend runs a serialised loop as one thread of one invocation, and
    on Vulkan (lavapipe included) such steps do not give the parallel loops' results."""
    return ti.lang.impl.current_cfg().arch in (ti.x64, ti.arm64)


def serial_loops(n: int, dim: int, reach: float) -> bool:
    """Whether a run of `n` particles runs its loops serially: on the CPU backend only,
    where n times the neighbours within `reach` (support radius over the mean spacing)
    is below SERIAL_PAIRS."""
    if not on_cpu():
        return False
    return n * support_neighbours(dim, reach) < SERIAL_PAIRS


class Simulation:
    """One SPH run of `physics` on `particles` in the box [0, box]."""

    def __init__(self, physics, particles: Particles, box, search: str = "grid",
                 guard: bool = True, serial: bool | None = None):
        self.physics = physics
        prec = physics.precision or runtime_precision()
        if prec != runtime_precision():
            raise ValueError(f"precision {prec} requested but the Taichi runtime was started "
                             f"with {runtime_precision()}; start it with "
                             f"taichi_sph.runtime.init(precision={prec!r})")
        self.precision = prec
        real = ti.f64 if prec == "f64" else ti.f32
        dim = physics.dim
        self.dim = dim
        self.box = np.asarray(box, dtype=np.float64)[:dim]
        has_frozen = particles.frozen is not None and bool(np.any(particles.frozen))
        check_fits(physics, particles.n, prec, has_frozen=has_frozen, guard=guard)
        self.kernel = Kernel(physics.kernel, dim)
        # serial particle loops: None decides from the size (`serial_loops`)
        if serial and not on_cpu():
            raise ValueError(f"serial particle loops run on the CPU backend only, not on "
                             f"{ti.lang.impl.current_cfg().arch.name}: pass serial=None "
                             f"(chosen from the size) or serial=False")
        self.serial = (serial_loops(particles.n, dim, self.kernel.zeta * physics.eta_value)
                       if serial is None else bool(serial))
        self.state = State(particles.n, dim, real, adaptive_h=physics.h_mode == "adaptive",
                           has_frozen=has_frozen, serial=self.serial)
        s = self.state
        if search not in SEARCHES:
            raise ValueError(f"unknown neighbour search {search!r}; valid: {', '.join(SEARCHES)}")
        self.search = SEARCHES[search](s, self.box, physics.periodic[:dim])
        self.eos = EquationOfState(physics, s)
        self.viscosity = viscosity_class(physics.viscosity)(s, physics,
                                                            physics.viscosity_params)
        self.balsara = BalsaraSwitch(s) if physics.balsara else None
        self.conductivity = conductivity_class(physics.conductivity)(
            s, physics, physics.conductivity_params)
        products = set(self.viscosity.needs) | set(self.conductivity.needs)
        if self.balsara is not None:
            products |= self.balsara.needs
        self.density = DensityPass(s, self.search, self.kernel, self.eos, physics, products,
                                   hooks=(self.viscosity,),
                                   keep=self.viscosity.previous_products)
        # parallel CPU runs on the cell grid take each force pair once, slab by slab
        # (forces.py); GPUs gather
        self.forces = ForcePass(s, self.search, self.kernel, physics, self.viscosity,
                                self.balsara, self.conductivity,
                                slabs=forces.SLABS and on_cpu()
                                and isinstance(self.search, Grid))
        self.integrator = Leapfrog(s, self.search, physics, self.eos,
                                   track_av=self.viscosity.name != "none")
        # minimum-image separations need zeta h <= L/2 on periodic axes; elsewhere h is
        # bounded by the box diagonal
        per = [self.box[k] for k in range(dim) if physics.periodic[k]]
        limit = 0.5 * min(per) if per else float(np.linalg.norm(self.box))
        self._h_cap = limit / self.kernel.zeta
        self.models = ModelHooks(s, self.viscosity, self.balsara, self.search)
        self.guard = (Guard(s, self.box, physics.periodic, self._h_cap, self.eos.evolves_u)
                      if guard else None)
        self.status = Status(s, self.integrator, self.guard, self.density, self.search)
        self.fused = FusedStep(s, self.integrator, self.search, self.density, self.models,
                               self.forces, self.guard, self.status)
        # True: one launch per phase, each synchronised and timed (`timings` by phase;
        # for the benchmark's split); False: the one launch of `step.FusedStep`,
        # timed as a whole ("step")
        self.phases = False
        s.finalize()             # one tree for the whole run, then the initial values
        self.t = 0.0
        self.step_count = 0
        self._builds = 0
        self.reorder_every = REORDER_EVERY
        self.many_after = MANY_AFTER       # see MANY_AFTER; 0: every advance is one launch
        self.dt_next = 0.0
        self.last_dt = 0.0
        self._io = np.zeros(step_io.STEP_IO)
        self.timings = {p: 0.0 for p in TIMINGS}
        self._load(particles)

    # ---- set-up ----
    def _load(self, p: Particles) -> None:
        s = self.state
        n, d = p.n, self.dim
        vals = {"x": np.asarray(p.x, dtype=np.float64).reshape(n, d),
                "v": np.asarray(p.v, dtype=np.float64).reshape(n, d),
                "m": p.m, "u": p.u, "h": p.h,
                "rho": p.rho if p.rho is not None else np.ones(n),
                "pid": p.ids if p.ids is not None else np.arange(n)}
        if s.has_frozen:
            vals["frozen"] = np.asarray(p.frozen, dtype=np.int32)
        if s.adaptive_h:
            vals["omega"] = np.ones(n)
            # the h solve's history: a file without it (one written before it was kept)
            # resumes with no extrapolation in its first step
            vals["h_prev"] = p.h
        s.set_many(vals)
        self.viscosity.initialise()
        by_snapshot = {f.snapshot: f.name for f in s.fields.values() if f.snapshot}
        extra = {}
        for name, values in p.extra.items():
            target = name if s.has(name) else by_snapshot.get(name)
            if target is not None:
                extra[target] = values
        s.set_many(extra)
        self.density.set_eos_everywhere()

    def start(self) -> None:
        """Densities and forces of the initial state, and the first time step."""
        # the models' neighbour sums read the neighbours' values of the previous pass: a
        # second pass over the unchanged state makes them the current ones
        passes = 2 if self.density.hooks else 1
        if self.phases:
            for _ in range(passes):
                self._evaluate(dt=0.0)
            self.dt_next = self._next_dt(check=False)
            return
        # a step of length 0 leaves the state as it is (x + 0 v, v = v + 0 a, ...)
        for _ in range(passes):
            self._fused_step(0.0)
        self.dt_next = self._decode()

    # ---- one step ----
    def _timed(self, phase: str, fn, *args):
        t0 = time.perf_counter()
        out = fn(*args)
        ti.sync()
        self.timings[phase] += time.perf_counter() - t0
        return out

    def _neighbours_and_density(self, dt: float) -> None:
        self._timed("neighbours", self._build)
        self._timed("density", self.density.run, self._h_cap, dt)
        self._timed("neighbours", self.search.update_cell_h, self.kernel.zeta)

    def _build(self) -> None:
        # the cell layout follows the mean h, decided on the device at every build
        self.search.configure_auto(CELL_FACTOR * self.kernel.zeta)
        self.search.build(reorder=self._count_build())

    def _count_build(self) -> bool:
        """Count a neighbour build; True where this one moves the fields into cell order
        (every `reorder_every` builds, the first included)."""
        reorder = self._builds % self.reorder_every == 0
        self._builds += 1
        return reorder

    def _evaluate(self, dt: float) -> None:
        self._neighbours_and_density(dt)
        self._timed("models", self.models.run, dt)
        self._timed("forces", self.forces.run)

    def _next_dt(self, check: bool = True) -> float:
        """The one read-back of a step: the next dt (reduced by the second kick; by
        `reduce_timestep` at the start) with the error counts beside it."""
        if not check:
            self.integrator.reduce_timestep()
        return self._raise_on(*self.status.read(check))

    def _raise_on(self, dt_next, n_bad, capped, bad_cell) -> float:
        if n_bad:
            self.guard.raise_report(n_bad, self.step_count, self.t)
        if capped:
            raise FloatingPointError(
                f"{capped} particles need a smoothing length above {self._h_cap:.4g}, half a "
                f"period over the kernel support: the periodic box is too small for the "
                f"resolution (use a wider box or more particles)")
        if bad_cell:
            raise FloatingPointError(f"neighbour cell size is not finite at t={self.t:g} "
                                     f"(smoothing lengths are not finite?)")
        return dt_next

    @property
    def h_solve(self) -> dict:
        """Smoothing-length solver counts since the start (read from the device)."""
        return self.density.solve_counts()

    def step(self, dt: float | None = None) -> float:
        """Advance by `dt` (default: the stable step); returns the dt taken."""
        dt = self.dt_next if dt is None else dt
        if not dt > 0.0:
            raise FloatingPointError(f"time step collapsed to {dt!r} at t={self.t:g}")
        if self.phases:
            if self.guard is not None:
                self._timed("diagnostics", self.guard.save)
            self._timed("integration", self.integrator.kick_drift, dt)
            self._evaluate(dt)
            self._timed("integration", self.integrator.kick, dt)
        else:
            t0 = time.perf_counter()
            self._fused_step(dt)
        self.t += dt
        self.last_dt = dt
        self.step_count += 1
        if self.phases:
            self.dt_next = self._timed("diagnostics", self._next_dt)
        else:
            self.dt_next = self._decode()
            self.timings["step"] += time.perf_counter() - t0
        return dt

    def _fused_step(self, dt: float) -> None:
        self._host_settings()
        # the fields move into the cell order of the last build (as `_build` does right
        # after it) before the launch, so that the step itself is one launch; `run_many`
        # applies the same rule on the device
        if self._builds > 0 and (self._builds - 1) % self.reorder_every == 0:
            self.search.reorder()
        self._builds += 1
        self.fused.run(dt)

    def _host_settings(self) -> None:
        # each written to the device only when it changes
        self.search.configure_auto(CELL_FACTOR * self.kernel.zeta)
        self.density.set_h_cap(self._h_cap)
        self.search.set_zeta(self.kernel.zeta)

    def _run_many(self, target, n, collapse, eps) -> np.ndarray:
        """One launch of `FusedStep.run_many`: up to n steps of the stable dt from self.t."""
        io = self._io
        io[step_io.T], io[step_io.TARGET], io[step_io.N_MAX] = self.t, target, n
        io[step_io.BUILDS], io[step_io.EVERY] = self._builds, self.reorder_every
        io[step_io.COLLAPSE], io[step_io.EPS] = collapse, eps
        io[step_io.DT_NEXT] = self.dt_next
        self.fused.run_many(io)
        self._builds = int(io[step_io.BUILDS])
        return io

    def advance(self, target: float, max_steps: int = 1, collapse: float = 0.0,
                eps: float = 0.0) -> float:
        """Up to `max_steps` steps of the stable dt, each capped at `target` - t.  Stops
        early once target - t <= eps (the caller decides what to do there, e.g. set t to
        the target), and raises FloatingPointError before a step whose stable dt is below
        `collapse` (or not positive), as a guard error is raised after its step.  Returns
        the smallest dt taken (inf for none).  A run with serial loops takes its steps
        past the first `many_after` in one launch, with the same results bit for bit."""
        host = max_steps
        if self.serial and not self.phases:
            host = min(max_steps, max(0, self.many_after - self.step_count))
        dt_min = np.inf
        for _ in range(host):
            if not self.dt_next >= collapse or not self.dt_next > 0.0:
                self._collapsed(collapse)
            dt = min(self.dt_next, target - self.t)
            self.step(dt)
            dt_min = min(dt_min, dt)
            if target - self.t <= eps:
                return dt_min
        if host >= max_steps:
            return dt_min
        t0 = time.perf_counter()
        self._host_settings()
        io = self._run_many(target, int(max_steps - host), collapse, eps)
        steps = int(io[step_io.STEPS])
        self.t = float(io[step_io.T])
        self.step_count += steps
        if steps:
            self.last_dt = float(io[step_io.LAST_DT])
        self.timings["step"] += time.perf_counter() - t0
        self.dt_next = self._decode()
        if int(io[step_io.REASON]) == step_io.COLLAPSED:
            self._collapsed(collapse)
        return min(dt_min, float(io[step_io.DT_MIN])) if steps else dt_min

    def _collapsed(self, collapse: float):
        below = f"; below {collapse:.3g}" if collapse > 0.0 else ""
        raise FloatingPointError(f"time step collapsed to {self.dt_next:.3g} at t={self.t:.6g} "
                                 f"(viscosity {self.physics.viscosity}{below})")

    def _decode(self) -> float:
        """The next dt written by the fused step, with its error counts checked."""
        return self._raise_on(*self.status.decode())

    def refresh(self) -> None:
        """Forces and the next dt of the current state with the current tunables, the
        state itself left as it is (after a tunable changed between steps).  Its two
        kernels are not part of a step: call it once early where it must not compile
        later (the viewer does, after the start)."""
        self.forces.run()
        self.dt_next = self.integrator.timestep()

    def close(self) -> None:
        """Free the run's fields (the object is unusable afterwards)."""
        self.state.destroy()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    # ---- read-out ----
    def get(self, name: str) -> np.ndarray:
        """A particle field as numpy ([n] or [n, dim]), in the current storage order (cell
        order as of the last reorder; `arrays()` sorts by particle ID)."""
        return self.state.get(name)

    def arrays(self) -> dict[str, np.ndarray]:
        """Every registered particle field, sorted by particle ID."""
        out = self.state.get_many(self.state.fields)
        order = np.argsort(out["pid"], kind="stable")
        return {name: a[order] for name, a in out.items()}

    def totals(self) -> dict[str, float]:
        """Mass, momentum, kinetic / thermal / total energy and the AV heat (float64)."""
        s = self.state
        names = ["m", "v", "u"] + (["u_av"] if s.has("u_av") else [])
        got = {k: a.astype(np.float64) for k, a in s.get_many(names).items()}
        m, v, u = got["m"], got["v"], got["u"]
        out = {"mass": float(m.sum()),
               "momentum": (m[:, None] * v).sum(axis=0).tolist(),
               "kinetic": float(0.5 * (m * (v * v).sum(axis=1)).sum()),
               "thermal": float((m * u).sum())}
        out["energy"] = out["kinetic"] + out["thermal"]
        if s.has("u_av"):
            out["av_heat"] = float((m * got["u_av"]).sum())
        return out

    # ---- run-time tunables (0-d fields: no recompilation) ----
    def _engine_tunables(self) -> dict:
        """engine key -> the pass that holds it as a 0-d field of the same name."""
        out = {"cfl": self.integrator, "cfl_force": self.integrator,
               "beta_sig": self.forces, "gamma": self.eos}
        if self.physics.eos == "isothermal":
            out["cs_iso"] = self.eos
        return out

    def tunables(self) -> dict:
        """Every key `set_tunable` takes -> its current value."""
        out = {k: float(getattr(owner, _FIELD.get(k, k))[None])
               for k, owner in self._engine_tunables().items()}
        for model in (self.viscosity, self.conductivity):
            out.update({k: model.values[k] for k in model.tunables()})
        return out

    def set_tunable(self, key: str, value) -> None:
        """Change a run-time tunable (an engine key such as cfl, or a tunable of the
        viscosity or conductivity model) without recompiling anything; the value is
        checked against the key's declared range.  A key that is not a run-time tunable
        of this simulation is an error listing the ones that are."""
        from .physics import PHYSICS_PARAMS
        engine = self._engine_tunables()
        if key in engine:
            value = PHYSICS_PARAMS[key].check(key, value)
            getattr(engine[key], _FIELD.get(key, key))[None] = float(value)
            return
        for model in (self.viscosity, self.conductivity):
            if key in model.tunables():
                model.set_tunable(key, value)
                return
        raise ConfigError(f"{key!r} is not a run-time tunable of this simulation "
                          f"(viscosity={self.viscosity.name}, conductivity="
                          f"{self.conductivity.name}); valid keys: {', '.join(self.tunables())}")

    def scheme(self) -> dict:
        """Kernel, viscosity and conductivity choices with their parameters."""
        out = {"kernel": self.kernel.name, "dimension": self.dim, "eta": self.physics.eta_value,
               "h_mode": self.physics.h_mode, "eos": self.physics.eos,
               "gamma": self.physics.gamma, "balsara": self.balsara is not None,
               "precision": self.precision}
        out.update(self.viscosity.scheme())
        out.update(self.conductivity.scheme())
        return out
