"""The comparison of docs/proposed.md: `recon_cd` against every published model.

    python benchmarks/proposed_comparison.py [--out media/proposed_comparison.md]
    python benchmarks/proposed_comparison.py --tune      # the tuning set only
    python benchmarks/proposed_comparison.py --only sod,noh --models recon_cd,cd10

Each case is one run (cubic spline, f64, CPU) on a fresh Taichi runtime; the
rows are appended to a JSON-lines file as they finish (`--rows`), and a rerun
skips the cases already there, so an interrupted comparison resumes.  The
problems, resolutions and scores were fixed in docs/proposed.md before any
tuning; the table marks per problem the best published score and whether
`recon_cd` is within 5 % of it ("="), better by more than 5 % ("+") or worse
("-").
"""
import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

from taichi_sph.viscosity import VISCOSITIES

ROOT = Path(__file__).resolve().parents[1]

# from the registry: the published models at their defaults (and MAGMA2's limiter), and
# the model(s) this code proposes
PUBLISHED = ([(m, {}) for m in VISCOSITIES.names(proposed=False)]
             + [("rosswog15", {"limiter": "minmod"})])
PROPOSED = [(m, {}) for m in VISCOSITIES.names(proposed=True)]

# problem: (scene, overrides, score metric, lower is better?, other metrics shown)
PROBLEMS = {
    "sod": ("sod", {"n": 800}, "L1_rho", True, ("postshock_osc", "contact_u_blip")),
    "thesis": ("shock_tube_thesis", {"n": 400}, "L1_rho", True, ("postshock_osc",)),
    "noh": ("noh", {"dim": 2, "n": 40}, "u_excess", True, ("rho_deficit", "rho_post_within10")),
    "colliding": ("colliding_flows", {"dim": 2, "n": 100}, "interpenetration", True,
                  ("rho_post_err",)),
    "gresho": ("gresho", {"n": 64, "t_end": 1.0}, "kinetic_energy_loss", True, ("L1_vphi",)),
    "sound": ("sound_wave", {"n": 200}, "damping_rate", True, ()),
    "kh": ("kelvin_helmholtz", {"n": 64, "t_end": 1.5}, "mode_growth", False,
           ("mode_amplitude",)),
    "sedov": ("sedov", {"dim": 2, "n": 64}, "shock_radius_mass_err", True,
              ("shock_radius_peak_err", "rho_peak")),
}
# metrics compared by magnitude
ABS = {"shock_radius_mass_err", "shock_radius_peak_err", "rho_post_err"}

# round 1: the Monaghan (1997) signal form; round 2: the MG83 mu form (beta mu^2 at
# constant beta), added after round 1 showed the signal form ringing behind shocks
TUNE_GRID = ([{"pair_form": "signal", "alpha_max": a, "alpha_noise": f, "pairing": p}
              for a in (1.0, 2.0) for f in (0.0, 0.3, 1.0) for p in ("max", "mean")]
             + [{"pair_form": "mu", "alpha_max": a, "alpha_noise": f, "pairing": "max"}
                for a in (1.0, 2.0) for f in (0.3, 1.0)]
             # round 3: an alpha floor under the switch (the reconstruction keeps it out of
             # linear flows); alpha_min = alpha_max = 1 is rosswog15 in the mu form
             + [{"pair_form": "mu", "alpha_max": 2.0, "alpha_noise": 1.0, "pairing": "max",
                 "alpha_min": m} for m in (0.1, 0.3, 1.0)]
             + [{"pair_form": "mu", "alpha_max": 1.0, "alpha_noise": 1.0, "pairing": "max",
                 "alpha_min": 1.0}])
# published references shown beside the grid (not part of the choice)
TUNE_REFERENCES = [("rosswog15", {"limiter": "minmod"}), ("cd10", {})]
TUNE_PROBLEMS = {"sod200": ("sod", {"n": 200}), "thesis100": ("shock_tube_thesis", {"n": 100})}


def label(model, extra):
    return model + "".join(f" {k}={v}" for k, v in sorted(extra.items()))


def run_one(scene, overrides):
    from taichi_sph import runtime
    from taichi_sph.runner import run
    from taichi_sph.scene import build_scene
    runtime.init("cpu", "f64")
    t0 = time.perf_counter()
    rec = run(build_scene(scene, overrides), None, progress=False).record
    return {"metrics": rec["metrics"], "wall_s": time.perf_counter() - t0,
            "steps": rec["steps"], "n_particles": rec["n_particles"],
            "energy_rel": rec["conservation"]["energy_rel"]}


def load_rows(path):
    rows = {}
    if path.exists():
        for line in path.read_text().splitlines():
            if line.strip():
                r = json.loads(line)
                rows[r["key"]] = r
    return rows


def run_cases(cases, path, run=None):
    """cases: [(key, scene, overrides)]; appends each finished case to `path`; `run`
    (scene, overrides) -> result dict, default `run_one`."""
    run = run or run_one
    rows = load_rows(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    for key, scene, ov in cases:
        if key in rows:
            continue
        print(f"+ {key}", flush=True)
        try:
            res = run(scene, ov)
        except Exception as err:          # a failed run is a result too (guard, dt collapse)
            res = {"failed": f"{type(err).__name__}: {err}"[:300]}
        row = {"key": key, **res}
        with path.open("a") as fh:
            fh.write(json.dumps(row, default=float) + "\n")
        rows[key] = row
        print(f"  {row.get('wall_s', 0):.0f} s", flush=True)
    return rows


def score(row, metric):
    if row is None or "failed" in row or metric not in row["metrics"]:
        return None
    v = float(row["metrics"][metric])
    return abs(v) if metric in ABS else v


def cost_in_turn(models, rounds=16):
    """Per-round seconds per step of each (model, overrides), 3D Sod tube (~4e4
    particles, f32, CPU), every model in two runs, all in one process and stepped in
    turn (`model_cost.in_turn`), so that a drift of the machine's speed falls on every
    model alike.  Returns ({label: [seconds per step per round]}, N)."""
    from model_cost import in_turn
    from taichi_sph import runtime
    runtime.init("cpu", "f32")
    cases = {label(m, extra): {"viscosity": m, **extra} for m, extra in models}
    return in_turn(cases, n=80, rounds=rounds, chunk=2, copies=2)


def cost_per_step(models, rounds=16):
    """Median seconds per step of each model (`cost_in_turn`)."""
    from model_cost import medians
    times, n_part = cost_in_turn(models, rounds)
    med = medians(times)
    for k, v in med.items():
        print(f"cost {k}: {v * 1e3:.1f} ms per step, N = {n_part}", flush=True)
    return med


def tune(path):
    cases = []
    for prob, (scene, ov) in TUNE_PROBLEMS.items():
        cases.append((f"{prob}|mg83", scene, {**ov, "viscosity": "mg83"}))
        for model, extra in TUNE_REFERENCES:
            cases.append((f"{prob}|{label(model, extra)}", scene,
                          {**ov, "viscosity": model, **extra}))
        for g in TUNE_GRID:
            cases.append((f"{prob}|{label('recon_cd', g)}", scene,
                          {**ov, "viscosity": "recon_cd", **g}))
    rows = run_cases(cases, path)
    lines = ["| setting | " + " | ".join(f"{p} L1(ρ) | {p} osc" for p in TUNE_PROBLEMS)
             + " | tuning score |", "|---" * (2 * len(TUNE_PROBLEMS) + 2) + "|"]
    best = None
    refs = [label(m, e) for m, e in TUNE_REFERENCES]
    for lab in [label("recon_cd", g) for g in TUNE_GRID] + refs:
        total, cells = 0.0, []
        for prob in TUNE_PROBLEMS:
            base = rows[f"{prob}|mg83"]["metrics"]
            m = rows[f"{prob}|{lab}"].get("metrics", {})
            l1, osc = m.get("L1_rho", float("inf")), m.get("postshock_osc", float("inf"))
            total += l1 / base["L1_rho"] + osc / base["postshock_osc"]
            cells += [f"{l1:.3g}", f"{osc:.3g}"]
        lines.append(f"| {lab} | " + " | ".join(cells) + f" | {total:.3f} |")
        if lab.startswith("recon_cd") and (best is None or total < best[0]):
            best = (total, lab)
    text = ("\n".join(lines) + f"\n\nBest: {best[1]} (score {best[0]:.3f}; mg83 scores "
            f"{2 * len(TUNE_PROBLEMS)}).\n")
    print(text)
    return text


def compare(path, only, models, with_cost):
    probs = {k: v for k, v in PROBLEMS.items() if not only or k in only}
    cases = []
    for prob, (scene, ov, *_rest) in probs.items():
        for model, extra in models:
            cases.append((f"{prob}|{label(model, extra)}", scene,
                          {**ov, "viscosity": model, **extra}))
    rows = run_cases(cases, path)
    labels = [label(m, e) for m, e in models]
    per_step = {}
    if with_cost:                      # measured once, kept beside the rows
        cost_file = path.with_name("cost.json")
        per_step = json.loads(cost_file.read_text()) if cost_file.exists() else {}
        if not all(label(m, e) in per_step for m, e in models):
            per_step = cost_per_step(models)
            cost_file.write_text(json.dumps(per_step, indent=1))
    head = ("| problem (score) | " + " | ".join(labels) + " | best published | recon_cd |")
    lines = [head, "|---" * (len(labels) + 3) + "|"]
    verdicts = {}
    for prob, (scene, ov, metric, lower, others) in probs.items():
        vals = {lab: score(rows.get(f"{prob}|{lab}"), metric) for lab in labels}
        pub = {k: v for k, v in vals.items() if v is not None and not k.startswith("recon_cd")}
        cells = []
        for lab in labels:
            r = rows.get(f"{prob}|{lab}")
            cells.append("failed" if r is not None and "failed" in r else
                         "–" if vals[lab] is None else f"{vals[lab]:.3g}")
        verdict = "–"
        if pub and vals.get("recon_cd") is not None:
            best_lab = (min if lower else max)(pub, key=pub.get)
            b, p = pub[best_lab], vals["recon_cd"]
            if b == 0 or p == 0:           # e.g. no interpenetration at all
                verdict = "=" if p == b else ("+" if (p < b) == lower else "-")
            else:
                ratio = (p / b) if lower else (b / p)
                verdict = "+" if ratio < 0.95 else "=" if ratio <= 1.05 else "-"
            cells.append(f"{best_lab} {b:.3g}")
        else:
            cells.append("–")
        verdicts[prob] = verdict
        cells.append(verdict)
        arrow = "lower" if lower else "higher"
        lines.append(f"| {prob}: {metric} ({arrow} is better) | " + " | ".join(cells) + " |")
    if per_step:
        base = per_step["mg83"]
        pub_costs = {k: v / base for k, v in per_step.items() if not k.startswith("recon_cd")}
        cells = [f"{per_step[lab] / base:.2f}" for lab in labels]
        lines.append("| cost per step / mg83 | " + " | ".join(cells)
                     + f" | {min(pub_costs.values()):.2f} | – |")
    detail = ["", "| problem | model | " + "other metrics | wall (s) |", "|---|---|---|---|"]
    for prob, (scene, ov, metric, lower, others) in probs.items():
        for lab in labels:
            r = rows.get(f"{prob}|{lab}")
            if r is None or "failed" in r:
                continue
            shown = ", ".join(f"{k} {r['metrics'][k]:.3g}" for k in others if k in r["metrics"])
            detail.append(f"| {prob} | {lab} | {shown} | {r['wall_s']:.0f} |")
    n_plus = sum(v == "+" for v in verdicts.values())
    n_minus = sum(v == "-" for v in verdicts.values())
    summary = (f"\nrecon_cd: better than every published model on {n_plus} problem(s), "
               f"within 5 % of the best on {sum(v == '=' for v in verdicts.values())}, "
               f"worse on {n_minus} ({', '.join(k for k, v in verdicts.items() if v == '-')}).\n")
    head = (f"Machine: {platform.machine()}, {os.cpu_count()} cores; cubic spline, f64, CPU; "
            f"`python benchmarks/proposed_comparison.py` (protocol: docs/proposed.md).\n\n")
    text = head + "\n".join(lines) + "\n" + summary + "\n".join(detail) + "\n"
    print(text)
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "media" / "proposed_comparison.md"))
    ap.add_argument("--rows", default=str(ROOT / "runs" / "proposed" / "rows.jsonl"))
    ap.add_argument("--tune", action="store_true")
    ap.add_argument("--only", default="", help="problems, comma-separated: "
                    + ",".join(PROBLEMS))
    ap.add_argument("--models", default="", help="subset of models (labels), comma-separated")
    ap.add_argument("--no-cost", action="store_true")
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    if args.tune:
        text = tune(Path(args.rows).with_name("tune.jsonl"))
        out = Path(args.out).with_name("proposed_tuning.md")
    else:
        only = [p for p in args.only.split(",") if p]
        bad = [p for p in only if p not in PROBLEMS]
        if bad:
            raise SystemExit(f"unknown problem(s) {bad}; choose from {', '.join(PROBLEMS)}")
        models = PUBLISHED + PROPOSED
        if args.models:
            want = set(args.models.split(","))
            models = [m for m in models if label(*m) in want]
        text = compare(Path(args.rows), only, models, not args.no_cost)
        out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)


if __name__ == "__main__":
    main()
