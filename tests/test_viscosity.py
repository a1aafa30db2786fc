"""Properties every viscosity model must have, and the only-what-is-asked-for rule."""
import dataclasses

import numpy as np
import pytest

from conftest import run_scene, viscosity_models
from pair_checks import pair_asymmetry
from taichi_sph.config import ConfigError
from taichi_sph.engine import Particles, Simulation
from taichi_sph.physics import Physics
from taichi_sph.runner import run
from taichi_sph.scene import Scene
from taichi_sph.viscosity import viscosity_class

SHOCK_MODELS = viscosity_models(include_none=False)      # every model that dissipates


def lattice_2d(n=16, v_fn=None, viscosity="mg83", balsara=False):
    dx = 1.0 / n
    g = (np.arange(n) + 0.5) * dx
    x = np.stack([a.ravel() for a in np.meshgrid(g, g, indexing="ij")], axis=1)
    v = v_fn(x) if v_fn is not None else np.zeros_like(x)
    m = np.full(len(x), dx * dx)
    parts = Particles(x=x, v=v, m=m, u=np.full(len(x), 1.5), h=np.full(len(x), 1.2 * dx),
                      rho=np.ones(len(x)))
    ph = Physics(dim=2, periodic=(True, True), viscosity=viscosity, balsara=balsara)
    return ph, parts


def colliding_periodic(viscosity, n=128):
    """1D periodic box with two streams colliding at 0.5 and at 0 (all forces internal)."""
    dx = 1.0 / n
    x = ((np.arange(n) + 0.5) * dx)[:, None]
    v = np.where(x < 0.5, 1.0, -1.0) + 0.01 * np.sin(2 * np.pi * x * 3)
    parts = Particles(x=x, v=v, m=np.full(n, dx), u=np.full(n, 0.05), h=np.full(n, 1.2 * dx),
                      rho=np.ones(n))
    ph = Physics(dim=1, periodic=(True,), gamma=5 / 3, viscosity=viscosity)
    return Scene("collide", {}, ph, parts, np.array([1.0]), t_end=0.1)


@pytest.mark.parametrize("model", SHOCK_MODELS)
def test_momentum_and_energy_conserved(ti_cpu, model):
    sc = colliding_periodic(model)
    res = run(sc, None, progress=False)
    c = res.record["conservation"]
    # pairwise antisymmetric forces: momentum to round-off (measured <= 1e-15)
    assert abs(c["momentum_change"][0]) < 1e-12
    # AV heat equals the kinetic energy it removes: total energy to time-integration
    # accuracy (measured 2.6e-4 for mg83 and 3.5e-4 for cd10 at Mach ~8; 1.9e-3 for
    # sphenix22, whose beta = 3 and switched alpha act over fewer steps); at half the dt
    # the error must fall, as a time-integration error does
    assert abs(c["energy_rel"]) < 2.5e-3
    if model in ("mg83", "sphenix22"):
        sc.physics = sc.physics.with_overrides(cfl=0.15)
        finer = run(sc, None, progress=False).record["conservation"]["energy_rel"]
        assert abs(finer) < 0.6 * abs(c["energy_rel"])     # measured 0.41 and 0.21
        assert abs(finer) < 1e-3
    series = res.record["av_dissipated"]
    heat = series[-1]["energy"]
    kin_lost = res.record["energy_series"][0]["kinetic"] - res.record["energy_series"][-1]["kinetic"]
    assert heat > 0.05 * kin_lost > 0                  # the AV did real work on the streams
    assert all(b["energy"] >= a["energy"] - 1e-12 for a, b in zip(series, series[1:]))
    # ... because Pi_ab = Pi_ba for every pair of the final, shocked state
    asym, biggest, approaching = pair_asymmetry(res.sim)
    assert approaching > 10 and asym <= 1e-12 * biggest, (asym, biggest)


@pytest.mark.parametrize("model", SHOCK_MODELS)
def test_no_dissipation_in_uniform_translation(ti_cpu, model):
    ph, parts = lattice_2d(v_fn=lambda x: np.tile([0.7, -0.3], (len(x), 1)), viscosity=model)
    sim = Simulation(ph, parts, [1.0, 1.0])
    sim.start()
    for _ in range(5):
        sim.step()
    assert np.max(np.abs(sim.get("du_av"))) < 1e-12
    assert np.max(np.abs(sim.get("u_av"))) < 1e-12
    assert np.allclose(sim.get("v"), [0.7, -0.3], atol=1e-12)


def test_balsara_switch_rotation_and_compression(ti_cpu):
    w = 1.0
    rot = lambda x: w * np.stack([-(x[:, 1] - 0.5), x[:, 0] - 0.5], axis=1)
    comp = lambda x: -0.5 * (x - 0.5)
    for fn, expect in ((rot, 0.0), (comp, 1.0)):
        ph, parts = lattice_2d(n=24, v_fn=fn, balsara=True)
        sim = Simulation(dataclasses.replace(ph, periodic=(False, False)), parts, [1.0, 1.0])
        sim.start()
        x = sim.get("x")
        inner = np.all(np.abs(x - 0.5) < 0.25, axis=1)
        f = sim.get("balsara")[inner]
        assert np.all(np.abs(f - expect) < 0.05), (expect, f.min(), f.max())
        if expect == 1.0:           # the switch keeps Pi_ab = Pi_ba (a pair mean of f)
            asym, biggest, approaching = pair_asymmetry(sim, balsara=True)
            assert approaching > 100 and asym <= 1e-12 * biggest, (asym, biggest)



@pytest.mark.parametrize("viscosity,balsara,field", [("mg83", True, "balsara"),
                                                     ("sphenix22", False, "sphenix_balsara")])
def test_balsara_factor_of_cold_gas_at_rest_is_zero(ti_cpu, viscosity, balsara, field):
    # div v = curl v = 0 and c = 0 (u = 0): f = |div v| / (|div v| + |curl v| + 1e-4 c/h)
    # is 0/0 there; the switch takes 0, as the gradient form does (no compression)
    ph, parts = lattice_2d(n=12, viscosity=viscosity, balsara=balsara)
    parts = dataclasses.replace(parts, u=np.zeros(len(parts.x)))
    sim = Simulation(ph, parts, [1.0, 1.0])
    sim.start()
    f = sim.get(field)
    assert np.all(np.isfinite(f)) and np.all(f == 0.0), (f.min(), f.max())
    assert np.all(sim.get("c") == 0.0)

FIELDS = {
    # model: fields it must add to the core set
    "none": set(),
    "mg83": {"du_av", "u_av"},
    "m97": {"du_av", "u_av"},
    "mm97": {"du_av", "u_av", "alpha", "div_v"},
    "cd10": {"du_av", "u_av", "alpha", "grad_v", "div_a", "cd10_R", "cd10_vsig",
             "cd10_divv_prev", "cd10_msgn"},
    "rosswog15": {"du_av", "u_av", "grad_v"},
    "recon_cd": {"du_av", "u_av", "alpha", "grad_v", "div_a", "cd10_R", "cd10_vsig",
                 "cd10_divv_prev", "cd10_msgn"},
    "wadsley17": {"du_av", "u_av", "alpha", "grad_v", "cd10_R", "cd10_vsig",
                  "cd10_divv_prev", "cd10_msgn", "wadsley_D_prev", "wadsley_D"},
    "sphenix22": {"du_av", "u_av", "alpha", "div_v", "curl_v", "sphenix_balsara",
                  "sphenix_divv_prev"},
    "magma2": {"du_av", "u_av", "alpha", "grad_v", "magma2_s_prev", "magma2_dt_span",
               "magma2_dt_last"},
    "recon_ws": {"du_av", "u_av", "alpha", "grad_v", "cd10_R", "cd10_vsig",
                 "cd10_divv_prev", "cd10_msgn", "wadsley_D_prev", "recon_ws_q",
                 "recon_ws_balsara"},
    "remix25": {"du_av", "u_av", "grad_v", "remix_balsara"},
}


def test_field_table_lists_every_registered_model():
    from taichi_sph.viscosity import VISCOSITIES
    assert set(FIELDS) == {"none", *VISCOSITIES.names()}


@pytest.fixture(scope="module")
def core_fields():
    """The fields of a run without viscosity, built once for the module."""
    from conftest import use_runtime
    use_runtime("cpu", "f64")
    ph, parts = lattice_2d(viscosity="none")
    with Simulation(ph, parts, [1.0, 1.0]) as sim:
        return set(sim.state.fields)


@pytest.mark.parametrize("model", list(FIELDS))
def test_only_the_fields_a_model_needs(ti_cpu, core_fields, model):
    ph, parts = lattice_2d(viscosity=model)
    core = core_fields
    fields = set(Simulation(ph, parts, [1.0, 1.0]).state.fields)
    assert fields - core == FIELDS[model]
    if model == "none":             # nothing for the switch to scale: refused
        with pytest.raises(ConfigError, match="balsara=true and viscosity=none"):
            dataclasses.replace(ph, balsara=True)
    else:
        ph_b = dataclasses.replace(ph, balsara=True)
        fb = set(Simulation(ph_b, parts, [1.0, 1.0]).state.fields)
        assert fb - fields == {"balsara", "div_v", "curl_v"} - fields
    ph_c = ph.with_overrides(conductivity="price08")
    assert set(Simulation(ph_c, parts, [1.0, 1.0]).state.fields) == fields


def test_every_registered_model_declares_params_and_reference():
    for name in viscosity_models():
        cls = viscosity_class(name)
        assert cls.name == name and cls.summary and cls.reference, name
        for key, p in cls.params.items():
            assert p.doc, (name, key)


def test_conductivity_smooths_the_contact_blip(ti_cpu, sod_runs):
    plain = sod_runs(n=200)["record"]["metrics"]                  # blip measured 0.0685
    cond = run_scene("sod", n=200, conductivity="price08").record  # blip measured 0.0151
    assert cond["metrics"]["contact_u_blip"] < 0.5 * plain["contact_u_blip"]
    assert abs(cond["conservation"]["energy_rel"]) < 1e-4
    assert cond["scheme"]["conductivity"] == "price08"
