"""Running a scene: the step loop, snapshots at output times, run.json, resume.

Snapshots are written atomically (`io.write_snapshot`), each holds everything
a restart needs, and `run(..., resume=True)` continues from the newest one.
"""
from __future__ import annotations

import json
import os
import platform
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import __version__, io
from .engine import Particles, Simulation
from .guard import RunGuardError
from .metrics import l1_errors
from .runtime import current


@dataclass
class RunResult:
    sim: Simulation
    record: dict
    out_dir: Path | None


class _Progress:
    """A one-line progress bar on a terminal; silent otherwise."""

    def __init__(self, t_end: float, enabled: bool | None):
        self.t_end = t_end
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.last = 0.0

    def update(self, t: float, step: int, dt: float, force: bool = False) -> None:
        now = time.perf_counter()
        if not self.enabled or (now - self.last < 0.2 and not force):
            return
        self.last = now
        frac = min(1.0, t / self.t_end)
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r[{bar:<30}] {100 * frac:5.1f}%  t={t:.4g}  step {step}  "
                         f"dt={dt:.3g}   ")
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def snapshot_of(sim: Simulation, scene) -> io.Snapshot:
    """The current state as a SWIFT-layout `io.Snapshot` (particles in ID order)."""
    arrays = sim.arrays()
    fields = {}
    for name, info in sim.state.fields.items():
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
    return io.Snapshot(
        time=sim.t, dim=sim.dim, box_size=sim.box, periodic=tuple(sim.physics.periodic[:sim.dim]),
        fields=fields, parameters=params,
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
    return Particles(x=f["Coordinates"], v=f["Velocities"], m=f["Masses"],
                     u=f["InternalEnergies"], h=f["SmoothingLengths"], rho=f["Densities"],
                     ids=f["ParticleIDs"], frozen=None if frozen is None else frozen != 0,
                     extra=extra)


def _conservation(first: dict, last: dict) -> dict:
    e0 = first["energy"]
    p0 = np.asarray(first["momentum"])
    p1 = np.asarray(last["momentum"])
    scale = np.sqrt(2.0 * first["mass"] * max(first["energy"], 1e-300))
    return {"mass_rel": abs(last["mass"] - first["mass"]) / first["mass"],
            "momentum_change": (p1 - p0).tolist(),
            "momentum_rel": float(np.abs(p1 - p0).max() / scale),
            "energy_rel": (last["energy"] - e0) / abs(e0)}


def _write_failure(sim: Simulation, scene, out, err: RunGuardError) -> None:
    """Write the failing state and the last good one beside the snapshots."""
    if out is None:
        return
    step = err.report["step"]
    snap = snapshot_of(sim, scene)
    x = snap.fields["Coordinates"]
    bad = ~np.isfinite(x) | (x < 0) | (x > sim.box)
    if np.any(bad):          # the file format needs coordinates inside the box
        snap.fields["Restart_x_unclipped"] = np.where(np.isfinite(x), x, np.nan)
        snap.fields["Coordinates"] = np.clip(np.nan_to_num(x), 0.0, sim.box)
    snap.extra["guard"] = str(err)
    written = [io.write_snapshot(out / f"failed_step_{step:06d}.hdf5", snap,
                                 code_version=__version__).name]
    if sim.guard is not None and sim.guard.restore():
        good = snapshot_of(sim, scene)
        good.time = sim.t - sim.last_dt
        good.extra["step"] = step - 1
        written.append(io.write_snapshot(out / f"last_good_step_{step - 1:06d}.hdf5", good,
                                         code_version=__version__).name)
    _write_json(out / "run.json", {"scene": scene.name, "status": "failed", "error": str(err),
                                   "guard": err.report, "files": written})
    err.args = (f"{err}; wrote {', '.join(written)} in {out}",)


def scene_metrics(sim: Simulation, scene) -> dict:
    """L1 errors against the exact solution and the scene's own metrics, now."""
    if scene.exact is None and scene.metrics is None:
        return {}
    arrays = sim.arrays()
    out = {}
    if scene.exact is not None:
        mask = scene.region(arrays["x"]) if scene.region else np.ones(len(arrays["m"]), bool)
        if "frozen" in arrays:
            mask &= arrays["frozen"] == 0
        out.update(l1_errors(arrays, scene.exact(arrays["x"], sim.t), mask))
    if scene.metrics is not None:
        out.update(scene.metrics(arrays, sim.t, scene))
    return out


def _write_json(path: Path, record: dict) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(json.dumps(record, indent=2, default=_jsonable))
    os.replace(tmp, path)


def _jsonable(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def run(scene, out_dir=None, *, progress: bool | None = None, figure: bool = False,
        resume: bool = False, diag_every: int = 20, max_steps: int | None = None,
        search: str = "grid", on_step=None) -> RunResult:
    """Run `scene` to its t_end.

    out_dir: where snapshot_NNNN.hdf5 and run.json go (None: write nothing).
    resume: continue from the newest snapshot in out_dir.
    diag_every: steps between conservation samples.  on_step(sim): called after each step.
    """
    out = Path(out_dir) if out_dir is not None else None
    if out is not None and not resume:
        out.mkdir(parents=True, exist_ok=True)
    particles, t0, step0, k0 = scene.particles, 0.0, 0, 0
    if resume:
        snaps = io.list_snapshots(out) if out is not None and out.is_dir() else []
        if not snaps:
            raise io.SnapshotError(out, "nothing to resume: no snapshots in this folder")
        snap = io.read_snapshot(snaps[-1])
        require_restart(snap, snaps[-1])
        particles = particles_from_snapshot(snap)
        t0, step0 = float(snap.time), int(snap.extra.get("step", 0))
        k0 = int(snaps[-1].stem.split("_")[-1]) + 1
    sim = Simulation(scene.physics, particles, scene.box, search=search)
    sim.t, sim.step_count = t0, step0
    wall0 = time.perf_counter()
    if resume:
        # every field, forces included, came back from the snapshot: carry on exactly
        # where the run stopped, without re-evaluating the state
        sim.dt_next = float(snap.extra["dt_next"])
    else:
        sim.start()
    series = [{"t": sim.t, "step": sim.step_count, **sim.totals()}]
    snapshots = []
    outputs = [t for t in scene.output_times if t > t0 + 1e-12 * scene.t_end]
    if out is not None and not resume:
        p = io.write_snapshot(io.snapshot_path(out, 0), snapshot_of(sim, scene),
                              code_version=__version__)
        snapshots.append(p.name)
        outputs = [t for t in outputs if t > 0.0]
    k = k0 if resume else 1
    bar = _Progress(scene.t_end, progress)
    dt_min, dt_first = np.inf, sim.dt_next
    while outputs:
        target = outputs[0]
        dt = min(sim.dt_next, target - sim.t)
        if sim.dt_next < 1e-12 * dt_first:
            raise FloatingPointError(f"time step collapsed to {sim.dt_next:.3g} at t={sim.t:.6g} "
                                     f"(first step {dt_first:.3g})")
        try:
            sim.step(dt)
        except RunGuardError as err:
            bar.close()
            _write_failure(sim, scene, out, err)
            raise
        dt_min = min(dt_min, dt)
        if target - sim.t <= 1e-12 * scene.t_end:
            sim.t = target
            outputs.pop(0)
            if out is not None:
                p = io.write_snapshot(io.snapshot_path(out, k), snapshot_of(sim, scene),
                                      code_version=__version__)
                snapshots.append(p.name)
            k += 1
        if sim.step_count % diag_every == 0 or not outputs:
            series.append({"t": sim.t, "step": sim.step_count, **sim.totals()})
        bar.update(sim.t, sim.step_count, dt, force=not outputs)
        if on_step is not None:
            on_step(sim)
        if max_steps is not None and sim.step_count - step0 >= max_steps:
            break
    bar.close()
    wall = time.perf_counter() - wall0
    steps = sim.step_count - step0
    rt = current()
    record = {
        "scene": scene.name, "description": scene.description, "params": scene.params,
        "physics": sim.physics.describe(), "scheme": sim.scheme(),
        "code": {"name": "taichi_sph", "version": __version__},
        "arch": rt.get("arch", "unknown"), "precision": sim.precision,
        "machine": {"node": platform.node(), "processor": platform.processor()
                    or platform.machine(), "cpus": os.cpu_count()},
        "n_particles": sim.state.n, "t_start": t0, "t": sim.t, "t_end": scene.t_end,
        "steps": steps, "dt_first": dt_first, "dt_min": float(dt_min),
        "wall_time_s": wall, "phase_time_s": dict(sim.timings),
        "particle_steps_per_s": steps * sim.state.n / wall if wall > 0 else None,
        "h_solve": dict(sim.h_solve), "state_bytes_per_particle": sim.state.nbytes() / sim.state.n,
        "conservation": _conservation(series[0], series[-1]),
        "energy_series": series,
        "metrics": scene_metrics(sim, scene), "snapshots": snapshots,
    }
    if "av_heat" in series[-1]:
        record["av_dissipated"] = [{"t": r["t"], "energy": r["av_heat"]} for r in series]
    if out is not None:
        _write_json(out / "run.json", record)
        if figure and scene.figure is not None:
            scene.figure(sim.arrays(), sim.t, scene, out / f"{scene.name}_profile.png")
    return RunResult(sim, record, out)


def summary(record: dict) -> str:
    """The one-line summary the CLI prints."""
    m = record.get("metrics", {})
    c = record["conservation"]
    parts = [f"{record['scene']}: N={record['n_particles']} t={record['t']:.4g} "
             f"steps={record['steps']} wall={record['wall_time_s']:.2f}s "
             f"({record['particle_steps_per_s'] or 0:.3g} particle-steps/s)",
             f"dE/E={c['energy_rel']:.2e}"]
    for key in ("L1_rho", "L1_v", "L1_P", "L1_u"):
        if key in m:
            parts.append(f"{key}={m[key]:.3e}")
    return "  ".join(parts)
