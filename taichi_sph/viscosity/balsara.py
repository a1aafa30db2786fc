"""The Balsara (1995) shear switch, J. Comput. Phys. 121, 357, eq. 4.1 (as in
Price 2012, JCP 231, 759, eq. 104 with the 1e-4 c/h guard of Monaghan 2005):

    f_a = |div v|_a / (|div v|_a + |curl v|_a + 1e-4 c_a / h_a)
    Pi_ab  ->  Pi_ab (f_a + f_b) / 2

Combinable with every viscosity model.  f_a ~ 0 in pure shear or rotation,
~ 1 in compression.
"""

import taichi as ti


@ti.func
def balsara_value(s: ti.template(), i, div_abs, curl):
    """f_a from |div v|_a and |curl v|_a (the formula above, with particle i's c and h);
    0 where div v = 0, so that cold gas at rest (div v = curl v = c = 0) gets 0, not 0/0."""
    f = 0.0 * div_abs
    if div_abs > 0.0:
        f = div_abs / (div_abs + curl + 1e-4 * s.c[i] / s.h[i])
    return f


@ti.func
def balsara_from_gradient(s: ti.template(), i):
    """f_a from the velocity-gradient matrix (grad v)_a (`grad_v`): |div v| its trace,
    |curl v| the norm of its antisymmetric part."""
    G = s.grad_v[i]
    div = ti.abs(G.trace())
    curl = 0.0 * div
    if ti.static(s.dim == 2):
        curl = ti.abs(G[1, 0] - G[0, 1])
    elif ti.static(s.dim == 3):
        curl = ti.sqrt((G[2, 1] - G[1, 2]) ** 2 + (G[0, 2] - G[2, 0]) ** 2
                       + (G[1, 0] - G[0, 1]) ** 2)
    return balsara_value(s, i, div, curl)


@ti.data_oriented
class BalsaraSwitch:
    needs = frozenset({"div_v", "curl_v"})
    n_fields = 1               # balsara (what __init__ registers; taichi_sph.memory reads it)

    def __init__(self, state):
        self.s = state
        self.f = state.add("balsara", snapshot="BalsaraSwitch", restart=False)

    @ti.func
    def update(self, i):
        self.f[i] = balsara_value(self.s, i, ti.abs(self.s.div_v[i]), self.s.curl_v[i])

    @ti.func
    def factor(self, i, j):
        return 0.5 * (self.f[i] + self.f[j])
