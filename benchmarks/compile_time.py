"""Compile time of a small run: start and the first steps of a 1D Sod tube, each case in
a fresh process with Taichi's offline cache off, so that every kernel is compiled.

    python benchmarks/compile_time.py [--n 60,100] [--viscosity mg83,cd10] [--repeats 2]
                                      [--many]

Per case: the seconds of `Simulation` + `start` + 3 steps (the one-launch step), and with
--many also of the first many-steps launch (`FusedStep.run_many`, built only past
`Simulation.many_after` steps in a run).  The loops are serial (the size's choice for
these n).  Prints a Markdown table of each repeat and the median.  Most of the test
suite's time is this compilation (docs/speed.md, "Compile time of serial loops").
"""
import argparse
import json
import statistics
import subprocess
import sys

CHILD = r"""
import json, sys, time
from taichi_sph import runtime
runtime.init("cpu", "f64", offline_cache=False)
from taichi_sph.engine import Simulation
from taichi_sph.scene import build_scene
n, model, many = int(sys.argv[1]), sys.argv[2], sys.argv[3] == "1"
sc = build_scene("sod", {"n": n, "viscosity": model})
t0 = time.perf_counter()
sim = Simulation(sc.physics, sc.particles, sc.box, serial=True)
sim.start()
for _ in range(3):
    sim.step()
t1 = time.perf_counter()
out = {"N": sim.state.n, "start": t1 - t0}
if many:
    sim.many_after = 0
    sim.advance(sc.t_end, 5)
    out["many"] = time.perf_counter() - t1
sim.close()
print(json.dumps(out))
"""


def one(n: int, model: str, many: bool) -> dict:
    res = subprocess.run([sys.executable, "-c", CHILD, str(n), model, "1" if many else "0"],
                         capture_output=True, text=True)
    if res.returncode != 0:
        raise SystemExit(f"case n={n} {model} failed:\n{res.stderr[-2000:]}")
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", default="60,100", help="left-state particle numbers, comma-separated")
    ap.add_argument("--viscosity", default="mg83,cd10", help="models, comma-separated")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--many", action="store_true", help="also time the many-steps launch")
    a = ap.parse_args(argv)
    if a.repeats < 1:
        ap.error("--repeats must be at least 1")
    ns = [int(float(v)) for v in a.n.split(",") if v]
    models = [m for m in a.viscosity.split(",") if m]
    head = "| n | N | model | start + 3 steps (s) |" + (" many-steps launch (s) |" if a.many else "")
    print(head)
    print("|" + "---|" * (head.count("|") - 1))
    for n in ns:
        for model in models:
            runs = [one(n, model, a.many) for _ in range(a.repeats)]
            cell = lambda key: (", ".join(f"{r[key]:.2f}" for r in runs)
                                + f" (median {statistics.median(r[key] for r in runs):.2f})")
            row = f"| {n} | {runs[0]['N']} | {model} | {cell('start')} |"
            if a.many:
                row += f" {cell('many')} |"
            print(row, flush=True)


if __name__ == "__main__":
    main()
