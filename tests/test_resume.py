"""Crash safety: resume continues bit-for-bit; runs are deterministic; SIGKILL loses nothing."""
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from conftest import run_scene
from taichi_sph import io

ROOT = Path(__file__).resolve().parents[1]


def final_fields(out):
    snap = io.read_snapshot(io.list_snapshots(out)[-1])
    return snap.time, snap.fields


def assert_same(a, b):
    ta, fa = a
    tb, fb = b
    assert ta == tb
    assert set(fa) == set(fb)
    for key in fa:
        assert np.array_equal(fa[key], fb[key]), key


def test_resume_is_bitwise_and_runs_are_deterministic(ti_cpu, tmp_path):
    kw = dict(n=100, t_end=0.1, viscosity="mm97")
    run_scene("sod", tmp_path / "a", **kw)
    run_scene("sod", tmp_path / "b", **kw)
    assert_same(final_fields(tmp_path / "a"), final_fields(tmp_path / "b"))    # determinism
    c = resume_from_the_third_snapshot(tmp_path / "a", tmp_path / "c", kw)
    assert_same(final_fields(tmp_path / "a"), final_fields(c))


def resume_from_the_third_snapshot(src, dst, kw, edit=None):
    """Copy run `src` to `dst`, keep its snapshots up to t = 0.05 (the first three), let
    `edit` change the last one kept, then resume the run there; returns `dst`."""
    shutil.copytree(src, dst)
    for p in io.list_snapshots(dst)[3:]:
        p.unlink()
    if edit is not None:
        edit(io.list_snapshots(dst)[-1])
    from taichi_sph.runner import run
    from taichi_sph.scene import build_scene
    run(build_scene("sod", kw), dst, resume=True, progress=False)
    return dst


def test_sigkill_then_resume_matches_uninterrupted_run(tmp_path):
    args = ["run", "sod", "--set", "n=300", "t_end=0.2", "--no-progress", "--threads", "2"]
    ref = tmp_path / "ref"
    r = subprocess.run([sys.executable, "-m", "taichi_sph", *args, "--out", str(ref)],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "taichi_sph", *args, "--out", str(out)],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 300
    while time.time() < deadline and len(io.list_snapshots(out) if out.exists() else []) < 2:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    done = io.list_snapshots(out)
    assert 2 <= len(done) < len(io.list_snapshots(ref))      # it died part-way
    for p in done:
        io.read_snapshot(p)                                    # every file left is whole
    # the scene and its parameters come back from the snapshots
    r = subprocess.run([sys.executable, "-m", "taichi_sph", "run", "--resume", str(out),
                        "--no-progress", "--threads", "2"],
                       cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert_same(final_fields(ref), final_fields(out))


def test_resume_from_a_file_without_the_h_history(ti_cpu, tmp_path):
    """A snapshot without the previous step's h (the first guess of the h solve; files
    written before it was kept have none) still resumes: the first step starts its solve
    from h itself, so the run ends within the solve's tolerance of the uninterrupted one,
    not bit for bit."""
    import h5py

    def drop_history(path):
        with h5py.File(path, "r+") as f:
            del f["PartType0/Restart_h_prev"]

    kw = dict(n=100, t_end=0.1, viscosity="mm97")
    run_scene("sod", tmp_path / "a", **kw)
    c = resume_from_the_third_snapshot(tmp_path / "a", tmp_path / "c", kw, drop_history)
    (ta, fa), (tc, fc) = final_fields(tmp_path / "a"), final_fields(c)
    assert ta == tc
    for key in ("Densities", "SmoothingLengths", "InternalEnergies"):
        assert np.allclose(fc[key], fa[key], rtol=1e-5, atol=0.0), key
    assert np.allclose(fc["Velocities"], fa["Velocities"], rtol=0.0, atol=1e-5)
    assert not np.array_equal(fc["SmoothingLengths"], fa["SmoothingLengths"])
