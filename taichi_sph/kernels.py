"""Smoothing kernels W(r, h) for d = 1, 2, 3, from one table.

Every kernel is written as W(r, h) = sigma_d / h^d * f(q), q = r/h, with compact
support q < zeta.  Three shapes of f cover the whole family:

* B-splines as sums of truncated powers, f(q) = sum_k c_k (b_k - q)_+^p
  - cubic M4 (Monaghan & Lattanzio 1985, A&A 149, 135, eq. 2.6),
  - quartic M5 and quintic M6 (Morris 1996, PhD thesis Monash; Price 2012,
    J. Comput. Phys. 231, 759, eqs. 6-8 with their normalisations);
* Wendland functions f(q) = (1 - s)^p P(s), s = q/zeta (Wendland 1995; Dehnen &
  Aly 2012, MNRAS 425, 1068, table 1: the 1D functions differ from 2D/3D);
* the Gaussian truncated at q = 3 and shifted to vanish there (Liu & Liu 2003,
  "Smoothed Particle Hydrodynamics", eq. 3.4, normalised over the truncated ball).

Derived quantities used by the solver (Price 2012, eqs. 25-27):
    dW/dr = sigma_d / h^(d+1) f'(q)
    dW/dh = -sigma_d / h^(d+1) (d f(q) + q f'(q))

`Kernel(name, dim)` gives Taichi functions for the particle loops and numpy
versions for tests, maps and figures.  `KERNELS` is the single registry.
"""

import taichi as ti

from .kernel_table import (_E9, ALIASES, KERNELS, HostKernel, KernelSpec,  # noqa: F401
                           kernel_spec)


@ti.func
def ipow(x, n: ti.template()):
    """x**n for a compile-time integer n >= 0, as n - 1 multiplications.  The product
    starts at x, not at 1: without fast math the compiler keeps every x * 0.0 + 1.0 and
    1.0 * x it is given (they differ from 1 and x for non-finite x), two dependent
    operations per call in the pair loops; for finite x the bits are the same."""
    res = x
    if ti.static(n == 0):
        res = x * 0.0 + 1.0
    for _ in ti.static(range(n - 1)):
        res *= x
    return res


@ti.data_oriented
class Kernel(HostKernel):
    """The kernel `name` in `dim` dimensions.

    Attributes: `zeta` (support radius in units of h), `sigma` (normalisation),
    `eta` (default h factor).  Taichi functions `W(r, h)`, `dWdr(r, h)`,
    `dWdh(r, h)` take scalars; the numpy methods `w`, `dwdr`, `dwdh` (of
    `kernel_table.HostKernel`) broadcast.
    """

    # ---- Taichi versions: the table is baked in at compile time ----
    @ti.func
    def f(self, q):
        res = q * 0.0
        if ti.static(self.spec.form == "spline"):
            for k in ti.static(range(len(self.spec.terms[self.dim]))):
                b, c = ti.static(self.spec.terms[self.dim][k])
                t = ti.max(b - q, 0.0)
                if ti.static(k == 0):                 # no 0.0 + first term (`ipow`)
                    res = c * ipow(t, self.spec.power)
                else:
                    res += c * ipow(t, self.spec.power)
        elif ti.static(self.spec.form == "wendland"):
            p, coef = ti.static(self.spec.terms[self.dim])
            rc = ti.static(coef[::-1])
            x = ti.min(q / self.zeta, 1.0)
            poly = q * 0.0
            for k in ti.static(range(len(rc))):
                poly = poly * x + rc[k]
            res = ipow(1.0 - x, p) * poly
        else:
            if q < 3.0:
                res = ti.exp(-q * q) - _E9
        return res

    @ti.func
    def df(self, q):
        res = q * 0.0
        if ti.static(self.spec.form == "spline"):
            for k in ti.static(range(len(self.spec.terms[self.dim]))):
                b, c = ti.static(self.spec.terms[self.dim][k])
                t = ti.max(b - q, 0.0)
                if ti.static(k == 0):                 # 0.0 - (no q * 0.0): same bits
                    res = 0.0 - self.spec.power * c * ipow(t, self.spec.power - 1)
                else:
                    res -= self.spec.power * c * ipow(t, self.spec.power - 1)
        elif ti.static(self.spec.form == "wendland"):
            p, coef = ti.static(self.spec.terms[self.dim])
            rc = ti.static(coef[::-1])
            x = ti.min(q / self.zeta, 1.0)
            poly = q * 0.0
            dpoly = q * 0.0
            for k in ti.static(range(len(rc))):
                dpoly = dpoly * x + poly
                poly = poly * x + rc[k]
            om = ipow(1.0 - x, p - 1)
            res = (om * (1.0 - x) * dpoly - p * om * poly) / self.zeta
        else:
            if q < 3.0:
                res = -2.0 * q * ti.exp(-q * q)
        return res

    @ti.func
    def W(self, r, h):
        return self.sigma / ipow(h, self.dim) * self.f(r / h)

    @ti.func
    def dWdr(self, r, h):
        return self.sigma / ipow(h, self.dim + 1) * self.df(r / h)

    @ti.func
    def dWdh(self, r, h):
        q = r / h
        return -self.sigma / ipow(h, self.dim + 1) * (self.dim * self.f(q) + q * self.df(q))

    @ti.func
    def W_dWdr_dWdh(self, r, h):
        """(W, dW/dr, dW/dh) sharing one evaluation of f and f'."""
        q = r / h
        hd = ipow(h, self.dim)
        f = self.f(q)
        df = self.df(q)
        return (self.sigma / hd * f, self.sigma / (hd * h) * df,
                -self.sigma / (hd * h) * (self.dim * f + q * df))
