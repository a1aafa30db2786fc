"""Throughput benchmark: particle-steps/s by phase for 1D, 2D and 3D Sod tubes.

    taichi-sph bench [--sizes 1e4,1e5,1e6] [--gpu-sizes 1e4,1e5] [--dims 1,2,3]
                     [--archs cpu,vulkan,cuda] [--precisions f32,f64] [--viscosity mg83]
                     [--set KEY=VALUE ...] [--steps 20] [--repeats 2] [--jit]
                     [--out media/benchmark.md]

Every (backend, precision) pair runs in its own process (Taichi starts once per process)
with its own, initially empty, offline cache; a backend that does not start here is
listed as skipped.  Per case: build the scene, run the first step (compilation), then
time `steps` steps (fewer for large N, at least 2) `repeats` times and keep the median.
`--jit` adds a table of the first-step time at N = 1e4 (f32) with a cold offline cache
and again, in a fresh process, with the cache warm.  Prints Markdown; --out writes it.
2D/3D tubes are made at least MIN_ROWS rows wide (the periodic width must hold the
kernel support twice), so N may exceed a small requested size; a size that still
cannot run is listed as skipped with the reason.  Full 3D physics at production size:
    taichi-sph bench --dims 3 --sizes 1e6 --precisions f32 --viscosity cd10 \
                     --set conductivity=price08
(adaptive h is the default) reports particle-steps/s, bytes per particle and the
phase split.  Speed is measured here, never in tests.
"""
from __future__ import annotations

import argparse
import itertools
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

from .atomic import write_atomic
from .argtypes import (arch, comma_text, key_value, one_of, particle_number, positive_int,
                       precision)
from .timing import PHASES as PHASE_COLUMNS      # the engine's timing phases, in order


def _sod_for(dim: int, n_target: float, viscosity: str, extra: dict):
    """A Sod tube of about n_target particles in `dim` dimensions."""
    from .startup import prepare_run
    if dim == 1:
        n = max(16, int(n_target * 8 / 9))
        kw = {"n": n}
    else:
        # left state n x rows^(d-1), right about 1/8 of it: N ~ 1.125 n rows^(d-1);
        # keep the tube a little longer than wide, and wide enough that the sparse right
        # state's kernel support fits twice into the periodic width (MIN_ROWS)
        rows = max(MIN_ROWS[dim], int(round((n_target / 1.125 / 4.0) ** (1.0 / dim))))
        n = max(16, int(n_target / 1.125 / rows ** (dim - 1)))
        kw = {"n": n, "rows": rows}
    return prepare_run("sod", {"dim": dim, "viscosity": viscosity, **kw, **extra},
                       init=False).scene       # the worker started the runtime


# rows across a 2D/3D tube so that 2 zeta h of the right state (8x sparser) fits the
# periodic width with room for h to grow: below this the run stops with "box too small"
MIN_ROWS = {2: 20, 3: 16}


def bench_case(dim, n_target, *, viscosity="mg83", steps=20, repeats=3, extra=None,
               serial=None):
    """Time one case; returns a dict of rates (particle-steps/s) and phase shares."""
    from .engine import Simulation
    sc = _sod_for(dim, n_target, viscosity, extra or {})
    t0 = time.perf_counter()
    sim = Simulation(sc.physics, sc.particles, sc.box, serial=serial)
    sim.start()
    sim.step()
    first = time.perf_counter() - t0
    n = sim.state.n
    steps = int(max(2, min(steps, 2e6 // n)))
    rates = []
    for _ in range(repeats):              # the run's own steps, as `Simulation.advance`
        it0 = sim.h_solve["iterations"]   # takes them (one launch for all where serial)
        t1 = time.perf_counter()
        sim.advance(float("inf"), steps)
        wall = time.perf_counter() - t1
        rates.append(n * steps / wall)
        iters = (sim.h_solve["iterations"] - it0) / (n * steps)
    # the split: one more repeat with one synchronised launch per phase (its kernels are
    # compiled by a first, untimed step)
    sim.phases = True
    sim.step()
    sim.timings = {k: 0.0 for k in sim.timings}
    t1 = time.perf_counter()
    for _ in range(steps):
        sim.step()
    wall_split = time.perf_counter() - t1
    share = {p: sim.timings[p] / wall_split for p in PHASE_COLUMNS}
    k = expected_neighbours(sc)
    rate = statistics.median(rates)
    out = {"dim": dim, "n": n, "rate": rate, "pairs": rate * k, "neighbours": k,
           "share": share, "split_rate": n * steps / wall_split,
           "first_step_s": first, "steps": steps, "loops": "serial" if sim.serial else "parallel",
           "h_iterations": iters, "bytes": sim.state.nbytes() / n}
    sim.close()
    return out


def expected_neighbours(sc) -> float:
    """Expected neighbours inside the support on a lattice: V_d (zeta eta)^d."""
    from .kernel_table import kernel_spec, support_neighbours
    spec = kernel_spec(sc.physics.kernel)
    return support_neighbours(sc.physics.dim, spec.zeta * sc.physics.eta_value)


def machine() -> str:
    """CPU model and core count (and the GPU where one is named)."""
    name = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    name = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{name}, {os.cpu_count()} cores"


def table(rows, meta) -> str:
    lines = [f"Machine: {meta['machine']}; Sod tubes, viscosity {meta['viscosity']}"
             f"{meta.get('extra', '')}; taichi_sph {meta['version']}. Shares are of the "
             f"wall time of a step, measured in extra steps that launch one kernel per phase (their rate in the last column; the rate in the first is that of the run's own fused steps); pair interactions/s = particle-steps/s x the "
             f"neighbours in the kernel support.", "",
             "| backend | precision | dim | N | loops | particle-steps/s | pair interactions/s | "
             "h iterations / particle-step | neighbours % | density % | models % | "
             "forces % | integration % | diagnostics % | bytes/particle | "
             "first step incl. JIT (s) | particle-steps/s, one launch per phase |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        s = r["share"]
        cells = " | ".join(f"{100 * s[p]:.0f}" for p in PHASE_COLUMNS)
        lines.append(
            f"| {r['arch']} | {r['precision']} | {r['dim']} | {r['n']:,} | {r['loops']} | {r['rate']:.3g} | "
            f"{r['pairs']:.3g} | {r['h_iterations']:.2f} | {cells} | {r['bytes']:.0f} | "
            f"{r['first_step_s']:.1f} | {r['split_rate']:.3g} |")
    return "\n".join(lines) + "\n"


def jit_table(rows) -> str:
    lines = ["First step (compilation included) at N = 1e4, each in a fresh process: with an "
             "empty offline cache, then with the cache the first run filled.", "",
             "| backend | precision | dim | cold cache (s) | warm cache (s) |",
             "|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['arch']} | {r['precision']} | {r['dim']} | {r['cold']:.1f} | "
                     f"{r['warm']:.1f} |")
    return "\n".join(lines) + "\n"


LOOPS = {"auto": None, "serial": True, "parallel": False}


def _extra(args) -> dict:
    """The scene keys of --set, {KEY: VALUE text}."""
    return dict(kv.split("=", 1) for kv in args.set)


def _key_value_text(text: str) -> str:
    """One KEY=VALUE, checked, kept as text (the workers get it as it is)."""
    key_value(text)
    return text


def _worker(args) -> int:
    """One backend and precision, in this process; prints one JSON line per case."""
    from .startup import start_runtime
    try:
        cache = {"offline_cache": True}
        if args.cache_dir:
            cache["offline_cache_file_path"] = args.cache_dir
        start_runtime(args.arch, args.precision, **cache)
    except Exception as exc:                       # backend absent on this machine
        print("SKIP " + json.dumps({"arch": args.arch, "precision": args.precision,
                                    "why": str(exc).splitlines()[0]}), flush=True)
        return 0
    extra = _extra(args)
    loops = [LOOPS[w] for w in args.loops.split(",")]
    dims = [int(d) for d in args.dims.split(",")]
    sizes = [float(v) for v in args.sizes.split(",")]
    for dim, size, serial in itertools.product(dims, sizes, loops):
        try:
            row = bench_case(dim, size, viscosity=args.viscosity, steps=args.steps,
                             repeats=args.repeats, extra=extra, serial=serial)
        except (ValueError, FloatingPointError) as exc:    # a size that cannot run
            why = f"dim {dim}, N {size:g}: {str(exc).splitlines()[0]}"
            print(f"  skipped {why}", file=sys.stderr, flush=True)
            print("SKIP " + json.dumps({"arch": args.arch, "precision": args.precision,
                                        "why": why}), flush=True)
            continue
        row.update(arch=args.arch, precision=args.precision)
        print("ROW " + json.dumps(row), flush=True)
    return 0


def _spawn(arch, precision, dims, sizes, args, cache_dir, steps=None, repeats=None):
    cmd = [sys.executable, "-m", "taichi_sph", "bench", "--worker", "--arch", arch,
           "--precision", precision, "--dims", dims, "--sizes", sizes,
           "--viscosity", args.viscosity, "--steps", str(steps or args.steps),
           "--repeats", str(repeats or args.repeats), "--cache-dir", cache_dir,
           "--loops", args.loops]
    if args.set:
        cmd += ["--set", *args.set]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    rows, skipped = [], []
    for line in proc.stdout:
        if line.startswith("ROW "):
            rows.append(json.loads(line[4:]))
            r = rows[-1]
            print(f"  {arch} {precision} dim {r['dim']} N {r['n']}: {r['rate']:.3g} "
                  f"particle-steps/s", flush=True)
        elif line.startswith("SKIP "):
            skipped.append(json.loads(line[5:]))
    proc.wait()
    if proc.returncode:
        raise RuntimeError(f"benchmark worker for {arch}/{precision} failed "
                           f"(exit {proc.returncode})")
    return rows, skipped


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The benchmark's options, on `ap` (its own parser or the `taichi-sph bench` sub-parser)."""
    ap.add_argument("--sizes", default="1e4,1e5,1e6", type=comma_text(particle_number),
                    help="particle numbers, comma-separated (a tube is sized to each)")
    ap.add_argument("--dims", default="1,2,3",
                    type=comma_text(one_of("dimension", ("1", "2", "3"))),
                    help="dimensions of the Sod tubes")
    ap.add_argument("--archs", default="cpu,vulkan,cuda", type=comma_text(arch),
                    help="backends, each in its own process; absent ones are skipped")
    ap.add_argument("--precisions", default="f32,f64",
                    type=comma_text(precision), help="f32 and/or f64")
    ap.add_argument("--gpu-sizes", default="1e4,1e5", type=comma_text(particle_number),
                    help="sizes on vulkan/cuda/metal (where Vulkan is Mesa's lavapipe, a "
                         "CPU emulation, 1e6 takes minutes per step)")
    ap.add_argument("--jit-archs", default="cpu,vulkan", type=comma_text(arch),
                    help="backends for the --jit table (f32)")
    ap.add_argument("--viscosity", default="mg83", help="viscosity model (taichi-sph viscosities)")
    ap.add_argument("--steps", type=positive_int, default=20,
                    help="timed steps (fewer for large N)")
    ap.add_argument("--repeats", type=positive_int, default=2,
                    help="timed repeats of each case (the median is reported)")
    ap.add_argument("--set", nargs="*", default=[], type=_key_value_text,
                    help="extra KEY=VALUE scene keys")
    ap.add_argument("--loops", default="auto",
                    type=comma_text(one_of("loop mode", tuple(LOOPS))),
                    help="particle loops: auto (serial below engine.SERIAL_PAIRS pair "
                         "interactions on the CPU), serial, parallel, or a comma list "
                         "(each size runs once per entry)")
    ap.add_argument("--jit", action="store_true", help="also time compilation, cold and warm")
    ap.add_argument("--out", default=None, help="also write the tables to this Markdown file")
    ap.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--arch", default="cpu", help=argparse.SUPPRESS)
    ap.add_argument("--precision", default="f32", help=argparse.SUPPRESS)
    ap.add_argument("--cache-dir", default=None, help=argparse.SUPPRESS)


def main(argv=None) -> int:
    """`taichi-sph bench ...` (see the module docstring)."""
    ap = argparse.ArgumentParser(prog="taichi-sph bench")
    add_arguments(ap)
    return run_from_args(ap.parse_args(argv))


def run_from_args(args) -> int:
    """Run what the parsed options ask for; the exit code."""
    from .version import __version__
    if args.worker:
        return _worker(args)
    # the model and the scene keys, checked before any worker starts (a ConfigError
    # names the bad one and the valid choices)
    extra = _extra(args)
    for dim in sorted({int(d) for d in args.dims.split(",")}):
        _sod_for(dim, 1e3, args.viscosity, extra)
    rows, skipped, jit = [], [], []
    with tempfile.TemporaryDirectory(prefix="taichi_sph_bench_") as tmp:
        for arch in args.archs.split(","):
            for prec in args.precisions.split(","):
                cache = os.path.join(tmp, f"{arch}_{prec}")
                sizes = args.sizes if arch == "cpu" else args.gpu_sizes
                r, s = _spawn(arch, prec, args.dims, sizes, args, cache)
                rows += r
                skipped += s
                if args.jit and r and prec == "f32" and arch in args.jit_archs.split(","):
                    for dim in args.dims.split(","):
                        cold_dir = os.path.join(tmp, f"jit_{arch}_{prec}_{dim}")
                        cold, _ = _spawn(arch, prec, dim, "1e4", args, cold_dir, 2, 1)
                        warm, _ = _spawn(arch, prec, dim, "1e4", args, cold_dir, 2, 1)
                        jit.append({"arch": arch, "precision": prec, "dim": int(dim),
                                    "cold": cold[0]["first_step_s"],
                                    "warm": warm[0]["first_step_s"]})
    meta = {"machine": machine(), "viscosity": args.viscosity, "version": __version__,
            "extra": "".join(f", {kv}" for kv in args.set)}
    text = table(rows, meta)
    if jit:
        text += "\n" + jit_table(jit)
    for s in skipped:
        text += f"\nSkipped {s['arch']} {s['precision']}: {s['why']}\n"
    print(text)
    if args.out:
        write_atomic(args.out, text)
    return 0
