"""Write the Woodward-Colella reference profile shipped with the scene.

    taichi-sph run woodward_colella --set n=2000 --out runs/wc2000
    python tools/make_wc_reference.py runs/wc2000 [--every 2]

Reads the run's snapshot at t = 0.038, folds the mirror half back onto [0, 1],
sorts by x and writes every `every`-th particle's x, rho, v, P, u to
scenes/data/woodward_colella_reference.csv with a header naming the run.
"""
import argparse
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run_dir")
    ap.add_argument("--every", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "scenes" / "data" /
                                         "woodward_colella_reference.csv"))
    args = ap.parse_args(argv)
    from taichi_sph import __version__, io
    snap = io.read_snapshot(io.list_snapshots(args.run_dir)[-1])
    f = snap.fields
    x = f["Coordinates"][:, 0]
    v = f["Velocities"][:, 0]
    mirror = x > 1.0
    xg = np.where(mirror, 2.0 - x, x)
    vg = np.where(mirror, -v, v)
    keep = ~mirror                                # one half: the other is its image
    order = np.argsort(xg[keep])[::args.every]
    cols = [xg[keep][order], f["Densities"][keep][order], vg[keep][order],
            f["Pressures"][keep][order], f["InternalEnergies"][keep][order]]
    rec = json.loads((Path(args.run_dir) / "run.json").read_text())
    header = (f"Woodward-Colella (1984) blasts at t = {snap.time:.6g}: taichi_sph {__version__}, "
              f"`taichi-sph run woodward_colella --set n={rec['params'].get('n')}` "
              f"(mirror walls, {rec['params'].get('viscosity')}, {rec['params'].get('kernel')}, "
              f"{rec['precision']}, {rec['n_particles']} particles, {rec['steps']} steps); "
              f"one particle in {args.every} of [0, 1]\nx,rho,v,P,u")
    np.savetxt(args.out, np.stack(cols, axis=1), delimiter=",", fmt="%.7g", header=header)
    print(f"wrote {args.out} ({len(order)} rows)")


if __name__ == "__main__":
    main()
