"""The command line: runs, outputs, and clear errors (exit 2, no traceback)."""
import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]


def cli(*args, timeout=300):
    return subprocess.run([sys.executable, "-m", "taichi_sph", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT)


def test_run_writes_snapshots_and_run_json(tmp_path):
    out = tmp_path / "sod"
    r = cli("run", "scenes/shock_tube_thesis.py", "--set", "n=100", "t_end=0.05",
            "--out", str(out), "--figure", "--no-progress")
    assert r.returncode == 0, r.stderr
    assert "shock_tube_thesis: N=" in r.stdout and "L1_rho=" in r.stdout
    rec = json.loads((out / "run.json").read_text())
    for key in ("scene", "physics", "params", "code", "arch", "precision", "steps",
                "wall_time_s", "phase_time_s", "conservation", "metrics", "energy_series"):
        assert key in rec, key
    assert rec["params"]["n"] == 100
    assert set(rec["metrics"]) >= {"L1_rho", "L1_v", "L1_P", "L1_u"}
    snaps = sorted(out.glob("snapshot_*.hdf5"))
    assert len(snaps) >= 2
    assert (out / "shock_tube_thesis_profile.png").stat().st_size > 10_000
    with h5py.File(snaps[-1], "r") as f:
        hdr = f["Header"].attrs
        assert hdr["Dimension"][0] == 1
        assert abs(hdr["Time"][0] - 0.05) < 1e-12
        n = int(hdr["NumPart_ThisFile"][0])
        assert f["PartType0/Coordinates"].shape == (n, 3)
        for name in ("Velocities", "Masses", "ParticleIDs", "SmoothingLengths", "Densities",
                     "InternalEnergies", "Pressures", "ViscousHeatingRates", "ViscousHeat"):
            assert f[f"PartType0/{name}"].shape[0] == n, name
        x = f["PartType0/Coordinates"][:]
        assert np.all(x[:, 0] >= 0) and np.all(x[:, 0] <= hdr["BoxSize"][0])
        assert f["HydroScheme"].attrs["viscosity"] in (b"mg83", "mg83")


@pytest.mark.parametrize("args,needle", [
    (["run", "nosuchscene"], "unknown scene 'nosuchscene'; valid scenes: "),
    (["run", "sod", "--set", "nn=3"], "unknown parameter(s) nn"),
    (["run", "sod", "--set", "n=abc"], "n expects an integer, got 'abc'"),
    (["run", "sod", "--set", "t_end=-1"], "t_end=-1.0 is below its valid range"),
    (["run", "sod", "--set", "viscosity=foo"], "unknown viscosity 'foo'; valid models: none, mg83"),
    (["run", "sod", "--set", "alpha=-1"], "alpha=-1.0 is below its valid range"),
    (["run", "sod", "--set", "gamma=1"], "gamma=1.0 is below its valid range"),
    (["run", "sod", "--set", "kernel=cubik"], "unknown kernel 'cubik'"),
    (["run", "sod", "--set", "dim=4"], "dim=4 is not valid; choose one of: 1, 2, 3"),
    (["run", "sod", "--arch", "tpu"], "unknown arch 'tpu'"),
    (["run", "sod", "--resume", "/nonexistent/dir"], "/nonexistent/dir: nothing to resume"),
])
def test_bad_input_is_a_clear_error(args, needle):
    r = cli(*args)
    assert r.returncode == 2, (r.stdout, r.stderr)
    assert needle in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_scenes_and_viscosities_listings():
    r = cli("scenes")
    assert r.returncode == 0
    assert "sod" in r.stdout and "shock_tube_thesis" in r.stdout and "t_end" in r.stdout
    r = cli("viscosities")
    assert r.returncode == 0
    assert "mg83" in r.stdout and "alpha" in r.stdout and "price08" in r.stdout


def test_scenes_listing_names_the_registered_choices():
    from taichi_sph.conduction import CONDUCTIVITIES
    from taichi_sph.kernel_table import KERNELS
    from taichi_sph.viscosity import VISCOSITIES
    r = cli("scenes")
    assert r.returncode == 0, r.stderr
    line = next(ln for ln in r.stdout.splitlines() if ln.split()[:2] == ["viscosity", "default"])
    assert "one of " + ", ".join(VISCOSITIES) in line
    line = next(ln for ln in r.stdout.splitlines() if ln.split()[:2] == ["kernel", "default"])
    assert "one of " + ", ".join(KERNELS) in line
    r = cli("viscosities")
    line = next(ln for ln in r.stdout.splitlines() if ln.split()[:2] == ["conductivity", "default"])
    assert "one of " + ", ".join(CONDUCTIVITIES) in line


NO_TAICHI = """
import sys
from taichi_sph.cli import main
try:
    rc = main({argv!r})
except SystemExit as e:
    rc = e.code
loaded = sorted(m for m in sys.modules if m == "taichi" or m.startswith("taichi."))
print("RC", rc, "LOADED", loaded)
"""


@pytest.mark.parametrize("argv", [
    ["--help"], ["run", "--help"], ["scenes"], ["viscosities"],
    ["run", "sod", "--arch", "tpu"], ["run", "sod", "--set", "n"],
    ["view", "sod", "--size", "12"], ["nosuchcommand"], ["study", "--help"], ["bench", "--help"],
    ["study", "--balsara", "maybe"],
])
def test_listings_help_and_argument_errors_do_not_start_taichi(argv):
    r = subprocess.run([sys.executable, "-c", NO_TAICHI.format(argv=argv)],
                       capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert "LOADED []" in r.stdout, r.stdout + r.stderr
    assert "[Taichi]" not in r.stdout + r.stderr
    rc = int(r.stdout.split("RC ")[1].split()[0])
    assert rc == (0 if argv in (["--help"], ["run", "--help"], ["scenes"], ["viscosities"],
                                ["study", "--help"], ["bench", "--help"])
                  else 2), r.stderr


@pytest.mark.parametrize("args,needle", [
    (["run", "sod", "--precision", "f16"], "unknown precision 'f16'; choose f32 or f64"),
    (["run", "sod", "--set", "n"], "--set expects KEY=VALUE, got 'n'"),
    (["view", "sod", "--size", "960by540"], "expects WIDTHxHEIGHT"),
])
def test_argument_type_errors_name_what_is_accepted(args, needle):
    r = cli(*args)
    assert r.returncode == 2 and needle in r.stderr, r.stderr
    assert "Traceback" not in r.stderr


def test_version_comes_from_the_package_metadata():
    from importlib.metadata import version
    import taichi_sph
    assert taichi_sph.__version__ == version("taichi_sph")
    r = cli("--version")
    assert r.returncode == 0 and r.stdout.strip() == f"taichi-sph {version('taichi_sph')}"


def test_a_source_tree_without_an_install_reads_the_version_of_its_pyproject():
    # tools/gpu_check.sh runs the tree from PYTHONPATH, where no metadata is installed
    from importlib.metadata import version
    from taichi_sph import version as v
    assert v._from_source_tree() == version("taichi_sph")
