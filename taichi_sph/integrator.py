"""Kick-drift-kick leapfrog with a global time step (Springel 2005, MNRAS 364,
1105, eqs. 24-27; Price et al. 2018, PASA 35, e031, eqs. 65-69 for the
velocity predictor used in the force evaluation).

    v^{n+1/2} = v^n + dt/2 a^n,          u^{n+1/2} = u^n + dt/2 (du/dt)^n
    x^{n+1}   = x^n + dt v^{n+1/2}
    v*        = v^{n+1/2} + dt/2 a^n     (predicted, for the forces)
    v^{n+1}   = v^{n+1/2} + dt/2 a^{n+1}, u likewise

Time step (Monaghan 1997; Price 2012, eqs. 70-71):
    dt = min_a min(C_cour h_a / v_sig,a,  C_force sqrt(h_a / |a_a|)),
with one signal-speed rule for every viscosity model and both pair forms
(`viscosity/_forms.py`, docs/viscosity.md):
    v_sig,a = max_b max(c_a + c_b - beta_sig min(0, w_ab),
                        alpha_ab (c_a + c_b - beta min(0, w_ab))),
alpha_ab, beta the model's own (w_ab from the jump its viscosity acts on): the
signal speed includes what the viscosity adds, does not depend on the form, and
scales with alpha where the viscosity dominates.
The AV heat per unit mass is integrated with the same kicks.
"""

import taichi as ti


@ti.data_oriented
class Leapfrog:
    def __init__(self, state, search, physics, eos, track_av: bool):
        self.s = state
        self.search = search
        self.dim = state.dim
        self.periodic = tuple(physics.periodic[: self.dim])
        self.evolve_u = eos.evolves_u
        self.track_av = track_av
        real = state.real
        if track_av:
            state.u_av = state.add("u_av", snapshot="ViscousHeat")
        self.cfl = state.scalar(value=physics.cfl)
        self.cfl_force = state.scalar(value=physics.cfl_force)
        self.dt_min = state.scalar()

    def kick_drift(self, dt: float) -> None:
        """First half kick, drift, and the velocity / energy predictor."""
        self._kick_drift(dt)

    def kick(self, dt: float) -> None:
        """Second half kick with the new accelerations, and (same launch) the next
        stable dt into `dt_min`."""
        self._kick(dt)

    def reduce_timestep(self) -> None:
        """The largest stable global dt into `dt_min`, on the device (nothing read)."""
        self._timestep()

    def timestep(self) -> float:
        """The largest stable global dt for the current state (reads it back)."""
        self._timestep()
        return float(self.dt_min[None])

    @ti.kernel
    def _kick_drift(self, dt_in: ti.f64):
        self.kick_drift_body(dt_in)

    @ti.func
    def kick_drift_body(self, dt_in):
        # dt arrives as a kernel argument (no field write per step), rounded once to
        # the run's precision as a field store would
        dt = ti.cast(dt_in, self.s.real)
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            if self.s.is_active(i):
                vh = self.s.v[i] + 0.5 * dt * self.s.a[i]
                self.s.vh[i] = vh
                x = self.s.x[i] + dt * vh
                for k in ti.static(range(self.dim)):
                    if ti.static(self.periodic[k]):
                        L = self.search.box[None][k]
                        x[k] -= L * ti.floor(x[k] / L)
                self.s.x[i] = x
                self.s.v[i] = vh + 0.5 * dt * self.s.a[i]
                if ti.static(self.evolve_u):
                    uh = self.s.u[i] + 0.5 * dt * self.s.du[i]
                    self.s.uh[i] = uh
                    self.s.u[i] = uh + 0.5 * dt * self.s.du[i]
                if ti.static(self.track_av):
                    self.s.u_av[i] += 0.5 * dt * self.s.du_av[i]

    @ti.kernel
    def _kick(self, dt_in: ti.f64):
        self.kick_body(dt_in)

    @ti.func
    def kick_body(self, dt_in):
        """The second half kick, then the next stable dt into `dt_min`."""
        dt = ti.cast(dt_in, self.s.real)
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            if self.s.is_active(i):
                self.s.v[i] = self.s.vh[i] + 0.5 * dt * self.s.a[i]
                if ti.static(self.evolve_u):
                    self.s.u[i] = self.s.uh[i] + 0.5 * dt * self.s.du[i]
                if ti.static(self.track_av):
                    self.s.u_av[i] += 0.5 * dt * self.s.du_av[i]
        self._reduce()

    @ti.kernel
    def _timestep(self):
        self._reduce()

    @ti.func
    def _reduce(self):
        self.dt_min[None] = 1e30
        ti.loop_config(serialize=self.s.serial)
        for i in range(self.s.count()):
            if self.s.is_active(i):
                h = self.s.h[i]
                dt_c = self.cfl[None] * h / ti.max(self.s.vsig[i], 1e-30)
                amag = self.s.a[i].norm()
                dt_f = self.cfl_force[None] * ti.sqrt(h / ti.max(amag, 1e-30))
                ti.atomic_min(self.dt_min[None], ti.min(dt_c, dt_f))
