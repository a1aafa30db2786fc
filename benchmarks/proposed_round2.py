"""Round two of docs/proposed.md: `recon_ws` against every published model.

    nice -n 10 python benchmarks/proposed_round2.py --tune     # the tuning set only
    nice -n 10 python benchmarks/proposed_round2.py            # the reporting set
    python benchmarks/proposed_round2.py --fallback            # its pre-registered smaller sizes
    python benchmarks/proposed_round2.py --cost                # time per step / mg83 (idle machine)

Problems, resolutions, scores and the decision rules were fixed in docs/proposed.md
("Round two") before the tuning.  Every model runs in the same pair form (signal), cubic
kernel, f64, CPU, one case at a time on a fresh Taichi runtime; finished cases are
appended to a JSON-lines file (`--rows`), so an interrupted run resumes.  Writes
media/proposed_round2.md (tuning and reporting tables: every model, the score per
problem, the best published model and the verdict).
"""
import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import proposed_comparison  # noqa: E402
from proposed_comparison import cost_in_turn, label  # noqa: E402

FORM = {"pair_form": "signal"}                 # held fixed across models
PUBLISHED = ["mg83", "mm97", "cd10", "rosswog15", "wadsley17", "sphenix22"]
# published models added to the field after the round was reported (run with --planned)
LATER = ["remix25"]
NEW = "recon_ws"
REFERENCE_ONLY = ["recon_cd"]                  # round one: shown, not a target
OUT_MD = ROOT / "media" / "proposed_round2.md"

# run id: (scene, overrides); each score: (id, run, metric, higher is better)
RUNS = {
    "sod": ("sod", {"n": 800}), "thesis": ("shock_tube_thesis", {"n": 400}),
    "noh2": ("noh", {"dim": 2, "n": 32}), "noh3": ("noh", {"dim": 3, "n": 10}),
    "col10": ("colliding_flows", {"dim": 2, "n": 40, "rows": 8, "mach": 10.0}),
    "col100": ("colliding_flows", {"dim": 2, "n": 40, "rows": 8, "mach": 100.0}),
    "gresho32": ("gresho", {"n": 32, "t_end": 1.0}), "gresho48": ("gresho", {"n": 48, "t_end": 1.0}),
    "sound": ("sound_wave", {"n": 200, "t_end": 3.0}),
    "kh": ("mcnally_kh", {"n": 32, "t_end": 1.5, "dt_out": 1.5}),
    "sedov": ("sedov", {"dim": 2, "n": 32}),
}
# the pre-registered fallback sizes (docs/proposed.md), used for every model if chosen
FALLBACK = {"sod": {"n": 400}, "gresho32": {"n": 24}, "gresho48": {"n": 32},
            "noh2": {"n": 24}, "kh": {"n": 24}, "sedov": {"n": 24}}
SCORES = [
    ("sod_L1", "sod", "L1_rho", False), ("sod_osc", "sod", "postshock_osc", False),
    ("sod_blip", "sod", "contact_u_blip", False),
    ("thesis_L1", "thesis", "L1_rho", False), ("thesis_osc", "thesis", "postshock_osc", False),
    ("noh2_u", "noh2", "core_u_excess", False), ("noh2_rho", "noh2", "core_rho_dip", False),
    ("noh3_u", "noh3", "core_u_excess", False), ("noh3_rho", "noh3", "core_rho_dip", False),
    ("col10_pen", "col10", "interpenetration", False), ("col10_pair", "col10", "pair_min", True),
    ("col10_heat", "col10", "contact_u_err", False),
    ("col100_pen", "col100", "interpenetration", False),
    ("col100_pair", "col100", "pair_min", True), ("col100_heat", "col100", "contact_u_err", False),
    ("gresho_L1", "gresho48", "L1_vphi", False), ("gresho_order", None, "order", True),
    ("sound", "sound", "damping_rate", False), ("kh_M", "kh", "mode_amplitude", True),
    ("sedov_R", "sedov", "shock_radius_mass_err", False),
    ("sedov_rho", "sedov", "rho_peak_err", False),
]
ZERO_TIE = {"interpenetration": 0.005}          # below this, a 0-best score ties
AIMS = {"Noh wall heating": ("noh2_u", "noh3_u"), "tube ringing": ("sod_osc", "thesis_osc"),
        "Gresho L1(v_phi)": ("gresho_L1",), "M(1.5) mcnally_kh": ("kh_M",)}

TUNE_RUNS = {
    "sod200": ("sod", {"n": 200}), "thesis100": ("shock_tube_thesis", {"n": 100}),
    "noh20": ("noh", {"dim": 2, "n": 20}),
    "col30": ("colliding_flows", {"dim": 2, "n": 30, "rows": 8, "mach": 30.0}),
    "gresho24": ("gresho", {"n": 24, "t_end": 1.0}),
    "kh20": ("mcnally_kh", {"n": 20, "t_end": 1.5, "dt_out": 1.5}),
}
TUNE_METRICS = [("sod200", "L1_rho"), ("sod200", "postshock_osc"), ("thesis100", "L1_rho"),
                ("thesis100", "postshock_osc"), ("noh20", "core_u_excess"),
                ("gresho24", "L1_vphi"), ("kh20", "kh_deficit")]
STAGE1 = [{"l_decay": l, "alpha_min": a, "q0": 1.0} for l in (0.05, 0.2) for a in (0.0, 0.1)]
# The revision of the form (docs/proposed.md, "Round two, revised"): read at every step,
# as the stability matrix now reads it, the colliding-flow constraint puts every setting
# of the grid out, which the protocol answers by revising the form and rerunning the grid
# on the tuning set; the revision starts every particle at alpha_max.
REVISION = {"initial": "alpha_max"}
# the revised grid's lowest score (media/proposed_round2.md, "Tuning, revised form")
REVISED = {**REVISION, "alpha_min": 0.1, "l_decay": 0.05, "q0": 0.5}


# ---- metrics computed from the final state (beside the scenes' own) ----
def extra_metrics(sc, arrays) -> dict:
    out = {}
    dim = sc.physics.dim
    x = arrays["x"][:, :dim]
    t = sc.t_end
    if sc.name == "noh":
        r = np.linalg.norm(x - 0.5 * sc.box[:dim], axis=1)
        core = r < 0.25 * (t / 3.0)                      # r_s = t/3 for gamma 5/3, v0 = 1
        if np.any(core):
            out["core_u_excess"] = abs(float(np.mean(arrays["u"][core])) / 0.5 - 1.0)
            out["core_rho_dip"] = 1.0 - float(np.mean(arrays["rho"][core])) / 4.0 ** dim
            out["core_n"] = int(np.count_nonzero(core))
    elif sc.name == "colliding_flows":
        from taichi_sph.stability import min_pair_over_h
        out["pair_min"] = min_pair_over_h(x, arrays["h"], sc.box, sc.physics.periodic)
        ex = sc.exact(x, t)
        u_ex = ex["u"]
        x_c = 0.5 * sc.box[0]        # equal-density streams: the contact stays at the plane
        near = np.abs(x[:, 0] - x_c) < 2.0 * float(np.median(arrays["h"]))
        if np.any(near):
            out["contact_u_err"] = abs(float(np.mean(arrays["u"][near]) / np.mean(u_ex[near])) - 1.0)
    elif sc.name == "mcnally_kh":
        from taichi_sph.scenes.kelvin_helmholtz import mode_amplitude
        out["kh_deficit"] = max(0.0, 0.148 - float(mode_amplitude(arrays)))
    return out


def run_one(scene, overrides):
    from taichi_sph import runtime
    from taichi_sph.runner import run
    from taichi_sph.scene import build_scene
    runtime.init("cpu", "f64")
    t0 = time.perf_counter()
    sc = build_scene(scene, overrides)
    hook, closest = None, [math.inf]
    if sc.name == "colliding_flows":         # the stability matrix's reading: every step
        from taichi_sph.stability import close_pair_over_h

        def hook(sim):
            st = sim.state
            closest[0] = min(closest[0], close_pair_over_h(st.get("x"), st.get("h"), sc.box,
                                                           sc.physics.periodic))
    res = run(sc, None, progress=False, on_step=hook)
    metrics = dict(res.record["metrics"])
    metrics.update(extra_metrics(sc, res.arrays()))
    if "pair_min" in metrics:
        metrics["pair_min_steps"] = min(closest[0], metrics["pair_min"])
    if "rho_peak" in metrics:
        metrics["rho_peak_err"] = abs(1.0 - metrics["rho_peak"] / 4.0)
    return {"metrics": metrics, "wall_s": time.perf_counter() - t0, "steps": res.record["steps"],
            "n_particles": res.record["n_particles"],
            "energy_rel": res.record["conservation"]["energy_rel"]}


def run_cases(cases, path):
    """cases: [(key, scene, overrides)], run one at a time with this page's `run_one`;
    each row appended to `path` (a failed run is a result: it scores worst)."""
    return proposed_comparison.run_cases(cases, path, run_one)


def metric(rows, key, name):
    r = rows.get(key)
    if r is None or "failed" in r or name not in r["metrics"]:
        return None
    v = r["metrics"][name]
    return abs(float(v)) if name in ("shock_radius_mass_err",) else float(v)


# ---- tuning ----
TUNE, TUNE_REVISED = "Tuning (tuning set only)", "Tuning, revised form (tuning set only)"
REPORT, REPORT_REVISED = "Reporting set", "Reporting set, revised form"


def tune_setting_label(g):
    return label(NEW, {**FORM, **g})


def tune(path, revised=False):
    extra = dict(REVISION) if revised else {}
    pair_name = "pair_min_steps" if revised else "pair_min"

    def cases_for(settings):
        out = []
        for rid, (scene, ov) in TUNE_RUNS.items():
            out.append((f"{rid}|mg83", scene, {**ov, "viscosity": "mg83", **FORM}))
            for g in settings:
                out.append((f"{rid}|{tune_setting_label({**extra, **g})}", scene,
                            {**ov, "viscosity": NEW, **FORM, **extra, **g}))
        return out

    def scores(rows, settings):
        res = []
        for g in settings:
            lab = tune_setting_label({**extra, **g})
            ok, total, cells = True, 0.0, []
            for rid, name in TUNE_METRICS:
                v, base = metric(rows, f"{rid}|{lab}", name), metric(rows, f"{rid}|mg83", name)
                if v is None or not base:
                    ok = False
                    cells.append("failed")
                    continue
                total += v / base
                cells.append(f"{v:.3g}")
            pen = metric(rows, f"col30|{lab}", "interpenetration")
            pen0 = metric(rows, "col30|mg83", "interpenetration") or 0.0
            pair = metric(rows, f"col30|{lab}", pair_name)
            if pen is None or pen > pen0 + 0.005 or pair is None or pair < 0.05:
                ok = False
            cells += [f"{pen if pen is not None else float('nan'):.3g}",
                      f"{pair if pair is not None else float('nan'):.3g}"]
            res.append((total if ok else math.inf, lab, cells, g))
        return res

    rows = run_cases(cases_for(STAGE1), path)
    s1 = scores(rows, STAGE1)
    best = min(s1, key=lambda s: s[0])
    stage2 = [{**best[3], "q0": q} for q in (0.5, 2.0)] if math.isfinite(best[0]) else []
    rows = run_cases(cases_for(stage2), path)
    s2 = scores(rows, stage2)
    head = ("| setting | " + " | ".join(f"{rid} {name}" for rid, name in TUNE_METRICS)
            + " | col30 interpenetration | col30 min r/h"
            + (" (every step)" if revised else "") + " | tuning score |")
    lines = [head, "|---" * (len(TUNE_METRICS) + 4) + "|"]
    base_cells = [f"{metric(rows, f'{rid}|mg83', name):.3g}" for rid, name in TUNE_METRICS]
    base_cells += [f"{metric(rows, 'col30|mg83', 'interpenetration'):.3g}",
                   f"{metric(rows, 'col30|mg83', pair_name):.3g}"]
    lines.append("| mg83 pair_form=signal (normaliser) | " + " | ".join(base_cells)
                 + f" | {len(TUNE_METRICS)} |")
    for total, lab, cells, _g in s1 + s2:
        sc = f"{total:.3f}" if math.isfinite(total) else "out"
        lines.append(f"| {lab} | " + " | ".join(cells) + f" | {sc} |")
    win = min(s1 + s2, key=lambda s: s[0])
    text = (f"## {TUNE_REVISED if revised else TUNE}\n\n" + "\n".join(lines)
            + f"\n\nBest: {win[1]} (score {win[0]:.3f}; mg83 scores {len(TUNE_METRICS)}).\n")
    print(text)
    return text


# ---- reporting ----
def model_list():
    return [(m, dict(FORM)) for m in PUBLISHED + LATER + [NEW] + REFERENCE_ONLY]


BUDGET_MG83_S = 240.0      # docs/proposed.md: above this, every model runs the fallback sizes


def _runs(fallback):
    """{run id: (key prefix, scene, overrides)} at the planned or the fallback sizes."""
    out = {}
    for rid, (sc, ov) in RUNS.items():
        if fallback and rid in FALLBACK:
            out[rid] = (f"{rid}@fallback", sc, {**ov, **FALLBACK[rid]})
        else:
            out[rid] = (rid, sc, ov)
    return out


def _cases(runs, models):
    return [(f"{pre}|{label(m, e)}", sc, {**ov, "viscosity": m, **e})
            for m, e in models for _rid, (pre, sc, ov) in runs.items()]


def report(path, fallback, models, revised=False):
    new_extra = {**FORM, **REVISED} if revised else dict(FORM)
    models = [(m, new_extra if m == NEW else e) for m, e in models]
    mg = label("mg83", FORM)
    why = "chosen on the command line" if fallback is not None else ""
    if fallback is None:             # the pre-registered rule: mg83's planned set first
        rows = run_cases(_cases(_runs(False), [("mg83", dict(FORM))]), path)
        wall = sum(rows[f"{rid}|{mg}"].get("wall_s", 0.0) for rid in RUNS)
        fallback = wall > BUDGET_MG83_S
        why = (f"mg83's planned set took {wall:.0f} s of wall time "
               f"({'>' if fallback else '<='} {BUDGET_MG83_S:.0f} s)")
    runs = _runs(fallback)
    found = run_cases(_cases(runs, models), path)
    rows = {k: v for k, v in found.items() if "@fallback" not in k}
    if fallback:                     # the fallback rows stand for their run ids
        rows.update({k.replace("@fallback", ""): v for k, v in found.items() if "@fallback" in k})
    runs = {rid: (sc, ov) for rid, (_pre, sc, ov) in runs.items()}
    labels = [label(m, e) for m, e in models]
    new_lab = label(NEW, new_extra)
    pub_labs = [label(m, FORM) for m in PUBLISHED + LATER]
    n32, n48 = runs["gresho32"][1]["n"], runs["gresho48"][1]["n"]

    def value(lab, sid, rid, name):
        if name == "order":
            a = metric(rows, f"gresho32|{lab}", "L1_vphi")
            b = metric(rows, f"gresho48|{lab}", "L1_vphi")
            return math.log(a / b) / math.log(n48 / n32) if a and b else None
        return metric(rows, f"{rid}|{lab}", name)

    lines = ["| score (better) | " + " | ".join(labels) + " | best published | recon_ws |",
             "|---" * (len(labels) + 3) + "|"]
    verdicts = {}
    for sid, rid, name, higher in SCORES:
        vals = {lab: value(lab, sid, rid, name) for lab in labels}
        pub = {k: v for k, v in vals.items() if k in pub_labs and v is not None}
        cells = ["–" if vals[lab] is None else f"{vals[lab]:.3g}" for lab in labels]
        p = vals.get(new_lab)
        verdict = "-"
        if pub and p is not None:
            best_lab = (max if higher else min)(pub, key=pub.get)
            b = pub[best_lab]
            if b == 0.0 and not higher:
                verdict = "=" if p <= ZERO_TIE.get(name, 0.0) else "-"
            elif higher:
                verdict = "+" if p >= 1.10 * b else "=" if p >= 0.95 * b else "-"
            else:
                verdict = "+" if p <= 0.90 * b else "=" if p <= 1.05 * b else "-"
            cells.append(f"{best_lab.split()[0]} {b:.3g}")
        else:
            cells.append("–")
        verdicts[sid] = verdict
        cells.append(verdict)
        lines.append(f"| {sid} ({'higher' if higher else 'lower'}) | " + " | ".join(cells) + " |")
    n_eq = sum(v in "=+" for v in verdicts.values())
    aims = {a: all(verdicts[s] == "+" for s in ids) for a, ids in AIMS.items()}
    summary = (f"\n`{new_lab}`: at least as good as the best published model (within 5 %) on "
               f"{n_eq} of {len(verdicts)} scores; worse on "
               f"{', '.join(k for k, v in verdicts.items() if v == '-') or 'none'}. "
               f"Better by >= 10 % on: "
               f"{', '.join(a for a, ok in aims.items() if ok) or 'none'} of the four aims.\n")
    detail = ["", "| run | model | N | steps | energy drift | wall (s) |", "|---|---|---|---|---|---|"]
    for rid in runs:
        for lab in labels:
            r = rows.get(f"{rid}|{lab}")
            if r is None:
                continue
            if "failed" in r:
                detail.append(f"| {rid} | {lab} | failed: {r['failed'][:80]} | | | |")
                continue
            detail.append(f"| {rid} | {lab} | {r['n_particles']} | {r['steps']} | "
                          f"{r['energy_rel']:.1e} | {r['wall_s']:.0f} |")
    sizes = "; ".join(f"{rid}: {sc} " + ", ".join(f"{k}={v}" for k, v in ov.items())
                      for rid, (sc, ov) in runs.items())
    head = (f"## {REPORT_REVISED if revised else REPORT}\n\nMachine: {platform.machine()}, {os.cpu_count()} cores (shared, "
            f"under load: wall times are not benchmarks); cubic spline, f64, CPU, "
            f"pair_form=signal for every model; {'fallback' if fallback else 'planned'} sizes "
            f"({why}): {sizes}. `+`: better than the best published model by >= 10 %, `=`: within 5 % "
            f"(or between), `-`: worse (docs/proposed.md, round two).\n\n")
    text = head + "\n".join(lines) + "\n" + summary + "\n".join(detail) + "\n"
    print(text)
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(OUT_MD))
    ap.add_argument("--rows", default=str(ROOT / "runs" / "proposed2" / "rows.jsonl"))
    ap.add_argument("--tune", action="store_true")
    ap.add_argument("--fallback", action="store_true", default=None,
                    help="the pre-registered smaller sizes (default: mg83's planned set decides)")
    ap.add_argument("--planned", action="store_true",
                    help="the planned sizes whatever mg83's time (to add models to a table "
                         "made with them)")
    ap.add_argument("--models", default="", help="subset of the model names, comma-separated")
    ap.add_argument("--cost", action="store_true", help="time per step / mg83 (idle machine)")
    ap.add_argument("--revised", action="store_true",
                    help="the revised form (docs/proposed.md, \"Round two, revised\"): with "
                         "--tune its grid, else its reporting run")
    args = ap.parse_args(argv)
    out = Path(args.out)
    rows = Path(args.rows)
    models = model_list()
    if args.models:
        want = set(args.models.split(","))
        bad = want - {m for m, _ in models}
        if bad:
            raise SystemExit(f"unknown model(s) {sorted(bad)}; choose from "
                             f"{', '.join(m for m, _ in models)}")
        models = [(m, e) for m, e in models if m in want]
    if args.cost:
        from model_cost import ratio_stats
        times, n_part = cost_in_turn(models)
        base = label("mg83", FORM)
        print(f"3D Sod tube, N = {n_part}, f32, cpu; the ratio to {base} taken round by "
              "round (median, quartiles)")
        for k, (med, lo, hi) in ratio_stats(times, base).items():
            print(f"{k}: {med:.2f} x mg83 ({lo:.2f}-{hi:.2f})")
        return
    sections = {}
    if out.exists():                      # keep the other section of the page
        text = out.read_text()
        for part in text.split("\n## ")[1:]:
            sections[part.split("\n", 1)[0].strip()] = "## " + part.rstrip() + "\n"
    if args.tune:
        sections[TUNE_REVISED if args.revised else TUNE] = tune(
            rows.with_name("tune_revised.jsonl" if args.revised else "tune.jsonl"),
            revised=args.revised)
    else:
        sections[REPORT_REVISED if args.revised else REPORT] = report(
            rows, False if args.planned else args.fallback, models, revised=args.revised)
    order = [TUNE, REPORT, TUNE_REVISED, REPORT_REVISED]
    body = "\n".join(sections[k] for k in order if k in sections)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("# Proposed viscosity, round two: `recon_ws` against the published models\n\n"
                   "Protocol: docs/proposed.md (\"Round two\"), fixed before the tuning. "
                   "`python benchmarks/proposed_round2.py [--tune]`.\n\n" + body)


if __name__ == "__main__":
    main()
