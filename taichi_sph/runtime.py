"""Starting the Taichi runtime: the only place `ti.init` is called.

The CLI and the test fixtures call `init`; library code never does.
"""
from __future__ import annotations

import os

import taichi as ti

from .config import ARCHS, BackendError  # noqa: F401 (re-exported)

_current: dict = {}

# Taichi's offline cache evicts a quarter of itself (least recently used first) whenever
# it passes offline_cache_max_size_of_files, 100 MB by default.  A step is one kernel per
# configuration (model, dimension, precision, options), so a few dozen configurations
# pass that and every later run recompiles what was evicted; the ceiling here is set
# well above it.  TAICHI_SPH_CACHE_MB overrides it
# (at most 2047).
CACHE_MB = 1024


def init(arch: str = "cpu", precision: str | None = "f64", threads: int | None = None,
         debug: bool = False, **kw) -> dict:
    """(Re)start Taichi on `arch` with default float type `precision`.

    Re-initialising resets every field and kernel, so call it between runs
    that need another arch or precision, never in the middle of a run.
    precision None: f64 on the cpu backend, f32 on GPUs (where f64 is slow or absent).
    Returns {"arch": actual arch name, "precision": ...}.
    """
    if precision is None:
        precision = "f64" if arch == "cpu" else "f32"
    if arch not in ARCHS:
        raise BackendError(f"unknown arch {arch!r}; choose one of {', '.join(ARCHS)}")
    if precision not in ("f32", "f64"):
        raise BackendError(f"unknown precision {precision!r}; choose f32 or f64")
    want = {"cpu": ti.cpu, "cuda": ti.cuda, "vulkan": ti.vulkan, "metal": ti.metal,
            "gpu": ti.gpu}[arch]
    fp = ti.f64 if precision == "f64" else ti.f32
    opts = dict(arch=want, default_fp=fp, default_ip=ti.i32, debug=debug, fast_math=False,
                **kw)
    if "TI_LOG_LEVEL" not in os.environ:
        # quiet by default; Taichi reads the variable itself where it is set (passing it
        # as well makes Taichi warn that the argument overrides it)
        opts.setdefault("log_level", "warn")
    if threads:
        opts["cpu_max_num_threads"] = threads
    mb = min(int(os.environ.get("TAICHI_SPH_CACHE_MB", CACHE_MB)), 2047)  # a C int
    opts.setdefault("offline_cache_max_size_of_files", mb << 20)
    ti.init(**opts)
    got = ti.lang.impl.current_cfg().arch
    name = {ti.x64: "cpu", ti.arm64: "cpu", ti.cuda: "cuda", ti.vulkan: "vulkan",
            ti.metal: "metal"}.get(got, str(got))
    if arch != "gpu" and name != arch:
        raise BackendError(
            f"the {arch} backend is not available here (Taichi fell back to {name}). "
            + ("Install a Vulkan driver, e.g. `sudo apt-get install libvulkan1 "
               "mesa-vulkan-drivers` (make demo does it where it can)." if arch == "vulkan"
               else "Use --arch cpu."))
    if precision == "f64" and name in ("vulkan", "metal"):
        # f64 on these backends depends on the device; probe it once
        probe = ti.field(ti.f64, shape=())
        probe[None] = 1.0 + 2.0**-40
        if float(probe[None]) == 1.0:
            raise BackendError(f"the {name} device does not support f64; use --precision f32")
    _current.update(arch=name, precision=precision)
    return dict(_current)


def current() -> dict:
    """{"arch", "precision"} of the running runtime, or {} before `init`."""
    return dict(_current)
