"""The throughput benchmark (taichi_sph.bench) runs, reports every engine phase and
positive rates; a backend that does not start is listed as skipped.  Speeds are
not judged here (DESIGN.md: speed is measured in benchmarks, never in tests)."""
import sys

import pytest

from taichi_sph import bench
from taichi_sph.timing import PHASES


def test_a_tiny_case_reports_every_phase_and_positive_throughput(ti_cpu):
    row = bench.bench_case(1, 150, steps=3, repeats=2)
    assert set(row["share"]) == set(PHASES)
    assert all(s >= 0.0 for s in row["share"].values())
    assert sum(row["share"].values()) <= 1.0 + 1e-9       # phases are parts of the wall time
    assert row["rate"] > 0 and row["pairs"] > row["rate"]
    assert row["steps"] == 3 and row["n"] > 100 and row["first_step_s"] > 0
    assert row["h_iterations"] >= 0 and row["bytes"] > 0
    # 1D lattice, cubic spline, eta = 1.2: 2 zeta eta = 4.8 neighbours in the support
    assert row["neighbours"] == pytest.approx(4.8)

    row.update(arch="cpu", precision="f64")
    text = bench.table([row], {"machine": bench.machine(), "viscosity": "mg83",
                               "version": "test"})
    header, _, line = text.splitlines()[2:5]
    for phase in PHASES:
        assert f"{phase} %" in header, phase
    cells = [c.strip() for c in line.strip("|").split("|")]
    assert cells[:3] == ["cpu", "f64", "1"]
    assert len(cells) == len(header.strip("|").split("|"))


@pytest.mark.skipif(sys.platform == "darwin", reason="macOS has the Metal backend")
def test_a_backend_that_does_not_start_is_listed_as_skipped(tmp_path, capsys):
    # metal: a backend this code knows, absent on a Linux machine
    out = tmp_path / "bench.md"
    assert bench.main(["--archs", "metal", "--precisions", "f32", "--dims", "1",
                       "--sizes", "100", "--out", str(out)]) == 0
    text = out.read_text()
    assert "Skipped metal f32" in text
    assert "| backend | precision | dim |" in text


def test_an_unknown_backend_is_refused_with_the_choices(capsys):
    with pytest.raises(SystemExit):
        bench.main(["--archs", "nosuch"])
    err = capsys.readouterr().err
    assert "unknown arch 'nosuch'" in err and "cpu, cuda, vulkan" in err


def test_an_unknown_loop_mode_is_refused_with_the_choices(capsys):
    with pytest.raises(SystemExit):
        bench.main(["--loops", "auto,fast"])
    err = capsys.readouterr().err
    assert "unknown loop mode 'fast'" in err and "auto, serial, parallel" in err


def test_a_case_runs_with_the_loop_mode_asked_for(ti_cpu):
    row = bench.bench_case(1, 150, steps=2, repeats=1, serial=False)
    assert row["loops"] == "parallel"
    assert bench.bench_case(1, 150, steps=2, repeats=1)["loops"] == "serial"
