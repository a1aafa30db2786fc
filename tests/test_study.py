"""The accuracy-vs-cost study (`taichi_sph.study`): the CSV, resume, the report, dask.

One small study runs once per module (Sod 1D, n = 50, 100, 200, mg83, t_end = 0.1, and
n = 50 in f32, two worker processes); the other tests read it, copy it, or re-run single
cases.
"""
import csv
import json
import math
import shutil

import numpy as np
import pytest

from taichi_sph import __version__, study
from taichi_sph.config import ConfigError
from taichi_sph.metrics import convergence_order

T_END = 0.1
NS = (50, 100, 200)


def sod_cases():
    return [study.Case("sod", n=n, dim=1, viscosity="mg83", extra={"t_end": T_END}) for n in NS]


def precision_cases():
    """The tiny plan with precision as its variable: Sod n = 50 in f64 and f32."""
    return study.plan([study.Sweep("sod", ns=(NS[0],), dim=1, models=("mg83",),
                                   balsara=(False,), conductivity=("none",),
                                   precisions=("f64", "f32"), extra=(("t_end", T_END),))])


def study_cases():
    return list(dict.fromkeys(sod_cases() + precision_cases()))


@pytest.fixture(scope="module")
def sod_study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study")
    res = study.run_study(study_cases(), out, workers=2, threads=1, progress=False)
    return res


def f64_rows(res):
    return [r for r in res.rows if r["precision"] == "f64"]


def _csv_lines(path):
    return path.read_text().splitlines()


def test_csv_has_every_column_and_finite_metrics(sod_study):
    with sod_study.csv.open(newline="") as f:
        reader = csv.DictReader(f)
        assert reader.fieldnames == list(study.COLUMNS)
        raw = list(reader)
    keys = {c.key: c for c in study_cases()}
    assert len(raw) == len(keys) and sod_study.ran == len(keys) and sod_study.failed == 0
    for r in sod_study.rows:
        case = keys[r["case_key"]]
        assert (r["scene"], r["n"], r["viscosity"], r["kernel"]) == ("sod", case.n, "mg83", "cubic")
        assert r["precision"] == case.precision
        assert r["status"] == "ok" and r["error"] is None
        assert r["pair_form"] == "mu" and r["in_sample"] is False
        assert r["backend"] == "cpu" and r["code_version"] == __version__ and r["machine"]
        assert r["steps"] > 0 and r["wall_time_s"] > 0 and r["particle_steps_per_s"] > 0
        # the cost without the JIT, and the JIT apart
        assert r["compile_s"] > 0 and r["step_mean_s"] > 0
        assert r["steps_time_s"] == pytest.approx(r["step_mean_s"] * r["steps"])
        assert r["step_rate"] == pytest.approx(r["n_particles"] / r["step_mean_s"])
        assert r["t_end"] == pytest.approx(T_END)
        for phase in study.PHASES:
            assert r[f"time_{phase}_s"] >= 0.0
        for key in ("L1_rho", "L1_v", "L1_P", "L1_u", "contact_u_blip"):
            assert r[key] is not None, key
        present = [k for k in study.KNOWN_METRICS if r.get(k) is not None]
        assert all(math.isfinite(r[k]) for k in present), {k: r[k] for k in present}
        assert r["mass_rel"] < 1e-12 and abs(r["energy_rel"]) < 1e-2
    # rows are sorted by case key once the study is complete
    assert [r["case_key"] for r in raw] == sorted(keys)


def test_sod_error_falls_with_resolution(sod_study):
    by_n = {r["n"]: r["L1_rho"] for r in f64_rows(sod_study)}
    errs = [by_n[n] for n in NS]
    assert errs[0] > errs[1] > errs[2]
    assert convergence_order(NS, errs) > 0.5


def test_second_run_skips_every_case_and_adds_no_rows(sod_study, monkeypatch):
    def boom(*a, **k):
        raise AssertionError("nothing should run")
    monkeypatch.setattr(study.driver, "_run_local", boom)
    monkeypatch.setattr(study.driver, "_run_dask", boom)
    before = _csv_lines(sod_study.csv)
    res = study.run_study(sod_cases(), sod_study.out_dir, progress=False, report=False)
    assert res.ran == 0 and res.skipped == len(NS)
    assert _csv_lines(sod_study.csv) == before


def test_interrupted_study_resumes_with_the_missing_case(sod_study, tmp_path, monkeypatch):
    """A CSV cut mid-row (a killed study) is repaired, and only the missing case runs."""
    lines = _csv_lines(sod_study.csv)
    dropped = lines[-1].split(",")[0]
    (tmp_path / "study.csv").write_text("\n".join(lines[:-1]) + "\n" + lines[-1][:40])
    old = {r["case_key"]: r for r in sod_study.rows}
    ran = []

    def fake_local(cases, workers, threads, on_result):      # replays the old row
        for c in cases:
            ran.append(c.key)
            on_result({k: ("" if v is None else v) for k, v in old[c.key].items()}, None)
    monkeypatch.setattr(study.driver, "_run_local", fake_local)
    res = study.run_study(study_cases(), tmp_path, progress=False, report=False)
    assert ran == [dropped] and res.ran == 1 and res.skipped == len(study_cases()) - 1
    assert _csv_lines(tmp_path / "study.csv") == lines


def test_markdown_and_plots(sod_study):
    import matplotlib.image as mpimg
    text = sod_study.markdown.read_text()
    keys = sorted(c.key for c in study_cases())
    table_keys = [ln.split("|")[1].strip() for ln in text.splitlines()
                  if ln.startswith("| ") and ln.split("|")[1].strip() in keys]
    assert table_keys == keys                                   # sorted by case key
    assert "Convergence of L1_rho" in text and "Pareto" in text
    assert "Time to reach a given error (steps_time_s)" in text
    assert "| mg83 (mu) cubic |" in text           # the f64 series, its pair form stated
    names = {p.name for p in sod_study.plots}
    assert {"pareto_sod_1D.png", "convergence_sod_1D.png", "model_bars.png"} <= names
    for p in sod_study.plots:
        assert p.stat().st_size > 10_000
        img = mpimg.imread(p)
        assert img.std() > 0.02, p                              # not a blank canvas


def test_dask_gives_the_same_rows(sod_study, tmp_path):
    distributed = pytest.importorskip("distributed")
    case = sod_cases()[0]
    with distributed.LocalCluster(processes=True, n_workers=1, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        res = study.run_study([case], tmp_path, scheduler=cluster.scheduler_address,
                              threads=1, progress=False, plots=False)
    assert res.ran == 1 and res.failed == 0
    (row,) = res.rows
    local = {r["case_key"]: r for r in sod_study.rows}[case.key]
    assert case.precision == "f64"
    skip = set(study.TIMING_COLUMNS)
    assert {k: v for k, v in row.items() if k not in skip} == \
        {k: v for k, v in local.items() if k not in skip}


def test_failed_case_is_a_row():
    row, record = study.run_case_subprocess(
        study.Case("no_such_scene", n=50).params(), threads=1)
    assert record is None and row["status"] == "failed"
    assert "no_such_scene" in row["error"]


def test_cli_lists_and_resumes(sod_study, tmp_path, capsys):
    shutil.copy(sod_study.csv, tmp_path / "study.csv")
    args = ["--scenes", "sod", "--dim", "1", "--n", "50", "--models", "mg83", "--kernels",
            "cubic", "--balsara", "off", "--conductivity", "none", "--set", "t_end=0.1",
            "--out", str(tmp_path), "--no-plots"]
    assert study.study_main(args + ["--list"]) == 0
    out = capsys.readouterr().out
    assert sod_cases()[0].key in out and "1 cases; all cases done" in out
    assert study.study_main(args) == 0
    assert "0 cases run" in capsys.readouterr().out
    assert study.study_main(["--scenes", "no_such_scene", "--out", str(tmp_path)]) == 2


def test_missing_scene_is_skipped_with_a_warning():
    sweeps = [study.Sweep("no_such_scene_xyz", ns=(50,)),
              study.Sweep("sod", ns=(50,), dim=1, models=("mg83",), balsara=(False,),
                          conductivity=("none",))]
    with pytest.warns(study.StudyWarning, match="no_such_scene_xyz"):
        cases = study.plan(sweeps, skip_missing=True)
    assert [c.scene for c in cases] == ["sod"]
    with pytest.raises(ConfigError):
        study.plan(sweeps)


def test_bad_value_fails_before_anything_runs():
    with pytest.raises(ConfigError, match="n"):
        study.plan([study.Sweep("sod", ns=(3,), dim=1, models=("mg83",))])
    with pytest.raises(ConfigError):
        study.plan([study.Sweep("sod", ns=(50,), dim=1, models=("no_such_model",))])


def test_default_and_quick_studies_cover_the_grid():
    cases = study.plan(study.default_sweeps(), skip_missing=True, validate=False)
    sod = [c for c in cases if c.scene == "sod"]
    assert sorted({c.n for c in sod}) == [50, 100, 200, 400]
    assert {c.viscosity for c in sod} == set(study.MODELS)
    assert {c.kernel for c in sod} == set(study.KERNELS)
    assert {(c.balsara, c.conductivity) for c in sod if c.viscosity == "mg83"} == \
        {(False, "none"), (True, "none"), (False, "price08"), (True, "price08")}
    assert all(not c.balsara and c.conductivity == "none" for c in cases
               if c.viscosity == "none")
    scenes = {c.scene for c in cases}           # a scene not there is skipped
    assert {c.scene for c in cases if c.viscosity == "none"} == \
        {"sod", "shock_tube_thesis", "sedov", "colliding_flows"} & scenes
    assert len({c.key for c in cases}) == len(cases)
    quick = study.plan(study.quick_sweeps(), validate=False)
    assert len(quick) <= 9 and {c.scene for c in quick} == {"sod"}


def test_case_key_is_stable_and_canonical():
    a = study.Case("sod", n=50, dim=1, extra={"t_end": "0.1", "mach": "10"})
    b = study.Case("sod", n=50, dim=1, extra=(("mach", 10.0), ("t_end", 0.1)))
    assert a.key == b.key and a == b
    assert study.Case("sod", n=50, dim=1).key == "1a17ed36e99d"    # pinned: resume needs it
    assert study.Case.from_params(a.params()) == a
    assert study.Case("sod", n=50, viscosity="cd10", balsara=True,
                      conductivity="price08").variant == "cd10+B+C"


def test_pareto_front():
    cost = [1.0, 2.0, 3.0, 4.0, 2.5]
    err = [5.0, 3.0, 4.0, 1.0, 3.0]
    assert study.pareto_front(cost, err) == [0, 1, 3]
    assert np.all(np.diff([err[i] for i in study.pareto_front(cost, err)]) < 0)


def test_precision_is_a_study_variable(sod_study):
    """f32 and f64 of one case are two cases, each run in its own process at its own
    precision (run.json says so), agreeing on Sod to well within the scheme's error."""
    cases = precision_cases()
    assert sorted(c.precision for c in cases) == ["f32", "f64"]
    assert len({c.key for c in cases}) == 2
    rows = {r["case_key"]: r for r in sod_study.rows}
    by_prec = {}
    for c in cases:
        record = json.loads((sod_study.out_dir / "runs" / f"{c.key}.json").read_text())
        assert record["precision"] == c.precision
        by_prec[c.precision] = rows[c.key]
    f32, f64 = by_prec["f32"], by_prec["f64"]
    assert f32["n_particles"] == f64["n_particles"]
    assert f32["L1_rho"] == pytest.approx(f64["L1_rho"], rel=0.02)
    # f64 keeps the total mass to round-off; f32 only to its own epsilon
    assert f64["mass_rel"] < 1e-12 and f32["mass_rel"] < 1e-5


def test_time_to_error_reads_the_hand_computed_line():
    # two runs on err = 1e-2 / cost: 2e-3 at cost 5, 1e-3 at 10 (the dearest run)
    costs, errs = [1.0, 10.0], [1e-2, 1e-3]
    tte = study.time_to_error
    assert (tte(costs, errs, 2e-3).kind, tte(costs, errs, 2e-3).cost) == ("fit", pytest.approx(5.0))
    assert tte(costs, errs, 1e-3).cost == pytest.approx(10.0)
    beyond = tte(costs, errs, 5e-4)                 # cost 20: twice the dearest, still read
    assert beyond.kind == "beyond" and beyond.cost == pytest.approx(20.0)
    assert tte(costs, errs, 8e-4).cost == pytest.approx(12.5)
    assert tte(costs, errs, 4e-4).kind == "not reached"          # cost 25 > 2 x 10
    cheap = tte(costs, errs, 2e-2)                  # met below the cheapest run
    assert cheap.kind == "cheapest" and cheap.cost == 1.0
    # three runs off the line ln err = -ln(cost) / 2 by (+d, -2d, +d) at ln cost = 0, 2 ln 2,
    # 4 ln 2: residuals orthogonal to 1 and ln cost, so least squares gives that line
    d = 0.1
    costs = [1.0, 4.0, 16.0]
    errs = [math.exp(d), 0.5 * math.exp(-2 * d), 0.25 * math.exp(d)]
    a, b = study.fit_line(costs, errs)
    assert a == pytest.approx(0.0, abs=1e-12) and b == pytest.approx(-0.5)
    assert tte(costs, errs, 0.5).cost == pytest.approx(4.0)
    assert tte(costs, errs, 0.3).cost == pytest.approx((1 / 0.3) ** 2)
    # an error that does not fall with cost never reaches a target below it
    assert tte([1.0, 2.0], [1e-3, 2e-3], 5e-4).kind == "not reached"
    assert tte([1.0], [1e-3], 1e-3).kind == "too few"


def _row(key, scene, n, model, cost, err, precision="f64", dim=1, metric="L1_rho"):
    return {"case_key": key, "scene": scene, "dim": dim, "n": n, "viscosity": model,
            "variant": model, "balsara": False, "conductivity": "none", "kernel": "cubic",
            "precision": precision, "arch": "cpu", "extra": "{}", "status": "ok",
            "n_particles": n, "steps_time_s": cost, metric: err}


def test_time_to_error_table_per_model_and_precision():
    rows = [_row("a00000000001", "sod", 100, "mg83", 1.0, 4e-3),
            _row("a00000000002", "sod", 200, "mg83", 10.0, 4e-4),
            _row("a00000000003", "sod", 100, "mg83", 1.0, 4e-3, precision="f32"),
            _row("a00000000004", "sod", 200, "mg83", 2.0, 4e-3, precision="f32"),
            _row("a00000000005", "sedov", 32, "cd10", 1.0, -0.04, dim=2,
                 metric="shock_radius_peak_err"),
            _row("a00000000006", "sedov", 64, "cd10", 4.0, 0.01, dim=2,
                 metric="shock_radius_peak_err")]
    table = {(prob, metric): {label: reaches for label, _, _, reaches in series}
             for prob, _, metric, _, series in study.time_to_error_table(rows)}
    sod = table[("sod 1D", "L1_rho")]
    assert [r.cost for r in sod["mg83 (mu) cubic"]] == [pytest.approx(2.0), pytest.approx(4.0)]
    assert [r.kind for r in sod["mg83 (mu) cubic f32"]] == ["not reached"] * 2
    # |R/R_exact - 1|: 0.04 -> 0.01 from cost 1 to 4 reaches 1 % at the dearest run
    (sedov,) = table[("sedov 2D", "shock_radius_peak_err")]["cd10 (signal) cubic"]
    assert sedov.cost == pytest.approx(4.0)
    text = study.markdown(rows)
    assert "| mg83 (mu) cubic f32 | no | 2 |" in text and "not reached" in text


def test_in_sample_rows_come_from_the_tuning_set():
    from taichi_sph.viscosity import VISCOSITIES
    info = VISCOSITIES.info("recon_cd")
    assert {"scene": "sod", "dim": 1, "n": 200} in info.tuning_set
    assert VISCOSITIES.info("mg83").tuning_set == ()
    inside = study.Case("sod", n=200, dim=1, viscosity="recon_cd", kernel="wendland_c2")
    assert study.case_in_sample(inside)
    assert study.case_in_sample(study.Case("sod", n=200, viscosity="recon_cd"))   # dim 1 default
    assert study.case_in_sample(study.Case("shock_tube_thesis", n=100, dim=1,
                                           viscosity="recon_cd", balsara=True))
    for out in (study.Case("sod", n=400, dim=1, viscosity="recon_cd"),
                study.Case("sod", n=200, dim=2, viscosity="recon_cd"),
                study.Case("sod", n=200, dim=1, viscosity="mg83"),
                study.Case("noh", n=200, dim=1, viscosity="recon_cd")):
        assert not study.case_in_sample(out), out
    assert study.pair_form_of("recon_cd") == "mu" and study.pair_form_of("cd10") == "signal"
    assert study.pair_form_of("cd10", {"pair_form": "mu"}) == "mu"
    assert study.pair_form_of("none") == ""
    rows = [_row("b00000000001", "sod", 200, "recon_cd", 1.0, 2e-3),
            _row("b00000000002", "sod", 400, "recon_cd", 2.0, 1e-3)]
    text = study.markdown(rows)
    assert "| sod 1D | recon_cd (mu) cubic | in-sample (n = 200) | 200, 400 |" in text
    run_lines = [ln for ln in text.splitlines() if ln.startswith("| b0000000000")]
    assert [("| yes |" in ln) for ln in run_lines] == [True, False]


def test_a_new_model_declares_its_own_tuning_set(tmp_path):
    """The declaration is read from the model's source, as its other attributes are."""
    from taichi_sph.registry import Registry
    (tmp_path / "tuned_x.py").write_text(
        "class X:\n    name = 'tuned_x'\n"
        "    tuning_set = ({'scene': 'noh', 'dim': 2, 'n': 20},)\n"
        "MODEL = X\n")
    reg = Registry("viscosity", "no_such_package", [str(tmp_path)])
    assert reg.info("tuned_x").tuning_set == ({"scene": "noh", "dim": 2, "n": 20},)


def test_production_plan_reaches_production_sizes():
    cases = study.plan(study.named_plan("production"), skip_missing=True, validate=False)
    def ns(scene, dim):
        return sorted({c.n for c in cases if c.scene == scene and c.dim == dim})
    assert max(ns("sod", 1)) == 3200
    for scene in ("sedov", "noh", "colliding_flows"):
        assert max(ns(scene, 2)) == 128, scene
    assert len({c.scene for c in cases if c.dim == 3}) == 1 and len(ns("sedov", 3)) >= 3
    assert {c.precision for c in cases} == {"f32", "f64"}
    assert {c.viscosity for c in cases if c.scene == "sod"} == set(study.MODELS)
    # the default study stays as it was: f64 only, Sod to n = 400
    default = study.plan(study.named_plan("default"), skip_missing=True, validate=False)
    assert {c.precision for c in default} == {"f64"}
    assert max(c.n for c in default if c.scene == "sod") == 400
    with pytest.raises(ConfigError, match="production"):
        study.named_plan("nope")


def test_cli_names_the_plan(capsys):
    assert study.study_main(["--plan", "quick", "--list", "--out", "/nonexistent/x"]) == 0
    assert "9 cases" in capsys.readouterr().out
    assert study.study_main(["--quick", "--plan", "production", "--list"]) == 2
    assert "two plans" in capsys.readouterr().err


def test_projection_scales_from_timed_runs_and_counts_the_rest():
    from taichi_sph.study.cli import projection
    todo = [study.Case("sod", n=100, dim=1), study.Case("sod", n=200, dim=1),
            study.Case("sedov", n=32, dim=2)]
    timed = study.Case("sod", n=100, dim=1, viscosity="m97")
    rows = [{"case_key": timed.key, "status": "ok", "scene": "sod", "dim": 1, "n": 100,
             "case_wall_s": 60.0, "case_cpu_s": 30.0}]
    text = projection(todo, rows, workers=1)
    # sod n = 100: 60 s; sod n = 200: 60 s x 2^(1 + 1); sedov 2D: no timing, counted apart
    assert "5.0 min by case_wall_s (1 from timed runs at the same n, 1 scaled" in text
    assert "2.5 min by case_cpu_s" in text
    assert "1 cases of problems with no timed run" in text
    assert projection(todo[:1], rows + [{"case_key": todo[0].key, "status": "ok"}], 1) \
        == "all cases done"
