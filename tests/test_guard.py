"""The run guard stops a broken run loudly and keeps both states."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from taichi_sph import io
from taichi_sph.engine import Particles
from taichi_sph.guard import RunGuardError
from taichi_sph.physics import Physics
from taichi_sph.runner import run
from taichi_sph.scene import Scene

ROOT = Path(__file__).resolve().parents[1]


def broken_scene():
    """No viscosity, colliding streams at Mach ~100 and a huge time step: it must blow up."""
    n = 64
    x = ((np.arange(n) + 0.5) / n)[:, None]
    v = np.where(x < 0.5, 3.0, -3.0)
    parts = Particles(x=x, v=v, m=np.full(n, 1.0 / n), u=np.full(n, 1e-4),
                      h=np.full(n, 1.2 / n), rho=np.ones(n))
    ph = Physics(dim=1, periodic=(False,), viscosity="none", cfl=1.0, cfl_force=1.0)
    return Scene("broken", {}, ph, parts, np.array([1.0]), t_end=0.5)


def test_guard_names_step_ids_and_writes_both_states(ti_cpu, tmp_path):
    with pytest.raises(RunGuardError) as info:
        run(broken_scene(), tmp_path, progress=False)
    msg = str(info.value)
    assert "run guard: step" in msg and "t=" in msg and "id " in msg
    rep = info.value.report
    assert rep["n_bad"] >= 1 and rep["particles"][0]["problems"]
    failed = list(tmp_path.glob("failed_step_*.hdf5"))
    good = list(tmp_path.glob("last_good_step_*.hdf5"))
    assert len(failed) == 1 and len(good) == 1
    g = io.read_snapshot(good[0])
    assert np.all(np.isfinite(g.fields["Densities"])) and np.all(g.fields["Densities"] > 0)
    assert g.time < io.read_snapshot(failed[0]).time
    assert "failed_step" in msg                        # the message says where they are


def test_restored_last_good_state_is_the_state_before_the_failing_step(ti_cpu):
    """The guard's copy, put back, is the whole state of a run stopped one step before
    the failure: every field, forces and the predicted-velocity terms included."""
    from taichi_sph.engine import Simulation
    sc = broken_scene()
    sim = Simulation(sc.physics, sc.particles, sc.box)
    sim.start()
    dts = []
    with pytest.raises(RunGuardError):
        for _ in range(10000):
            dts.append(sim.dt_next)
            sim.step()
    assert len(dts) >= 2
    assert sim.guard.restore()
    got = sim.arrays()
    ref = Simulation(sc.physics, sc.particles, sc.box)
    ref.start()
    for dt in dts[:-1]:
        ref.step(dt)
    want = ref.arrays()
    for name in ("x", "v", "u", "h", "rho", "a", "du", "P", "c", "vsig"):
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    sim.close()
    ref.close()
