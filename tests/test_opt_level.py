"""The suite compiles at Taichi's IR optimisation level `conftest.OPT_LEVEL` (0: about
half the compile time of a step), while runs of the package use Taichi's default
(`runtime.init`).  That is sound only where both levels give the same bits: asserted
here for serial and parallel loops, with and without the models' density-pass sums."""
import numpy as np
import pytest

from conftest import OPT_LEVEL
from taichi_sph import runtime
from taichi_sph.engine import Simulation
from taichi_sph.startup import prepare_run


def _run(scene_args, serial, steps=20):
    sc = prepare_run("sod", scene_args, init=False).scene
    with Simulation(sc.physics, sc.particles, sc.box, serial=serial) as sim:
        sim.start()
        for _ in range(steps):
            sim.step()
        out = sim.arrays()
        return sim.step_count, sim.t, sim.dt_next, out


@pytest.mark.parametrize("scene_args, serial", [
    ({"dim": 1, "n": 160, "viscosity": "mg83"}, True),
    ({"dim": 2, "n": 40, "rows": 16, "viscosity": "cd10", "conductivity": "price08"}, True),
    ({"dim": 2, "n": 40, "rows": 16, "viscosity": "recon_ws"}, False),
], ids=["1d-mg83-serial", "2d-cd10-price08-serial", "2d-recon_ws-parallel"])
def test_the_default_optimisation_level_gives_the_tests_bits(ti_cpu, scene_args, serial):
    import taichi as ti
    # (the test starts on a runtime with no fields: conftest's per-test restart)
    assert ti.lang.impl.current_cfg().opt_level == OPT_LEVEL
    low = _run(scene_args, serial)
    runtime.init("cpu", "f64", offline_cache=True)          # Taichi's default level
    assert ti.lang.impl.current_cfg().opt_level != OPT_LEVEL
    default = _run(scene_args, serial)
    assert low[:3] == default[:3]
    assert set(low[3]) == set(default[3])
    for name, a in low[3].items():
        assert np.array_equal(a, default[3][name], equal_nan=True), name
