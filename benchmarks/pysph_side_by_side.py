"""taichi_sph and PySPH on the same problems, in one run, side by side.

    .venv/bin/python benchmarks/pysph_side_by_side.py [--pysph-python .bench-venv/bin/python]
        [--problems sod1d,sedov2d,noh2d] [--sod-n 800,3200] [--match-n 640,720,2400,2560,2720]
        [--repeats 3] [--beside 3]
        [--sedov-n 100,200] [--noh-nx 50]
        [--precision f64]
        [--pysph-threads serial,openmp] [--out media/pysph_side_by_side.md]

PySPH lives in its own environment (never a dependency of taichi_sph):
    python3 -m venv .bench-venv && .bench-venv/bin/pip install pysph
(`make bench-pysph` does both and runs this script).  Problems, at the same resolution:
  sod1d  Sod tube, t = 0.2: PySPH's `gas_dynamics.sod_shocktube --nl N` and our `sod`
         with n = N (N | N/8 particles); L1 over |x| < 0.4.  Ours also runs (its first
         model) at the `--match-n` sizes, so that the cost of reaching PySPH's error can be
         read at any resolution, not only at PySPH's.
  sedov2d Sedov blast in 2D on taichi_sph's lattice (n particles per unit length), the same
         particles handed to PySPH's `gas_dynamics.sedov` (`mpm` and `psph`), 100 steps on
         both sides: throughput only (PySPH's fixed dt, our adaptive one).
  noh2d  Noh implosion, gamma 5/3, t = 0.6: PySPH's `gas_dynamics.noh` on its [-1, 1]^2
         square of NX^2 particles, ours on a disc of the same spacing (n = NX/2 per unit
         length, so N differs by the shape); L1 over r < 0.5.
Wall time excludes compilation on both sides (PySPH's "Run took"; ours from the second
step on, the first one, which compiles, reported apart); each of ours is the median of
`--repeats` runs.  PySPH is compared at its best:
each scheme runs serial and with --openmp (on a loaded machine OpenMP threads wait on busy
cores and run many times slower), and the ratio column is our particle-steps/s over the
faster of the two runs of the PySPH scheme named by `--ratio-to` on the same problem and
size parameter (default: the first one run; the particle numbers differ a little where the
set-ups do, e.g. PySPH's Sod tube at n = 3200 has 3,665 particles, ours 3,600).  The machine's load average is printed with the table.
Paired in time: this machine's speed can drift by a third over minutes, which moves a ratio
of runs made minutes apart as much as the codes differ.  So each PySPH run has `--beside`
runs of our first model (same problem and size) just before it and as many just after it,
and the "beside it" column and the paired table set PySPH's run against the median wall
time of those, seconds away on either side (every one of them kept, no choice among them).
PySPH's `mpm` scheme takes a single step on its Noh example (its adaptive step sees no
sound speed in the cold gas), so Noh runs `adke` (fixed dt 1e-3, like the example's
default `crksph`, which is several times slower still: --pysph-schemes noh2d=crksph).
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))

PYSPH_SCHEMES = {"sod1d": ["mpm", "adke"], "noh2d": ["adke"], "sedov2d": ["mpm", "psph"]}
OURS = {"sod1d": ["mg83", "m97", "rosswog15 limiter=minmod kernel=quintic"],
        "noh2d": ["mg83", "cd10"], "sedov2d": ["mg83", "cd10"]}
SEDOV_STEPS = 100           # sedov2d: steps timed on both sides (throughput only)
# PySPH's examples fix dt = 1e-4 at any resolution; it is stable at the example's own
# sizes (Sod n = 800, Sedov n = 100 here) and is scaled with the spacing above them
PYSPH_DT = {"sod1d": (800, 1e-4), "sedov2d": (100, 1e-4)}


def pysph_dt(problem, size):
    """The fixed time step PySPH runs with: the example's, times the spacing ratio above
    the size it was set for (None: the example's own choice)."""
    if problem not in PYSPH_DT:
        return None
    n_ref, dt = PYSPH_DT[problem]
    return dt * min(1.0, n_ref / float(size))


def sedov_ic(n, path):
    """taichi_sph's Sedov 2D set-up at n particles per unit length, written for PySPH."""
    from taichi_sph.scene import build_scene
    sc = build_scene("sedov", {"n": n, "dim": 2})
    p = sc.particles
    gamma = sc.physics.gamma
    np.savez(path, x=p.x[:, 0], y=p.x[:, 1], rho=p.rho, e=p.u, p=(gamma - 1.0) * p.rho * p.u,
             h=p.h, m=p.m)
    return path


def run_pysph(python, problem, scheme, size, tmp, threads="openmp"):
    out = os.path.join(tmp, f"{problem}_{scheme}_{size}_{threads}")
    arg = str(size)
    if problem == "sedov2d":
        arg = os.path.join(tmp, f"sedov_ic_{size}.npz")
        if not os.path.exists(arg):
            sedov_ic(size, arg)
    dt = pysph_dt(problem, size)
    proc = subprocess.run([python, os.path.join(HERE, "pysph_runner.py"), problem, scheme,
                           arg, out, threads, *([repr(dt)] if dt else [])],
                          capture_output=True, text=True)
    for line in proc.stdout.splitlines():
        if line.startswith("RESULT "):
            return {**json.loads(line[7:]), "size": size}
    # a failed PySPH run is reported in the table (with PySPH's own last error line), and the
    # comparison goes on with the runs that finished
    errors = [ln.strip() for ln in (proc.stderr + proc.stdout).splitlines()
              if "Error" in ln and not ln.startswith(" ")]
    reason = errors[-1][:160] if errors else f"exit code {proc.returncode}"
    print(f"PySPH {problem} {scheme} ({threads}) failed:\n{proc.stdout[-2000:]}\n"
          f"{proc.stderr[-2000:]}", file=sys.stderr)
    return {"code": "PySPH", "problem": problem, "scheme": scheme, "threads": threads,
            "N": None, "size": size, "failed": reason}


def timed_steps(rec):
    """The steps a record's wall time covers: a Sedov run's fixed count, or a Sod run's
    steps after the first (which compiles)."""
    return rec["steps"] if rec["problem"] == "sedov2d" else rec["steps"] - 1


def pair_with_ours(pysph_rec, before, after):
    """Add to a PySPH record the runs of ours just before and after it (`beside`; lists of
    records): the median wall time of each side, the particle-steps/s of the median of all
    of them, and its ratio to PySPH's."""
    walls = [r["wall_s"] for r in before + after]
    wall = float(np.median(walls))
    rate = before[0]["N"] * timed_steps(before[0]) / wall
    pysph_rec["beside"] = {"scheme": before[0]["scheme"], "runs": len(walls),
                           "walls_s": [float(np.median([r["wall_s"] for r in before])),
                                       float(np.median([r["wall_s"] for r in after]))],
                           "wall_s": wall, "particle_steps_per_s": rate,
                           "ratio": rate / pysph_rec["particle_steps_per_s"]}


def run_ours(problem, model, size, repeats=1):
    """`repeats` runs (each a new run of the same set-up, the results the same bits), the
    median wall time kept: this machine's speed drifts between runs by more than the
    differences of interest, and ours are short enough to repeat."""
    recs = [_run_ours_once(problem, model, size) for _ in range(repeats)]
    walls = sorted(r["wall_s"] for r in recs)
    rec = dict(recs[0])
    rec["wall_s"] = float(np.median(walls))
    rec["walls_s"] = walls
    rec["particle_steps_per_s"] = rec["N"] * timed_steps(rec) / rec["wall_s"]
    return rec


def _run_ours_once(problem, model, size):
    """One run to t_end; wall time from the second step on."""
    from taichi_sph.engine import Simulation
    from taichi_sph.runner import scene_metrics
    from taichi_sph.scene import build_scene
    words = model.split()
    over = {"viscosity": words[0], **dict(w.split("=", 1) for w in words[1:])}
    if problem == "sod1d":
        sc = build_scene("sod", {"n": size, **over})
    elif problem == "sedov2d":
        sc = build_scene("sedov", {"n": size, "dim": 2, **over})
    else:
        sc = build_scene("noh", {"n": size // 2, "dim": 2, **over})
    sim = Simulation(sc.physics, sc.particles, sc.box)
    # at its best: where the loops are serial every step after the first goes through the
    # many-steps launch (`Simulation.many_after`), compiled by that first, untimed step
    sim.many_after = 0
    if problem == "sedov2d":            # a fixed number of steps: throughput only
        sim.start()
        t0 = time.perf_counter()
        sim.advance(float("inf"), 1)
        first = time.perf_counter() - t0
        t1 = time.perf_counter()
        sim.advance(float("inf"), SEDOV_STEPS)
        wall = time.perf_counter() - t1
        rec = {"code": "taichi_sph", "problem": problem, "scheme": model, "size": size,
               "N": sim.state.n, "t": sim.t, "steps": SEDOV_STEPS, "wall_s": wall,
               "first_step_s": first, "loops": "serial" if sim.serial else "parallel"}
        rec["particle_steps_per_s"] = rec["N"] * timed_steps(rec) / wall
        sim.close()
        return rec
    t0 = time.perf_counter()
    eps = 1e-12 * sc.t_end
    sim.start()
    sim.advance(sc.t_end, 1, eps=eps)
    first = time.perf_counter() - t0
    t1 = time.perf_counter()
    while sc.t_end - sim.t > eps:           # as `taichi_sph.runner.run` steps: 20 at a time
        sim.advance(sc.t_end, 20, eps=eps)
    wall = time.perf_counter() - t1
    m = scene_metrics(sim, sc)
    rec = {"code": "taichi_sph", "problem": problem, "scheme": model, "size": size,
           "N": sim.state.n,
           "t": sim.t, "steps": sim.step_count, "wall_s": wall, "first_step_s": first,
           **{k: m[k] for k in ("L1_rho", "L1_v", "L1_P", "L1_u", "rho_post_mean") if k in m}}
    rec["particle_steps_per_s"] = rec["N"] * timed_steps(rec) / wall
    sim.close()
    return rec


def table(recs, meta, ratio_to) -> str:
    lines = [f"Machine: {meta['machine']}; load average {meta['load']} (before, after); "
             f"both codes in one run of `benchmarks/pysph_side_by_side.py`; taichi_sph on cpu, "
             f"{meta['precision']}, Taichi's thread pool, the median of {meta['repeats']} runs "
             f"of each, many steps per launch where the loops "
             f"are serial (`many_after = 0`, compiled by the untimed first step); "
             f"PySPH {meta['pysph']} (f64), every scheme serial and with --openmp; × PySPH is against the faster run of "
             f"{meta['ratio_scheme']} at the same size parameter. PySPH's fixed dt "
             f"is its example's 1e-4 up to Sod n = 800 and Sedov n = 100, and scaled with "
             f"the spacing above (at 1e-4 the Sod example ends in a segmentation fault at "
             f"n = 3200; the Sedov `mpm` run at n = 200 ends in one with the scaled dt "
             f"too); ours is adaptive (CFL 0.3). Every PySPH run has {meta['beside']} runs "
             f"of our first model just before it and {meta['beside']} just after it "
             f"(\"ours beside it\": the median of their wall times).", "",
             "| problem | code | scheme | threads | N | dt | steps | wall (s) | "
             "particle-steps/s | × PySPH | ours beside it: particle-steps/s (×) | "
             "L1(ρ) | L1(v) | L1(P) | L1(u) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in recs:
        if r.get("failed"):
            lines.append(f"| {r['problem']} | {r['code']} | {r['scheme']} | {r['threads']} | "
                         f"(n = {r['size']}) | failed: {r['failed']} |||||||||| ")
            continue
        ref = ratio_to.get((r["problem"], r["size"]))
        ratio = r["particle_steps_per_s"] / ref if ref and r["code"] != "PySPH" else None
        f = lambda k: f"{r[k]:.3g}" if k in r else "–"
        dt = f"{r['dt']:.3g}" if r.get("dt") else ("adaptive" if r["code"] != "PySPH"
                                                     else "example's")
        b = r.get("beside")
        beside = (f"{b['particle_steps_per_s']:.3g} ({b['ratio']:.1f}×)" if b else "–")
        lines.append(f"| {r['problem']} | {r['code']} | {r['scheme']} | "
                     f"{r.get('threads', 'pool')} | {r['N']:,} | {dt} | "
                     f"{r['steps']} | {r['wall_s']:.2f} | {r['particle_steps_per_s']:.3g} | "
                     f"{'%.1f' % ratio if ratio else '–'} | {beside} | {f('L1_rho')} | "
                     f"{f('L1_v')} | {f('L1_P')} | {f('L1_u')} |")
    lines += ["", "Paired in time: PySPH's fastest run at each size against the runs of our "
              "first model made just before and just after it (the median wall time of each "
              "side, and the particle-steps/s of the median of both), so that both codes see "
              "the machine in the same state.", "",
              "| problem | N (PySPH) | PySPH (fastest) | particle-steps/s | ours | wall before, "
              "after (s) | particle-steps/s | ratio |", "|---|---|---|---|---|---|---|---|"]
    for (problem, size), rate in ratio_to.items():
        fast = [r for r in recs if r["code"] == "PySPH" and r["problem"] == problem
                and r["size"] == size and not r.get("failed")
                and r["particle_steps_per_s"] == rate and r.get("beside")]
        if not fast:
            continue
        r = fast[0]
        b = r["beside"]
        lines.append(f"| {problem} | {r['N']:,} | {r['scheme']} ({r['threads']}) | {rate:.3g} | "
                     f"{b['scheme']} | {b['walls_s'][0]:.3g}, {b['walls_s'][1]:.3g} | "
                     f"{b['particle_steps_per_s']:.3g} | {b['ratio']:.1f} |")
    lines += ["", "Sod 1D to t = 0.2 at equal or better accuracy: PySPH's most accurate "
              "run (lowest L1(ρ), at its faster build) against our fastest run with an "
              "L1(ρ) no larger, wall times of the whole run without compilation.", "",
              "The paired column sets PySPH's run against the runs of our first model just "
              "before and after it, where that model's L1(ρ) is no larger.", "",
              "| n | PySPH | L1(ρ) | wall (s) | taichi_sph | L1(ρ) | wall (s) | time ratio | "
              "paired: wall before, after (s), ratio |",
              "|---|---|---|---|---|---|---|---|---|"]
    for size, pysph, ours in equal_accuracy(recs):
        if ours is None:
            lines.append(f"| {size} | {pysph['scheme']} ({pysph['threads']}) | "
                         f"{pysph['L1_rho']:.3g} | {pysph['wall_s']:.2f} | none as accurate "
                         f"| – | – | – | – |")
            continue
        # paired where the model beside PySPH's run is itself as accurate at this n
        b = pysph.get("beside")
        as_accurate = b is not None and any(
            r["code"] != "PySPH" and r["problem"] == "sod1d" and r["scheme"] == b["scheme"]
            and r["size"] == size and r.get("L1_rho", float("inf")) <= pysph["L1_rho"]
            for r in recs)
        paired = (f"{b['walls_s'][0]:.3g}, {b['walls_s'][1]:.3g}, "
                  f"{pysph['wall_s'] / b['wall_s']:.1f}" if as_accurate else "–")
        lines.append(f"| {size} | {pysph['scheme']} ({pysph['threads']}) | "
                     f"{pysph['L1_rho']:.3g} | {pysph['wall_s']:.2f} | {ours['scheme']} | "
                     f"{ours['L1_rho']:.3g} | {ours['wall_s']:.2f} | "
                     f"{pysph['wall_s'] / ours['wall_s']:.1f} | {paired} |")
    lines += ["", "The same at any resolution: PySPH's most accurate run at each n against "
              "our fastest Sod run at any n (those of the table and the `--match-n` ones) "
              "with an L1(ρ) no larger: the cost of reaching PySPH's error.", "",
              "| PySPH n | PySPH | L1(ρ) | wall (s) | taichi_sph | n | L1(ρ) | wall (s) | "
              "time ratio |", "|---|---|---|---|---|---|---|---|---|"]
    for size, pysph, ours in equal_accuracy(recs, any_size=True):
        if ours is None:
            lines.append(f"| {size} | {pysph['scheme']} ({pysph['threads']}) | "
                         f"{pysph['L1_rho']:.3g} | {pysph['wall_s']:.2f} | none as accurate "
                         f"| – | – | – | – |")
            continue
        lines.append(f"| {size} | {pysph['scheme']} ({pysph['threads']}) | "
                     f"{pysph['L1_rho']:.3g} | {pysph['wall_s']:.2f} | {ours['scheme']} | "
                     f"{ours['size']} | {ours['L1_rho']:.3g} | {ours['wall_s']:.2f} | "
                     f"{pysph['wall_s'] / ours['wall_s']:.1f} |")
    return "\n".join(lines) + "\n"


def equal_accuracy(recs, any_size=False):
    """(size, PySPH's most accurate run, our fastest run at least as accurate or None) per
    Sod size; PySPH's runs of one scheme are the same physics in either build, so its
    faster build is taken.  Our runs are those at the same size, or (`any_size`) at any."""
    out = []
    done = [r for r in recs if r["problem"] == "sod1d" and not r.get("failed")
            and "L1_rho" in r]
    sizes = sorted({r["size"] for r in done if r["code"] == "PySPH"})
    for size in sizes:
        theirs = [r for r in done if r["code"] == "PySPH" and r["size"] == size]
        best = min(r["L1_rho"] for r in theirs)
        pysph = min((r for r in theirs if r["L1_rho"] == best), key=lambda r: r["wall_s"])
        ours = [r for r in done if r["code"] != "PySPH" and r["L1_rho"] <= best
                and (any_size or r["size"] == size)]
        out.append((size, pysph, min(ours, key=lambda r: r["wall_s"]) if ours else None))
    return out


def main(argv=None):
    from taichi_sph import runtime
    from taichi_sph.bench import machine
    ap = argparse.ArgumentParser()
    ap.add_argument("--pysph-python", default=os.path.join(HERE, "..", ".bench-venv", "bin",
                                                           "python"))
    ap.add_argument("--problems", default="sod1d,sedov2d")
    ap.add_argument("--sod-n", default="800,3200", help="left-state particle numbers")
    ap.add_argument("--repeats", type=int, default=3,
                    help="runs of each of ours, the median wall time kept")
    ap.add_argument("--beside", type=int, default=3,
                    help="runs of our first model just before every PySPH run and after the "
                         "last, to pair with it (the median of those on both sides is kept)")
    ap.add_argument("--match-n", default="640,720,2400,2560,2720",
                    help="Sod n at which only taichi_sph runs (its first model), for the "
                         "table at equal accuracy at any resolution ('' for none)")
    ap.add_argument("--noh-nx", default="50", help="particles per side of PySPH's square")
    ap.add_argument("--sedov-n", default="100,200",
                    help="particles per unit length of the Sedov 2D lattice (~1.2e4, 4.6e4)")
    ap.add_argument("--pysph-threads", default="serial,openmp",
                    help="PySPH builds to run each scheme with (the faster is compared)")
    ap.add_argument("--precision", default="f64")
    ap.add_argument("--pysph-schemes", default=None,
                    help="e.g. sod1d=mpm+adke,noh2d=mpm (default: %s)" % PYSPH_SCHEMES)
    ap.add_argument("--ratio-to", default=None,
                    help="PySPH scheme the ratio refers to (default: the first one run)")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    if args.beside < 1:
        ap.error(f"--beside must be at least 1 (runs of ours on each side of a PySPH run), "
                 f"got {args.beside}")
    schemes = dict(PYSPH_SCHEMES)
    if args.pysph_schemes:
        for item in args.pysph_schemes.split(","):
            k, v = item.split("=")
            schemes[k] = v.split("+")
    runtime.init("cpu", args.precision)
    sizes = {"sod1d": [int(float(v)) for v in args.sod_n.split(",")],
             "noh2d": [int(float(v)) for v in args.noh_nx.split(",")],
             "sedov2d": [int(float(v)) for v in args.sedov_n.split(",")]}
    threads = args.pysph_threads.split(",")
    load0 = os.getloadavg()[0]
    recs = []
    with tempfile.TemporaryDirectory(prefix="pysph_side_by_side_") as tmp:
        for problem in args.problems.split(","):
            for size in sizes[problem]:
                # our first model just before every PySPH run and after the last
                # (`pair_with_ours`)
                first = OURS[problem][0]
                beside = [[_run_ours_once(problem, first, size) for _ in range(args.beside)]]
                for scheme in schemes[problem]:
                    for mode in threads:
                        rec = run_pysph(args.pysph_python, problem, scheme, size, tmp, mode)
                        beside.append([_run_ours_once(problem, first, size)
                                       for _ in range(args.beside)])
                        if not rec.get("failed"):
                            pair_with_ours(rec, beside[-2], beside[-1])
                        recs.append(rec)
                        print(json.dumps(recs[-1]), flush=True)
                for model in OURS[problem]:
                    recs.append(run_ours(problem, model, size, args.repeats))
                    print(json.dumps(recs[-1]), flush=True)
            if problem == "sod1d":
                for size in [int(float(v)) for v in args.match_n.split(",") if v]:
                    recs.append(run_ours(problem, OURS[problem][0], size, args.repeats))
                    print(json.dumps(recs[-1]), flush=True)
    load1 = os.getloadavg()[0]
    ratio_to = {}
    for problem in args.problems.split(","):
        for r in recs:
            # PySPH at its best: the fastest run of any scheme and build at that size
            # (or of the scheme --ratio-to names)
            if (r["code"] == "PySPH" and r["problem"] == problem and not r.get("failed")
                    and (args.ratio_to is None or r["scheme"] == args.ratio_to)):
                key = (problem, r["size"])
                ratio_to[key] = max(ratio_to.get(key, 0.0), r["particle_steps_per_s"])
    ver = subprocess.run([args.pysph_python, "-c", "import pysph; print(pysph.__version__)"],
                         capture_output=True, text=True).stdout.strip()
    meta = {"machine": machine(), "precision": args.precision, "pysph": ver,
            "load": f"{load0:.2f}, {load1:.2f}", "repeats": args.repeats,
            "beside": args.beside,
            "ratio_scheme": args.ratio_to or "every PySPH scheme run"}
    text = table(recs, meta, ratio_to)
    print(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text)


if __name__ == "__main__":
    sys.exit(main())
