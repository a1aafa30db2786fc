"""Run one of PySPH's gas-dynamics examples and measure it the way taichi_sph measures itself.

Runs inside an environment with PySPH (`pip install pysph`); needs only numpy from
taichi_sph (its exact solutions).  Prints one JSON record.

    python benchmarks/pysph_runner.py sod1d  SCHEME N_LEFT OUTDIR [serial|openmp] [DT]
    python benchmarks/pysph_runner.py noh2d  SCHEME NX     OUTDIR [serial|openmp]
    python benchmarks/pysph_runner.py sedov2d SCHEME IC.npz OUTDIR [serial|openmp] [DT]

The fifth argument picks PySPH's serial build or its OpenMP one (`--openmp`, default).
DT replaces the example's fixed time step (1e-4 in both examples, whatever the
resolution: at Sod n = 3200 it breaks the Courant limit and the run ends in a
segmentation fault; the side-by-side script scales it with the spacing).

sod1d: `gas_dynamics.sod_shocktube` with --nl N_LEFT --tf 0.2 (N_LEFT + N_LEFT/8 particles
       on [-0.5, 0.5], jump at 0).  L1 over |x| < 0.4, like taichi_sph's Sod scene.
noh2d: `gas_dynamics.noh` (cylindrical implosion, gamma 5/3, t 0.6) on its [-1, 1]^2 square
       of NX x NX particles (the example fixes NX = 100; other NX by setting its module
       constants).  L1 over r < 0.5, like taichi_sph's Noh scene.
sedov2d: `gas_dynamics.sedov` (Sedov blast, gamma 5/3, its fixed dt 1e-4 and its schemes) on
       the particles in IC.npz (x, y, rho, p, e, h, m: taichi_sph's Sedov 2D set-up, the
       same particles both codes run) for 100 steps: throughput only.

Wall time is PySPH's own "Run took" (the time loop, without its code generation and
compilation); particle-steps/s = N * steps / wall.
"""
import glob
import json
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from taichi_sph.exact.noh import noh_profile  # noqa: E402  (numpy only)
from taichi_sph.exact.riemann import RiemannState, solve_riemann  # noqa: E402


def _last_output(folder):
    files = glob.glob(os.path.join(folder, "*.npz")) + glob.glob(os.path.join(folder, "*.hdf5"))
    files.sort(key=lambda p: int(re.findall(r"_(\d+)\.", p)[-1]))
    from pysph.solver.utils import load
    return load(files[-1])


def _run_took(folder):
    logs = glob.glob(os.path.join(folder, "*.log"))
    text = open(logs[0]).read()
    return float(re.findall(r"Run took: ([0-9.]+) secs", text)[-1])


def _l1(ours, exact, mask):
    return {f"L1_{k}": float(np.mean(np.abs(ours[k][mask] - exact[k][mask]))) for k in ours}


def run_sod(scheme, n_left, out, threads=(), dt=None):
    from pysph.examples.gas_dynamics.sod_shocktube import SodShockTube
    app = SodShockTube()
    step = ("--timestep", repr(dt)) if dt else ()
    app.run(["--scheme", scheme, "--nl", str(n_left), "--tf", "0.2", "-d", out, *threads,
             *step])
    data = _last_output(out)
    f = data["arrays"]["fluid"]
    t = float(data["solver_data"]["t"])
    sol = solve_riemann(RiemannState(1.0, 0.0, 1.0), RiemannState(0.125, 0.0, 0.1), 1.4)
    ex = sol.profile(f.x, t, 0.0)
    mask = np.abs(f.x) < 0.4
    err = _l1({"rho": f.rho, "v": f.u, "P": f.p, "u": f.e},
              {"rho": ex["rho"], "v": ex["v"], "P": ex["p"], "u": ex["u"]}, mask)
    return t, int(data["solver_data"]["count"]), len(f.x), err


def run_noh(scheme, nx, out, threads=(), dt=None):
    from pysph.examples.gas_dynamics import noh
    noh.nx = noh.ny = int(nx)
    noh.dx = (noh.xmax - noh.xmin) / noh.nx
    noh.dxb2 = 0.5 * noh.dx
    noh.h0 = noh.kernel_factor * noh.dx
    noh.m0 = noh.dx * noh.dx * noh.rho0
    app = noh.NohImplosion()
    step = ("--timestep", repr(dt)) if dt else ()
    app.run(["--scheme", scheme, "-d", out, *threads, *step])
    data = _last_output(out)
    f = data["arrays"]["fluid"]
    t = float(data["solver_data"]["t"])
    r = np.hypot(f.x, f.y)
    ex = noh_profile(r, t, noh.gamma, 2)
    rhat_x = np.where(r > 0, f.x / np.where(r > 0, r, 1.0), 0.0)
    mask = r < 0.5
    err = _l1({"rho": f.rho, "v": f.u, "P": f.p, "u": f.e},
              {"rho": ex["rho"], "v": ex["v"] * rhat_x, "P": ex["p"], "u": ex["u"]}, mask)
    rho_post = ((noh.gamma + 1.0) / (noh.gamma - 1.0)) ** 2
    r_s = t / 3.0
    post = (r > 0.3 * r_s) & (r < 0.9 * r_s)
    err["rho_post_mean"] = float(np.mean(f.rho[post]) / rho_post)
    return t, int(data["solver_data"]["count"]), len(f.x), err


def run_sedov(scheme, ic_path, out, threads=(), dt=None, steps=100):
    """PySPH's `gas_dynamics.sedov` application on the particles of `ic_path` (taichi_sph's
    own Sedov 2D set-up, written by the side-by-side script) for a fixed number of steps of
    the example's fixed dt: throughput only, no error."""
    from pysph.base.utils import get_particle_array
    from pysph.examples.gas_dynamics import sedov

    ic = np.load(ic_path)

    class Blast(sedov.SedovPointExplosion):
        def create_particles(self):
            fluid = get_particle_array(name="fluid", x=ic["x"], y=ic["y"], rho=ic["rho"],
                                       p=ic["p"], e=ic["e"], h=ic["h"], m=ic["m"])
            self.scheme.setup_properties([fluid])
            return [fluid]

        def configure_scheme(self):
            self.scheme.configure_solver(dt=dt or sedov.dt, tf=steps * (dt or sedov.dt),
                                         adaptive_timestep=False, pfreq=10 * steps)

    app = Blast()
    app.run(["--scheme", scheme, "-d", out, *threads])
    data = _last_output(out)
    f = data["arrays"]["fluid"]
    return (float(data["solver_data"]["t"]), int(data["solver_data"]["count"]), len(f.x),
            {})


def _c_power_semantics():
    """Cython 3 turns `a ** b` of doubles into a complex power, and a negative base
    then stops PySPH's generated code with a TypeError (its `mpm` density iteration at
    Sod n = 3200, for one); Cython 0.29, which PySPH was written against, gave C's
    pow (NaN there).  The `cpow` directive restores that for the code PySPH compiles
    in this process."""
    try:
        from Cython.Compiler import Options
    except ImportError:
        return
    Options.get_directive_defaults()["cpow"] = True


def main(argv):
    _c_power_semantics()
    problem, scheme, size, out = argv[1], argv[2], argv[3], argv[4]
    mode = argv[5] if len(argv) > 5 else "openmp"
    if mode not in ("serial", "openmp"):
        raise SystemExit(f"threads must be serial or openmp, got {mode!r}")
    problems = {"sod1d": run_sod, "noh2d": run_noh, "sedov2d": run_sedov}
    if problem not in problems:
        raise SystemExit(f"unknown problem {problem!r}; valid: {', '.join(problems)}")
    os.makedirs(out, exist_ok=True)
    dt = float(argv[6]) if len(argv) > 6 else None
    if problem != "sedov2d":
        size = int(float(size))
    t, steps, n, err = problems[problem](scheme, size, out,
                                         ("--openmp",) if mode == "openmp" else (), dt=dt)
    wall = _run_took(out)
    rec = {"code": "PySPH", "problem": problem, "scheme": scheme, "threads": mode, "N": n,
           "t": t, "dt": dt,
           "steps": steps, "wall_s": wall, "particle_steps_per_s": n * steps / wall, **err}
    print("RESULT " + json.dumps(rec))


if __name__ == "__main__":
    main(sys.argv)
