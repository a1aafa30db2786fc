"""Slope limiters of the reconstructed jump (taichi_sph/viscosity/_forms.py).

In the mean-slope form 1/2 Phi(A) (s_a + s_b), with s = x_ab.(grad v).x_ab and
A = s_a/s_b, minmod must give min(s_a, s_b) and van Leer the harmonic mean
2 s_a s_b/(s_a + s_b) for slopes of the same sign, and 0 for opposite signs;
`minmod_half` (the earlier Phi = min(A, 1/A)) gives (1 + A')/2 min(s_a, s_b).
The expected values are those limiters' textbook definitions (e.g. LeVeque 2002,
Finite Volume Methods, eqs. 6.26-6.29), evaluated here in numpy.
"""
import numpy as np
import pytest
import taichi as ti

from taichi_sph.engine import Particles, Simulation
from taichi_sph.physics import Physics

# slope pairs (s_a, s_b): ratios 1, 2, 1/2, 10, 1/7, opposite signs, one zero, negatives
PAIRS = [(1.0, 1.0), (2.0, 1.0), (1.0, 2.0), (10.0, 1.0), (1.0, 7.0), (-1.5, -0.5),
         (1.0, -1.0), (-2.0, 3.0), (0.0, 1.0), (3.0, 3.0001)]


def two_particle_sim(limiter):
    x = np.array([[0.0], [0.1]])
    parts = Particles(x=x, v=np.zeros_like(x), m=np.full(2, 0.1), u=np.ones(2),
                      h=np.full(2, 0.12), rho=np.ones(2))
    ph = Physics(dim=1, viscosity="rosswog15",
                 viscosity_params={"limiter": limiter, "eta_damping": False})
    sim = Simulation(ph, parts, [10.0])
    sim.start()
    return sim


@ti.kernel
def _phi(visc: ti.template(), s: ti.template(), out: ti.types.ndarray()):
    for _ in range(1):
        dx = s.x[0] - s.x[1]
        out[0] = visc.limited_slopes(0, 1, dx, dx.norm())[0]
        out[1] = visc.limited_slopes(1, 0, -dx, dx.norm())[0]


def reconstructed_slopes(limiter):
    """1/2 Phi (s_a + s_b) and Phi_ab - Phi_ba for each pair of PAIRS."""
    sim = two_particle_sim(limiter)
    dx2 = 0.1 ** 2
    rec, asym = [], []
    for sa, sb in PAIRS:
        # 1D: s = dx^2 (dv/dx), so grad v = s / dx^2
        sim.state.set("grad_v", np.array([[[sa / dx2]], [[sb / dx2]]]))
        out = np.zeros(2)
        _phi(sim.viscosity, sim.state, out)
        rec.append(0.5 * out[0] * (sa + sb))
        asym.append(out[0] - out[1])
    return np.array(rec), np.array(asym)


def minmod(a, b):
    return np.where(a * b > 0.0, np.sign(a) * np.minimum(np.abs(a), np.abs(b)), 0.0)


def harmonic(a, b):
    return np.where(a * b > 0.0, 2.0 * a * b / np.where(a + b == 0, 1.0, a + b), 0.0)


@pytest.mark.parametrize("limiter", ["minmod", "van_leer", "minmod_half"])
def test_reconstructed_slope_is_the_limiter(ti_cpu, limiter):
    rec, asym = reconstructed_slopes(limiter)
    sa, sb = np.array(PAIRS).T
    if limiter == "minmod":
        expect = minmod(sa, sb)
    elif limiter == "van_leer":
        expect = harmonic(sa, sb)
    else:
        a = np.where(sa * sb > 0, np.minimum(sa / np.where(sb == 0, 1, sb),
                                             sb / np.where(sa == 0, 1, sa)), 0.0)
        expect = 0.5 * (1.0 + a) * minmod(sa, sb)
    np.testing.assert_allclose(rec, expect, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(asym, 0.0, atol=1e-14)          # Phi_ab = Phi_ba


def test_old_limiter_was_more_diffusive_than_minmod(ti_cpu):
    # at A = 2 the earlier form reconstructs only 0.75 min(s_a, s_b)
    half, _ = reconstructed_slopes("minmod_half")
    true, _ = reconstructed_slopes("minmod")
    k = PAIRS.index((2.0, 1.0))
    assert true[k] == pytest.approx(1.0, rel=1e-12)
    assert half[k] == pytest.approx(0.75, rel=1e-12)


def test_defaults_use_true_minmod():
    from taichi_sph.viscosity import viscosity_class
    assert viscosity_class("recon_cd").params["limiter"].default == "minmod"
    ph = Physics(dim=1, viscosity="rosswog15", viscosity_params={"limiter": "minmod"})
    assert ph.viscosity_params["limiter"] == "minmod"
