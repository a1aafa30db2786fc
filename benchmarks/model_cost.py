"""Cost per step of viscosity models against each other, measured fairly: every run
lives in the same process and the runs are stepped in turn, a few steps each, so that
a drift of the machine's speed falls on all of them alike; each model runs in two
copies (two allocations: a run's speed also depends on where its fields land), and
the ratio to the yardstick is taken round by round, its median reported.

    python benchmarks/model_cost.py [--n 80] [--rounds 16] [--chunk 2] [--copies 2]
                                    [--models mg83,cd10] [--conductivity none,price08]

A 3D Sod tube (f32, CPU, adaptive h) of n particles per unit length per run.  Prints
ms per step (median over rounds), particle-steps/s and the median over rounds of the
ratio of each model to the first model with the same conductivity, with the quartiles
of that ratio.  `in_turn` is the measurement, for other benchmarks.
Taichi is initialised as every run of this code is (`runtime.init`: fast_math off).
"""
import argparse
import statistics
import time


def in_turn(cases, n=80, rounds=16, chunk=2, copies=2):
    """Seconds per step of each case (a {label: scene overrides} dict) in each round,
    on the 3D Sod tube; the caller has initialised Taichi (CPU, f32).  A round steps
    every copy of every case `chunk` steps; a case's time in a round is the mean over
    its copies.  Returns ({label: [seconds per step, one per round]}, N)."""
    from taichi_sph.engine import Simulation
    from taichi_sph.scene import build_scene
    sims = {}
    for label, over in cases.items():
        sc = build_scene("sod", {"dim": 3, "n": n, **over})
        sims[label] = []
        for _ in range(copies):
            sim = Simulation(sc.physics, sc.particles, sc.box)
            sim.start()
            sim.step()                          # compiles the step outside the timing
            sims[label].append(sim)
    n_part = sims[next(iter(sims))][0].state.n
    times = {k: [] for k in sims}
    for _ in range(rounds):
        for k, runs in sims.items():
            t = 0.0
            for sim in runs:
                t0 = time.perf_counter()
                for _ in range(chunk):
                    sim.step()
                t += (time.perf_counter() - t0) / chunk
            times[k].append(t / len(runs))
    for runs in sims.values():
        for sim in runs:
            sim.close()
    return times, n_part


def ratio_stats(times, base):
    """{label: (median, lower quartile, upper quartile)} of the per-round ratio of each
    case's time to `base`'s in the same round."""
    out = {}
    for k, ts in times.items():
        r = sorted(t / b for t, b in zip(ts, times[base]))
        q = statistics.quantiles(r, n=4) if len(r) > 1 else [r[0]] * 3
        out[k] = (statistics.median(r), q[0], q[2])
    return out


def medians(times):
    """{label: median over rounds} of `in_turn`'s per-round times."""
    return {k: statistics.median(v) for k, v in times.items()}


def per_step_in_turn(cases, n=80, rounds=16, chunk=2, copies=2):
    """Median seconds per step of each case (`in_turn`).  Returns (medians, N)."""
    times, n_part = in_turn(cases, n, rounds, chunk, copies)
    return medians(times), n_part


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=80, help="particles per unit length of the tube")
    ap.add_argument("--rounds", type=int, default=16)
    ap.add_argument("--chunk", type=int, default=2, help="steps per run and round")
    ap.add_argument("--copies", type=int, default=2, help="runs of each model")
    ap.add_argument("--models", default="mg83,cd10")
    ap.add_argument("--conductivity", default="none,price08")
    args = ap.parse_args(argv)
    # the runtime's own settings (those of the CLI, `taichi-sph bench` and every run:
    # fast_math off); Taichi's default fast_math=True compiles other code
    from taichi_sph import runtime
    runtime.init("cpu", "f32")
    models = args.models.split(",")
    conds = args.conductivity.split(",")
    cases = {}
    for c in conds:
        for m in models:
            cases[(m, c)] = {"viscosity": m, **({"conductivity": c} if c != "none" else {})}
    times, n_part = in_turn(cases, args.n, args.rounds, args.chunk, args.copies)
    print(f"3D Sod tube, f32, cpu, N = {n_part}; {args.rounds} rounds of {args.chunk} steps "
          f"per run, {args.copies} runs per case, the runs stepped in turn\n")
    print(f"| viscosity | conductivity | ms / step | particle-steps/s | / {models[0]}, "
          "median of the rounds | quartiles |")
    print("|---|---|---|---|---|---|")
    for c in conds:
        sub = {m: times[(m, c)] for m in models}
        stats = ratio_stats(sub, models[0])
        for m in models:
            t = statistics.median(times[(m, c)])
            med, lo, hi = stats[m]
            print(f"| {m} | {c} | {1e3 * t:.1f} | {n_part / t:.3g} | {med:.2f} | "
                  f"{lo:.2f}–{hi:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
