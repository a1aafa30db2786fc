"""A step gives the same bits whichever way it is launched: one fused launch, one
launch per phase (`Simulation.phases`), or many steps in one launch
(`Simulation.advance` past `many_after` steps).
Every sum of a pass runs over one particle's neighbours in a fixed order, and the
reductions across particles are order-free (max, min, integer counts), so none of
these choices may change a result.  Serial and parallel particle loops
(`Simulation(serial=...)`) give the same bits on the CPU too: both take each force
pair once and add it to both particles, the parallel loops slab by slab in the serial
order (`forces.py`).  Gathering each particle's pairs (the GPUs' force pass;
`forces.SLABS` off on the CPU) agrees with them to round-off: the terms of a
particle's sums come in another order."""
import numpy as np
import pytest

from conftest import fresh_runtime
from taichi_sph.engine import Simulation
from taichi_sph.startup import prepare_run


def _run(scene_args, *, phases, serial, steps=25, scene="sod", slabs=True, check=None):
    fresh_runtime()
    sc = prepare_run(scene, scene_args, init=False).scene
    from taichi_sph import forces
    keep = forces.SLABS
    forces.SLABS = slabs
    try:
        sim = Simulation(sc.physics, sc.particles, sc.box, serial=serial)
    finally:
        forces.SLABS = keep
    sim.phases = phases
    sim.start()
    for _ in range(steps):
        sim.step()
    out = sim.arrays()
    out["t"] = np.array(sim.t)
    if check is not None:
        check(sim)
    sim.close()
    return out


def _slabs_in_use(least):
    def check(sim):
        assert sim.forces.slabs
        assert sim.forces.slab.to_numpy()[1] >= least      # slabs of the last step
    return check


@pytest.mark.parametrize("scene,scene_args,least", [
    ("sod", {"dim": 1, "n": 160, "viscosity": "mg83"}, 8),
    ("sod", {"dim": 2, "n": 48, "rows": 20, "viscosity": "cd10", "conductivity": "price08"},
     8),
    ("sod", {"dim": 2, "n": 48, "rows": 20, "viscosity": "recon_ws"}, 8),
    # periodic on both axes: the slabs across y wrap, slab 0 pairs with the last
    ("gresho", {"n": 24, "viscosity": "cd10"}, 3),
], ids=["1d-mg83", "2d-cd10-price08", "2d-recon_ws", "gresho-periodic-cd10"])
def test_fused_split_serial_and_parallel_steps_agree_bit_for_bit(ti_cpu, scene, scene_args,
                                                                 least):
    ref = _run(scene_args, scene=scene, phases=False, serial=True)
    split = _run(scene_args, scene=scene, phases=True, serial=True)
    assert set(split) == set(ref)
    for name in ref:
        assert np.array_equal(ref[name], split[name]), name
    par = {phases: _run(scene_args, scene=scene, phases=phases, serial=False,
                        check=_slabs_in_use(least)) for phases in (False, True)}
    for phases, other in par.items():
        assert set(other) == set(ref)
        for name in ref:
            assert np.array_equal(ref[name], other[name]), (phases, name)
    assert float(ref["t"]) > 0.0


@pytest.mark.parametrize("scene,scene_args", [
    ("sod", {"dim": 2, "n": 48, "rows": 20, "viscosity": "cd10", "conductivity": "price08"}),
    ("gresho", {"n": 24, "viscosity": "cd10"}),
], ids=["2d-cd10-price08", "gresho-periodic-cd10"])
def test_gathered_force_pairs_agree_with_pairs_taken_once_to_round_off(ti_cpu, scene,
                                                                        scene_args):
    ref = _run(scene_args, scene=scene, phases=False, serial=True)
    other = _run(scene_args, scene=scene, phases=False, serial=False, slabs=False)
    assert set(other) == set(ref)
    for name in ref:
        a, b = ref[name], other[name]
        if a.dtype.kind != "f":
            assert np.array_equal(a, b), name
            continue
        # 25 steps, f64: far below any physical difference (a force pair missed or
        # counted twice moves these by 1e-3 and more)
        scale = max(float(np.max(np.abs(b))), 1e-300)
        assert np.max(np.abs(a - b)) <= 1e-9 * scale, name


def test_small_cpu_runs_choose_serial_loops_and_large_ones_parallel(ti_cpu):
    from taichi_sph.engine import SERIAL_PAIRS, serial_loops
    # 1D cubic at eta = 1.2: 4.8 neighbours per particle
    assert serial_loops(int(SERIAL_PAIRS / 4.8) - 10, 1, 2.4)
    assert not serial_loops(int(SERIAL_PAIRS / 4.8) + 10, 1, 2.4)
    # the same particle number is parallel in 3D, where each has ~58 neighbours
    assert not serial_loops(int(SERIAL_PAIRS / 4.8) - 10, 3, 2.4)


def _to(sim, target, chunk):
    """Steps to `target` as the runner takes them: one by one (chunk 0) or `advance`."""
    eps = 1e-12 * target
    while target - sim.t > eps:
        if chunk:
            sim.advance(target, chunk, eps=eps)
        else:
            sim.step(min(sim.dt_next, target - sim.t))


@pytest.mark.parametrize("scene_args", [
    {"dim": 1, "n": 100, "viscosity": "cd10"},
    {"dim": 2, "n": 32, "rows": 16, "viscosity": "mg83"},
], ids=["1d-cd10", "2d-mg83"])
def test_many_steps_in_one_launch_agree_with_steps_one_by_one(ti_cpu, scene_args):
    """`advance` takes the stable dt capped at the target on the device, the fields'
    reorders among the steps; the result must be the host loop's, bit for bit, with
    the same count of steps and the same time, whatever the length of a launch."""
    sc = prepare_run("sod", scene_args, init=False).scene
    runs = []
    # (steps per advance, steps taken one launch each before the many-steps launch)
    for chunk, many_after in ((0, 0), (7, 0), (1000, 0), (1000, 13)):
        fresh_runtime()
        with Simulation(sc.physics, sc.particles, sc.box) as sim:
            assert sim.serial
            sim.many_after = many_after
            sim.start()
            _to(sim, 0.02, chunk)
            _to(sim, 0.05, chunk)
            out = sim.arrays()
            runs.append((sim.step_count, sim.t, sim.dt_next, sim.last_dt, out))
    ref = runs[0]
    assert ref[0] > 20                     # past a few reorders (every 10 builds)
    for other in runs[1:]:
        assert other[:4] == ref[:4]
        for name in ref[4]:
            assert np.array_equal(ref[4][name], other[4][name]), name


def test_a_guard_failure_inside_a_launch_stops_at_the_same_step(ti_cpu):
    """Steps of one launch stop at the first failing one: the error names the step a
    host loop reaches, and the time includes it."""
    from test_guard import broken_scene
    from taichi_sph.guard import RunGuardError
    sc = broken_scene()
    where = []
    for chunk in (0, 1000):
        with Simulation(sc.physics, sc.particles, sc.box) as sim:
            sim.many_after = 0
            sim.start()
            with pytest.raises(RunGuardError) as info:
                _to(sim, sc.t_end, chunk)
            where.append((sim.step_count, sim.t, info.value.report["step"]))
    assert where[0] == where[1]
    assert where[0][0] >= 2


def test_advance_refuses_a_collapsed_time_step(ti_cpu):
    sc = prepare_run("sod", {"dim": 1, "n": 100}, init=False).scene
    for many_after in (0, 1000):           # in the many-steps launch and on the host
        with Simulation(sc.physics, sc.particles, sc.box) as sim:
            sim.many_after = many_after
            sim.start()
            with pytest.raises(FloatingPointError, match="time step collapsed"):
                sim.advance(0.2, 10, collapse=10.0 * sim.dt_next)
            assert sim.step_count == 0


def test_serial_loops_are_the_cpu_backends_alone(ti_vulkan):
    """Off the CPU a small run's loops stay parallel, and asking for serial ones is an
    error that names the valid choices (on lavapipe a serialised step drifts from the
    parallel one, and its many-steps launch loses time)."""
    sc = prepare_run("sod", {"dim": 1, "n": 100}, init=False).scene
    with Simulation(sc.physics, sc.particles, sc.box) as sim:
        assert not sim.serial
    with pytest.raises(ValueError, match=r"CPU backend only, not on vulkan.*serial=None"):
        Simulation(sc.physics, sc.particles, sc.box, serial=True)


def test_parallel_steps_give_the_same_bits_on_any_number_of_threads(ti_cpu):
    """The slabs of the force pass and every other loop's order do not depend on how the
    thread pool splits the work: one thread and three give the same bits."""
    import taichi as ti
    from conftest import init_runtime
    args = {"dim": 2, "n": 48, "rows": 20, "viscosity": "cd10", "conductivity": "price08"}
    out = []
    try:
        for threads in (1, 3):
            init_runtime(threads=threads)

            def check(sim, threads=threads):
                _slabs_in_use(8)(sim)
                assert ti.lang.impl.current_cfg().cpu_max_num_threads == threads
            out.append(_run(args, phases=False, serial=False, check=check))
    finally:
        init_runtime()
    for name in out[0]:
        assert np.array_equal(out[0][name], out[1][name]), name
