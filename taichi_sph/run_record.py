"""A run's records on disk: run.json (JSON of numpy values), params.toml, the
failure snapshot of a guarded run, and the one-line summary.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import io
from .atomic import write_atomic
from .engine import Simulation
from .guard import RunGuardError
from .restart import snapshot_of
from .runtime import current
from .version import __version__


def write_failure(sim: Simulation, scene, out, err: RunGuardError) -> None:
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
        # what the copy holds: the state the failing step started from (`guard.Guard`)
        good = snapshot_of(sim, scene, only=sim.guard.restored_fields())
        good.time = sim.t - sim.last_dt
        good.extra["step"] = step - 1
        written.append(io.write_snapshot(out / f"last_good_step_{step - 1:06d}.hdf5", good,
                                         code_version=__version__).name)
    write_json(out / "run.json", {"scene": scene.name, "status": "failed", "error": str(err),
                                   "guard": err.report, "files": written})
    err.args = (f"{err}; wrote {', '.join(written)} in {out}",)


def write_json(path: Path, record: dict) -> None:
    write_atomic(path, json.dumps(record, indent=2, default=jsonable))


def jsonable(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)


def write_run_params(scene, out_dir, scene_ref: str | None = None) -> Path:
    """Write ``out_dir/params.toml``: every parameter of `scene`, its unit system and
    the arch / precision of the running Taichi runtime, so that
    ``taichi-sph run --params out_dir/params.toml`` repeats the run."""
    from .paramfile import resolved_params, write_params
    rt = current()
    run_table = {k: rt[k] for k in ("arch", "precision") if k in rt}
    if scene.physics.precision:
        run_table["precision"] = scene.physics.precision
    header = (f"Parameters of a taichi_sph {__version__} run of {scene.name}.\n"
              "Repeat it with: taichi-sph run --params THIS_FILE [--out DIR]")
    return write_params(Path(out_dir) / "params.toml", scene_ref or scene.name,
                        resolved_params(scene), run_table, header)


def summary(record: dict) -> str:
    """The one-line summary the CLI prints."""
    m = record.get("metrics", {})
    c = record["conservation"]
    parts = [f"{record['scene']}: N={record['n_particles']} t={record['t']:.4g} "
             f"steps={record['steps']} wall={record['wall_time_s']:.2f}s "
             f"({record['particle_steps_per_s'] or 0:.3g} particle-steps/s)",
             "dE/E=n/a (isothermal)" if c["energy_rel"] is None
             else f"dE/E={c['energy_rel']:.2e}"]
    for key in ("L1_rho", "L1_v", "L1_P", "L1_u"):
        if key in m:
            parts.append(f"{key}={m[key]:.3e}")
    return "  ".join(parts)
