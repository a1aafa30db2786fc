"""Per-model comparison on the 1D Sod tube and a sound wave, and the cost per step.

    python benchmarks/viscosity_models.py [--n 800] [--out media/viscosity_models.md]

Sod 1D (n | n/8 particles, t = 0.2): L1 errors of rho, v, P, u, post-shock
oscillation, contact u blip, shock width; sound wave (n = 200, 3 periods):
damping rate; cost: median wall time per step on a 3D Sod tube of ~4e4 particles
(f32), relative to viscosity=none, every run stepped in turn in one process
(`model_cost.per_step_in_turn`).  Every row states its pair form and whether a
model's tuning set holds the case (in-sample); the second table puts every model
that offers both pair forms in each form, so that switches are compared at equal
form.
"""
import argparse
import os
import platform
import sys

from model_cost import per_step_in_turn
from taichi_sph.conduction import CONDUCTIVITIES
from taichi_sph.study.declared import pair_form_of, tuned_on
from taichi_sph.viscosity import VISCOSITIES

FORMS = ("signal", "mu")


def _has_forms(model):
    return "pair_form" in VISCOSITIES.info(model).params


# every registered model at its defaults, then the variants worth a row of their own,
# then every model that offers both pair forms in the form it does not default to
DEFAULTS = [(m, {}) for m in VISCOSITIES]
VARIANTS = ([("mg83", {"balsara": "true"}), ("mm97", {"source": "rosswog00"}),
             ("cd10", {"form": "fd"}), ("rosswog15", {"limiter": "minmod"})]
            + [(m, {"conductivity": c}) for c in CONDUCTIVITIES.names() for m in ("mg83", "cd10")])
# a model whose default pair term is tied to one form needs another setting for the other
# (magma2: its per-particle form=magma2 is a mu-form variant; form=mg83 takes either form)
FORM_NEEDS = {"magma2": {"form": "mg83"}}
OTHER_FORM = [(m, {**FORM_NEEDS.get(m, {}), "pair_form": f}) for m in VISCOSITIES
              if m != "none" and _has_forms(m) for f in FORMS if f != pair_form_of(m)]
CASES = DEFAULTS + VARIANTS + OTHER_FORM


def label(model, extra):
    return model + "".join(f" {k}={v}" for k, v in extra.items())


def in_sample(model, extra, n):
    """The problems of this table that a model's tuning set holds ("" when none)."""
    cond = extra.get("conductivity", "none")
    hits = []
    if tuned_on("sod", model, cond, n=n, dim=1, extra=extra):
        hits.append("Sod")
    if tuned_on("sound_wave", model, cond, extra=extra):
        hits.append("sound wave")
    return ", ".join(hits)


def accuracy(n):
    from taichi_sph import runtime
    from taichi_sph.runner import run
    from taichi_sph.scene import build_scene
    runtime.init("cpu", "f64")
    rows = {}
    for model, extra in CASES:
        rec = run(build_scene("sod", {"n": n, "viscosity": model, **extra}), None,
                  progress=False).record
        snd = run(build_scene("sound_wave", {"viscosity": model, **extra}), None,
                  progress=False).record
        rows[label(model, extra)] = (rec["metrics"], snd["metrics"])
        print(label(model, extra), rec["metrics"].get("L1_rho"), flush=True)
    return rows


def cost(n_tube=80):
    from taichi_sph import runtime
    runtime.init("cpu", "f32")
    cases = {label(m, e): {"viscosity": m, **e} for m, e in CASES}
    per_step, n_part = per_step_in_turn(cases, n=n_tube, rounds=5, chunk=3)
    return per_step, n_part


def table(cases, rows, per_step, n, form_column=True):
    f = lambda m, k: f"{m[k]:.3g}" if k in m else "–"
    head = ("| model |" + (" pair form |" if form_column else "") + " in-sample | L1(ρ) | L1(v) "
            "| L1(P) | L1(u) | post-shock osc. | contact u blip | shock width (h) "
            "| sound damping rate | cost / step |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    base = per_step[label("none", {})]
    for model, extra in cases:
        name = label(model, extra)
        m, s = rows[name]
        form = pair_form_of(model, extra) or "–"
        out.append(f"| {name} |" + (f" {form} |" if form_column else "")
                   + f" {in_sample(model, extra, n) or 'no'} | {f(m, 'L1_rho')} | "
                   f"{f(m, 'L1_v')} | {f(m, 'L1_P')} | {f(m, 'L1_u')} | "
                   f"{f(m, 'postshock_osc')} | {f(m, 'contact_u_blip')} | "
                   f"{f(m, 'shock_width_h')} | {f(s, 'damping_rate')} | "
                   f"{per_step[name] / base:.2f} |")
    return out


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=800)
    ap.add_argument("--out", default="media/viscosity_models.md")
    args = ap.parse_args(argv)
    rows = accuracy(args.n)
    per_step, n_part = cost()
    lines = [f"Sod 1D ({args.n} | {args.n // 8} particles, t = 0.2, cubic kernel, f64) and a "
             f"sound wave (n = 200, amplitude 1e-3, 3 periods); cost per step on a 3D Sod tube "
             f"({n_part} particles, f32, cpu, every run stepped in turn in one process) "
             f"relative to `none` (5 rounds of 3 steps: between runs it scatters by about "
             f"±0.2; `model_cost.py` measures two models closer). Machine: "
             f"{platform.machine()}, {os.cpu_count()} cores. "
             "In-sample: the case is in a tuning set of the row's model. In the mu form "
             "`rosswog15` and `magma2` (form=magma2) apply their per-particle terms Q_a / "
             "rho_a^2 + Q_b / rho_b^2, the other models the pair mean of Monaghan & Gingold "
             "(1983).", "",
             "## Every model at its defaults, and variants", ""]
    lines += table(DEFAULTS + VARIANTS, rows, per_step, args.n)
    by_form = {f: [] for f in FORMS}
    for model, extra in DEFAULTS[1:] + OTHER_FORM:
        if _has_forms(model):
            by_form[pair_form_of(model, extra)].append((model, extra))
    for f in FORMS:
        lines += ["", f"## Switches at equal pair form: {f} form "
                  f"(`_forms.py`; rows sorted by L1(ρ))", ""]
        cases = sorted(by_form[f], key=lambda c: rows[label(*c)][0].get("L1_rho", 1e9))
        lines += table(cases, rows, per_step, args.n, form_column=False)
    text = "\n".join(lines) + "\n"
    print(text)
    with open(args.out, "w") as fh:
        fh.write(text)


if __name__ == "__main__":
    sys.exit(main())
