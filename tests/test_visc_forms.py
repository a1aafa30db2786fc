"""Pair form and switch decoupled (`pair_form`), and the one time-step rule.

With its alpha held fixed, every switched model's mu form must give mg83's Pi_ab
and its signal form m97's, pair by pair (with the reconstruction switched off by a
zero velocity gradient, Phi_ab = 0).  The Courant signal speed must not depend on
the form at equal alpha, beta, and must grow with alpha
(taichi_sph/viscosity/_forms.py, integrator.py).
"""
import numpy as np
import pytest
import taichi as ti

from conftest import viscosity_models

from taichi_sph.config import ConfigError
from taichi_sph.engine import Particles, Simulation
from taichi_sph.physics import Physics
from taichi_sph.viscosity import viscosity_class

# models and the parameters that hold alpha at 1 (beta = 2 everywhere)
FIXED = {
    "mg83": {},
    "m97": {},
    "mm97": {"alpha_min": 1.0, "alpha_max": 1.0},
    "cd10": {"alpha_min": 1.0, "alpha_max": 1.0},
    "rosswog15": {},
    "recon_cd": {"alpha_min": 1.0, "alpha_max": 1.0, "alpha_noise": 1.0},
    "wadsley17": {"alpha_min": 1.0, "alpha_max": 1.0, "beta": 2.0},
    "sphenix22": {"alpha_min": 1.0, "alpha_max": 1.0, "beta": 2.0, "balsara_factor": False},
    "magma2": {"alpha_min": 1.0, "alpha_max": 1.0, "form": "mg83"},
}
# models whose pair term cannot be brought to mg83's / m97's by their parameters, and why
NOT_FIXED = {
    "recon_ws": "its pair alpha carries a Balsara weight that no parameter turns off",
    "remix25": "its jump is reconstructed by 1 - B_a, which no parameter turns off",
}


def test_form_table_covers_every_registered_model():
    from taichi_sph.viscosity import VISCOSITIES
    assert set(FIXED) | set(NOT_FIXED) == set(VISCOSITIES.names())
    assert not set(FIXED) & set(NOT_FIXED)


def random_state(viscosity, params, n=10, seed=3):
    """A 2D jittered lattice (open box) with random velocities and sound speeds."""
    rng = np.random.default_rng(seed)
    dx = 1.0 / n
    g = (np.arange(n) + 0.5) * dx
    x = np.stack([a.ravel() for a in np.meshgrid(g, g, indexing="ij")], axis=1)
    x += 0.15 * dx * rng.uniform(-1, 1, x.shape)
    v = rng.normal(size=x.shape)
    u = rng.uniform(0.5, 2.0, len(x))
    parts = Particles(x=x, v=v, m=np.full(len(x), dx * dx), u=u,
                      h=np.full(len(x), 1.2 * dx), rho=np.ones(len(x)))
    ph = Physics(dim=2, viscosity=viscosity, viscosity_params=params, gamma=5 / 3)
    sim = Simulation(ph, parts, [1.0, 1.0])
    sim.start()
    return sim


def all_pairs(sim):
    x = sim.get("x")
    h = sim.get("h")
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
    hmax = np.maximum(h[:, None], h[None, :])
    i, j = np.nonzero((d > 0) & (d < sim.kernel.zeta * hmax))
    return i.astype(np.int32), j.astype(np.int32)


@ti.kernel
def _pairs(visc: ti.template(), s: ti.template(), I: ti.types.ndarray(),
           J: ti.types.ndarray(), out: ti.types.ndarray()):
    for k in range(I.shape[0]):
        i = I[k]
        j = J[k]
        dx = s.x[i] - s.x[j]
        pi_ab, vs = visc.pair(i, j, dx, dx.norm(), s.v[i] - s.v[j])
        out[k, 0] = pi_ab
        out[k, 1] = vs


def pair_values(sim, I, J):
    """(Pi_ab, v_visc,ab) for each pair; reconstruction off (grad v = 0) where present."""
    if sim.state.has("grad_v"):
        sim.state.set("grad_v", 0.0)
    out = np.zeros((len(I), 2))
    _pairs(sim.viscosity, sim.state, I, J, out)
    return out


def evaluate(viscosity, params, form):
    sim = random_state(viscosity, {**params, "pair_form": form})
    I, J = all_pairs(sim)
    vals = pair_values(sim, I, J)
    scheme = sim.scheme()
    # the pairs named by particle ID, in one order: a model with neighbour-sum hooks
    # leaves start() with its fields in cell order, one without in the order given
    pid = sim.get("pid")
    sim.close()
    I, J = pid[I], pid[J]
    order = np.lexsort((J, I))
    return vals[order], I[order], J[order], scheme


_REF: dict = {}


def reference(form):
    """mg83 in the mu form, m97 in the signal form: the references of each form."""
    if form not in _REF:
        _REF[form] = evaluate("mg83" if form == "mu" else "m97", {}, form)
    return _REF[form]


@pytest.mark.parametrize("form", ["mu", "signal"])
@pytest.mark.parametrize("model", list(FIXED))
def test_fixed_alpha_form_equals_reference_pair_by_pair(ti_cpu, model, form):
    ref, I0, J0, _ = reference(form)
    got, I, J, scheme = evaluate(model, FIXED[model], form)
    assert np.array_equal(I, I0) and np.array_equal(J, J0)
    approaching = ref[:, 0] != 0.0
    assert approaching.sum() > 100                      # the test sees real pairs
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-13)
    assert scheme["viscosity:pair_form"] == form


def test_forms_differ_and_pi_is_symmetric(ti_cpu):
    mu, I, J, _ = reference("mu")
    sig, _, _, _ = reference("signal")
    approaching = mu[:, 0] > 0.0
    # the two forms are really different pair terms ...
    assert np.max(np.abs(mu[approaching, 0] - sig[approaching, 0])) > 0.1
    # ... with the same time-step speed at equal alpha, beta
    np.testing.assert_allclose(mu[:, 1], sig[:, 1], rtol=1e-12)
    # Pi_ab = Pi_ba
    key = {(a, b): k for k, (a, b) in enumerate(zip(I, J))}
    back = np.array([key[(b, a)] for a, b in zip(I, J)])
    for vals in (mu, sig):
        np.testing.assert_allclose(vals[:, 0], vals[back, 0], rtol=1e-12, atol=1e-14)


def test_default_form_is_the_papers(ti_cpu):
    expect = {"mg83": "mu", "m97": "signal", "mm97": "mu", "cd10": "signal",
              "rosswog15": "mu", "recon_cd": "mu", "wadsley17": "signal",
              "sphenix22": "signal", "magma2": "mu", "recon_ws": "signal",
              "remix25": "mu"}
    for name, form in expect.items():
        assert viscosity_class(name).params["pair_form"].default == form


@pytest.mark.parametrize("model", viscosity_models(include_none=False))
def test_bad_pair_form_names_the_choices(model):
    with pytest.raises(ConfigError, match="pair_form.*mu.*signal"):
        Physics(dim=1, viscosity=model, viscosity_params={"pair_form": "mg83"})


def test_magma2_pressures_need_the_mu_form():
    with pytest.raises(ConfigError, match="form=magma2.*pair_form=mu"):
        Physics(dim=1, viscosity="rosswog15",
                viscosity_params={"form": "magma2", "pair_form": "signal"})


# ---- one time-step rule ----
def colliding(viscosity, params, n=64):
    """1D open tube, two cold streams colliding at Mach ~4: a viscosity-limited step."""
    dx = 1.0 / n
    x = ((np.arange(n) + 0.5) * dx)[:, None]
    v = np.where(x < 0.5, 1.0, -1.0)
    parts = Particles(x=x, v=v, m=np.full(n, dx), u=np.full(n, 0.05),
                      h=np.full(n, 1.2 * dx), rho=np.ones(n))
    ph = Physics(dim=1, gamma=5 / 3, viscosity=viscosity, viscosity_params=params)
    sim = Simulation(ph, parts, [1.0])
    sim.start()
    return sim


def courant_dt(sim):
    return sim.physics.cfl * float(np.min(sim.get("h") / sim.get("vsig")))


@pytest.mark.parametrize("model", ["mg83", "mm97", "cd10"])
def test_courant_step_is_the_same_for_both_forms(ti_cpu, model):
    params = FIXED[model]
    dts, vsigs = [], []
    for form in ("mu", "signal"):
        sim = colliding(model, {**params, "pair_form": form})
        dts.append(courant_dt(sim))
        vsigs.append(sim.get("vsig"))
        assert sim.dt_next <= dts[-1] * (1 + 1e-12)
        sim.close()
    np.testing.assert_allclose(vsigs[0], vsigs[1], rtol=1e-12)
    assert dts[0] == pytest.approx(dts[1], rel=1e-12)


def test_mg83_and_m97_take_the_same_courant_step(ti_cpu):
    a = colliding("mg83", {})
    b = colliding("m97", {})
    assert courant_dt(a) == pytest.approx(courant_dt(b), rel=1e-12)
    a.close()
    b.close()


def test_larger_alpha_cuts_the_step(ti_cpu):
    dts = {}
    for alpha in (1.0, 2.0):
        sim = colliding("cd10", {"alpha_min": alpha, "alpha_max": alpha})
        dts[alpha] = courant_dt(sim)
        sim.close()
    # at the collision the viscous speed alpha (c_a + c_b - beta w) dominates the
    # sound speed (c ~ 0.24, |w| = 2): doubling alpha halves the Courant step there
    assert dts[2.0] == pytest.approx(0.5 * dts[1.0], rel=1e-9)


# ---- shared by the model tests (test_visc_<model>.py) ----
def periodic_sod(viscosity, params=None, n=200, t_end=0.1):
    """A periodic double Sod tube on [0, 1): rho, P = 1, 1 in [0.25, 0.75), 0.125, 0.1
    outside, equal masses (denser spacing in the middle), gamma = 1.4.  With no walls
    total momentum and energy are conserved by the scheme itself."""
    from taichi_sph.scene import Scene
    gamma = 1.4
    n_in = int(round(n * 8 / 9))             # mass 0.5 inside, 0.0625 outside
    n_out = n - n_in
    x_in = 0.25 + (np.arange(n_in) + 0.5) * (0.5 / n_in)
    x_out = 0.75 + (np.arange(n_out) + 0.5) * (0.5 / n_out)
    x = np.mod(np.concatenate([x_in, x_out]), 1.0)[:, None]
    inside = (x[:, 0] >= 0.25) & (x[:, 0] < 0.75)
    m = np.full(n, (0.5 + 0.0625) / n)
    rho = np.where(inside, 1.0, 0.125)
    P = np.where(inside, 1.0, 0.1)
    u = P / ((gamma - 1.0) * rho)
    ph = Physics(dim=1, periodic=(True,), gamma=gamma, viscosity=viscosity,
                 viscosity_params=params or {})
    h = 1.2 * m / rho
    parts = Particles(x=x, v=np.zeros_like(x), m=m, u=u, h=h, rho=rho)
    return Scene("periodic_sod", {}, ph, parts, np.array([1.0]), t_end=t_end)


def assert_conserves(viscosity, params=None):
    from taichi_sph.runner import run
    res = run(periodic_sod(viscosity, params), None, progress=False)
    c = res.record["conservation"]
    assert abs(c["momentum_change"][0]) < 1e-12            # pairwise antisymmetric forces
    assert abs(c["energy_rel"]) < 1e-3                      # time-integration accuracy
    heat = res.record["av_dissipated"][-1]["energy"]
    assert heat > 0.0                                       # the viscosity acted
    return res


def assert_pairs_symmetric(viscosity, params=None, seed=5):
    """Pi_ab = Pi_ba and v_visc,ab = v_visc,ba for random states and random alphas."""
    sim = random_state(viscosity, params or {}, seed=seed)
    rng = np.random.default_rng(seed)
    if sim.state.has("alpha"):
        sim.state.set("alpha", rng.uniform(0.1, 2.0, sim.state.n))
    I, J = all_pairs(sim)
    out = np.zeros((len(I), 2))
    _pairs(sim.viscosity, sim.state, I, J, out)
    key = {(a, b): k for k, (a, b) in enumerate(zip(I, J))}
    back = np.array([key[(b, a)] for a, b in zip(I, J)])
    assert np.count_nonzero(out[:, 0]) > 100
    np.testing.assert_allclose(out[:, 0], out[back, 0], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(out[:, 1], out[back, 1], rtol=1e-12, atol=1e-14)
    sim.close()


def sod_l1_against_mg83(viscosity, n=200, factor=1.5, **overrides):
    """L1(rho) of the Sod tube (exact solution, scene metric) for this model and for
    mg83 in the same session; returns both and the run of the model."""
    from conftest import fresh_runtime, run_scene
    # the reference first, each run first on its runtime: the mg83 run is the same in
    # every model's test and loads its kernels from the cache after the first
    ref = run_scene("sod", n=n, viscosity="mg83")
    l1_ref = ref.record["metrics"]["L1_rho"]
    ref.sim.close()
    fresh_runtime()
    res = run_scene("sod", n=n, viscosity=viscosity, **overrides)
    l1 = res.record["metrics"]["L1_rho"]
    assert l1 < factor * l1_ref, (l1, l1_ref)
    return l1, l1_ref, res
