"""Run every scene at its default resolution from the CLI and tabulate wall time and metrics.

    python tools/scene_survey.py [--only NAME ...] [--out media/scenes.md] [--threads K]
    python tools/scene_survey.py --noh-models        # Noh 2D wall heating per viscosity model

Each case is one `taichi-sph run` (so exactly what a user runs); the table is
read from the cases' run.json.  Wall times include nothing but the run loop
(`wall_time_s`: no start-up or JIT of the first step is excluded, so small
cases carry a few seconds of compilation).
"""
import argparse
import json
import os
import platform
import shutil
import subprocess
import sys
import time
from pathlib import Path

from taichi_sph.conduction import CONDUCTIVITIES
from taichi_sph.viscosity import VISCOSITIES

ROOT = Path(__file__).resolve().parents[1]
RUNS = ROOT / "runs" / "survey"

# label: (scene, --set arguments, metrics to show)
TUBE = ("L1_rho", "L1_v", "L1_P", "L1_u")
CASES = {
    "sod 1D": ("sod", [], TUBE),
    "sod 2D": ("sod", ["dim=2"], TUBE),
    "shock_tube_thesis": ("shock_tube_thesis", [], TUBE),
    "toro123": ("toro123", [], TUBE),
    "leblanc": ("leblanc", [], TUBE),
    "woodward_colella": ("woodward_colella", [], ("rho_peak", "x_peak")),
    "sound_wave": ("sound_wave", [], ("amplitude_ratio", "damping_rate")),
    "sedov 1D": ("sedov", ["dim=1"], ("shock_radius_peak_err", "shock_radius_mass_err",
                                      "rho_peak")),
    "sedov 2D": ("sedov", ["dim=2"], ("shock_radius_peak_err", "shock_radius_mass_err",
                                      "rho_peak")),
    "sedov 3D": ("sedov", ["dim=3"], ("shock_radius_peak_err", "shock_radius_mass_err",
                                      "rho_peak")),
    "noh 1D": ("noh", ["dim=1"], ("rho_post_mean", "rho_deficit", "u_excess")),
    "noh 2D": ("noh", ["dim=2"], ("rho_post_mean", "rho_post_within10", "rho_deficit",
                                  "u_excess")),
    "noh 3D": ("noh", ["dim=3"], ("rho_post_mean", "rho_deficit", "u_excess")),
    "colliding_flows 1D": ("colliding_flows", [], ("rho_post_err", "interpenetration",
                                                   "counterstreaming")),
    "colliding_flows 2D slab": ("colliding_flows", ["dim=2"],
                                ("rho_post_err", "interpenetration", "counterstreaming")),
    "colliding_flows 2D clouds": ("colliding_flows", ["dim=2", "geometry=clouds"],
                                  ("rho_post_err", "interpenetration", "counterstreaming")),
    "colliding_flows 3D slab": ("colliding_flows", ["dim=3"],
                                ("rho_post_err", "interpenetration", "counterstreaming")),
    "kelvin_helmholtz": ("kelvin_helmholtz", [], ("mode_amplitude", "mode_growth")),
    "gresho": ("gresho", [], ("L1_vphi", "kinetic_energy_loss")),
}
# every registered model, then the switch and the conductivity on the reference model
NOH_MODELS = (list(VISCOSITIES) + ["mg83 balsara=true"]
              + [f"mg83 conductivity={c}" for c in CONDUCTIVITIES.names()])


def run_case(label, scene, sets, threads):
    run_dir = RUNS / label.replace(" ", "_").replace("=", "-")
    shutil.rmtree(run_dir, ignore_errors=True)
    cmd = [sys.executable, "-m", "taichi_sph", "run", scene, "--out", str(run_dir),
           "--no-progress", *(["--threads", str(threads)] if threads else []),
           *(["--set", *sets] if sets else [])]
    print("+", " ".join(cmd[2:]), flush=True)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    total = time.perf_counter() - t0
    if proc.returncode != 0:
        print(proc.stdout[-2000:], proc.stderr[-2000:])
        return {"label": label, "failed": proc.stderr.strip().splitlines()[-1:] or ["?"],
                "total_s": total}
    rec = json.loads((run_dir / "run.json").read_text())
    rec["label"], rec["total_s"] = label, total
    return rec


def fmt(v):
    if isinstance(v, float):
        return f"{v:.3g}"
    return str(v)


def table(rows, metric_keys) -> str:
    lines = ["| case | N | steps | wall (s) | command total (s) | dE/E | metrics |",
             "|---|---|---|---|---|---|---|"]
    for rec in rows:
        if "failed" in rec:
            lines.append(f"| {rec['label']} | - | - | - | {rec['total_s']:.0f} | - | "
                         f"FAILED: {rec['failed'][0]} |")
            continue
        m = rec.get("metrics", {})
        shown = ", ".join(f"{k} {fmt(m[k])}" for k in metric_keys[rec["label"]] if k in m)
        de = rec["conservation"]["energy_rel"]
        lines.append(f"| {rec['label']} | {rec['n_particles']:,} | {rec['steps']} | "
                     f"{rec['wall_time_s']:.1f} | {rec['total_s']:.0f} | "
                     f"{'-' if de is None else f'{de:.1e}'} | {shown} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None, help="case labels (substring match)")
    ap.add_argument("--out", default=None, help="Markdown file (default media/scenes.md, "
                                                "media/noh_models.md with --noh-models)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--noh-models", action="store_true",
                    help="Noh 2D (n = 40) wall heating for each viscosity model")
    ap.add_argument("--noh-n", type=int, default=40)
    args = ap.parse_args(argv)
    if args.noh_models:
        cases = {f"noh 2D {m}": ("noh", ["dim=2", f"n={args.noh_n}",
                                         *[f"viscosity={w}" if "=" not in w else w
                                           for w in m.split()]],
                                 ("rho_post_mean", "rho_post_within10", "rho_deficit",
                                  "u_excess", "shock_radius_err"))
                 for m in NOH_MODELS}
        out = Path(args.out or ROOT / "media" / "noh_models.md")
    else:
        cases = {k: v for k, v in CASES.items()
                 if not args.only or any(o in k for o in args.only)}
        out = Path(args.out or ROOT / "media" / "scenes.md")
    load0 = os.getloadavg()[0]
    rows = [run_case(label, scene, sets, args.threads)
            for label, (scene, sets, _) in cases.items()]
    load1 = os.getloadavg()[0]
    keys = {label: c[2] for label, c in cases.items()}
    from taichi_sph import __version__
    head = (f"Machine: {platform.machine()}, {len(os.sched_getaffinity(0))} cores; "
            f"backend cpu, f64 (the CLI default); taichi_sph {__version__}; "
            f"{args.threads or 'all'} thread(s) per run; load average {load0:.2f}, "
            f"{load1:.2f} (before, after); "
            f"`python tools/scene_survey.py{' --noh-models' if args.noh_models else ''}"
            f"{f' --threads {args.threads}' if args.threads else ''}`.\n\n")
    text = head + table(rows, keys) + "\n"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    print(text)
    return 0 if all("failed" not in r for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
