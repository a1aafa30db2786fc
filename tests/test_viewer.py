"""The desktop viewer (`taichi-sph view`): the controller the widgets drive,
the widget layer with a scripted imgui stand-in, frames, and the GGUI canvas
through a headless window (skipped without Vulkan).

One controller per dimension is shared by the tests of its class (each
Simulation compiles its kernels once); every test sets up what it needs
(pause state, a few steps) so it also runs on its own.
"""
import numpy as np
import pytest
import taichi as ti
from conftest import use_runtime

from taichi_sph.config import ConfigError
from taichi_sph.render import movie, viewer, window
from taichi_sph.render.viewer import ViewerController, ViewerUnavailable, draw_widgets
from taichi_sph.runtime import BackendError
from taichi_sph.scene import build_scene


def compiled_kernels() -> dict:
    """Every compiled Taichi kernel instance of the program, by identity: the
    same dict before and after means nothing was compiled or recompiled."""
    rt = ti.lang.impl.get_runtime()
    return {(id(k), key): id(v) for k in rt.kernels for key, v in k.compiled_kernels.items()}


def by_id(ctl, name):
    return ctl.sim.arrays()[name]


def ensure_steps(ctl, n):
    """At least n steps taken, so that a shock (and AV heating) exists."""
    while ctl.step_count < n:
        ctl.step_once()


def region(img, rect):
    x, y, w, h = rect
    return img[y:y + h, x:x + w].astype(np.int64)


class FakeGui:
    """The imgui calls `draw_widgets` makes, scripted: `press` holds widget ids
    (the part after ##, or the label) of buttons clicked this frame, `values`
    the new values of sliders / checkboxes. Records every label declared."""

    def __init__(self, press=(), values=None):
        self.press = set(press)
        self.values = dict(values or {})
        self.labels = []

    @staticmethod
    def _id(label):
        return label.split("##", 1)[1] if "##" in label else label

    def sub_window(self, name, x, y, w, h):
        assert 0.0 <= x < 1.0 and 0.0 < w <= 1.0
        return self

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def text(self, text, color=None):
        self.labels.append(text)

    def button(self, label):
        self.labels.append(label)
        return self._id(label) in self.press

    def _value(self, label, old):
        self.labels.append(label)
        return self.values.get(self._id(label), old)

    checkbox = slider_int = lambda self, label, old, *rng: self._value(label, old)
    slider_float = slider_int


# ---------------------------------------------------------------------------
# 1D Sod


@pytest.fixture(scope="class")
def ctl1():
    use_runtime("cpu", "f64")
    ctl = ViewerController(build_scene("sod", {"n": 100}), size=(320, 200))
    yield ctl
    ctl.close()


@pytest.mark.shared_runtime
class TestViewer1D:
    def test_running_advances_time_and_pause_stops_it(self, ctl1):
        ctl1.set_paused(False)
        ctl1.set_steps_per_frame(2)
        t0, k0 = ctl1.t, ctl1.step_count
        assert ctl1.tick() == 2 and ctl1.tick() == 2
        assert ctl1.step_count == k0 + 4 and ctl1.t > t0
        ctl1.toggle_pause()
        assert ctl1.state.paused
        t1, k1 = ctl1.t, ctl1.step_count
        assert ctl1.tick() == 0
        assert (ctl1.t, ctl1.step_count) == (t1, k1)
        ctl1.set_steps_per_frame(1)

    def test_step_once_is_exactly_one_step(self, ctl1):
        ctl1.set_paused(False)
        t0, k0, dt = ctl1.t, ctl1.step_count, ctl1.sim.dt_next
        assert ctl1.step_once() == 1
        assert ctl1.state.paused                      # single step pauses
        assert ctl1.step_count == k0 + 1
        assert ctl1.t == pytest.approx(t0 + dt, rel=1e-12)

    def test_sliders_come_from_the_model_params(self, ctl1):
        specs = {s.key: s for s in ctl1.tunable_specs()}
        assert set(specs) == {"alpha", "beta", "eps", "cfl"}     # mg83 + the Courant factor
        assert (specs["alpha"].lo, specs["alpha"].hi) == (0.0, 10.0)
        assert (specs["beta"].lo, specs["beta"].hi) == (0.0, 20.0)
        assert specs["alpha"].group == "viscosity" and specs["cfl"].group == "integrator"
        with pytest.raises(ConfigError, match="above its valid range"):
            ctl1.set_tunable("alpha", 11.0)
        with pytest.raises(ConfigError, match="tunables: alpha, beta, eps, cfl"):
            ctl1.set_tunable("alpha_max", 1.0)

    def test_alpha_moves_without_rebuild_or_recompile(self, ctl1):
        ensure_steps(ctl1, 8)
        ctl1.set_paused(True)
        ctl1.step_once()
        ctl1.frame()                                   # everything compiled once,
        ctl1.values("heating")                         # the read-out of du_av too
        sim, before = ctl1.sim, compiled_kernels()
        ctl1.set_tunable("beta", 0.0)                  # Pi = -alpha c mu / rho: linear in alpha
        ctl1.set_tunable("alpha", 1.0)
        du1 = ctl1.values("heating")
        ctl1.set_tunable("alpha", 2.0)
        du2 = ctl1.values("heating")
        assert ctl1.sim is sim and ctl1.state.rebuilds == 0
        assert sim.viscosity.alpha[None] == 2.0 and sim.viscosity.beta[None] == 0.0
        assert ctl1.state.tunable("alpha") == 2.0
        assert ctl1.physics.viscosity_params["alpha"] == 2.0      # kept for rebuilds
        assert du1.max() > 0.0                          # heating at the shock
        np.testing.assert_allclose(du2, 2.0 * du1, rtol=1e-9, atol=1e-12 * du1.max())
        dt0 = sim.dt_next
        ctl1.set_tunable("cfl", 0.15)
        dt1 = sim.dt_next
        assert sim.integrator.cfl[None] == 0.15 and dt1 < dt0
        ctl1.step_once()
        assert sim.last_dt == dt1                       # the next step takes the new dt
        ctl1.frame()
        assert compiled_kernels() == before            # nothing compiled or recompiled
        for key, value in (("alpha", 1.0), ("beta", 2.0), ("cfl", 0.3)):
            ctl1.set_tunable(key, value)

    def test_frames_change_over_time_and_between_quantities(self, ctl1):
        ensure_steps(ctl1, 5)
        ctl1.set_quantity("density")
        rect = ctl1.plot_rect()
        f0 = ctl1.frame()
        assert f0.shape == (200, 320, 3) and f0.dtype == np.uint8
        for _ in range(10):
            ctl1.step_once()
        f1 = ctl1.frame()
        assert np.abs(region(f1, rect) - region(f0, rect)).sum() > 0
        pics = {}
        for q in ("density", "heating", "pressure", "speed"):
            ctl1.set_quantity(q)
            pics[q] = region(ctl1.frame(), rect)
        names = list(pics)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                assert np.abs(pics[a] - pics[b]).sum() > 0, (a, b)
        with pytest.raises(ConfigError, match="valid: density, heating, pressure, speed"):
            ctl1.set_quantity("vorticity")
        ctl1.set_quantity("density")

    def test_stop_at_t_end_and_run_past_it(self, ctl1):
        ctl1.set_paused(True)
        ensure_steps(ctl1, 3)
        t_end = ctl1.scene.t_end
        try:
            ctl1.scene.t_end = ctl1.t + 2.5 * ctl1.sim.dt_next
            ctl1.set_stop_at_end(True)
            ctl1.set_paused(False)
            for _ in range(10):
                ctl1.tick()
            assert ctl1.state.paused and ctl1.t == ctl1.scene.t_end
            assert "t_end" in ctl1.state.message
            ctl1.toggle_pause()                         # goes on past t_end
            assert ctl1.tick() == 1 and ctl1.t > ctl1.scene.t_end
        finally:
            ctl1.scene.t_end = t_end
            ctl1.set_paused(True)
            ctl1.set_stop_at_end(True)

    def test_model_switch_and_conductivity_rebuild_keep_the_state(self, ctl1):
        ensure_steps(ctl1, 5)
        ctl1.set_paused(True)
        old, t, k = ctl1.sim, ctl1.t, ctl1.step_count
        x, u_av = by_id(ctl1, "x"), by_id(ctl1, "u_av")
        n0 = ctl1.state.rebuilds
        ctl1.set_model("mm97")
        assert ctl1.sim is not old and ctl1.state.rebuilds == n0 + 1
        assert ctl1.state.model == "mm97" and ctl1.sim.viscosity.name == "mm97"
        assert (ctl1.t, ctl1.step_count) == (t, k)
        np.testing.assert_array_equal(by_id(ctl1, "x"), x)
        np.testing.assert_array_equal(by_id(ctl1, "u_av"), u_av)   # accumulated AV heat kept
        specs = {s.key for s in ctl1.tunable_specs()}
        assert {"alpha_min", "alpha_max", "beta", "cfl"} <= specs and "alpha" not in specs
        ctl1.set_tunable("alpha_max", 1.2)
        assert ctl1.sim.viscosity.alpha_max[None] == 1.2
        with pytest.raises(ConfigError, match="must not exceed"):
            ctl1.set_tunable("alpha_min", 1.3)
        ctl1.step_once()
        alpha = by_id(ctl1, "alpha")
        # conductivity on: a rebuild that keeps the model's own fields (alpha)
        ctl1.set_conductivity(True)
        assert ctl1.state.conductivity and ctl1.sim.conductivity.name != "none"
        assert ctl1.state.model == "mm97" and ctl1.state.tunable("alpha_max") == 1.2
        np.testing.assert_array_equal(by_id(ctl1, "alpha"), alpha)
        sim = ctl1.sim
        ctl1.set_tunable("alpha_u", 0.5)
        assert ctl1.sim is sim and sim.conductivity.alpha_u[None] == 0.5
        with pytest.raises(ConfigError, match="unknown viscosity"):
            ctl1.set_model("nope")

    def test_reset_goes_back_to_the_initial_particles(self, ctl1):
        ensure_steps(ctl1, 2)
        model = ctl1.state.model
        ctl1.reset()
        assert ctl1.t == 0.0 and ctl1.step_count == 0 and ctl1.state.model == model
        p0 = ctl1.scene.particles
        np.testing.assert_allclose(by_id(ctl1, "x")[:, 0], p0.x[np.argsort(p0.ids), 0])
        ctl1.set_paused(False)
        ctl1.tick()
        assert ctl1.t > 0.0


# ---------------------------------------------------------------------------
# 2D Sod


@pytest.fixture(scope="class")
def ctl2():
    use_runtime("cpu", "f64")
    ctl = ViewerController(build_scene("sod", {"dim": 2, "n": 40, "rows": 16}),
                           size=(320, 160))
    yield ctl
    ctl.close()


@pytest.mark.shared_runtime
class TestViewer2D:
    def test_steps_pause_and_single_step(self, ctl2):
        ctl2.set_paused(False)
        t0, k0 = ctl2.t, ctl2.step_count
        for _ in range(3):
            ctl2.tick()
        assert ctl2.step_count == k0 + 3 and ctl2.t > t0
        ctl2.set_paused(True)
        t1 = ctl2.t
        ctl2.tick()
        assert ctl2.t == t1
        ctl2.step_once()
        assert ctl2.step_count == k0 + 4 and ctl2.t > t1

    def test_alpha_scales_the_heating_without_recompile(self, ctl2):
        ensure_steps(ctl2, 6)
        ctl2.set_paused(True)
        ctl2.step_once()
        ctl2.frame()
        ctl2.values("heating")
        sim, before = ctl2.sim, compiled_kernels()
        ctl2.set_tunable("beta", 0.0)
        ctl2.set_tunable("alpha", 0.5)
        du1 = ctl2.values("heating")
        ctl2.set_tunable("alpha", 1.5)
        du2 = ctl2.values("heating")
        assert du1.max() > 0.0
        np.testing.assert_allclose(du2, 3.0 * du1, rtol=1e-9, atol=1e-12 * du1.max())
        ctl2.step_once()
        ctl2.frame()
        assert ctl2.sim is sim and compiled_kernels() == before
        ctl2.set_tunable("alpha", 1.0)
        ctl2.set_tunable("beta", 2.0)

    def test_map_frames_change_over_time_and_between_quantities(self, ctl2):
        ensure_steps(ctl2, 4)
        ctl2.set_quantity("density")
        rect = ctl2.plot_rect()
        x, y, w, h = rect
        assert w / h == pytest.approx(ctl2.sim.box[0] / ctl2.sim.box[1], rel=0.05)
        f0 = ctl2.frame()
        assert f0.shape == (160, 320, 3)
        for _ in range(5):
            ctl2.step_once()
        assert np.abs(region(ctl2.frame(), rect) - region(f0, rect)).sum() > 0
        pics = {}
        for q in ctl2.quantities():
            ctl2.set_quantity(q)
            pics[q] = region(ctl2.frame(), rect)
        assert set(pics) == {"density", "heating", "pressure", "speed"}
        names = list(pics)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                assert np.abs(pics[a] - pics[b]).sum() > 0, (a, b)
        ctl2.set_quantity("density")

    def test_widgets_drive_the_controller(self, ctl2):
        """The widget layer with a scripted imgui: each widget calls its method."""
        ctl2.set_paused(True)
        gui = FakeGui()
        draw_widgets(gui, ctl2, x=0.7, width=0.3)
        assert any(lab.startswith("alpha##") for lab in gui.labels)
        assert any("m_cd10" in lab for lab in gui.labels)            # one button per model
        k, sim = ctl2.step_count, ctl2.sim
        draw_widgets(FakeGui(press={"step"}, values={"viscosity_alpha": 1.5}), ctl2)
        assert ctl2.step_count == k + 1 and ctl2.sim is sim
        assert sim.viscosity.alpha[None] == 1.5
        draw_widgets(FakeGui(press={"pause", "q_pressure"}), ctl2)
        assert not ctl2.state.paused and ctl2.state.quantity == "pressure"
        draw_widgets(FakeGui(press={"pause"}, values={"viscosity_alpha": 11.0}), ctl2)
        assert ctl2.state.paused and "alpha" in ctl2.state.message   # a bad value: a message
        assert sim.viscosity.alpha[None] == 1.5
        # a model button rebuilds from the current state: t and positions kept; with
        # no viscosity there is no AV heating to show, so the view falls back to density
        ctl2.set_quantity("heating")
        t, step, x = ctl2.t, ctl2.step_count, by_id(ctl2, "x")
        draw_widgets(FakeGui(press={"m_none"}), ctl2)
        assert ctl2.state.model == "none" and ctl2.sim is not sim
        assert ctl2.state.rebuilds == 1
        assert (ctl2.t, ctl2.step_count) == (t, step)
        np.testing.assert_array_equal(by_id(ctl2, "x"), x)
        assert ctl2.state.quantity == "density" and "heating" not in ctl2.quantities()
        assert {s.key for s in ctl2.tunable_specs()} == {"cfl"}
        # reset and conductivity rebuild too (tested on the 1D run): here only the wiring
        calls = []
        monkey = {"reset": lambda: calls.append("reset"),
                  "set_conductivity": lambda on: calls.append(("conductivity", on))}
        for name, fn in monkey.items():
            setattr(ctl2, name, fn)
        try:
            draw_widgets(FakeGui(press={"reset"}, values={"conductivity": True}), ctl2)
        finally:
            for name in monkey:
                delattr(ctl2, name)
        assert calls == ["reset", ("conductivity", True)]
        ctl2.set_paused(False)
        k = ctl2.step_count
        ctl2.tick()
        assert ctl2.step_count == k + 1                 # the rebuilt run steps

    def test_ggui_canvas_headless(self, ctl2, tmp_path, monkeypatch):
        """The frame drawn on the device and put on a headless GGUI canvas
        (set_image of the window's field), read back: the controller's frame
        on the left, the dark strip under the widget panel on the right."""
        if not movie.vulkan_available():
            pytest.skip("no Vulkan driver (install libvulkan1 mesa-vulkan-drivers)")
        monkeypatch.chdir(tmp_path)                  # imgui writes its imgui.ini here
        win = viewer.ViewerWindow(ctl2, show_window=False, panel_width=120, vsync=False)
        try:
            assert win.res == (440, 160)
            ctl2.set_paused(True)
            ensure_steps(ctl2, 2)
            f = ctl2.frame()
            win.draw()
            back = win.read_back()
            assert back.shape == (160, 440, 3)
            assert np.abs(back[:, :320].astype(int) - f.astype(int)).max() <= 1
            assert np.abs(back[:, 320:].astype(int) - 40).max() <= 1
            rect = ctl2.plot_rect()
            assert np.abs(region(f, rect) - 18).mean() > 10       # a map, not background
            ctl2.set_paused(False)
            win.frame_once()                      # real imgui widgets, tick, draw
            one = win.read_back()
            win.frame_once()
            two = win.read_back()
            assert np.abs(region(two, rect) - region(one, rect)).sum() > 0
            assert any("t = " in line for line in ctl2.captions)   # shown as imgui text
            with pytest.raises(RuntimeError, match="show_window=True"):
                win.loop()
        finally:
            win.close()
            ctl2.set_paused(True)


# ---------------------------------------------------------------------------
# `view` without Vulkan / without a display


def test_view_without_vulkan_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(window, "vulkan_available", lambda: False)
    with pytest.raises(ViewerUnavailable) as err:
        viewer.view("sod", {"n": 100})
    assert isinstance(err.value, movie.GGUIUnavailable) and isinstance(err.value, BackendError)
    msg = str(err.value)
    assert "taichi-sph view" in msg and "Vulkan" in msg and "mesa-vulkan-drivers" in msg


def test_view_checks_the_size_the_display_and_the_scene(monkeypatch):
    with pytest.raises(ConfigError, match="WIDTHxHEIGHT"):
        viewer.view("sod", {}, size="big")
    monkeypatch.setattr(window, "vulkan_available", lambda: True)
    monkeypatch.setattr(window.sys, "platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(BackendError, match="no display"):
        viewer.view("sod", {"n": 100})
    # with a display, the runtime starts and then the scene's keys are checked
    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setattr(window.runtime, "init", lambda *a, **k: {})
    with pytest.raises(ConfigError, match="unknown parameter"):
        viewer.view("sod", {"nope": 1}, size="320x200")


# ---------------------------------------------------------------------------
# window size, start-up order, side-by-side models


def test_window_fits_the_screen():
    from taichi_sph.render.window import FALLBACK_SCREEN, fit_to_screen, screen_size
    for screen in ((1280, 720), (1280, 1024), (1920, 1080), (3840, 2160), (1024, 600)):
        for panels in (1, 3):
            fw, fh, panel = fit_to_screen(screen, panels)
            assert fw + panel <= screen[0] and fh <= screen[1]
            assert fw >= 0.5 * (screen[0] - panel)          # the map gets most of it
    assert FALLBACK_SCREEN == (1280, 720)
    w, h = screen_size()
    assert w > 0 and h > 0


def test_view_starts_taichi_before_building_the_scene(monkeypatch):
    """A scene may run Taichi while it is built (an SPH glass): view must
    start the runtime first, as run does."""
    import taichi_sph.scene as scene_mod
    order = []

    class Stop(Exception):
        pass

    def fake_build(name, sets):
        order.append("build")
        raise Stop

    monkeypatch.setattr(window, "vulkan_available", lambda: True)
    monkeypatch.setenv("DISPLAY", ":99")
    monkeypatch.setattr(window.runtime, "init", lambda *a, **k: order.append("init") or {})
    monkeypatch.setattr(scene_mod, "build_scene", fake_build)
    with pytest.raises(Stop):
        viewer.view("kelvin_helmholtz", {"lattice": "glass"}, size="320x200")
    assert order == ["init", "build"]
    with pytest.raises(ConfigError, match="2 to 4"):
        viewer.view("sod", {}, compare="mg83")
    with pytest.raises(ConfigError, match="unknown viscosity model"):
        viewer.view("sod", {}, compare="mg83,nonsense")


def test_compare_controller_same_time_shared_limits(ti_cpu):
    from taichi_sph.render.compare import CompareController
    cc = CompareController(build_scene("sod", {"n": 100}), "mg83,cd10", size=(480, 200),
                           paused=True)
    try:
        assert [c.state.model for c in cc.panels] == ["mg83", "cd10"]
        cc.set_paused(False)
        for _ in range(4):
            cc.tick()
        assert cc.panels[0].t == cc.panels[1].t > 0            # the same time in both
        img = cc.frame()
        assert img.shape == (200, 480, 3)
        assert cc.panels[0]._limits is cc.panels[1]._limits is cc.limits
        a, b = (region(img, r) for r in cc.plot_rects())
        assert a.shape == b.shape
        assert "L1(rho)" in cc.label(0) and cc.label(1).startswith("cd10")
        from taichi_sph.run_metrics import scene_metrics
        l1 = scene_metrics(cc.panels[0].sim, cc.scene)["L1_rho"]     # the run record's L1
        assert f"L1(rho) = {l1:.3e}" in cc.label(0)
        assert any(cc.label(1) in line for line in cc.captions)      # listed in the panel
        # sliders: one panel, or all that have the tunable
        cc.set_target(0)
        cc.set_tunable("alpha", 0.5)
        assert cc.panels[0].state.tunable("alpha") == 0.5
        assert "alpha" not in cc.panels[1].state.tunable_dict or \
            cc.panels[1].state.tunable("alpha") != 0.5
        cc.set_target("all")
        with pytest.raises(ConfigError, match="not a tunable"):
            cc.set_tunable("nonsense", 1.0)
        with pytest.raises(ConfigError, match="target"):
            cc.set_target(5)
        # the widget layer drives it too: a scripted press pauses every panel
        draw_widgets(FakeGui(press={"pause"}), cc)
        assert all(c.state.paused for c in cc.panels)
    finally:
        cc.close()
