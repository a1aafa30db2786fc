"""The adaptive-h solve against a density sum evaluated here in numpy: rho_a and
h_a satisfy rho_a = sum_b m_b W(r_ab, h_a) = m_a (eta / h_a)^d (Price 2012, JCP 231,
759, eqs. 10-11), and Omega_a = 1 + h_a / (d rho_a) d rho_a/dh_a (eq. 12) equals a
central finite difference of that sum in h."""
import numpy as np
import pytest

from taichi_sph.engine import Particles, Simulation
from taichi_sph.kernels import Kernel
from taichi_sph.physics import Physics


def disordered_lattice(n_side, dim, rng, jitter=0.3):
    """Periodic unit box, n_side^dim particles displaced by up to jitter spacings;
    masses vary by +-20 % so the h_a differ from particle to particle."""
    dx = 1.0 / n_side
    g = (np.arange(n_side) + 0.5) * dx
    x = np.stack([a.ravel() for a in np.meshgrid(*[g] * dim, indexing="ij")], axis=1)
    x = (x + jitter * dx * rng.uniform(-1, 1, x.shape)) % 1.0
    m = dx**dim * rng.uniform(0.8, 1.2, len(x))
    return Particles(x=x, v=np.zeros_like(x), m=m, u=np.ones(len(x)),
                     h=np.full(len(x), 1.2 * dx), rho=np.ones(len(x)))


def density_sum(x, m, a, h, kernel):
    """sum_b m_b W(|x_a - x_b|, h) with periodic images in the unit box."""
    d = x - x[a]
    d -= np.round(d)
    return float(np.sum(m * kernel.w(np.linalg.norm(d, axis=1), h)))


@pytest.mark.parametrize("kernel,dim,n_side", [
    ("cubic", 2, 14),
    pytest.param("wendland_c4", 3, 7, marks=pytest.mark.slow),     # the same check in 3D
])
def test_omega_matches_finite_difference_of_the_density_sum(ti_cpu, rng, kernel, dim, n_side):
    # tol 1e-10: a last Newton step taken without a new sum (below 10 tol h) moves h by
    # under 1e-9 h, so rho, Omega and h agree to the digits checked here
    x, m, h, rho, omega, eta = solve(disordered_lattice(n_side, dim, rng), dim, kernel, 1e-10)
    fd, direct = sums(x, m, h, rho, dim, Kernel(kernel, dim))
    assert np.max(np.abs(direct - rho) / rho) < 1e-10          # the same sum, here in numpy
    assert np.max(np.abs(rho - m * (eta / h) ** dim) / rho) < 1e-9   # converged h
    assert np.max(np.abs(omega - 1.0)) > 1e-2                  # disorder makes Omega matter
    assert np.max(np.abs(omega - fd)) < 1e-7


def test_newton_steps_without_a_new_sum_stay_within_the_tolerance(ti_cpu, rng):
    """At the default tol (1e-7, f64) the last Newton step of many particles is taken
    without a new sum: rho is carried to the new h to first order.  The stored pair
    (rho, h) still meets the convergence test |f| < tol rho, rho is the sum at the
    stored h to well within tol, and Omega, from the last sum at an h within 10 tol of
    the stored one, is off its finite difference by no more than that step allows."""
    dim, kernel = 2, "cubic"
    x, m, h, rho, omega, eta = solve(disordered_lattice(14, dim, rng), dim, kernel, 0.0)
    fd, direct = sums(x, m, h, rho, dim, Kernel(kernel, dim))
    tol = 1e-7
    assert np.max(np.abs(rho - m * (eta / h) ** dim) / rho) < tol
    assert np.max(np.abs(direct - rho) / rho) < 0.1 * tol
    off = np.abs(omega - fd)
    assert np.max(off) < 10 * tol * 2.0
    assert np.max(off) > 1e-9        # some steps were taken without a sum (else 1e-10)


def solve(parts, dim, kernel, h_tol):
    """x, m, h, rho, Omega and eta after the start of a periodic run, no viscosity
    (h_tol 0: the default tol of the precision)."""
    ph = Physics(dim=dim, periodic=(True,) * dim, kernel=kernel, viscosity="none",
                 h_tol=h_tol)
    with Simulation(ph, parts, [1.0] * dim) as sim:
        sim.start()
        return (*(sim.get(k) for k in ("x", "m", "h", "rho", "omega")), ph.eta_value)


def sums(x, m, h, rho, dim, k):
    """Omega from a central difference of the numpy density sum in h, and that sum."""
    fd, direct = [], []
    for a in range(len(m)):
        eps = 1e-5 * h[a]
        up, down = (density_sum(x, m, a, h[a] + s * eps, k) for s in (1.0, -1.0))
        fd.append(1.0 + h[a] / (dim * rho[a]) * (up - down) / (2.0 * eps))
        direct.append(density_sum(x, m, a, h[a], k))
    return np.array(fd), np.array(direct)
