"""The McNally, Lyra & Passy (2012, ApJS 201, 18) Kelvin-Helmholtz set-up:
bands, ramps, uniform pressure, the seeded mode amplitude, its reference curve."""
import numpy as np
import pytest

from conftest import run_scene
from taichi_sph.config import ConfigError
from taichi_sph.scene import build_scene
from taichi_sph.scenes import kelvin_helmholtz as kh
from taichi_sph.scenes import mcnally_kh as mk


def _arrays(sc):
    p = sc.particles
    return {"x": p.x, "v": p.v, "m": p.m, "rho": p.rho, "u": p.u}


def ramp_profile(y, f1, f2, width=0.025):
    """McNally et al. (2012, eqs. 1-2), written out independently of the scene."""
    fm = 0.5 * (f1 - f2)
    y = np.asarray(y)
    return np.select([y < 0.25, y < 0.5, y < 0.75],
                     [f1 - fm * np.exp((y - 0.25) / width), f2 + fm * np.exp((0.25 - y) / width),
                      f2 + fm * np.exp((y - 0.75) / width)],
                     f1 - fm * np.exp((0.75 - y) / width))


def test_mcnally_bands_ramps_and_uniform_pressure():
    sc = build_scene("mcnally_kh", {"n": 24})
    a = _arrays(sc)
    y = a["x"][:, 1]
    gamma = sc.physics.gamma
    assert gamma == pytest.approx(5.0 / 3.0)
    # bands: rho 1 / 2 / 1 and v_x -0.5 / +0.5 / -0.5 away from the interfaces
    centre_out, centre_in = (y < 0.05) | (y > 0.95), np.abs(y - 0.5) < 0.05
    assert np.allclose(a["rho"][centre_out], 1.0, atol=1e-3)
    assert np.allclose(a["rho"][centre_in], 2.0, atol=1e-3)
    assert np.allclose(a["v"][centre_out, 0], -0.5, atol=1e-3)
    assert np.allclose(a["v"][centre_in, 0], 0.5, atol=1e-3)
    # ramps: rho and v_x follow the exponential profiles, 1.5 and 0 at the interfaces
    assert np.allclose(a["rho"], ramp_profile(y, 1.0, 2.0), rtol=1e-12)
    assert np.allclose(a["v"][:, 0], ramp_profile(y, -0.5, 0.5), atol=1e-12)
    # pressure uniform at 2.5; seed v_y = 0.01 sin(4 pi x) everywhere; equal masses
    p = (gamma - 1.0) * a["rho"] * a["u"]
    assert np.allclose(p, 2.5, rtol=1e-12)
    assert np.allclose(a["v"][:, 1], 0.01 * np.sin(4.0 * np.pi * a["x"][:, 0]), atol=1e-15)
    assert np.ptp(a["m"]) == 0.0
    # the particles follow the ramped mass profile: per-band counts as the mass
    # integral of rho over the band (the light bands hold half the mass of the dense one)
    inner = np.abs(y - 0.5) < 0.25
    assert np.count_nonzero(inner) == pytest.approx(2 * np.count_nonzero(~inner), rel=0.02)


def test_mcnally_seed_mode_amplitude_and_reference():
    sc = build_scene("mcnally_kh", {"n": 16})
    assert kh.mode_amplitude(_arrays(sc)) == pytest.approx(0.01, rel=0.03)
    for t, m in mk.REFERENCE:
        assert mk.reference_amplitude(t) == pytest.approx(m, rel=1e-12)
    # between points the reference grows monotonically
    ts = np.linspace(0.5, 1.5, 21)
    assert np.all(np.diff(mk.reference_amplitude(ts)) > 0)
    with pytest.raises(ValueError, match="covers t in"):
        mk.reference_amplitude(2.0)


def test_mcnally_is_the_smooth_uniform_kelvin_helmholtz():
    a = _arrays(build_scene("mcnally_kh", {"n": 20}))
    b = _arrays(build_scene("kelvin_helmholtz", {"n": 20, "smooth": True,
                                                 "perturbation": "uniform", "amp": 0.01}))
    for k in a:
        assert np.array_equal(a[k], b[k])


def test_mcnally_rejects_other_dimensions():
    with pytest.raises(ConfigError, match="dim=2"):
        build_scene("mcnally_kh", {"dim": 3})


def test_mcnally_short_run_metrics_and_figure(ti_cpu, tmp_path):
    res = run_scene("mcnally_kh", tmp_path, n=16, t_end=0.04, dt_out=0.02)
    m = res.record["metrics"]
    # log-linear between (0, 0.0100) and (0.5, 0.0105)
    assert m["mode_amplitude_reference"] == pytest.approx(0.01 * 1.05 ** (0.04 / 0.5), rel=1e-9)
    assert 0.0 < m["mode_amplitude"] < 0.05
    t, amp = mk.mode_history(tmp_path)
    assert list(np.round(t, 6)) == [0.0, 0.02, 0.04]
    sc = build_scene("mcnally_kh", {"n": 16})
    sc.figure(res.sim.arrays(), res.sim.t, sc, tmp_path / "mk.png")
    assert (tmp_path / "mk.png").stat().st_size > 10_000


def test_mcnally_placement_by_masses_reads_the_band_densities(ti_cpu):
    """placement=masses: one lattice, m proportional to the ramped rho; with sharp
    bands the engine's first density pass reads 1 and 2 away from the jumps."""
    from taichi_sph.engine import Particles, Simulation
    from taichi_sph.physics import Physics
    sc = build_scene("mcnally_kh", {"n": 24, "placement": "masses", "kernel": "quintic"})
    a = _arrays(sc)
    y = a["x"][:, 1]
    assert np.allclose(a["rho"], ramp_profile(y, 1.0, 2.0), rtol=1e-12)
    assert np.allclose(a["m"] / a["rho"], a["m"][0] / a["rho"][0], rtol=1e-12)
    assert np.ptp(np.diff(np.unique(np.round(y, 12)))) < 1e-9       # one lattice: even rows
    x, v, m, rho, u, h = kh.shear_layers(48, 0.01, "uniform", False, 0.025, "hexagonal", 0,
                                         "quintic", 5.0 / 3.0, "masses")
    sim = Simulation(Physics(dim=2, periodic=(True, True), kernel="quintic", viscosity="none"),
                     Particles(x=x, v=v, m=m, u=u, h=h, rho=rho, ids=np.arange(len(x))),
                     np.array([1.0, 1.0]), guard=False)
    try:
        sim.start()
        got, yy = sim.get("rho"), sim.get("x")[:, 1]
    finally:
        sim.close()
    out, inner = (yy < 0.03) | (yy > 0.97), np.abs(yy - 0.5) < 0.03
    assert np.count_nonzero(out) > 0 and np.count_nonzero(inner) > 0
    assert np.allclose(got[out], 1.0, rtol=1e-7)
    assert np.allclose(got[inner], 2.0, rtol=1e-7)
    with pytest.raises(ConfigError, match="placement"):
        build_scene("mcnally_kh", {"placement": "mass"})
