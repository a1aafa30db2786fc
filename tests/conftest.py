"""Shared fixtures: the Taichi runtime (the only ti.init in the tests) and scene runs."""
import os

import numpy as np
import pytest

from taichi_sph import runtime


def vulkan_available() -> bool:
    import ctypes.util
    if not ctypes.util.find_library("vulkan"):
        return False
    icd_dirs = ["/usr/share/vulkan/icd.d", "/etc/vulkan/icd.d"]
    return any(os.path.isdir(d) and os.listdir(d) for d in icd_dirs)


# Taichi's own IR optimisation level for the tests: 0 compiles a step in about half the
# time of the default (1) and gives the same bits (tests/test_opt_level.py asserts it;
# runs of the package itself, and the tests that start the CLI, use the default)
OPT_LEVEL = 0


def init_runtime(arch="cpu", precision="f64", threads=None):
    """(Re)start the runtime as the tests run it (offline cache on, `OPT_LEVEL`)."""
    runtime.init(arch, precision, threads=threads, offline_cache=True, opt_level=OPT_LEVEL)


def use_runtime(arch="cpu", precision="f64"):
    """Start (or keep) the Taichi runtime with this arch and precision."""
    cur = runtime.current()
    if (cur.get("arch") != arch or cur.get("precision") != precision
            or _opt_level() != OPT_LEVEL):
        init_runtime(arch, precision)
    return runtime.current()


def _opt_level() -> int:
    import taichi as ti
    return ti.lang.impl.current_cfg().opt_level


@pytest.fixture(autouse=True, scope="module")
def _fresh_runtime_per_module():
    """Free the fields of runs earlier test modules left open (Taichi allows a few
    hundred field trees per process) by starting each module on a fresh runtime."""
    cur = runtime.current()
    if cur and _trees() > 50:
        init_runtime(cur["arch"], cur["precision"])
    yield


@pytest.fixture(autouse=True)
def _fresh_runtime_per_test(request):
    """Start each test on a runtime with no fields (where an earlier test left some).
    A kernel's key in Taichi's offline cache includes the ids of the fields it reads,
    and those count up from the runtime's start: on a fresh runtime a run built the
    way an earlier test built one (in this worker or the other) gets the same ids and
    loads its kernels from the cache instead of compiling them again.  Tests that share
    Taichi objects across tests (a class-scoped fixture, a module's dict of runs) are
    marked `shared_runtime`."""
    if request.node.get_closest_marker("shared_runtime") is None:
        fresh_runtime()
    yield


def fresh_runtime():
    """Restart the runtime where fields exist (`_fresh_runtime_per_test`); for tests that
    build several runs of one configuration one after another, each after closing the
    last, so that all but the first load their kernels from the cache."""
    cur = runtime.current()
    if cur and (_trees() > 0 or _opt_level() != OPT_LEVEL):
        init_runtime(cur["arch"], cur["precision"])


def _trees() -> int:
    import taichi as ti
    prog = ti.lang.impl.get_runtime().prog
    return prog.get_snode_tree_size() if prog is not None else 0


@pytest.fixture
def ti_cpu():
    """Taichi on the CPU with f64 (re-initialised only when another test changed it)."""
    return use_runtime("cpu", "f64")


@pytest.fixture
def ti_cpu32():
    return use_runtime("cpu", "f32")


@pytest.fixture
def ti_vulkan():
    if not vulkan_available():
        pytest.skip("no Vulkan driver (install libvulkan1 mesa-vulkan-drivers)")
    return use_runtime("vulkan", "f32")


def viscosity_models(include_none=True) -> list[str]:
    """Every registered viscosity model, from the registry (a new model file is
    swept by each test parametrised with this)."""
    from taichi_sph.viscosity import VISCOSITIES
    return list(VISCOSITIES.names(exclude=() if include_none else ("none",)))


@pytest.fixture(scope="session")
def sod_runs():
    """sod_runs(precision="f64", **overrides): the 1D Sod scene run once per session
    per (precision, overrides) on the cpu backend and shared between the tests that
    compare with it (a baseline computed in the same run, not a number copied from
    earlier output). Returns a dict with the run record, the final arrays (sorted
    by particle ID) and the final time."""
    cache = {}

    def get(precision="f64", **overrides):
        key = (precision, *sorted(overrides.items()))
        if key not in cache:
            use_runtime("cpu", precision)
            res = run_scene("sod", **overrides)
            cache[key] = {"record": res.record, "arrays": res.sim.arrays(), "t": res.sim.t}
            res.sim.close()
        return cache[key]
    return get


def run_scene(name, out_dir=None, **overrides):
    """Build scene `name` with `overrides` and run it; returns the RunResult."""
    from taichi_sph.runner import run
    from taichi_sph.scene import build_scene
    sc = build_scene(name, overrides)
    return run(sc, out_dir, progress=False)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
