"""Tests of the exact solutions against PHYSICS.md ("Test problems") and Toro table 4.3."""
import math

import numpy as np
import pytest

from taichi_sph.exact import (RiemannState, noh_profile, noh_shock_radius, sedov_profile,
                              sedov_xi0, shock_radius, solve_riemann)

S = RiemannState
SOD = (S(1.0, 0.0, 1.0), S(0.125, 0.0, 0.1), 1.4)
TORO = {  # name: (left, right, gamma, p*, u*, rho*L, rho*R, rel. tolerance)
    "sod": (*SOD, 0.30313, 0.92745, 0.42632, 0.26557, 2e-5),
    "123": (S(1, -2, 0.4), S(1, 2, 0.4), 1.4, 1.894e-3, 0.0, 0.02185, 0.02185, 3e-4),
    "test3": (S(1, 0, 1000), S(1, 0, 0.01), 1.4, 460.894, 19.5975, 0.57506, 5.99924, 1e-5),
    "test4": (S(1, 0, 0.01), S(1, 0, 100), 1.4, 46.0950, -6.19633, 5.99242, 0.57511, 1e-5),
    "test5": (S(5.99924, 19.5975, 460.894), S(5.99242, -6.19633, 46.0950), 1.4,
              1691.64, 8.68975, 14.2823, 31.0426, 1e-5),
}
LEBLANC = (S(1.0, 0.0, (2 / 3) * 1.0 * 0.1), S(1e-3, 0.0, (2 / 3) * 1e-3 * 1e-7), 5 / 3)


def sig_equal(x, ref, digits=5):
    """x agrees with ref to `digits` significant digits (half a unit in the last)."""
    return abs(x - ref) <= 0.5 * 10.0 ** (math.floor(math.log10(abs(ref))) - digits + 1)


def gauss_integrate(func, breaks, order=20, panels=8):
    """Composite Gauss-Legendre integral of func over consecutive breakpoints."""
    x, w = np.polynomial.legendre.leggauss(order)
    total = 0.0
    for a, b in zip(breaks[:-1], breaks[1:]):
        edges = np.linspace(a, b, panels + 1)
        for lo, hi in zip(edges[:-1], edges[1:]):
            total += 0.5 * (hi - lo) * np.sum(w * func(0.5 * (hi + lo) + 0.5 * (hi - lo) * x))
    return total


# ----------------------------------------------------------------------------- Riemann
def test_sod_star_state_and_shock_speed():
    sol = solve_riemann(*SOD)
    assert (sol.left_wave, sol.right_wave) == ("rarefaction", "shock")
    for got, ref in [(sol.p_star, 0.30313), (sol.u_star, 0.92745), (sol.rho_star_left, 0.42632),
                     (sol.rho_star_right, 0.26557), (sol.shock_speed_right, 1.7522)]:
        assert sig_equal(got, ref), (got, ref)
    assert sol.shock_speed_left is None and sol.head_speed_right is None


@pytest.mark.parametrize("name", sorted(TORO))
def test_toro_table_4_3(name):
    left, right, gamma, p, u, rl, rr, rel = TORO[name]
    sol = solve_riemann(left, right, gamma)
    assert sol.p_star == pytest.approx(p, rel=rel)
    assert sol.u_star == pytest.approx(u, rel=rel, abs=1e-12)
    assert sol.rho_star_left == pytest.approx(rl, rel=rel)
    assert sol.rho_star_right == pytest.approx(rr, rel=rel)


def test_wave_patterns():
    pattern = {name: (lambda s: (s.left_wave, s.right_wave))(solve_riemann(*TORO[name][:3]))
               for name in TORO}
    assert pattern["123"] == ("rarefaction", "rarefaction")
    assert pattern["test3"] == ("rarefaction", "shock")
    assert pattern["test4"] == ("shock", "rarefaction")
    assert pattern["test5"] == ("shock", "shock")


def test_toro_123_symmetric():
    sol = solve_riemann(*TORO["123"][:3])
    assert sig_equal(sol.p_star, 1.894e-3, 4)
    assert abs(sol.u_star) < 1e-14
    assert sol.head_speed_left == pytest.approx(-sol.head_speed_right)


def test_vacuum_generation_raises():
    with pytest.raises(ValueError, match="vacuum.*positivity"):
        solve_riemann(S(1, -5, 0.4), S(1, 5, 0.4), 1.4)


@pytest.mark.parametrize("left, right, gamma", [
    (S(0, 0, 1), S(1, 0, 1), 1.4), (S(1, 0, -1), S(1, 0, 1), 1.4),
    (S(1, 0, 1), S(1, 0, 0), 1.4), (S(1, 0, 1), S(1, 0, 1), 1.0)])
def test_invalid_input_raises(left, right, gamma):
    with pytest.raises(ValueError):
        solve_riemann(left, right, gamma)


def test_leblanc_strong_shock():
    left, right, gamma = LEBLANC
    sol = solve_riemann(left, right, gamma)
    assert (sol.left_wave, sol.right_wave) == ("rarefaction", "shock")
    assert right.p < sol.p_star < left.p
    # Strong shock: compression close to (gamma+1)/(gamma-1) = 4; Mach number ~ 1e3 or more.
    assert sol.rho_star_right / right.rho == pytest.approx(4.0, rel=1e-3)
    c_right = math.sqrt(gamma * right.p / right.rho)
    assert sol.shock_speed_right / c_right > 2e3
    # Left rarefaction keeps the Riemann invariant v + 2c/(gamma-1) and the entropy.
    c_sl = math.sqrt(gamma * sol.p_star / sol.rho_star_left)
    c_l = math.sqrt(gamma * left.p / left.rho)
    assert sol.u_star + 2 * c_sl / (gamma - 1) == pytest.approx(2 * c_l / (gamma - 1), rel=1e-10)
    assert sol.p_star / sol.rho_star_left**gamma == pytest.approx(left.p / left.rho**gamma, rel=1e-10)
    # Shock from x0 = 3 is near x = 8 at t = 6 (the tube is [0, 9]).
    assert 7.5 < 3 + 6 * sol.shock_speed_right < 8.5


@pytest.mark.parametrize("name", sorted(TORO) + ["leblanc"])
def test_conservation_of_sampled_profile(name):
    """int U dx over [-X, X] changes only by the boundary fluxes (mass, momentum, energy)."""
    left, right, gamma = LEBLANC if name == "leblanc" else TORO[name][:3]
    sol = solve_riemann(left, right, gamma)
    t = 0.1
    X = 1.5 * t * max(abs(s) for s in sol.wave_speeds())
    breaks = [-X] + [t * s for s in sol.wave_speeds()] + [X]

    def conserved(rho, v, p):  # mass, momentum, energy densities and their fluxes
        e = 0.5 * rho * v**2 + p / (gamma - 1)
        return (rho, rho * v, e), (rho * v, rho * v**2 + p, v * (e + p))

    (UL, FL), (UR, FR) = (conserved(s.rho, s.v, s.p) for s in (left, right))
    for k, name in enumerate(("mass", "momentum", "energy")):
        got = gauss_integrate(
            lambda x: conserved(*(sol.profile(x, t, 0.0)[q] for q in ("rho", "v", "p")))[0][k],
            breaks)
        expected = X * (UL[k] + UR[k]) + t * (FL[k] - FR[k])
        scale = X * (abs(UL[k]) + abs(UR[k])) + t * (abs(FL[k]) + abs(FR[k]))
        assert abs(got - expected) <= 1e-6 * scale, (name, got, expected)


def test_sod_rankine_hugoniot():
    sol = solve_riemann(*SOD)
    s, eps = sol.shock_speed_right, 1e-9
    pre, post = (sol.sample(np.array([xi])) for xi in (s + eps, s - eps))
    pre = {k: v[0] for k, v in pre.items()}
    post = {k: v[0] for k, v in post.items()}
    w1, w2 = pre["v"] - s, post["v"] - s  # velocities in the shock frame
    assert post["rho"] == pytest.approx(sol.rho_star_right)
    assert pre["rho"] * w1 == pytest.approx(post["rho"] * w2, rel=1e-12)
    assert pre["rho"] * w1**2 + pre["p"] == pytest.approx(post["rho"] * w2**2 + post["p"], rel=1e-12)
    h1 = pre["u"] + pre["p"] / pre["rho"] + 0.5 * w1**2
    h2 = post["u"] + post["p"] / post["rho"] + 0.5 * w2**2
    assert h1 == pytest.approx(h2, rel=1e-12)


def test_sod_rarefaction_fan():
    sol = solve_riemann(*SOD)
    g = 1.4
    head, tail = sol.head_speed_left, sol.tail_speed_left
    xi = np.linspace(head, tail, 101)[1:-1]
    st = sol.sample(xi)
    c = np.sqrt(g * st["p"] / st["rho"])
    assert np.allclose(st["v"] - c, xi, rtol=0, atol=1e-12)  # C- characteristics through origin
    assert np.allclose(st["p"] / st["rho"] ** g, 1.0, rtol=1e-12)  # isentropic
    edges = sol.sample(np.array([head - 1e-12, head + 1e-12, tail - 1e-12, tail + 1e-12]))
    assert edges["rho"][0] == pytest.approx(edges["rho"][1], rel=1e-9)  # continuous at head
    assert edges["rho"][2] == pytest.approx(edges["rho"][3], rel=1e-9)  # and at tail
    assert edges["rho"][3] == pytest.approx(sol.rho_star_left)
    assert np.all(np.diff(st["rho"]) < 0)


def test_profile_shapes_and_energy():
    sol = solve_riemann(*SOD)
    x = np.linspace(0, 1, 50)
    prof = sol.profile(x, 0.2, 0.5)
    assert set(prof) == {"rho", "v", "p", "u"}
    assert all(a.shape == x.shape for a in prof.values())
    assert np.allclose(prof["u"], prof["p"] / (0.4 * prof["rho"]))
    init = sol.profile(x, 0.0, 0.5)
    assert np.all(init["rho"][x < 0.5] == 1.0) and np.all(init["rho"][x > 0.5] == 0.125)


# ----------------------------------------------------------------------------- Sedov
@pytest.mark.parametrize("gamma, dim, xi0", [(5 / 3, 3, 1.1517), (5 / 3, 2, 1.1538),
                                             (5 / 3, 1, 1.1837), (1.4, 3, 1.033)])
def test_sedov_xi0(gamma, dim, xi0):
    assert sedov_xi0(gamma, dim) == pytest.approx(xi0, rel=1e-3)


def test_sedov_shock_radius_scaling():
    R1 = shock_radius(1.0, 1.0, 1.0, 5 / 3, 3)
    assert R1 == pytest.approx(sedov_xi0(5 / 3, 3))
    assert shock_radius(2.0, 3.0, 0.5, 5 / 3, 3) == pytest.approx(R1 * (3.0 * 4.0 / 0.5) ** 0.2)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("gamma", [5 / 3, 1.4])
def test_sedov_profile(gamma, dim):
    E, rho0, t = 1.0, 1.0, 0.7
    R = shock_radius(t, E, rho0, gamma, dim)
    r = np.linspace(0.0, 1.2 * R, 601)
    prof = sedov_profile(r, t, E, rho0, gamma, dim)
    inside = (r > 0) & (r <= R)
    # Strong-shock jump just inside R, ambient gas at rest outside.
    post = sedov_profile(np.array([R * (1 - 1e-12)]), t, E, rho0, gamma, dim)
    U = 2 * R / ((dim + 2) * t)
    assert post["rho"][0] == pytest.approx(rho0 * (gamma + 1) / (gamma - 1), rel=1e-9)
    assert post["v"][0] == pytest.approx(2 * U / (gamma + 1), rel=1e-9)
    assert post["p"][0] == pytest.approx(2 * rho0 * U**2 / (gamma + 1), rel=1e-9)
    assert np.all(prof["rho"][r > R] == rho0) and np.all(prof["p"][r > R] == 0)
    # Density falls monotonically towards the centre; finite central pressure.
    assert np.all(np.diff(prof["rho"][inside]) >= 0)
    assert prof["rho"][0] == 0 and 0 < prof["p"][0] < post["p"][0]
    assert np.all(np.isfinite(prof["p"]))


def test_sedov_density_5_3_is_4():
    for dim in (1, 2, 3):
        R = shock_radius(1.0, 1.0, 1.0, 5 / 3, dim)
        assert sedov_profile(np.array([R]), 1.0, 1.0, 1.0, 5 / 3, dim)["rho"][0] == pytest.approx(4.0)


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("gamma", [5 / 3, 1.4])
def test_sedov_energy_integral(gamma, dim):
    E, rho0, t = 2.5, 1.3, 0.4
    R = shock_radius(t, E, rho0, gamma, dim)
    sigma = {1: 2.0, 2: 2 * np.pi, 3: 4 * np.pi}[dim]

    def energy_density(r):
        s = sedov_profile(r, t, E, rho0, gamma, dim)
        return (0.5 * s["rho"] * s["v"] ** 2 + s["p"] / (gamma - 1)) * sigma * r ** (dim - 1)

    assert gauss_integrate(energy_density, [0.0, R], panels=64) == pytest.approx(E, rel=1e-3)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_sedov_satisfies_euler_equations(dim):
    """Finite-difference residuals of continuity, momentum and entropy transport."""
    gamma, E, rho0 = 1.4, 1.0, 1.0
    t, dt = 1.0, 1e-5
    R = shock_radius(t, E, rho0, gamma, dim)
    r = np.linspace(0.3, 0.9, 13) * R
    dr = 1e-5 * R
    f = {k: lambda rr, tt, k=k: sedov_profile(rr, tt, E, rho0, gamma, dim)[k]
         for k in ("rho", "v", "p")}
    rho, v, p = (f[k](r, t) for k in ("rho", "v", "p"))

    def d_t(k):
        return (f[k](r, t + dt) - f[k](r, t - dt)) / (2 * dt)

    def d_r(k):
        return (f[k](r + dr, t) - f[k](r - dr, t)) / (2 * dr)

    mass = d_t("rho") + v * d_r("rho") + rho * (d_r("v") + (dim - 1) * v / r)
    mom = d_t("v") + v * d_r("v") + d_r("p") / rho
    # entropy: D ln(p/rho^gamma)/Dt = 0
    ent = (d_t("p") + v * d_r("p")) / p - gamma * (d_t("rho") + v * d_r("rho")) / rho
    assert np.max(np.abs(mass)) < 1e-5 * np.max(np.abs(rho * d_r("v")))
    assert np.max(np.abs(mom)) < 1e-5 * np.max(np.abs(d_r("p") / rho))
    assert np.max(np.abs(ent)) < 1e-5 * np.max(np.abs(d_t("p") / p))


def test_sedov_rejects_bad_input():
    with pytest.raises(ValueError):
        sedov_xi0(5 / 3, 4)
    with pytest.raises(ValueError):
        sedov_xi0(1.0, 3)
    with pytest.raises(ValueError):
        sedov_profile(np.array([0.1]), 0.0, 1.0, 1.0, 5 / 3, 3)


# ----------------------------------------------------------------------------- Noh
def test_noh_shock_radius():
    assert noh_shock_radius(0.6, 5 / 3) == pytest.approx(0.2)
    assert noh_shock_radius(0.6, 1.4, v0=2.0) == pytest.approx(0.24)


@pytest.mark.parametrize("dim, rho_post", [(1, 4.0), (2, 16.0), (3, 64.0)])
def test_noh_profile(dim, rho_post):
    gamma, t = 5 / 3, 0.6
    r_s = t / 3
    r = np.array([0.0, 0.5 * r_s, 0.99 * r_s, 1.01 * r_s, 0.5, 1.0])
    prof = noh_profile(r, t, gamma, dim)
    post, pre = slice(0, 3), slice(3, None)
    assert np.allclose(prof["rho"][post], rho_post)
    assert np.all(prof["v"][post] == 0) and np.allclose(prof["u"][post], 0.5)
    assert np.allclose(prof["p"][post], (gamma - 1) * rho_post * 0.5)
    assert np.allclose(prof["rho"][pre], (1 + t / r[pre]) ** (dim - 1))
    assert np.all(prof["v"][pre] == -1.0) and np.all(prof["p"][pre] == 0) and np.all(prof["u"][pre] == 0)


def test_noh_scaling_and_rh():
    """Post-shock state obeys the jump conditions for a shock moving at r_s/t into inflow."""
    gamma, dim, t, rho0, v0 = 1.4, 2, 0.5, 2.0, 3.0
    r_s = noh_shock_radius(t, gamma, v0)
    pre = noh_profile(np.array([r_s * (1 + 1e-12)]), t, gamma, dim, rho0, v0)
    post = noh_profile(np.array([r_s * (1 - 1e-12)]), t, gamma, dim, rho0, v0)
    s = r_s / t
    m1, m2 = pre["rho"][0] * (pre["v"][0] - s), post["rho"][0] * (post["v"][0] - s)
    assert m1 == pytest.approx(m2, rel=1e-9)
    assert pre["rho"][0] * (pre["v"][0] - s) ** 2 == pytest.approx(
        post["rho"][0] * s**2 + post["p"][0], rel=1e-9)
    assert post["rho"][0] == pytest.approx(rho0 * ((gamma + 1) / (gamma - 1)) ** dim)
    assert post["u"][0] == pytest.approx(0.5 * v0**2)
    assert np.all(noh_profile(np.array([0.0, 1.0]), 0.0, gamma, dim, rho0, v0)["rho"] == rho0)


def test_l1_velocity_of_a_radial_flow_sees_every_direction():
    """A radial exact solution compares the whole velocity vector: an error
    along y is counted as much as one along x."""
    from taichi_sph.blasts import radial_exact
    from taichi_sph.metrics import l1_errors
    rng = np.random.default_rng(3)
    x = rng.uniform(0.0, 1.0, (500, 2))
    centre = np.array([0.5, 0.5])

    def profile(r, t):
        return {"rho": np.ones_like(r), "v": -np.ones_like(r), "p": np.ones_like(r),
                "u": np.ones_like(r)}
    ex = radial_exact(profile, centre, 2)(x, 0.1)
    v = ex["v"].copy()
    v[:, 1] += 0.3                                  # a pure y error of 0.3
    arrays = {"rho": ex["rho"], "v": v, "P": ex["P"], "u": ex["u"]}
    m = l1_errors(arrays, ex, np.ones(len(x), bool))
    assert m["L1_v"] == pytest.approx(0.3, rel=1e-12)
    assert m["L1_rho"] == 0.0
    # tubes give one component and are compared with v_x
    tube = {"v": np.zeros(len(x))}
    assert l1_errors({**arrays, "v": v}, tube, np.ones(len(x), bool))["L1_v"] == pytest.approx(
        np.mean(np.abs(v[:, 0])))
