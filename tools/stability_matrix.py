"""The stability matrix: every hard case with every viscosity model meant for shocks.

    python tools/stability_matrix.py [--out media/stability.md] [--from RESULTS.jsonl]
                                     [--only LABEL] [--models M,...] [--set KEY=VALUE ...]
                                     [--threads N]

Runs `taichi_sph.stability.STRESS_CASES` x every registered viscosity model
(`taichi_sph.stability.VISCOSITIES_FOR_SHOCKS`, from the registry) on the
CPU in f64 and writes a Markdown table (pass / fail, energy drift, min dt over the
first dt, floor hits, min pair distance over h).  With --from it only formats the
results that `make stress`'s slow tests wrote (one JSON object per line), so the
matrix runs once.  Two control cases without viscosity must fail the checks.
`--set` gives every model case the same options (a variant of a model, say
`--models recon_ws --set initial=alpha_max`); the page's head names them.
Exit code 1 if a case failed or a control passed.
"""
import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "media" / "stability.md"))
    ap.add_argument("--from", dest="results", default=None,
                    help="format these results (JSON lines) instead of running the cases")
    ap.add_argument("--only", default=None, help="run only cases whose label contains this")
    ap.add_argument("--models", default=None,
                    help="run only these viscosity models (comma-separated)")
    ap.add_argument("--controls", action="store_true",
                    help="run only the control cases (no viscosity; they must fail)")
    ap.add_argument("--set", action="append", nargs="+", metavar="KEY=VALUE", default=None,
                    help="options added to every model case (not to the controls)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--json", default=None, help="also append each result to this file "
                    "(JSON lines, readable with --from)")
    args = ap.parse_args(argv)
    from taichi_sph import stability
    from taichi_sph.config import parse_sets
    extra = parse_sets(args.set)
    t0 = time.time()
    if args.results:
        rows = [json.loads(line) for line in Path(args.results).read_text().splitlines()
                if line.strip()]
        cases = stability.matrix() + list(stability.CONTROL_CASES)
        order = {(lab, json.dumps(ov, sort_keys=True)): k
                 for k, (lab, _, ov) in enumerate(cases)}
        rows.sort(key=lambda r: order.get((r["label"], json.dumps(r["overrides"],
                                                                  sort_keys=True)), 1e9))
    else:
        from taichi_sph import runtime
        runtime.init("cpu", "f64", threads=args.threads, offline_cache=True)
        rows = []
        cases = [(c, False) for c in stability.matrix()] if not args.controls else []
        cases += [(c, True) for c in stability.CONTROL_CASES]
        for (label, name, ov), control in cases:
            if args.only and args.only not in label:
                continue
            if args.models and ov.get("viscosity") not in args.models.split(","):
                continue
            if not control:
                ov = {**ov, **extra}
            res = stability.check_case(name, ov)
            row = {**res.row(), "label": label, "overrides": ov, "control": control}
            rows.append(row)
            if args.json:
                with open(args.json, "a") as f:
                    f.write(json.dumps(row, default=float) + "\n")
            print(f"{label:30s} {ov['viscosity']:10s} {'pass' if res.passed else 'FAIL':4s} "
                  f"drift={res.energy_drift:.2e} dt={res.dt_ratio:.3g} "
                  f"pair={res.pair_min:.3g} N={res.n_particles} steps={res.steps} "
                  f"wall={res.wall_s:.0f}s {'; '.join(res.failures)}", flush=True)
    sizes = "; ".join(f"{lab}: " + ", ".join(f"{k}={v}" for k, v in ov.items())
                      for lab, _, ov in stability.STRESS_CASES)
    opts = (" with " + " ".join(f"{k}={v}" for k, v in extra.items())) if extra else ""
    head = (f"# Stability matrix\n\nCPU, f64, cubic kernel, model defaults{opts}; machine: "
            f"{platform.machine()}, {os.cpu_count()} cores (shared). "
            f"Sizes: {sizes}.\n\n")
    text = head + stability.markdown_table(rows)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    n_fail = sum(r["passed"] == bool(r.get("control")) for r in rows)
    print(f"{len(rows)} cases, {n_fail} not as required, {time.time() - t0:.0f} s -> {args.out}")
    return 1 if n_fail else 0


if __name__ == "__main__":
    raise SystemExit(main())
