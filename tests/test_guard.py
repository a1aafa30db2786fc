"""The run guard stops a broken run loudly and keeps both states."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import fresh_runtime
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
    """The guard's copy, put back, is the state of a run stopped one step before the
    failure: every field it keeps (forces and heating rates included) and those no step
    changes; `restored_fields` names them and leaves out what every step rebuilds."""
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
    names = sim.guard.restored_fields()
    sim.close()
    fresh_runtime()                # the same run again: its kernels from the cache
    ref = Simulation(sc.physics, sc.particles, sc.box)
    ref.start()
    for dt in dts[:-1]:
        ref.step(dt)
    want = ref.arrays()
    assert {"x", "v", "u", "h", "rho", "a", "du", "P", "m", "pid"} <= set(names)
    assert not {"vh", "uh", "c", "vsig", "pterm"} & set(names)      # rebuilt by a step
    for name in names:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    ref.close()


def _models():
    from conftest import viscosity_models
    cases = [dict(viscosity=m) for m in viscosity_models()]
    cases += [dict(viscosity="mm97", balsara=True, conductivity="price08"),
              dict(viscosity="cd10", form="fd")]
    return cases


@pytest.mark.parametrize("over", _models(), ids=lambda o: "-".join(map(str, o.values())))
def test_a_run_continues_from_the_guards_copy_bit_for_bit(ti_cpu, over):
    """The copy holds every field a step reads before writing it (`restart=True`) for
    every model: put back after a step and that step taken again, the run is where the
    one never interrupted was, to the last bit of every field.  (A field left out of the copy
    but read first would hold stale values and change the result.)  Sod tube
    with its frozen ends, past the shock's formation so that the switches are moving."""
    from taichi_sph.engine import Simulation
    from taichi_sph.scene import build_scene
    sc = build_scene("sod", {"n": 60, **over})
    sim = Simulation(sc.physics, sc.particles, sc.box)
    sim.start()
    early = {}
    for k in range(24):
        sim.step()
        if k == 4:
            early = {name: sim.state.get(name) for name in sim.state.fields}
    want = sim.arrays()                    # the run never interrupted, after step 24
    last_dt = sim.last_dt
    assert sim.guard.restore()             # back to the state before step 24
    # what the copy does not hold gets the values of step 5 (particle by particle, by ID;
    # the same as now for the frozen ends, which no step rewrites): it must not matter
    restored = set(sim.guard.restored_fields())
    pid = sim.state.get("pid")
    for name, old in early.items():
        if name not in restored:
            by_id = np.empty_like(old)
            by_id[early["pid"]] = old
            sim.state.set(name, by_id[pid].reshape(
                (sim.state.n,) + sim.state.fields[name].shape))
    sim.step(last_dt)                      # step 24 again
    got = sim.arrays()
    assert set(got) == set(want)
    for name in want:
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)
    sim.close()
