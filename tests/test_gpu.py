"""The GPU path (`pytest -m gpu`, run by tools/gpu_check.sh): Sod in 1D, 2D and 3D on
the device in f32 (accuracy against the exact solution and conservation), the cpu and
the device agreeing in f32, and a headless GGUI frame drawn and read back on the GPU.

Every test skips where the backend does not start.  The backend is CUDA unless
TAICHI_SPH_GPU_ARCH names another (`vulkan` runs the same kernels on Mesa's lavapipe).
"""
import os

import numpy as np
import pytest

from conftest import run_scene, use_runtime, vulkan_available
from taichi_sph import runtime

GPU_ARCH = os.environ.get("TAICHI_SPH_GPU_ARCH", "cuda")

pytestmark = pytest.mark.gpu


@pytest.fixture
def ti_gpu():
    """Taichi on the device in f32; skips (and puts the previous runtime back) where
    the backend does not start."""
    before = runtime.current()
    if GPU_ARCH == "vulkan" and not vulkan_available():
        pytest.skip("no Vulkan driver")
    try:
        return use_runtime(GPU_ARCH, "f32")
    except runtime.BackendError as err:
        if before:
            runtime.init(before["arch"], before["precision"], offline_cache=True)
        pytest.skip(f"no {GPU_ARCH} device: {str(err).splitlines()[0]}")


def test_sod_1d_2d_3d_on_the_device(ti_gpu):
    r1 = run_scene("sod", n=400).record
    assert r1["arch"] == GPU_ARCH
    assert r1["metrics"]["L1_rho"] < 8e-3      # test_sod: <= 3e-3 at n = 800, order ~0.8
    assert r1["conservation"]["mass_rel"] == 0.0
    assert abs(r1["conservation"]["energy_rel"]) < 1e-3
    r2 = run_scene("sod", dim=2, n=60, rows=16).record
    assert r2["metrics"]["L1_rho"] < 2e-2
    assert abs(r2["conservation"]["energy_rel"]) < 1e-3
    r3 = run_scene("sod", dim=3, n=30, rows=12, t_end=0.05).record
    assert r3["metrics"]["L1_rho"] < 2.5e-2
    assert abs(r3["conservation"]["energy_rel"]) < 1e-3


def test_cpu_and_device_agree_in_f32(ti_gpu):
    dev = run_scene("sod", n=200).record
    use_runtime("cpu", "f32")
    cpu = run_scene("sod", n=200).record["metrics"]
    # the same f32 arithmetic, compiled for two targets, rounds a few operations
    # differently (fused multiply-adds, reductions); the L1 errors stay within 0.1 %
    for key in ("L1_rho", "L1_v", "L1_P", "L1_u"):
        assert abs(dev["metrics"][key] - cpu[key]) <= 1e-3 * abs(cpu[key]), key


def test_headless_ggui_frame_on_the_device(ti_gpu):
    """A frame drawn on the device and read back through a headless GGUI window holds the
    pixels of the image field itself: where each shape was drawn, row order and colour
    channels included."""
    from taichi_sph.render import GGUIUnavailable
    from taichi_sph.render.device import DeviceFrame
    try:
        shown = DeviceFrame(64, 48, ["viridis"], window=True)
    except GGUIUnavailable as err:
        pytest.skip(f"no headless GGUI window: {err}")
    plain = DeviceFrame(64, 48, ["viridis"], window=False)
    try:
        for fr in (shown, plain):
            fr.clear(0.25)
            fr.rect((8, 4, 20, 10), (1.0, 0.5, 0.0))     # x, y from the top left, w, h
            fr.bar((30, 30, 30, 12), "viridis")
        back, field = shown.read(), plain.read()
    finally:
        shown.close()
        plain.close()
    assert back.shape == field.shape == (48, 64, 3)
    assert np.abs(back.astype(int) - field.astype(int)).max() <= 1
    near = lambda px, rgb: np.abs(px.astype(int) - np.array(rgb)).max() <= 1   # noqa: E731
    assert near(back[9, 18], (255, 128, 0))               # inside the rectangle
    assert near(back[2, 2], (64, 64, 64)) and near(back[20, 40], (64, 64, 64))
    # the colour bar runs along its width: its two ends differ
    assert np.abs(back[36, 30].astype(int) - back[36, 59].astype(int)).max() > 50
