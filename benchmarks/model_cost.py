"""Cost per step of viscosity models against each other, measured fairly: every run
lives in the same process and the runs are stepped in turn, a few steps each, so that
a drift of the machine's speed falls on all of them alike; the medians are compared.

    python benchmarks/model_cost.py [--n 80] [--rounds 8] [--chunk 4]
                                    [--models mg83,cd10] [--conductivity none,price08]

A 3D Sod tube (f32, CPU, adaptive h) of n particles per unit length per run.  Prints
ms per step, particle-steps/s and the ratio of each run to the first model with the
same conductivity.  `per_step_in_turn` is the measurement, for other benchmarks.
Taichi is initialised as every run of this code is (`runtime.init`: fast_math off).
"""
import argparse
import statistics
import time


def per_step_in_turn(cases, n=80, rounds=8, chunk=4):
    """Median seconds per step of each case, a {label: scene overrides} dict, on the 3D
    Sod tube; the caller has initialised Taichi (CPU, f32).  Returns (medians, N)."""
    from taichi_sph.engine import Simulation
    from taichi_sph.scene import build_scene
    sims = {}
    for label, over in cases.items():
        sc = build_scene("sod", {"dim": 3, "n": n, **over})
        sim = Simulation(sc.physics, sc.particles, sc.box)
        sim.start()
        sim.step()                          # compiles the step outside the timing
        sims[label] = sim
    n_part = next(iter(sims.values())).state.n
    times = {k: [] for k in sims}
    for _ in range(rounds):
        for k, sim in sims.items():
            t0 = time.perf_counter()
            for _ in range(chunk):
                sim.step()
            times[k].append((time.perf_counter() - t0) / chunk)
    for sim in sims.values():
        sim.close()
    return {k: statistics.median(v) for k, v in times.items()}, n_part


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=80, help="particles per unit length of the tube")
    ap.add_argument("--rounds", type=int, default=8)
    ap.add_argument("--chunk", type=int, default=4, help="steps per run and round")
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
    med, n_part = per_step_in_turn(cases, args.n, args.rounds, args.chunk)
    print(f"3D Sod tube, f32, cpu, N = {n_part}; {args.rounds} rounds of {args.chunk} steps "
          f"per run, the runs stepped in turn; medians\n")
    print(f"| viscosity | conductivity | ms / step | particle-steps/s | / {models[0]} |")
    print("|---|---|---|---|---|")
    for (m, c), t in med.items():
        print(f"| {m} | {c} | {1e3 * t:.1f} | {n_part / t:.3g} | {t / med[(models[0], c)]:.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
