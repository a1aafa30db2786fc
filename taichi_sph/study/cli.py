"""`taichi-sph study ...`: the command line of the study (see the package docstring).
"""
from __future__ import annotations

import argparse
import dataclasses
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from ..argtypes import arch, comma_list, key_value, on_off, positive_int, precision
from ..config import ConfigError, parse_sets
from .declared import case_in_sample, pair_form_of
from .driver import default_workers, run_study
from .plan import (
    CONDUCTIVITIES, KERNELS, MODELS, PLANS, StudyError, StudyWarning, _canon, named_plan, plan,
)
from .report import write_report
from .store import read_rows
from .tables import COST_LABELS, _finite


def sweeps_from_args(args) -> list:
    """The base study (--plan, default or --quick) with the command line's choices applied."""
    base = named_plan(plan_name(args))
    if args.scenes:
        names = args.scenes
        template = base[0]
        base = [sw for sw in base if sw.scene in names] + [
            dataclasses.replace(template, scene=n, ns=(None,), dim=None, extra=(),
                                switches="single")
            for n in names if n not in {sw.scene for sw in base}]
    change = {}
    for name, attr in (("n", "ns"), ("models", "models"), ("kernels", "kernels"),
                       ("precision", "precisions"), ("arch", "archs"),
                       ("conductivity", "conductivity"), ("balsara", "balsara")):
        vals = getattr(args, name)           # tuples already: argtypes.comma_list
        if vals:
            change[attr] = vals
    out = []
    for sw in base:
        extra = {**dict(sw.extra), **{k: _canon(v) for k, v in parse_sets(args.set).items()}}
        out.append(dataclasses.replace(sw, **change, extra=tuple(extra.items()),
                                       **({"dim": args.dim} if args.dim else {})))
    return out


def plan_name(args) -> str:
    """The plan the options name: --plan, or "quick" for --quick, else "default"."""
    name = getattr(args, "plan", None)
    if getattr(args, "quick", False):
        if name not in (None, "quick"):
            raise ConfigError(f"--quick and --plan {name} name two plans; give one")
        return "quick"
    return name or "default"


def projection(cases, rows, workers: int) -> str:
    """How long the cases not in `rows` will take, from the timings of the rows there:
    case_wall_s (this machine as loaded as it was) and case_cpu_s (an idle machine, one
    thread per worker).

    A case is projected from the timed rows of the same scene, dimension and n; failing
    that, from those of the same scene and dimension at the nearest n, scaled by
    (n / n_timed)^(dim + 1) (particles go as n^dim, steps as n); a case whose scene and
    dimension have no timed row at all is counted apart, not guessed."""
    done = {r["case_key"] for r in rows if r.get("status") == "ok"}
    todo = [c for c in cases if c.key not in done]
    if not todo:
        return "all cases done"

    def _int(v):
        try:
            return int(float(v))
        except (TypeError, ValueError):
            return None

    out = []
    for col in ("case_wall_s", "case_cpu_s"):
        per = {}
        for r in rows:
            if r.get("status") == "ok" and _finite(r.get(col)):
                key = (r["scene"], _int(r.get("dim")))
                per.setdefault(key, {}).setdefault(_int(r.get("n")), []).append(float(r[col]))
        total = 0.0
        same = scaled = unknown = 0
        for c in todo:
            by_n = per.get((c.scene, c.dim), {})
            if c.n in by_n:
                total += float(np.mean(by_n[c.n]))
                same += 1
            elif c.n is not None and any(n is not None for n in by_n):
                n_ref = min((n for n in by_n if n is not None),
                            key=lambda n: abs(np.log(n / c.n)))
                total += float(np.mean(by_n[n_ref])) * (c.n / n_ref) ** ((c.dim or 1) + 1)
                scaled += 1
            else:
                unknown += 1
        if same + scaled:
            out.append(f"{total / max(1, workers) / 60:.1f} min by {col} ({same} from timed "
                       f"runs at the same n, {scaled} scaled from another n)")
    if not out:
        return f"{len(todo)} cases to run (no timings yet to project from)"
    tail = (f"; {unknown} cases of problems with no timed run are not in these figures"
            if unknown else "")
    return f"{len(todo)} cases to run with {workers} workers: about " + ", ".join(out) + tail


DESCRIPTION = ("accuracy-vs-cost study over scenes, viscosity models, switches, kernels "
               "and resolutions")


def add_arguments(ap: argparse.ArgumentParser) -> None:
    """The study's options, on `ap` (its own parser or the `taichi-sph study` sub-parser)."""
    ap.add_argument("--quick", action="store_true",
                    help="Sod 1D, n = 50, 100, 200, mg83 / m97 / cd10, cubic (about 1 min)")
    ap.add_argument("--plan", default=None, metavar="NAME", choices=tuple(PLANS),
                    help=f"the named plan to run: {', '.join(PLANS)} (default: default); "
                         "production: Sod 1D to n = 3200, 2D to n = 128, Sedov 3D, f64 and "
                         "f32 (hours; docs/study.md)")
    ap.add_argument("--out", default=None,
                    help="output folder (default runs/study, runs/study_PLAN for another plan)")
    ap.add_argument("--workers", type=positive_int, default=None,
                    help=f"local worker processes (default: cores, {default_workers()})")
    ap.add_argument("--threads", type=positive_int, default=None,
                    help="CPU threads per case (default: cores // workers)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="run on this dask.distributed scheduler (e.g. tcp://host:8786)")
    ap.add_argument("--scenes", default=None, type=comma_list(),
                    help="comma list: only these scenes")
    ap.add_argument("--dim", type=int, default=None, help="dimension for every scene")
    ap.add_argument("--n", default=None, type=comma_list(int),
                    help="comma list of resolutions for every scene")
    ap.add_argument("--models", default=None, type=comma_list(),
                    help=f"comma list (default {','.join(MODELS)})")
    ap.add_argument("--balsara", default=None, type=comma_list(on_off),
                    help="comma list of on/off (default off,on)")
    ap.add_argument("--conductivity", default=None, type=comma_list(),
                    help=f"comma list (default {','.join(CONDUCTIVITIES)})")
    ap.add_argument("--kernels", default=None, type=comma_list(),
                    help=f"comma list (default {','.join(KERNELS)})")
    ap.add_argument("--precision", default=None, type=comma_list(precision),
                    help="comma list of f64 / f32 (default: the plan's; f64, and both in "
                         "the production plan)")
    ap.add_argument("--arch", default=None, type=comma_list(arch),
                    help="comma list of backends (default cpu)")
    ap.add_argument("--set", action="append", nargs="+", metavar="KEY=VALUE", type=key_value,
                    help="scene keyword or physics tunable for every case (repeatable)")
    ap.add_argument("--error-metric", default="L1_rho",
                    help="the error of the Pareto and convergence plots (default L1_rho)")
    ap.add_argument("--cost-metric", default="steps_time_s", choices=tuple(COST_LABELS),
                    help="the cost of the Pareto plots and the time-to-error table: "
                         "steps_time_s (default: the steps, JIT left out), wall_time_s (JIT "
                         "included), case_wall_s, case_cpu_s or steps")
    ap.add_argument("--retry-failed", action="store_true", help="run failed cases again")
    ap.add_argument("--list", action="store_true", help="list the cases, run nothing")
    ap.add_argument("--report-only", action="store_true",
                    help="rewrite study.md and the plots from study.csv, run nothing")
    ap.add_argument("--no-plots", action="store_true", help="Markdown only")


def study_main(argv=None) -> int:
    """`taichi-sph study ...` (see the package docstring)."""
    ap = argparse.ArgumentParser(prog="taichi-sph study", description=DESCRIPTION)
    add_arguments(ap)
    return run_from_args(ap.parse_args(argv))


def run_from_args(args) -> int:
    """Run what the parsed options ask for; the exit code."""
    out = Path(args.out or "runs/study")
    try:
        name = plan_name(args)
        out = Path(args.out or ("runs/study" if name == "default" else f"runs/study_{name}"))
        if args.report_only:
            md, pngs = write_report(out, error_metric=args.error_metric,
                                    plots=not args.no_plots, cost_metric=args.cost_metric)
            print(f"study: wrote {md} and {len(pngs)} plots")
            return 0
        explicit = bool(args.scenes)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", StudyWarning)
            cases = plan(sweeps_from_args(args), skip_missing=not explicit)
        for w in caught:
            if not issubclass(w.category, StudyWarning):
                warnings.showwarning(w.message, w.category, w.filename, w.lineno)
                continue
            print(f"taichi-sph study: warning: {w.message}", file=sys.stderr)
        workers = args.workers or default_workers()
        if args.list:
            for c in cases:
                form = pair_form_of(c.viscosity, c.extra) or "-"
                print(f"{c.key}  {c.problem:24s} n={c.n!s:6s} {c.variant:18s} {form:6s} "
                      f"{c.kernel:12s} {c.precision} {c.arch} {dict(c.extra) or ''}"
                      + ("  in-sample" if case_in_sample(c) else ""))
            print(f"{len(cases)} cases; {projection(cases, read_rows(out / 'study.csv'), workers)}")
            return 0
        t0 = time.perf_counter()
        res = run_study(cases, out, workers=args.workers, threads=args.threads,
                        scheduler=args.scheduler, retry_failed=args.retry_failed,
                        plots=not args.no_plots, error_metric=args.error_metric,
                        cost_metric=args.cost_metric)
        keys = {c.key for c in cases}
        failed = sum(r.get("status") != "ok" for r in res.rows if r["case_key"] in keys)
        print(f"study: {res.ran} cases run ({res.failed} failed), {res.skipped} already in "
              f"{res.csv}; {time.perf_counter() - t0:.0f} s; report {res.markdown}, "
              f"{len(res.plots)} plots in {out / 'plots'}"
              + (f"; {failed} failed rows (--retry-failed runs them again)" if failed else ""))
        return 0 if res.failed == 0 else 1
    except (ConfigError, StudyError) as err:
        print(f"taichi-sph study: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"taichi-sph study: interrupted; the rows in {out / 'study.csv'} are complete "
              f"(run the same command again to resume)", file=sys.stderr)
        return 130
