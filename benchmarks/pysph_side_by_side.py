"""taichi_sph and PySPH on the same problems, in one run, side by side.

    .venv/bin/python benchmarks/pysph_side_by_side.py [--pysph-python .bench-venv/bin/python]
        [--problems sod1d,noh2d] [--sod-n 800] [--noh-nx 50] [--precision f64]
        [--out media/pysph_side_by_side.md]

PySPH lives in its own environment (never a dependency of taichi_sph):
    python3 -m venv .bench-venv && .bench-venv/bin/pip install pysph
(`make bench-pysph` does both and runs this script).  Problems, at the same resolution:
  sod1d  Sod tube, t = 0.2: PySPH's `gas_dynamics.sod_shocktube --nl N` and our `sod`
         with n = N (N | N/8 particles); L1 over |x| < 0.4.
  noh2d  Noh implosion, gamma 5/3, t = 0.6: PySPH's `gas_dynamics.noh` on its [-1, 1]^2
         square of NX^2 particles, ours on a disc of the same spacing (n = NX/2 per unit
         length, so N differs by the shape); L1 over r < 0.5.
Wall time excludes compilation on both sides (PySPH's "Run took"; ours from the second
step on, the first one, which compiles, reported apart).  Both use every core (PySPH
--openmp, Taichi's thread pool).  The ratio column is our particle-steps/s over that of
the PySPH scheme named by `--ratio-to` on the same problem (default: the first one run).
PySPH's `mpm` scheme takes a single step on its Noh example (its adaptive step sees no
sound speed in the cold gas), so Noh runs `adke` (fixed dt 1e-3, like the example's
default `crksph`, which is several times slower still: --pysph-schemes noh2d=crksph).
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))

PYSPH_SCHEMES = {"sod1d": ["mpm"], "noh2d": ["adke"]}
OURS = {"sod1d": ["mg83", "m97", "rosswog15 limiter=minmod kernel=quintic"],
        "noh2d": ["mg83", "cd10"]}


def run_pysph(python, problem, scheme, size, tmp):
    out = os.path.join(tmp, f"{problem}_{scheme}")
    proc = subprocess.run([python, os.path.join(HERE, "pysph_runner.py"), problem, scheme,
                           str(size), out], capture_output=True, text=True)
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            return json.loads(line[7:])
    raise RuntimeError(f"PySPH {problem} {scheme} failed:\n{proc.stdout[-2000:]}\n"
                       f"{proc.stderr[-2000:]}")


def run_ours(problem, model, size):
    """One run to t_end; wall time from the second step on."""
    from taichi_sph.engine import Simulation
    from taichi_sph.runner import scene_metrics
    from taichi_sph.scene import build_scene
    words = model.split()
    over = {"viscosity": words[0], **dict(w.split("=", 1) for w in words[1:])}
    if problem == "sod1d":
        sc = build_scene("sod", {"n": size, **over})
    else:
        sc = build_scene("noh", {"n": size // 2, "dim": 2, **over})
    sim = Simulation(sc.physics, sc.particles, sc.box)
    t0 = time.perf_counter()
    sim.start()
    sim.step(min(sim.dt_next, sc.t_end))
    first = time.perf_counter() - t0
    t1 = time.perf_counter()
    while sc.t_end - sim.t > 1e-12 * sc.t_end:
        sim.step(min(sim.dt_next, sc.t_end - sim.t))
    wall = time.perf_counter() - t1
    steps = sim.step_count - 1
    m = scene_metrics(sim, sc)
    rec = {"code": "taichi_sph", "problem": problem, "scheme": model, "N": sim.state.n,
           "t": sim.t, "steps": sim.step_count, "wall_s": wall, "first_step_s": first,
           "particle_steps_per_s": sim.state.n * steps / wall,
           **{k: m[k] for k in ("L1_rho", "L1_v", "L1_P", "L1_u", "rho_post_mean") if k in m}}
    sim.close()
    return rec


def table(recs, meta, ratio_to) -> str:
    lines = [f"Machine: {meta['machine']}; both codes in one run of "
             f"`benchmarks/pysph_side_by_side.py`; taichi_sph on cpu, {meta['precision']}; "
             f"PySPH {meta['pysph']} with --openmp (f64).", "",
             "| problem | code | scheme | N | steps | wall (s) | particle-steps/s | "
             "× PySPH | L1(ρ) | L1(v) | L1(P) | L1(u) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in recs:
        ref = ratio_to.get(r["problem"])
        ratio = r["particle_steps_per_s"] / ref if ref and r["code"] != "PySPH" else None
        f = lambda k: f"{r[k]:.3g}" if k in r else "–"
        lines.append(f"| {r['problem']} | {r['code']} | {r['scheme']} | {r['N']:,} | "
                     f"{r['steps']} | {r['wall_s']:.2f} | {r['particle_steps_per_s']:.3g} | "
                     f"{'%.1f' % ratio if ratio else '–'} | {f('L1_rho')} | {f('L1_v')} | "
                     f"{f('L1_P')} | {f('L1_u')} |")
    return "\n".join(lines) + "\n"


def main(argv=None):
    from taichi_sph import runtime
    from taichi_sph.bench import machine
    ap = argparse.ArgumentParser()
    ap.add_argument("--pysph-python", default=os.path.join(HERE, "..", ".bench-venv", "bin",
                                                           "python"))
    ap.add_argument("--problems", default="sod1d,noh2d")
    ap.add_argument("--sod-n", type=int, default=800)
    ap.add_argument("--noh-nx", type=int, default=50)
    ap.add_argument("--precision", default="f64")
    ap.add_argument("--pysph-schemes", default=None,
                    help="e.g. sod1d=mpm+adke,noh2d=mpm (default: %s)" % PYSPH_SCHEMES)
    ap.add_argument("--ratio-to", default=None,
                    help="PySPH scheme the ratio refers to (default: the first one run)")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    schemes = dict(PYSPH_SCHEMES)
    if args.pysph_schemes:
        for item in args.pysph_schemes.split(","):
            k, v = item.split("=")
            schemes[k] = v.split("+")
    runtime.init("cpu", args.precision)
    size = {"sod1d": args.sod_n, "noh2d": args.noh_nx}
    recs = []
    with tempfile.TemporaryDirectory(prefix="pysph_side_by_side_") as tmp:
        for problem in args.problems.split(","):
            for scheme in schemes[problem]:
                recs.append(run_pysph(args.pysph_python, problem, scheme, size[problem], tmp))
                print(json.dumps(recs[-1]), flush=True)
            for model in OURS[problem]:
                recs.append(run_ours(problem, model, size[problem]))
                print(json.dumps(recs[-1]), flush=True)
    ratio_to = {}
    for r in recs:
        if r["code"] == "PySPH" and (r["scheme"] == args.ratio_to or
                                     (args.ratio_to is None and r["problem"] not in ratio_to)):
            ratio_to[r["problem"]] = r["particle_steps_per_s"]
    ver = subprocess.run([args.pysph_python, "-c", "import pysph; print(pysph.__version__)"],
                         capture_output=True, text=True).stdout.strip()
    text = table(recs, {"machine": machine(), "precision": args.precision, "pysph": ver},
                 ratio_to)
    print(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text)


if __name__ == "__main__":
    sys.exit(main())
