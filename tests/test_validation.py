"""Bad input gets a clear error (exit code 2, no traceback); the memory estimate is exact."""
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from taichi_sph import cli, io
from taichi_sph.config import ConfigError
from taichi_sph.engine import Simulation
from taichi_sph.memory import available_bytes, bytes_per_particle, check_fits
from taichi_sph.scene import build_scene

ROOT = Path(__file__).resolve().parents[1]


# every case fails before the Taichi runtime starts: (arguments, words the message must hold)
BAD_RUNS = [
    (["run", "nosuch"], ["unknown scene", "sod", "noh"]),
    (["run", "sod", "--set", "foo=1"], ["unknown parameter", "foo", "valid", "cfl"]),
    (["run", "sod", "--set", "viscosity=bogus"], ["unknown viscosity", "mg83", "cd10"]),
    (["run", "sod", "--set", "viscosity=cd10", "alpha=1"], ["unknown parameter", "alpha_max"]),
    (["run", "sod", "--set", "conductivity=foo"], ["conductivity", "price08"]),
    (["run", "sod", "--set", "kernel=foo"], ["unknown kernel", "wendland_c4"]),
    (["run", "sod", "--set", "gamma=1"], ["gamma", "must be above 1", "(1, 10]"]),
    (["run", "sod", "--set", "gamma=0.7"], ["gamma", "below", "(1, 10]"]),
    (["run", "sod", "--set", "alpha=-1"], ["alpha", "below", "[0, 10]"]),
    (["run", "sod", "--set", "beta=-0.5"], ["beta", "below"]),
    (["run", "sod", "--set", "cfl=-0.1"], ["cfl", "below"]),
    (["run", "sod", "--set", "cfl=inf"], ["cfl", "finite"]),
    (["run", "sod", "--set", "t_end=0"], ["t_end", "below"]),
    (["run", "sedov", "--set", "t_end=-1"], ["t_end", "below"]),
    (["run", "sod", "--set", "n=abc"], ["n expects an integer", "'abc'"]),
    (["run", "sod", "--set", "n=1.5"], ["n expects an integer"]),
    (["run", "sod", "--set", "balsara=maybe"], ["balsara expects true or false"]),
    (["run", "sod", "--set", "gamma=fast"], ["gamma expects a number"]),
    (["run", "sod", "--set", "novalue"], ["KEY=VALUE"]),
    (["run", "kelvin_helmholtz", "--set", "dim=1"], ["do not fit together", "dim=2"]),
    (["run", "colliding_flows", "--set", "dim=1", "geometry=clouds"], ["clouds", "dim 2 or 3"]),
    (["run", "sod", "--set", "viscosity=none", "balsara=true"],
     ["do not fit together", "balsara=false", "cd10"]),
    (["run", "sod", "--set", "eos=isothermal", "conductivity=price08"],
     ["do not fit together", "eos=ideal"]),
    (["run", "sod", "--set", "viscosity=mm97", "alpha_min=2", "alpha_max=1"],
     ["alpha_min", "must not exceed"]),
    (["run", "sod", "--precision", "f16"], ["precision", "f32 or f64"]),
    (["run", "sod", "--arch", "tpu"], ["unknown arch", "cpu", "cuda"]),
    (["run", "sod", "--threads", "-2"], ["--threads", "whole number >= 1"]),
    (["run", "sod", "--threads", "0"], ["--threads", "whole number >= 1"]),
]


@pytest.mark.parametrize("argv,words", BAD_RUNS, ids=lambda v: " ".join(v[1:]) if
                         isinstance(v, list) and v and v[0] == "run" else None)
def test_bad_run_input_is_a_clear_error(capsys, tmp_path, argv, words):
    assert cli.main(argv + ["--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("taichi-sph: error:") and "Traceback" not in err
    for w in words:
        assert w in err, (w, err)


# the benchmark's options: refused before any worker process starts
BAD_BENCH = [
    (["--dims", "4"], ["--dims", "unknown dimension '4'", "1, 2, 3"]),
    (["--sizes", "1e3,abc"], ["--sizes", "'abc' is not a particle number"]),
    (["--gpu-sizes", "0"], ["--gpu-sizes", "'0' is not a particle number"]),
    (["--archs", "cpu,tpu"], ["--archs", "unknown arch 'tpu'", "cuda"]),
    (["--precisions", "f16"], ["--precisions", "unknown precision 'f16'", "f32 or f64"]),
    (["--steps", "0"], ["--steps", "whole number >= 1"]),
    (["--repeats", "two"], ["--repeats", "whole number >= 1"]),
    (["--loops", "threads"], ["--loops", "unknown loop mode", "serial, parallel"]),
    (["--set", "alpha"], ["--set", "KEY=VALUE", "'alpha'"]),
    (["--dims", "1", "--viscosity", "bogus"], ["unknown viscosity 'bogus'", "mg83"]),
    (["--dims", "1", "--set", "foo=1"], ["unknown parameter", "foo", "valid"]),
]


BAD_STUDY = [
    (["--workers", "0"], ["--workers", "whole number >= 1"]),
    (["--threads", "-1"], ["--threads", "whole number >= 1"]),
    (["--cost-metric", "fast"], ["--cost-metric", "steps_time_s", "case_cpu_s"]),
]


@pytest.mark.parametrize("argv,words", [(["bench", *a], w) for a, w in BAD_BENCH]
                         + [(["study", *a, "--list"], w) for a, w in BAD_STUDY],
                         ids=lambda v: " ".join(v) if isinstance(v, list) and v
                         and v[0] in ("bench", "study") else None)
def test_bad_bench_and_study_options_are_a_clear_error(capsys, tmp_path, argv, words):
    if argv[0] == "study":
        argv = argv + ["--out", str(tmp_path / "study")]
    with pytest.raises(SystemExit) as exit_info:
        code = cli.main(argv)
        raise SystemExit(code)
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "error:" in err, err
    for w in words:
        assert w in err, (w, err)


def _snapshot_dirs(tmp_path):
    (tmp_path / "missing").mkdir()
    (tmp_path / "garbage").mkdir()
    (tmp_path / "garbage" / "snapshot_0000.hdf5").write_bytes(b"not an HDF5 file\n" * 40)
    (tmp_path / "foreign").mkdir()
    with h5py.File(tmp_path / "foreign" / "snapshot_0000.hdf5", "w") as f:
        f["data"] = np.arange(4)
    # SWIFT layout, but without the run state a restart needs
    (tmp_path / "swift").mkdir()
    n = 8
    snap = io.Snapshot(time=0.0, dim=1, box_size=np.array([1.0]), periodic=(True,),
                       fields={"Coordinates": (np.arange(n)[:, None] + 0.5) / n,
                               "Velocities": np.zeros((n, 1)), "Masses": np.full(n, 1 / n),
                               "InternalEnergies": np.ones(n), "SmoothingLengths":
                               np.full(n, 0.15), "Densities": np.ones(n),
                               "ParticleIDs": np.arange(n)})
    io.write_snapshot(tmp_path / "swift" / "snapshot_0000.hdf5", snap)
    return {"missing": "nothing to resume", "garbage": "not a readable HDF5 file",
            "foreign": "not a SWIFT-layout snapshot", "swift": "cannot resume from this file"}


def test_resume_from_missing_corrupt_or_foreign_files_is_a_clear_error(capsys, tmp_path):
    for sub, words in _snapshot_dirs(tmp_path).items():
        assert cli.main(["run", "--resume", str(tmp_path / sub)]) == 2, sub
        err = capsys.readouterr().err
        assert words in err and str(tmp_path / sub) in err and "Traceback" not in err, err
    assert cli.main(["run", "--resume", str(tmp_path / "nowhere")]) == 2
    assert "nothing to resume" in capsys.readouterr().err


# ---- memory ----

MEMORY_CASES = [
    ("sod", dict(n=40, dim=3, rows=4, viscosity="cd10", conductivity="price08")),
    ("sod", dict(n=100, viscosity="mm97", balsara=True)),
    ("sod", dict(n=100, viscosity="cd10", form="fd")),
    ("sod", dict(n=100, viscosity="recon_cd")),
    ("sedov", dict(n=8, dim=2, viscosity="rosswog15")),
    ("noh", dict(n=8, dim=2, viscosity="none", h_mode="fixed")),
    ("kelvin_helmholtz", dict(n=16, viscosity="m97")),
]


@pytest.mark.parametrize("name,overrides", MEMORY_CASES)
def test_memory_estimate_matches_what_a_run_allocates(ti_cpu32, name, overrides):
    sc = build_scene(name, overrides)
    for guard in (True, False) if name == "sod" and "dim" in overrides else (True,):
        est = bytes_per_particle(sc.physics, "f32", has_frozen=sc.particles.frozen is not None
                                 and bool(np.any(sc.particles.frozen)), guard=guard,
                                 n=sc.particles.n)
        with Simulation(sc.physics, sc.particles, sc.box, guard=guard) as sim:
            assert sim.state.nbytes() / sim.state.n == pytest.approx(est, rel=1e-12)


def test_full_3d_physics_fits_the_memory_budget():
    """The design's budget: a 3D f32 run with adaptive h, cd10 and conductivity needs at
    most 400 bytes per particle with the guard's last good copy (1e7 particles in 4 GiB);
    a frozen-particle flag adds one int32 (no step writes it: not copied).  The copy holds
    x, v, a (3 x 12 B), u, du/dt, h, the previous step's h, rho, P, the AV heat and its
    rate, cd10's alpha, (div v)^(n-1) and m sgn((div v)^(n-1)) (11 x 4 B) and the guard's
    int32 flags.  The estimate itself is checked
    against what a run allocates by test_memory_estimate_matches_what_a_run_allocates."""
    sc = build_scene("sod", dict(n=16, dim=3, rows=2, viscosity="cd10",
                                 conductivity="price08"))
    full = bytes_per_particle(sc.physics, "f32", has_frozen=False, guard=True)
    assert full <= 400
    assert bytes_per_particle(sc.physics, "f32", has_frozen=True, guard=True) == full + 4
    bare = bytes_per_particle(sc.physics, "f32", has_frozen=False, guard=False)
    assert full - bare == 3 * 12 + 11 * 4 + 4
    assert bytes_per_particle(sc.physics, "f64", has_frozen=False, guard=True) > full


def test_check_fits_refuses_before_allocating_with_the_numbers():
    sc = build_scene("sod", dict(n=16, dim=3, rows=2))
    assert check_fits(sc.physics, 1000, "f64", available=10**9) > 0
    with pytest.raises(ConfigError) as info:
        check_fits(sc.physics, 10**9, "f64", available=8 * 2**30)
    msg = str(info.value)
    assert "1,000,000,000 particles" in msg and "8 GiB is available" in msg
    assert "f32" in msg and "bytes per particle" in msg


def test_memory_limit_from_environment(monkeypatch):
    monkeypatch.setenv("TAICHI_SPH_MEMORY_LIMIT", "3M")
    assert available_bytes() == 3 * 2**20
    monkeypatch.setenv("TAICHI_SPH_MEMORY_LIMIT", "lots")
    with pytest.raises(ConfigError, match="TAICHI_SPH_MEMORY_LIMIT"):
        available_bytes()


def test_too_many_particles_via_the_cli_exit_2_without_traceback(tmp_path):
    env = {**os.environ, "TAICHI_SPH_MEMORY_LIMIT": "1M"}
    r = subprocess.run([sys.executable, "-m", "taichi_sph", "run", "sod", "--set", "n=20000",
                        "--out", str(tmp_path / "o"), "--no-progress"], cwd=ROOT, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    assert "particles need about" in r.stderr and "Traceback" not in r.stderr
    assert not list((tmp_path / "o").glob("*.hdf5"))        # nothing was written


def test_initial_arrays_beyond_memory_are_a_clear_error():
    from taichi_sph.scene import scene

    @scene()
    def huge(n: int = 10):
        np.empty((n, 10**5, 10**5))          # 8e13 bytes: beyond any machine

    with pytest.raises(ConfigError, match="needs more memory for its initial particles"):
        build_scene(huge, {"n": 10**4})
