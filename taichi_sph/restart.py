"""Restarts and initial conditions: a running simulation as a `Snapshot`, the checks
a snapshot must pass to restart from, its particles, and a `Scene` from a
SWIFT-format initial-conditions file.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from . import io
from .config import ConfigError
from .engine import Simulation
from .particles import Particles


def snapshot_of(sim: Simulation, scene, only=None) -> io.Snapshot:
    """The current state as a SWIFT-layout `io.Snapshot` (particles in ID order);
    `only`: the names of the fields to write (default: every field)."""
    arrays = sim.arrays()
    fields = {}
    for name, info in sim.state.fields.items():
        if only is not None and name not in only:
            continue
        data = arrays[name]
        if info.snapshot == "ParticleIDs":
            data = data.astype(np.int64)
        elif data.dtype.kind == "f":
            data = data.astype(np.float64)     # exact for f32 too: restarts stay bitwise
        else:
            data = data.astype(np.int64)
        # SWIFT names where the field has one; every other field is kept for restarts
        fields[info.snapshot or "Restart_" + name] = data
    params = {k: v for k, v in scene.params.items()
              if isinstance(v, (bool, int, float, str))}
    params.update({f"Physics:{k}": v for k, v in sim.physics.describe().items()
                   if isinstance(v, (bool, int, float, str))})
    units = getattr(scene, "units", None)
    return io.Snapshot(
        time=sim.t, dim=sim.dim, box_size=sim.box, periodic=tuple(sim.physics.periodic[:sim.dim]),
        fields=fields, parameters=params,
        units=units.snapshot_units() if units is not None else None,
        hydro_scheme={k: v for k, v in sim.scheme().items()
                      if isinstance(v, (bool, int, float, str))},
        extra={"step": sim.step_count, "scene": scene.name, "dt_next": sim.dt_next,
               "precision": sim.precision})


def require_restart(snap: io.Snapshot, path) -> None:
    """A snapshot that `run --resume` cannot continue (e.g. SWIFT's own) is an error."""
    missing = [k for k in ("scene", "step", "dt_next") if k not in snap.extra]
    if missing:
        raise io.SnapshotError(path, "cannot resume from this file: it lacks the run state "
                               f"({', '.join(missing)}) that taichi-sph run writes; only a "
                               "run's own snapshot_NNNN.hdf5 files can be resumed")


def particles_from_snapshot(snap: io.Snapshot, sim_fields=None) -> Particles:
    """Initial `Particles` from a snapshot, with any model / restart fields as extras."""
    f = snap.fields
    core = {"Coordinates", "Velocities", "Masses", "InternalEnergies", "SmoothingLengths",
            "Densities", "ParticleIDs", "Frozen"}
    extra = {(k[len("Restart_"):] if k.startswith("Restart_") else k): v
             for k, v in f.items() if k not in core}
    frozen = f.get("Frozen")
    missing = [k for k in ("Coordinates", "Velocities", "Masses", "InternalEnergies",
                           "SmoothingLengths") if k not in f]
    if missing:
        raise ConfigError(f"cannot start from this file: it has no {', '.join(missing)} "
                          "(an entropy-based file, Flag_Entropy_ICs = 1, is not supported)")
    ids = f.get("ParticleIDs")
    return Particles(x=f["Coordinates"], v=f["Velocities"], m=f["Masses"],
                     u=f["InternalEnergies"], h=f["SmoothingLengths"], rho=f.get("Densities"),
                     ids=None if ids is None else ids.astype(np.int64),
                     frozen=None if frozen is None else frozen != 0,
                     extra=extra)


def scene_from_ics(path, t_end: float, *, n_outputs: int = 4, name: str | None = None,
                   units=None, **physics):
    """A `Scene` that starts from an initial-conditions file.

    Parameters
    ----------
    path : path-like
        A SWIFT-format initial-conditions file (singular dataset names such as
        ``SmoothingLength`` and ``InternalEnergy`` accepted, see
        `io.read_ics`) or any snapshot of this code. Coordinates must lie in
        ``[0, BoxSize]``; the smoothing lengths are a first guess (with
        adaptive h the code solves for its own).
    t_end : float
        End time, in the file's unit of time.
    n_outputs : int
        Snapshots after the initial one, equally spaced in time.
    name : str, optional
        Scene name (default: the file's stem).
    units : optional
        Unit system (`taichi_sph.units.resolve_units`); default: the file's ``/Units``.
    **physics
        `Physics` keywords (``gamma``, ``kernel``, ``viscosity``, ``alpha``, ...);
        ``dim`` and ``periodic`` come from the file (``InitialConditions:periodic``
        or our own per-axis flags; default non-periodic).

    Returns
    -------
    Scene
    """
    from .physics import Physics
    from .scene import Scene
    from .units import resolve_units
    path = Path(path)
    snap = io.read_ics(path)
    dim = snap.dim
    base = {k: physics.pop(k) for k in list(physics)
            if k in ("kernel", "eta", "h_mode", "h_tol", "gamma", "eos", "cs_iso", "viscosity",
                     "balsara", "conductivity", "cfl", "cfl_force", "beta_sig", "precision")}
    phys = Physics(dim=dim, periodic=tuple(snap.periodic), **base)
    if physics:
        phys = phys.with_overrides(**physics)
    if units is None and snap.units is not None:
        units = {k: snap.units[k] for k in ("mass", "length", "time")}
    if not (isinstance(n_outputs, int) and n_outputs >= 1):
        raise ConfigError(f"n_outputs must be an integer >= 1, got {n_outputs!r}")
    return Scene(name=name or path.stem, params={"ics": str(path), "t_end": float(t_end)},
                 physics=phys, particles=particles_from_snapshot(snap),
                 box=snap.box_size[:dim], t_end=t_end,
                 output_times=list(np.linspace(0.0, t_end, n_outputs + 1)),
                 description=f"initial conditions from {path.name}",
                 units=resolve_units(units))
