"""Gasoline2 shock detector (taichi_sph/viscosity/wadsley17.py): conservation,
pair symmetry, the detector's defining property -- alpha stays at its floor in
uniform compression, where cd10 switches on -- and L1(rho) on Sod against mg83."""
import numpy as np
import pytest

from taichi_sph.engine import Particles, Simulation
from taichi_sph.exact.riemann import RiemannState, solve_riemann
from taichi_sph.physics import Physics
from test_visc_forms import assert_conserves, assert_pairs_symmetric, sod_l1_against_mg83

SOD = solve_riemann(RiemannState(1.0, 0.0, 1.0), RiemannState(0.125, 0.0, 0.1), 1.4)


def test_conserves_momentum_and_energy(ti_cpu):
    assert_conserves("wadsley17")


@pytest.mark.parametrize("form", ["signal", "mu"])
def test_pair_terms_are_symmetric(ti_cpu, form):
    assert_pairs_symmetric("wadsley17", {"pair_form": form})


def strengthening(viscosity, axes, n=24, k0=1.0, k1=1.5, dt=1e-3, hot_axis=None, **params):
    """alpha after one update in which a linear compression v_i = -k (x_i - 1/2) on
    `axes` strengthens from k0 to k1 (so d(div v)/dt < 0), on a cold 2D lattice whose
    u rises along `hot_axis` (a pressure gradient; none: uniform u); returns alpha on
    the particles more than 2 supports from the open edges."""
    dx = 1.0 / n
    g = (np.arange(n) + 0.5) * dx
    x = np.stack([a.ravel() for a in np.meshgrid(g, g, indexing="ij")], axis=1)
    mask = np.array([k in axes for k in range(2)], dtype=float)
    parts = Particles(x=x, v=-k0 * (x - 0.5) * mask, m=np.full(len(x), dx * dx),
                      u=1e-4 * (1.0 if hot_axis is None else 1.0 + x[:, hot_axis]),
                      h=np.full(len(x), 1.2 * dx), rho=np.ones(len(x)))
    sim = Simulation(Physics(dim=2, viscosity=viscosity, gamma=5 / 3,
                             viscosity_params=params), parts, [1.0, 1.0])
    sim.start()                                   # seeds the detector's history
    sim.state.set("v", -k1 * (sim.get("x") - 0.5) * mask)   # (particles are reordered)
    sim._neighbours_and_density(0.0)              # gradients of the new velocities
    sim.models.run(dt)
    a = sim.arrays()
    inner = np.max(np.abs(a["x"] - 0.5), axis=1) < 0.5 - 4.0 * np.max(a["h"])
    sim.close()
    return a["alpha"][inner]


def test_alpha_stays_at_floor_in_uniform_compression(ti_cpu):
    iso = strengthening("wadsley17", axes=(0, 1))
    assert len(iso) >= 16
    # D = 0 in any isotropic linear compression, however fast it strengthens
    assert iso.max() < 1e-6
    # cd10's d(div v)/dt detector fires on the same flow ...
    assert strengthening("cd10", axes=(0, 1)).min() > 0.1
    # ... and wadsley17's fires on a planar compression of the same strength, along
    # the pressure gradient (a shock's compression)
    assert strengthening("wadsley17", axes=(0,), hot_axis=0).min() > 0.1


def test_shock_normal_follows_the_pressure_gradient(ti_cpu):
    # a planar compression across the pressure gradient (v_x = -k x, P rising along y)
    # is no shock to Gasoline2: n along grad P is y, n.(grad v).n = 0 and D = k > 0
    across = strengthening("wadsley17", axes=(0,), hot_axis=1)
    assert len(across) >= 16 and across.max() < 1e-6
    # the strain-axis reading takes n along x, the compression, and fires
    assert strengthening("wadsley17", axes=(0,), hot_axis=1, normal="strain").min() > 0.1
    # both readings are blind to isotropic compression, whatever the pressure gradient
    for normal in ("pressure", "strain"):
        iso = strengthening("wadsley17", axes=(0, 1), hot_axis=0, normal=normal)
        assert iso.max() < 1e-6, normal


def test_sod_l1_and_alpha_at_the_shock(ti_cpu):
    l1, l1_ref, res = sod_l1_against_mg83("wadsley17", n=200, factor=2.0)
    a = res.sim.arrays()
    x, alpha, h = a["x"][:, 0], a["alpha"], a["h"]
    live = a["frozen"] == 0
    xs = 0.5 + SOD.shock_speed_right * res.sim.t
    near = live & (np.abs(x - xs) < 0.03)
    assert alpha[near].max() > 0.2                      # the detector fires at the shock
    quiet = live & (x < 0.15)
    assert quiet.sum() > 20 and alpha[quiet].max() < 0.02
