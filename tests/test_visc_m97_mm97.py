"""Monaghan 1997 (m97) and Morris & Monaghan 1997 (mm97) viscosities on the Sod tube.

Measured values (Taichi CPU, f64, Sod 1D n=400, t=0.2) sit next to each threshold;
mg83 at the same resolution gives L1_rho = 3.53e-3.
"""
import numpy as np
import pytest

from conftest import run_scene
from taichi_sph.config import ConfigError
from taichi_sph.exact.riemann import RiemannState, solve_riemann

N = 400
SOD = solve_riemann(RiemannState(1.0, 0.0, 1.0), RiemannState(0.125, 0.0, 0.1), 1.4)
X0 = 0.5
_RUNS: dict = {}
# the runs of `sod_run` live across this file's tests
pytestmark = pytest.mark.shared_runtime


def sod_run(**overrides):
    """One Sod run per distinct set of overrides, shared by the tests of this file."""
    key = tuple(sorted(overrides.items()))
    if key not in _RUNS:
        _RUNS[key] = run_scene("sod", n=N, **overrides)
    return _RUNS[key]


def shock_frame(arrays, t):
    """Exact shock and contact positions, the post-shock h, and x (all at time t)."""
    x = arrays["x"][:, 0]
    x_shock = X0 + SOD.shock_speed_right * t
    x_contact = X0 + SOD.u_star * t
    plateau = (x > x_contact + 0.01) & (x < x_shock - 0.01)
    h_post = float(np.median(arrays["h"][plateau]))
    return x, x_shock, x_contact, h_post


@pytest.mark.parametrize("overrides, limit", [
    (dict(viscosity="m97"), 4.0e-3),                      # measured 3.49e-3
    (dict(viscosity="mm97"), 4.5e-3),                     # measured 3.96e-3
    (dict(viscosity="mm97", pair_form="signal"), 4.7e-3),  # measured 4.07e-3
], ids=["m97", "mm97", "mm97-m97form"])
def test_sod_shock_captured(ti_cpu, overrides, limit):
    m = sod_run(**overrides).record["metrics"]
    assert m["L1_rho"] < limit
    assert m["L1_rho"] < 1.5 * 3.53e-3          # within 1.5x of mg83 at n=400
    assert m["postshock_osc"] < 0.02            # measured 3.8e-3, 4.6e-3, 1.2e-2


def test_mm97_alpha_rises_at_shock_and_decays_behind(ti_cpu):
    res = sod_run(viscosity="mm97")
    a = res.sim.arrays()
    alpha, h = a["alpha"], a["h"]
    live = a["frozen"] == 0
    x, xs, xc, hp = shock_frame(a, res.sim.t)
    a_min, a_max, decay = 0.1, 1.5, 0.1
    # the source drives alpha up where the flow converges
    near = np.abs(x - xs) < 2.0 * hp
    assert alpha[near].max() > 0.55                 # measured 0.666 (0.44 alpha_max)
    assert alpha[near].mean() > 0.45                # measured 0.58
    # far (> 10 h) behind the shock, before the contact, it has decayed
    d = (xs - x) / hp
    assert (xc - xs) / hp < -20.0                   # the plateau is ~29 h long
    far = (d > 10.0) & (d < 20.0)
    assert alpha[far].max() < 0.32                  # measured 0.27
    assert alpha[far].max() < 0.5 * alpha[near].max()
    # ... at the MM97 rate: a particle d behind the shock was shocked d/(v_s - u*) ago,
    # so alpha - alpha_min ~ exp(-d / L) with L = h (v_s - u*) / (C c_2)
    c2 = np.sqrt(1.4 * SOD.p_star / SOD.rho_star_right)
    L_pred = (SOD.shock_speed_right - SOD.u_star) / (decay * c2)   # 6.52 h
    fit = (d > 5.0) & (d < 20.0)
    slope = np.polyfit(d[fit], np.log(alpha[fit] - a_min), 1)[0]
    assert -1.0 / slope == pytest.approx(L_pred, rel=0.15)         # measured 6.82 h (+4.5 %)
    # undisturbed gas ahead of the shock stays at alpha_min (its initial value)
    ahead = live & (x > xs + 6.0 * h)
    assert ahead.sum() >= 4
    assert alpha[ahead].min() >= a_min - 1e-12
    assert alpha[ahead].max() - a_min < 2e-3        # measured 1.3e-3 (shock precursor)
    assert alpha.min() >= a_min - 1e-12 and alpha.max() <= a_max + 1e-12


def test_mm97_update_is_exact_for_large_dt(ti_cpu):
    """dt >> tau: one update lands on the equilibrium min(alpha_min + S tau, alpha_max)."""
    sim = sod_run(viscosity="mm97").sim
    saved = sim.get("alpha")
    try:
        sim.models.run(1e6)
        a = sim.arrays()
        tau = a["h"] / (0.1 * a["c"])
        eq = np.minimum(0.1 + np.maximum(-a["div_v"], 0.0) * tau, 1.5)
        live = a["frozen"] == 0
        np.testing.assert_allclose(a["alpha"][live], eq[live], rtol=1e-12, atol=1e-14)
        assert np.any(eq[live] == 1.5) and np.any(eq[live] == 0.1)   # both ends reached
    finally:
        sim.state.set("alpha", saved)


def test_rosswog00_source_stays_bounded(ti_cpu):
    from taichi_sph.runner import run
    from taichi_sph.scene import build_scene
    a_min, a_max, decay = 0.1, 1.5, 0.1
    sc = build_scene("sod", {"n": N, "viscosity": "mm97", "source": "rosswog00",
                             "initial": "alpha_max"})
    lo, hi = [np.inf], [-np.inf]

    def track(sim):
        al = sim.get("alpha")
        lo[0] = min(lo[0], al.min())
        hi[0] = max(hi[0], al.max())

    res = run(sc, None, progress=False, on_step=track)
    assert lo[0] >= a_min and hi[0] <= a_max          # every step, every particle
    assert res.record["metrics"]["L1_rho"] < 4.5e-3   # measured 3.96e-3
    a = res.sim.arrays()
    x, xs, _, _ = shock_frame(a, res.sim.t)
    # with S = 0 the update is exact: alpha_min + (alpha_max - alpha_min) exp(-t C c / h)
    ahead = (a["frozen"] == 0) & (x > xs + 6.0 * a["h"])
    pred = a_min + (a_max - a_min) * np.exp(-res.sim.t * decay * a["c"] / a["h"])
    assert ahead.sum() >= 4
    np.testing.assert_allclose(a["alpha"][ahead], pred[ahead], atol=2e-3)  # measured 4e-4
    # dt >> tau lands on the equilibrium (alpha_min/tau + D alpha_max) / (1/tau + D)
    res.sim.models.run(1e6)
    b = res.sim.arrays()
    inv_tau = decay * b["c"] / b["h"]
    D = np.maximum(-b["div_v"], 0.0)
    eq = (a_min * inv_tau + D * a_max) / (inv_tau + D)
    live = b["frozen"] == 0
    np.testing.assert_allclose(b["alpha"][live], eq[live], rtol=1e-12)


@pytest.mark.parametrize("overrides, key", [
    ({"viscosity": "mm97", "alpha_min": -1}, "alpha_min"),
    ({"viscosity": "mm97", "alpha_max": 11}, "alpha_max"),
    ({"viscosity": "mm97", "decay": 0}, "decay"),
    ({"viscosity": "mm97", "source": "cd10"}, "source"),
    ({"viscosity": "mm97", "pair_form": "x"}, "pair_form"),
    ({"viscosity": "m97", "beta": -1}, "beta"),
    ({"viscosity": "m97", "alpha_min": 0.1}, "alpha_min"),   # not a key of m97
])
def test_bad_parameters_name_the_key(overrides, key):
    from taichi_sph.scene import build_scene
    with pytest.raises(ConfigError, match=key):
        build_scene("sod", overrides)


def test_alpha_min_above_alpha_max_is_rejected(ti_cpu):
    from taichi_sph.scene import build_scene
    # rejected while the scene is built, before anything is allocated
    with pytest.raises(ConfigError, match="alpha_min=2.0 must not exceed alpha_max=1.5"):
        build_scene("sod", {"n": 32, "viscosity": "mm97", "alpha_min": 2.0})
