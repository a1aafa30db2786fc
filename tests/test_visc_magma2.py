"""MAGMA2 (taichi_sph/viscosity/magma2.py): the entropy trigger of Rosswog (2020,
ApJ 898, 60, eqs. 15-20) against the formulas computed here from the state, its
per-particle viscous pressures (eqs. 7-8) pair by pair, conservation, Sod against
the exact solution and mg83, and the trigger's two sides: on at a shock, off in a
smooth wave."""
import numpy as np
import pytest

from conftest import run_scene
from taichi_sph.config import ConfigError
from taichi_sph.engine import Particles, Simulation
from taichi_sph.exact.riemann import RiemannState, solve_riemann
from taichi_sph.physics import Physics
from taichi_sph.scene import build_scene
from test_visc_forms import (all_pairs, assert_conserves, assert_pairs_symmetric,
                             pair_values, random_state, reference, sod_l1_against_mg83)

SOD = solve_riemann(RiemannState(1.0, 0.0, 1.0), RiemannState(0.125, 0.0, 0.1), 1.4)
GAMMA = 5 / 3


def test_conserves_momentum_and_energy(ti_cpu):
    assert_conserves("magma2")


@pytest.mark.parametrize("params", [{}, {"form": "mg83"},
                                    {"form": "mg83", "pair_form": "signal"}],
                         ids=["magma2", "mg83-mu", "mg83-signal"])
def test_pair_terms_are_symmetric(ti_cpu, params):
    assert_pairs_symmetric("magma2", params)


# ---- the pair term at a fixed alpha = 1, reconstruction off (grad v = 0) ----
FIXED = {"alpha_min": 1.0, "alpha_max": 1.0}


@pytest.mark.parametrize("form", ["mu", "signal"])
def test_mg83_form_equals_the_reference_pair_by_pair(ti_cpu, form):
    ref, I0, J0, _ = reference(form)                    # mg83 (mu), m97 (signal)
    sim = random_state("magma2", {**FIXED, "form": "mg83", "pair_form": form})
    I, J = all_pairs(sim)
    got = pair_values(sim, I, J)
    sim.close()
    assert np.array_equal(I, I0) and np.array_equal(J, J0)
    assert np.count_nonzero(ref[:, 0]) > 100
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-13)


def test_per_particle_pressures_follow_eqs_7_8(ti_cpu):
    sim = random_state("magma2", {**FIXED, "beta": 2.0})
    I, J = all_pairs(sim)
    got = pair_values(sim, I, J)
    x, v, h, c, rho = (sim.get(k) for k in ("x", "v", "h", "c", "rho"))
    sim.close()
    dx = x[I] - x[J]
    r2 = np.sum(dx * dx, axis=1)
    vx = np.sum((v[I] - v[J]) * dx, axis=1)
    approaching = vx < 0
    # mu_a = h_a v_ab.x_ab / (r^2 + eps h_a^2) (eq. 8, eps = 0.1^2),
    # Pi_ab = sum over a, b of alpha (-c mu + 2 mu^2) / rho (eq. 7, Q / rho^2)
    expect = np.zeros(len(I))
    for k in (I, J):
        mu = h[k] * vx / (r2 + 0.01 * h[k] ** 2)
        expect += (-c[k] * mu + 2.0 * mu * mu) / rho[k]
    expect[~approaching] = 0.0
    assert approaching.sum() > 100
    np.testing.assert_allclose(got[:, 0], expect, rtol=1e-12, atol=1e-13)
    # time-step speed: the common rule alpha (c_a + c_b - beta min(0, w_ab))
    w = vx / np.sqrt(r2)
    np.testing.assert_allclose(got[:, 1], c[I] + c[J] - 2.0 * np.minimum(w, 0.0), rtol=1e-12)


# ---- the trigger, eqs. 15-20, on a gas at rest whose u is changed by hand ----
def gas_at_rest(n=64, **params):
    dx = 1.0 / n
    x = ((np.arange(n) + 0.5) * dx)[:, None]
    parts = Particles(x=x, v=np.zeros_like(x), m=np.full(n, dx), u=np.ones(n),
                      h=np.full(n, 1.2 * dx), rho=np.ones(n))
    ph = Physics(dim=1, periodic=(True,), gamma=GAMMA, viscosity="magma2",
                 viscosity_params=params)
    sim = Simulation(ph, parts, [1.0])
    sim.start()                                          # seeds s^(n-1)
    return sim


def update_with(sim, u, dt):
    """Set u (storage order), recompute P and c, and run the trigger for a step dt."""
    sim.state.set("u", u)
    sim._neighbours_and_density(0.0)
    sim.models.run(dt)
    return sim.get("alpha")


def smoothstep_alpha(epsdot, alpha_max=1.0, lo=1e-4, hi=5e-2):
    x = np.clip((np.log(epsdot) - np.log(lo)) / (np.log(hi) - np.log(lo)), 0.0, 1.0)
    return alpha_max * (6 * x**5 - 15 * x**4 + 10 * x**3)


def test_alpha_follows_the_entropy_rate(ti_cpu):
    sim = gas_at_rest()
    n = sim.state.n
    dt = 1e-3
    h = sim.get("h")
    # at fixed rho, s = P / rho^gamma scales with u: delta is the relative entropy change
    epsdot = np.geomspace(1e-5, 1.0, n)
    u_new = np.ones(n)
    tau = 0.5 * sim.kernel.zeta * h / np.sqrt(GAMMA * (GAMMA - 1.0) * u_new)  # h / c, h = H/2
    delta = epsdot * dt / tau
    alpha = update_with(sim, 1.0 + delta, dt)
    tau = 0.5 * sim.kernel.zeta * h / sim.get("c")
    expect = smoothstep_alpha(np.abs(delta) / 1.0 * tau / dt)
    np.testing.assert_allclose(alpha, expect, rtol=1e-9, atol=1e-12)
    assert alpha.min() == 0.0 and alpha.max() == 1.0          # both ends of eq. 20 reached
    assert 0.2 < alpha[np.argmin(np.abs(epsdot - np.sqrt(5e-6)))] < 0.8
    # no further change of s: alpha decays by eq. 17, d alpha/dt = -alpha / (30 tau)
    u_now = sim.get("u")
    again = update_with(sim, u_now, dt)
    np.testing.assert_allclose(again, alpha * np.exp(-dt / (30.0 * tau)), rtol=1e-9,
                               atol=1e-15)
    sim.close()


def test_a_step_cut_short_is_merged_with_the_next(ti_cpu):
    sim = gas_at_rest()
    n = sim.state.n
    dt = 1e-3
    update_with(sim, np.ones(n), dt)                     # one full, quiet step
    # a relative change of 1e-9 in a step of 1e-6 dt alone would read as
    # epsdot = 1e-3 tau / dt = 1.8e-2 (alpha 0.95); merged with the next full step
    # the rate is 1e-9 tau / dt: no trigger
    short = update_with(sim, np.full(n, 1.0 + 1e-9), 1e-6 * dt)
    assert short.max() == 0.0
    full = update_with(sim, sim.get("u"), dt)
    assert full.max() == 0.0
    # ... while a real entropy jump in a full step still fires
    assert update_with(sim, 1.01 * sim.get("u"), dt).min() > 0.99
    sim.close()


# ---- on at a shock, off in smooth flow ----
def test_sod_l1_and_alpha_at_the_shock(ti_cpu):
    # measured at n = 200: L1(rho) 7.5e-3 against mg83's 6.3e-3 (exact solution);
    # alpha 0.999 at the shock, 3e-5 in the undisturbed gas
    l1, l1_ref, res = sod_l1_against_mg83("magma2", n=200, factor=1.5)
    assert res.record["metrics"]["postshock_osc"] < 0.015
    a = res.sim.arrays()
    x, alpha = a["x"][:, 0], a["alpha"]
    live = a["frozen"] == 0
    xs = 0.5 + SOD.shock_speed_right * res.sim.t
    assert alpha[live & (np.abs(x - xs) < 0.03)].max() > 0.9
    quiet = live & (x < 0.15)
    assert quiet.sum() > 20 and alpha[quiet].max() < 0.01


def test_smooth_wave_does_not_trigger(ti_cpu):
    # a nonlinear but smooth sound wave (amplitude 1e-2): the entropy changes too
    # little for eq. 20 (measured: alpha = 0 everywhere), so the viscosity stays off
    res = run_scene("sound_wave", n=100, t_end=0.5, amp=1e-2, viscosity="magma2")
    assert res.sim.get("alpha").max() < 1e-3
    ref = run_scene("sound_wave", n=100, t_end=0.5, amp=1e-2, viscosity="mg83")
    rate, rate_mg83 = (r.record["metrics"]["damping_rate"] for r in (res, ref))
    assert rate_mg83 > 0.02 and rate < 0.05 * rate_mg83       # measured 4.4e-4 vs 5.9e-2 at this amplitude


# ---- refusals and layout ----
def test_isothermal_gas_is_refused():
    with pytest.raises(ConfigError, match="viscosity=magma2 and eos=isothermal.*eos=ideal"):
        Physics(dim=1, eos="isothermal", viscosity="magma2")


def test_thresholds_out_of_order_are_refused(ti_cpu):
    with pytest.raises(ConfigError, match="eps_low=0.1 must not exceed eps_high=0.05"):
        Physics(dim=1, viscosity="magma2", viscosity_params={"eps_low": 0.1})
    sim = gas_at_rest(n=16)                      # ... and as a run-time tunable
    with pytest.raises(ConfigError, match="eps_low=0.1 must not exceed eps_high=0.05"):
        sim.set_tunable("eps_low", 0.1)
    sim.close()


def test_memory_estimate_matches_the_allocation(ti_cpu):
    from taichi_sph.memory import bytes_per_particle
    sc = build_scene("sod", dict(n=60, viscosity="magma2"))
    est = bytes_per_particle(sc.physics, "f64", has_frozen=True, guard=True,
                             n=sc.particles.n)
    with Simulation(sc.physics, sc.particles, sc.box, guard=True) as sim:
        assert sim.state.nbytes() / sim.state.n == pytest.approx(est, rel=1e-12)
