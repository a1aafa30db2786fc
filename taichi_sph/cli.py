"""The `taichi-sph` command line (also `python -m taichi_sph`, `python scenes/X.py`).

    taichi-sph run SCENE [--set KEY=VALUE ...] [--params FILE] [--arch A] [--precision P]
                         [--out DIR] [--figure] [--resume DIR] [--write-ics FILE]
                         [--video [FILE] [--frames N] [--compare M1,M2,...]]
    taichi-sph scenes            list scenes, their summary line and parameters
    taichi-sph viscosities       list viscosity / conductivity models and tunables
    taichi-sph bench [...]       particle-steps/s by phase (see `taichi_sph.bench`)
    taichi-sph render DIR [...]  movie of density | AV heating (see `taichi_sph.render`)
    taichi-sph study [...]       accuracy-vs-cost sweep (see docs/study.md)
    taichi-sph view SCENE [...]  live desktop window with sliders (needs Vulkan, a display)

Bad input ends with a one-line message naming the problem and exit code 2.  The
parser, the listings (`--help`, `scenes`, `viscosities`) and argument errors do not
import Taichi: the models are described by their registries, the scenes by Param specs.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import argtypes
from .config import BackendError, ConfigError, parse_sets


def _add_set(p: argparse.ArgumentParser) -> None:
    p.add_argument("--set", action="append", nargs="+", metavar="KEY=VALUE",
                   type=argtypes.key_value,
                   help="scene keyword or physics tunable (repeatable)")


def _add_run_args(p: argparse.ArgumentParser) -> None:
    _add_set(p)
    p.add_argument("--params", default=None, metavar="FILE",
                   help="parameters from a TOML file (a run's DIR/params.toml repeats it); "
                        "--set overrides them")
    p.add_argument("--arch", default=None, type=argtypes.arch,
                   help="cpu | cuda | vulkan | metal | gpu (default cpu, or the --params file's)")
    p.add_argument("--precision", default=None, type=argtypes.precision,
                   help="f32 | f64 (default: the --params file's, else f64 on cpu, "
                        "f32 on GPUs)")
    p.add_argument("--out", default=None, help="output folder (default runs/SCENE)")
    p.add_argument("--write-ics", default=None, metavar="FILE",
                   help="write the scene's initial conditions for SWIFT to FILE (HDF5) and "
                        "a SWIFT parameter file beside it (.yml), then stop")
    p.add_argument("--figure", action="store_true", help="write the scene's figure at the end")
    p.add_argument("--resume", default=None, metavar="DIR",
                   help="continue the run in DIR from its newest snapshot")
    p.add_argument("--threads", type=argtypes.positive_int, default=None, help="CPU threads")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--video", nargs="?", const="", default=None, metavar="FILE",
                   help="write a movie rendered from the live run (default DIR/movie.mp4; "
                        "2D/3D need Vulkan)")
    p.add_argument("--frames", type=int, default=None, metavar="N",
                   help="--video: frames at equally spaced times, hit exactly (default 100)")
    p.add_argument("--compare", default=None, metavar="M1,M2[,...]",
                   help="--video: the scene once per viscosity model (2-4), side by side")


def _cmd_run(args) -> int:
    from .runner import run, summary
    from .startup import prepare_run
    prep = prepare_run(args.scene, parse_sets(args.set), arch=args.arch,
                       precision=args.precision, threads=args.threads,
                       params_file=args.params, resume=args.resume)
    scene, name, info = prep.scene, prep.name, prep.runtime
    if args.write_ics:
        from .runner import write_ics
        h5, yml = write_ics(scene, args.write_ics)
        print(f"{scene.name}: N={scene.particles.n} initial conditions for SWIFT -> {h5}, "
              f"parameters -> {yml}")
        return 0
    out = args.resume or args.out or str(Path("runs") / scene.name)
    if (args.frames is not None or args.compare) and args.video is None:
        raise ConfigError("--frames and --compare go with --video [FILE]")
    if args.compare:
        from .render.live import compare_movie
        path = args.video or Path(out) / "compare.mp4"
        movie = compare_movie(scene, args.compare, path,
                              frames=args.frames if args.frames is not None else 100)
        print(f"movie: {movie.path} ({movie.n_frames} frames, models "
              f"{', '.join(movie.models)} side by side; no snapshots written)")
        return 0
    live = None
    if args.video is not None:
        from .render.live import LiveMovie
        t0 = 0.0
        if args.resume:                        # frames continue from the newest snapshot
            from . import io
            t0 = float(io.read_snapshot(io.list_snapshots(args.resume)[-1]).time)
        live = LiveMovie(scene, args.video or Path(out) / "movie.mp4", t0=t0,
                         frames=args.frames if args.frames is not None else 100)
    ref = name if not str(name).endswith(".py") else str(Path(name).resolve())
    hooks = (dict(stop_times=live.times, on_start=live.on_start, on_step=live.on_step)
             if live is not None else {})
    try:
        res = run(scene, out, progress=False if args.no_progress else None,
                  figure=args.figure, resume=args.resume is not None, scene_ref=ref, **hooks)
    except BaseException:
        if live is not None:                   # keep the frames rendered so far playable
            try:
                live.close()
            except Exception:
                pass
        raise
    print(summary(res.record) + f"  [{info['arch']}, {info['precision']}] -> {out}")
    if live is not None:
        movie = live.close()
        print(f"movie: {movie.path} ({movie.n_frames} frames, rendered from the live run)")
    return 0


def _choices() -> dict:
    """The valid values of the keys whose Param says only `str`: from the registries."""
    from .conduction import CONDUCTIVITIES
    from .kernel_table import KERNELS
    from .viscosity import VISCOSITIES
    return {"viscosity": tuple(VISCOSITIES), "kernel": tuple(KERNELS),
            "conductivity": tuple(CONDUCTIVITIES)}


def _describe(key: str, p, choices: dict) -> str:
    import dataclasses
    if key in choices and not p.choices:
        p = dataclasses.replace(p, choices=choices[key])
    return p.describe() + (f"  -- {p.doc}" if p.doc else "")


def _cmd_scenes(args) -> int:
    from .scene import list_scenes, summary_line
    choices = _choices()
    for name, fn in list_scenes().items():
        print(f"{name:20s} {summary_line(fn)}")
        for key, p in fn.params.items():
            print(f"    {key:16s} {_describe(key, p, choices)}")
    return 0


def _cmd_viscosities(args) -> int:
    from .conduction import CONDUCTIVITIES
    from .physics import PHYSICS_PARAMS
    from .viscosity import VISCOSITIES
    choices = _choices()
    for title, reg in (("viscosity models (--set viscosity=NAME):", VISCOSITIES),
                       ("conductivity (--set conductivity=NAME):", CONDUCTIVITIES)):
        print(title)
        for name in reg:
            info = reg.info(name)
            print(f"  {name:12s} {info.summary}  [{info.reference}]")
            for key, p in info.params.items():
                print(f"      {key:14s} {_describe(key, p, choices)}")
        if reg is VISCOSITIES:
            print("switch: balsara=true  (Balsara 1995; combinable with every model)")
    print("engine keys:")
    for key, p in PHYSICS_PARAMS.items():
        print(f"      {key:14s} {_describe(key, p, choices)}")
    return 0


def _cmd_view(args) -> int:
    from .render.viewer import view
    size = "{}x{}".format(*args.size) if args.size else None
    return view(args.scene, parse_sets(args.set), arch=args.arch, precision=args.precision,
                threads=args.threads, size=size, paused=args.paused, compare=args.compare)


class _UsageError(Exception):
    """An argument argparse refused (its message names the option and what it takes)."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a refused argument ends like every other bad input: one line
    "taichi-sph: error: ..." and exit code 2 from `main` (sub-parsers inherit this)."""

    def error(self, message):
        raise _UsageError(message)


def build_parser() -> argparse.ArgumentParser:
    from .version import __version__
    ap = _Parser(prog="taichi-sph", description="SPH for shocks and "
                                 "colliding flows, built to study artificial viscosity")
    ap.add_argument("--version", action="version", version=f"taichi-sph {__version__}")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="run a scene")
    p.add_argument("scene", nargs="?", default=None,
                   help="scene name (taichi-sph scenes) or path to a scene script")
    _add_run_args(p)
    p.set_defaults(fn=_cmd_run)
    sub.add_parser("scenes", help="list scenes").set_defaults(fn=_cmd_scenes)
    sub.add_parser("viscosities", help="list viscosity models").set_defaults(fn=_cmd_viscosities)
    p = sub.add_parser("view", help="run a scene live in a desktop window with sliders "
                                    "(needs Vulkan and a display)")
    p.add_argument("scene", help="scene name (taichi-sph scenes) or path to a scene script")
    _add_set(p)
    p.add_argument("--arch", default="cpu", type=argtypes.arch,
                   help="cpu | cuda | vulkan | metal | gpu")
    p.add_argument("--precision", default=None, type=argtypes.precision,
                   help="f32 | f64 (default: f64 on cpu, f32 on GPUs)")
    p.add_argument("--threads", type=argtypes.positive_int, default=None, help="CPU threads")
    p.add_argument("--size", default=None, type=argtypes.size,
                   help="frame WIDTHxHEIGHT (default: the window fits the screen; "
                        "1280x720 assumed when its size is unknown)")
    p.add_argument("--compare", default=None, metavar="M1,M2[,...]",
                   help="the scene once per viscosity model (2-4), side by side")
    p.add_argument("--paused", action="store_true", help="start paused")
    p.set_defaults(fn=_cmd_view)
    from . import bench
    from .study import cli as study_cli
    p = sub.add_parser("bench", help="throughput benchmark: particle-steps/s by phase")
    bench.add_arguments(p)
    p.set_defaults(fn=bench.run_from_args)
    p = sub.add_parser("study", help="accuracy-vs-cost sweep (docs/study.md)",
                       description=study_cli.DESCRIPTION)
    study_cli.add_arguments(p)
    p.set_defaults(fn=study_cli.run_from_args)
    sub.add_parser("render", help="movie of density | AV heating from a run's snapshots "
                                  "(taichi-sph render --help)")
    return ap


def main(argv=None) -> int:
    from .io import SnapshotError
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["render"]:             # its own option parser (taichi_sph.render.cli)
        from .render.cli import render_main
        return render_main(argv[1:])
    try:
        args = build_parser().parse_args(argv)
    except _UsageError as err:
        print(f"taichi-sph: error: {err}", file=sys.stderr)
        return 2
    try:
        return args.fn(args)
    except (ConfigError, SnapshotError, BackendError) as err:
        print(f"taichi-sph: error: {err}", file=sys.stderr)
        return 2
    except FloatingPointError as err:
        print(f"taichi-sph: run failed: {err}", file=sys.stderr)
        return 3
    except KeyboardInterrupt:
        print("taichi-sph: interrupted; the snapshots written so far are complete "
              "(continue with --resume DIR)", file=sys.stderr)
        return 130


def scene_main(script: str, argv=None) -> int:
    """`python scenes/X.py [run options]`: run that script."""
    argv = list(sys.argv[1:] if argv is None else argv)
    return main(["run", script] + argv)
