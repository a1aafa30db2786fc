"""The test-problem scenes: Toro 123, Leblanc, Woodward-Colella, Sedov, Noh, colliding flows.

Every scene builds, runs a few steps with finite values, writes snapshots (which
checks every particle stays inside the box) and draws its figure; then the
physics each scene exists for, at reduced resolution, with the measured values
beside the thresholds (f64 CPU, cubic spline, MG83 unless stated).
"""
import numpy as np
import pytest

from conftest import run_scene
from taichi_sph.blasts import blast_lattice, deposit_energy, shock_front
from taichi_sph.exact.riemann import RiemannState, solve_riemann
from taichi_sph.ics import fcc_lattice, hexagonal_lattice
from taichi_sph.scene import build_scene

SMOKE = [
    ("toro123", dict(n=200, t_end=0.01)),
    ("leblanc", dict(n=2000, t_end=0.1)),
    ("woodward_colella", dict(n=100, t_end=0.002)),
    ("woodward_colella", dict(n=100, t_end=0.002, walls="frozen")),
    ("sedov", dict(dim=1, n=100, t_end=0.01)),
    ("sedov", dict(dim=2, n=32, t_end=0.01)),
    ("sedov", dict(dim=3, n=16, t_end=0.005)),
    ("noh", dict(dim=1, n=100, t_end=0.05)),
    ("noh", dict(dim=2, n=24, t_end=0.05, r_region=0.2)),
    ("noh", dict(dim=3, n=10, t_end=0.05, r_region=0.2)),
    ("colliding_flows", dict(dim=1, n=100, t_end=0.05)),
    ("colliding_flows", dict(dim=1, n=100, t_end=0.02, isothermal=True)),
    ("colliding_flows", dict(dim=1, n=100, t_end=0.05, density_ratio=4.0, gamma=1.4)),
    ("colliding_flows", dict(dim=2, n=40, t_end=0.05)),
    ("colliding_flows", dict(dim=2, n=60, t_end=0.02, geometry="clouds")),
    ("colliding_flows", dict(dim=3, n=16, t_end=0.03, rows=6)),
]


@pytest.mark.parametrize("name, kw", SMOKE,
                         ids=[f"{n}-" + "-".join(f"{k}{v}" for k, v in kw.items())
                              for n, kw in SMOKE])
def test_scene_builds_runs_and_draws(ti_cpu, tmp_path, name, kw):
    res = run_scene(name, tmp_path, **kw)         # snapshots: coordinates inside the box
    a = res.sim.arrays()
    for key in ("x", "v", "rho", "u", "h", "P"):
        assert np.all(np.isfinite(a[key])), key
    assert np.all(a["rho"] > 0) and np.all(a["h"] > 0)
    rec = res.record
    assert rec["steps"] > 0 and rec["t"] == pytest.approx(kw["t_end"])
    assert rec["conservation"]["mass_rel"] == 0.0
    assert rec["metrics"] and all(np.isfinite(v) for v in rec["metrics"].values()
                                  if isinstance(v, float))
    sc = build_scene(name, kw)
    path = tmp_path / "figure.png"
    sc.figure(a, res.sim.t, sc, path)
    assert path.stat().st_size > 10_000


# ---- set-up helpers (no runs) ----

def test_close_packed_lattices_tile_the_box():
    x = hexagonal_lattice(20, [1.0, 1.0], centre=[0.5, 0.5])
    assert x.shape == (20 * 24, 2) and np.all((x >= 0) & (x < 1))
    assert np.min(np.sum((x - 0.5) ** 2, axis=1)) < 1e-24          # a site at the centre
    d = np.sqrt(np.sum((x[:, None] - x[None]) ** 2, axis=2)) + np.eye(len(x))
    dx, dy = 1 / 20, 1 / 24                 # 24 rows: nearest to 1 / (dx sqrt(3)/2)
    assert d.min() == pytest.approx(min(dx, np.hypot(dx / 2, dy)))
    x3 = fcc_lattice(4, [1.0, 1.0, 1.0])
    assert x3.shape == (256, 3)
    d3 = np.sqrt(np.sum((x3[:, None] - x3[None]) ** 2, axis=2)) + np.eye(256)
    assert d3.min() == pytest.approx(0.25 / np.sqrt(2))             # fcc: a / sqrt(2)
    for dim in (1, 2, 3):                   # about n^d sites per unit volume
        pts = blast_lattice(dim, 20, np.ones(dim), np.full(dim, 0.5))
        assert len(pts) == pytest.approx(20**dim, rel=0.15)     # fcc: 4 * 13^3 = 8788


def test_energy_deposit_sums_to_E():
    x = blast_lattice(2, 50, np.ones(2), np.full(2, 0.5), jitter=0.05)
    m = np.full(len(x), 1.0 / len(x))
    u = deposit_energy(x, m, [0.5, 0.5], 2.5, 0.03, "cubic", 2)
    assert np.sum(m * u) == pytest.approx(2.5, rel=1e-12)
    assert np.count_nonzero(u) < 60                       # only within 2 h_dep


def test_shock_front_of_a_step():
    r = np.linspace(0, 1, 20001)
    rho = np.where(r < 0.5, 1.0 + 3.0 * r / 0.5, 1.0)     # ramp up to 4 at r = 0.5, then 1
    front = shock_front(r, rho, 1.0, dr=0.01)
    assert front["r_peak"] == pytest.approx(0.5, abs=0.01)
    assert front["r_half"] == pytest.approx(0.5, abs=0.01)


def test_colliding_flow_jumps():
    from taichi_sph.scenes.colliding_flows import IsothermalRiemann
    for mach in (2.0, 10.0, 30.0):          # isothermal, equal streams: rho*/rho = s^2
        cs = 1.0 / mach
        sol = IsothermalRiemann(RiemannState(1, 1, cs**2), RiemannState(1, -1, cs**2), cs)
        s = 0.5 * (mach + np.sqrt(mach**2 + 4))
        assert sol.rho_star_left == pytest.approx(s**2, rel=1e-9)
        assert sol.u_star == pytest.approx(0.0, abs=1e-12)
        # mass flux through the shock: rho (v0 - S) = rho* (u* - S)
        assert 1.0 - sol.edge_left == pytest.approx(sol.rho_star_left * -sol.edge_left)
    for gamma, strong in ((5 / 3, 4.0), (1.4, 6.0)):    # ideal gas: strong-shock limit
        p = 1.0 / (gamma * 1e4**2)
        sol = solve_riemann(RiemannState(1, 1, p), RiemannState(1, -1, p), gamma)
        assert sol.rho_star_left == pytest.approx(strong, rel=1e-4)
    p = 1.0 / (5 / 3 * 100)                 # Mach 10, gamma 5/3: 3.934, below the limit
    sol = solve_riemann(RiemannState(1, 1, p), RiemannState(1, -1, p), 5 / 3)
    assert sol.rho_star_left == pytest.approx(3.9343, rel=1e-4)


# ---- physics ----

def test_toro123_stays_positive(ti_cpu):
    res = run_scene("toro123", n=200)
    a = res.sim.arrays()
    live = a["frozen"] == 0
    # no floor needed; exact centre rho* = 0.0219, u* = 0.217; measured minima
    # rho 0.0226 / u 0.221 at n=1600, rho 0.037 at n=400
    assert np.all(a["rho"][live] > 0.0) and np.all(a["u"][live] > 0.0)
    assert a["rho"][live].min() < 0.08
    assert a["u"][live].min() < 0.45                # measured 0.33 at n=200
    assert res.record["metrics"]["L1_rho"] < 0.02   # measured 0.0025 (n=1600), 0.0045 (800)


def test_sedov_2d_shock_radius(ti_cpu):
    rec = run_scene("sedov", dim=2, n=64).record
    m = rec["metrics"]
    # issue target: shock radius within 3 % in 2D (measured at n=64: peak -1.3 %,
    # shocked-mass radius +1.3 %, half-height +3.5 %; n=100: -0.9 %, +1.3 %, +2.3 %)
    assert abs(m["shock_radius_peak_err"]) < 0.03
    assert abs(m["shock_radius_mass_err"]) < 0.03
    assert abs(m["shock_radius_half_err"]) < 0.05
    assert 2.5 < m["rho_peak"] < 4.2              # measured 2.79 (3.08 at n=100, 3.29 at 140)
    assert abs(rec["conservation"]["energy_rel"]) < 2e-3          # measured 5.5e-4


@pytest.mark.slow
def test_sedov_3d_shock_radius(ti_cpu):
    m = run_scene("sedov", dim=3, n=32).record["metrics"]
    # issue target 3 % in 3D; measured at n=32 (32000 particles, 100 CPU-s): shocked-
    # mass radius +0.33 %, density peak -3.5 %, half-height +6.4 %; rho_peak 2.03
    assert abs(m["shock_radius_mass_err"]) < 0.03
    assert abs(m["shock_radius_peak_err"]) < 0.04
    assert m["rho_peak"] > 1.8


def test_noh_2d_post_shock_density(ti_cpu):
    # r_region 0.3 only trims the inflow the analysis does not use (same metrics)
    m = run_scene("noh", dim=2, n=40, r_region=0.3).record["metrics"]
    # issue target: within 10 % of 16 (measured mean 0.916 of 16 at n=40, 0.889 at 32)
    assert abs(m["rho_post_mean"] - 1.0) < 0.1
    assert abs(m["shock_radius_err"]) < 0.1                        # measured +6.7 %
    # wall heating: measured rho deficit 0.155, u excess 0.149
    assert 0.05 < m["rho_deficit"] < 0.3 and 0.05 < m["u_excess"] < 0.3


def test_colliding_flows_1d_mach10(ti_cpu):
    m = run_scene("colliding_flows", dim=1, n=100).record["metrics"]
    # issue target with AV: < 0.5 % interpenetrate (measured 0) and the post-shock
    # density within 5 % of the jump 3.934 (measured +0.17 % at n=200 and 400)
    assert m["rho_jump_exact"] == pytest.approx(3.9343, rel=1e-4)
    assert m["interpenetration"] < 0.005
    assert m["counterstreaming"] < 0.005
    assert m["rho_post_err"] < 0.05


@pytest.mark.slow
def test_colliding_flows_2d_mach10(ti_cpu):
    m = run_scene("colliding_flows", dim=2, n=100, eta=1.6).record["metrics"]
    # issue target in 2D: the compressed cubic lattice needs ~32 neighbours (eta 1.6):
    # measured rho_post_err 3.8 % (14 % at the default eta 1.2, 8.7 % at 1.4)
    assert m["interpenetration"] < 0.005                           # measured 0
    assert m["rho_post_err"] < 0.05


def test_colliding_flows_without_viscosity_fail_to_stop(ti_cpu):
    # 1D: the streams reflect (equal masses swap velocities) and stream back through
    # themselves: counterstreaming 1.0 (measured), post-shock density 0.54 of the jump
    m = run_scene("colliding_flows", dim=1, n=200, t_end=0.05, viscosity="none").record[
        "metrics"]
    assert m["counterstreaming"] > 0.5
    assert m["rho_post_err"] > 0.3
    # 2D: particles slip past each other: 62 % interpenetrate (measured, n=100, t = 0.1)
    m = run_scene("colliding_flows", dim=2, n=60, t_end=0.1, viscosity="none").record[
        "metrics"]
    assert m["interpenetration"] > 0.3


def test_woodward_colella_mirror_walls(ti_cpu):
    res = run_scene("woodward_colella", n=200, t_end=0.005)
    a = res.sim.arrays()
    x, rho = a["x"][:, 0], a["rho"]
    # the image half mirrors the gas: rho(x) = rho(2 - x) particle by particle
    order, image = np.argsort(x), np.argsort(2.0 - x)
    assert np.allclose(rho[order], rho[image], rtol=1e-6)
    assert abs(res.record["conservation"]["energy_rel"]) < 1e-4


def test_woodward_colella_reference_profile():
    """The shipped converged profile: the dense shell where converged solutions put
    it, and the reference L1 metric measures distance from it."""
    from taichi_sph.scenes import woodward_colella as wc
    ref = wc.reference()
    assert ref is not None and len(ref["x"]) >= 500
    assert np.all(np.diff(ref["x"]) >= 0) and 0.0 <= ref["x"][0] and ref["x"][-1] <= 1.0
    k = int(np.argmax(ref["rho"]))
    assert 0.74 < ref["x"][k] < 0.82 and 5.0 < ref["rho"][k] < 8.0     # shell at ~0.77-0.80
    same = {"x": ref["x"][:, None], "rho": ref["rho"], "v": ref["v"][:, None], "P": ref["P"]}
    assert all(v == 0.0 for v in wc.reference_l1(same, ref).values())
    off = {**same, "rho": ref["rho"] + 0.1}
    assert wc.reference_l1(off, ref)["L1_rho_ref"] == pytest.approx(0.1)
