"""Density, smoothing length and velocity derivatives: the first neighbour pass.

Adaptive h (Springel & Hernquist 2002, MNRAS 333, 649, eq. 5; Price 2012, JCP
231, 759, eqs. 10-12, 22-24): solve, per particle,
    f(h_a) = sum_b m_b W_ab(h_a) - m_a (eta / h_a)^d = 0
by Newton-Raphson, falling back to bisection when a step leaves the bracket,
to |f| < tol rho.  The first guess of a step is h_a extrapolated linearly from
the last two steps, 2 h_a^n - h_a^(n-1) (kept within 0.8 and 1.25 h_a^n), which
in smooth flow lands within the tolerance more often than h_a^n does.  Steps of
length 0 (the start) start from h_a^n and reset the history.
A Newton step shorter than 10 tol h_a is taken without a new neighbour sum (the
sum is redone only where h changes significantly, as in Price & Monaghan 2004,
MNRAS 348, 139): rho_a is carried to the new h_a to first order, rho + (d rho /
dh) dh, off the sum at that h by ~ d^2 (10 tol)^2 rho, far below tol rho, and
Omega_a, the velocity derivatives and the models' sums stay those of the last
sum, at an h within 10 tol of the stored one.  Together, in a 3D Sod tube of
39,780 particles, these cut the Newton iterations per particle-step from 0.30 to
0.08 in f32 (tol 1e-5) and from about 0.44 to 0.22 in f64 (tol 1e-7; docs/speed.md,
"Fewer h iterations").
Then rho_a = sum_b m_b W_ab(h_a) and
    Omega_a = 1 + h_a / (d rho_a) sum_b m_b dW_ab(h_a)/dh_a.
Only particle a's own h enters its density, so the whole iteration runs
inside one thread; no other particle waits on it.

Velocity derivatives requested by the models (same loop, at the h of the last sum):
  div v_a  = -1 / (Omega_a rho_a) sum_b m_b v_ab . grad_a W_ab(h_a)       (Price 2012, eq. 79)
  curl v_a =  1 / (Omega_a rho_a) sum_b m_b v_ab x grad_a W_ab(h_a)       (eq. 80; magnitude kept)
  grad v_a = [sum_b m_b v_ab (x) grad W] [sum_b m_b x_ab (x) grad W]^-1    (linearly exact;
             Frontiere, Raskin & Owen 2017, JCP 332, 160, eq. 13; Rosswog 2015, MNRAS 448, 3628, eq. 9)
  div a_a  = -1 / (Omega_a rho_a) sum_b m_b a_ab . grad_a W_ab(h_a)       (Cullen & Dehnen 2010, eq. B11)
Models add their own neighbour sums to the same loop (`hooks`, e.g. the CD10 limiter
R_a, eq. 17, and v_sig,a), so no model needs a second neighbour pass.
"""

import taichi as ti

from .kernels import ipow

PRODUCTS = ("div_v", "curl_v", "grad_v", "div_a")
MAX_ITER = 40


@ti.data_oriented
class DensityPass:
    """Solves (rho, h) and fills P, c and the requested velocity derivatives."""

    def __init__(self, state, search, kernel, eos, physics, products, hooks=(), keep=()):
        """`keep`: the products some model reads before this pass rewrites them (their
        previous step's value): marked restart fields, kept by the guard's copy."""
        unknown = (set(products) | set(keep)) - set(PRODUCTS)
        if unknown:
            raise ValueError(f"unknown derivative product(s) {sorted(unknown)}; "
                             f"known: {PRODUCTS}")
        keep = frozenset(keep)
        self.s = state
        self.search = search
        self.kernel = kernel
        self.eos = eos
        self.dim = state.dim
        self.adaptive = physics.h_mode == "adaptive"
        self.products = frozenset(products)
        self.eta = state.scalar(value=physics.eta_value)
        default_tol = 1e-5 if state.real == ti.f32 else 1e-7
        self.tol = state.scalar(value=physics.h_tol or default_tol)
        d = self.dim
        real = state.real
        # P / (Omega rho^2), the pressure factor of the force pass, once per particle
        state.pterm = state.add("pterm", restart=False)
        if self.adaptive:
            self.h_prev = state.add("h_prev", restart=True)
        if "div_v" in self.products:
            state.div_v = state.add("div_v", snapshot="VelocityDivergences",
                                    restart="div_v" in keep)
        if "curl_v" in self.products:
            state.curl_v = state.add("curl_v", snapshot="VelocityCurls",
                                     restart="curl_v" in keep)
        if "grad_v" in self.products:
            state.grad_v = state.add("grad_v", shape=(d, d), restart="grad_v" in keep)
        if "div_a" in self.products:
            state.div_a = state.add("div_a", restart="div_a" in keep)
        # models that gather neighbour sums here get slots hk[base .. base + slots)
        self.hooks = [m for m in hooks if m is not None and m.density_slots > 0]
        self.n_hk = 0
        for m in self.hooks:
            m.hook_base = self.n_hk
            self.n_hk += m.density_slots
        self.Acc = ti.types.struct(
            h=real, ih=real, rho=real, drho=real, divv=real, diva=real,
            curl=ti.types.vector(3, real), gv=ti.types.matrix(d, d, real),
            gx=ti.types.matrix(d, d, real), hk=ti.types.vector(max(1, self.n_hk), real))
        # capped (this solve), unconverged, max iterations (since the start), iterations
        # (this solve); the iteration total since the start is kept in f64
        self.stats = state.array(4, ti.i32)
        self.iter_total = state.scalar(ti.f64)
        self.h_cap = state.scalar()
        self._h_cap_host = None

    @ti.func
    def _pair(self, i, j, dx, r2, acc: ti.template()):
        # sums of f(q) and f'(q) only: h is fixed within one evaluation, so the kernel
        # normalisation sigma / h^d (and 1 / h for derivatives) is applied once, in
        # `_evaluate`, instead of per pair
        r = ti.sqrt(r2)
        q = r * acc.ih
        mj = self.s.m[j]
        f = self.kernel.f(q)
        df = self.kernel.df(q)
        acc.rho += mj * f
        # one division per pair, shared with the hooks (0 for the particle itself,
        # where dx = 0)
        ir = ti.select(r > 0.0, 1.0 / r, 0.0)
        dv = self.s.v[i] - self.s.v[j]
        for k in ti.static(range(len(self.hooks))):
            self.hooks[k].density_pair(i, j, dx, r, ir, dv, f, df, acc)
        if ti.static(self.adaptive):
            acc.drho += mj * (self.dim * f + q * df)          # -h^(d+1)/sigma dW/dh
        if ti.static(len(self.products) > 0):
            if r > 0.0:
                mgw = (mj * df * ir) * dx                     # m_b h^(d+1)/sigma grad W
                if ti.static("div_v" in self.products):
                    acc.divv += dv.dot(mgw)
                if ti.static("curl_v" in self.products):
                    if ti.static(self.dim == 2):
                        acc.curl[2] += dv[0] * mgw[1] - dv[1] * mgw[0]
                    elif ti.static(self.dim == 3):
                        acc.curl += dv.cross(mgw)
                if ti.static("grad_v" in self.products):
                    acc.gv += dv.outer_product(mgw)
                    # x_ab (x) grad W is symmetric: its upper triangle only (`_evaluate`
                    # fills the lower)
                    for a in ti.static(range(self.dim)):
                        for b in ti.static(range(a, self.dim)):
                            acc.gx[a, b] += dx[a] * mgw[b]
                if ti.static("div_a" in self.products):
                    acc.diva += (self.s.a[i] - self.s.a[j]).dot(mgw)

    @ti.func
    def _zero(self, h):
        return self.Acc(h=h, ih=1.0 / h, rho=0.0, drho=0.0, divv=0.0, diva=0.0,
                        curl=ti.Vector.zero(self.s.real, 3),
                        gv=ti.Matrix.zero(self.s.real, self.dim, self.dim),
                        gx=ti.Matrix.zero(self.s.real, self.dim, self.dim),
                        hk=ti.Vector.zero(self.s.real, max(1, self.n_hk)))

    @ti.func
    def _evaluate(self, i, h):
        acc = self._zero(h)
        self.search.for_each_neighbour(i, self.kernel.zeta * h, self._pair, acc)
        w = self.kernel.sigma * ipow(acc.ih, self.dim)        # W = w f(q)
        g = w * acc.ih                                        # dW/dr = g f'(q)
        acc.rho *= w
        acc.drho *= -g
        acc.divv *= g
        acc.diva *= g
        acc.curl *= g
        acc.gv *= g
        if ti.static("grad_v" in self.products):
            for a in ti.static(range(self.dim)):
                for b in ti.static(range(a + 1, self.dim)):
                    acc.gx[b, a] = acc.gx[a, b]
        acc.gx *= g
        return acc

    @ti.kernel
    def _solve(self, dt_in: ti.f64):
        self.solve_body(dt_in)

    @ti.func
    def solve_body(self, dt_in):
        """Density and (adaptive h) smoothing length of every particle, the models'
        neighbour sums beside them (one loop)."""
        h_cap = self.h_cap[None]
        # a Newton step below 10 tol h is taken without a new sum (module docstring):
        # its square below small h^2
        small = 100.0 * self.tol[None] * self.tol[None]
        self.stats[0] = 0
        self.stats[3] = 0
        d = ti.static(self.dim)
        # c depends on u alone (eos.py), which this pass does not change: set first, in
        # a loop of its own, so the neighbour sums can read any c_b while the pass runs
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            self.s.c[i] = self.eos.sound_speed(self.s.u[i])
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            if self.s.is_active(i):
                h0 = self.s.h[i]
                h = h0
                if ti.static(self.adaptive):
                    if dt_in > 0.0:
                        h = ti.min(ti.max(2.0 * h0 - self.h_prev[i], 0.8 * h0), 1.25 * h0)
                h = ti.min(h, h_cap)
                m_eta = self.s.m[i] * ipow(self.eta[None], d)
                lo = 0.0 * h
                hi = h_cap
                done = False
                it = 0
                acc = self._zero(h)
                # one neighbour sum per pass, the first at the guess; the loop is its only
                # call site, so the neighbour loop is compiled once
                again = True
                while again:
                    acc = self._evaluate(i, h)
                    again = False
                    if ti.static(self.adaptive):
                        if it < MAX_ITER:
                            rho_h = m_eta / ipow(h, d)
                            f = acc.rho - rho_h
                            if ti.abs(f) < self.tol[None] * rho_h:
                                done = True
                            else:
                                if f < 0.0:
                                    lo = h
                                else:
                                    hi = h
                                fp = acc.drho + d * rho_h / h
                                h_new = h - f / fp
                                if fp <= 0.0 or h_new <= lo or h_new >= hi:
                                    h_new = 0.5 * (lo + hi)
                                elif (h_new - h) * (h_new - h) < small * h * h:
                                    acc.rho += acc.drho * (h_new - h)
                                    acc.h = h_new
                                    done = True
                                if not done:
                                    h = h_new
                                    it += 1
                                    again = True
                if ti.static(self.adaptive):
                    ti.atomic_max(self.stats[2], it)
                    ti.atomic_add(self.stats[3], it)
                    if not done:
                        if h > 0.999 * h_cap:
                            ti.atomic_add(self.stats[0], 1)
                        else:
                            ti.atomic_add(self.stats[1], 1)
                self._store(i, acc)
                if ti.static(self.adaptive):
                    # this step's h for the next guess; a step of length 0 keeps no history
                    self.h_prev[i] = ti.select(dt_in > 0.0, h0, acc.h)
        self.iter_total[None] += ti.cast(self.stats[3], ti.f64)

    @ti.func
    def _store(self, i, acc):
        rho = acc.rho
        self.s.rho[i] = rho
        self.s.h[i] = acc.h
        om = 1.0
        if ti.static(self.adaptive):
            om = 1.0 + acc.h / (self.dim * rho) * acc.drho
            if om < 0.1:          # guard for pathological h (isolated particles)
                om = 0.1
            self.s.omega[i] = om
        norm = 1.0 / (om * rho)
        if ti.static("div_v" in self.products):
            self.s.div_v[i] = -norm * acc.divv
        if ti.static("curl_v" in self.products):
            self.s.curl_v[i] = norm * acc.curl.norm()
        if ti.static("grad_v" in self.products):
            gx = acc.gx
            g = -norm * acc.gv
            if ti.abs(gx.determinant()) > 1e-6 * ti.abs(gx.trace()) ** self.dim:
                g = acc.gv @ gx.inverse()
            self.s.grad_v[i] = g
        if ti.static("div_a" in self.products):
            self.s.div_a[i] = -norm * acc.diva
        P, _ = self.eos.pressure_sound(rho, self.s.u[i])     # c: set before the loop
        self.s.P[i] = P
        self.s.pterm[i] = P / (om * rho * rho)
        for q in ti.static(range(len(self.hooks))):
            self.hooks[q].density_store(i, acc)

    @ti.kernel
    def _eos_all(self):
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            rho = self.s.rho[i]
            P, c = self.eos.pressure_sound(rho, self.s.u[i])
            self.s.P[i] = P
            self.s.c[i] = c
            om = 1.0
            if ti.static(self.adaptive):
                om = self.s.omega[i]
            self.s.pterm[i] = P / (om * rho * rho)

    def set_h_cap(self, h_cap: float) -> None:
        """The largest h a solve may reach (written to the device only when it changes)."""
        if self._h_cap_host != h_cap:
            self._h_cap_host = h_cap
            self.h_cap[None] = h_cap

    def run(self, h_cap: float, dt: float) -> None:
        """One solve, on the device: the counts stay there (`stats`, `solve_counts`)."""
        self.set_h_cap(h_cap)
        self._solve(dt)

    def solve_counts(self) -> dict:
        """Unconverged particles, the most iterations of one particle and the iteration
        total, since the start (a device read: for reports, not per step)."""
        st = self.stats.to_numpy()
        return {"unconverged": int(st[1]), "max_iterations": int(st[2]),
                "iterations": int(self.iter_total[None])}

    def set_eos_everywhere(self) -> None:
        """P and c from (rho, u) for every particle, frozen ones included."""
        self._eos_all()
