"""Stability checks for hard cases: run a scene and judge what the run did.

`check(scene)` runs a built `Scene` to its end through `runner.run` and
records, over the whole run,

  finite        every x, v, rho, u, h finite at every step (the run guard stops
                the run at the first step that breaks this or rho > 0, u >= 0)
  rho_min,
  u_min         smallest density and internal energy seen at any step
  floor_hits    how often a density or energy floor was applied: the engine has
                no floors (a bad value stops the run through the guard instead),
                so this is 0 by construction and is reported as such
  energy_drift  (E(t_end) - E(0)) / |E(0)|, E = kinetic + thermal, all particles
  dt_ratio      smallest stable time step over the first one (the runner's
                shortened steps that land on output times are not counted)
  inside        every particle inside the box [0, L_k] on every axis, every step
  pair_min      smallest r_ab / h_ab over all pairs (h_ab = (h_a + h_b) / 2,
                minimum image on periodic axes) at any step: a pairing /
                clumping instability drives it towards 0, and so do two particles
                of colliding streams that pass through each other between two
                output times

and `passed` applies the stated bounds (`Bounds`).  The pair distance is
computed exactly by brute force in blocks (O(N^2)) at every output time and at
the end, and at every step for the pairs closer than one h_ab, found through a
cell list (`close_pair_over_h`); the two together give the exact minimum over
every step wherever it is below 1.
"""
from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field

import numpy as np

from .config import ConfigError
from .guard import RunGuardError
from .viscosity import VISCOSITIES

# every registered model but "none" (a new model file enters the matrix by itself)
VISCOSITIES_FOR_SHOCKS = VISCOSITIES.names()


@dataclass(frozen=True)
class Bounds:
    """What a stable run must satisfy."""

    energy_drift: float = 1e-2      # |dE/E| at the end
    dt_ratio: float = 1e-3          # smallest stable dt / first dt (a 1000-fold fall is a collapse)
    pair_min: float = 0.05          # smallest r_ab / h_ab (lattices start at ~0.8 / eta)


@dataclass
class Result:
    scene: str
    params: dict
    n_particles: int = 0
    steps: int = 0
    t: float = 0.0
    t_end: float = 0.0
    finite: bool = True
    rho_min: float = np.inf
    u_min: float = np.inf
    floor_hits: int = 0
    energy_drift: float = np.nan
    dt_ratio: float = np.nan
    inside: bool = True
    pair_min: float = np.inf
    error: str = ""
    wall_s: float = 0.0
    failures: list = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return not self.failures

    def judge(self, b: Bounds) -> "Result":
        f = []
        if self.error:
            f.append(self.error)
        if not self.finite:
            f.append("non-finite values")
        if not self.rho_min > 0.0:
            f.append(f"rho_min={self.rho_min:.3g} <= 0")
        if not self.u_min >= 0.0:
            f.append(f"u_min={self.u_min:.3g} < 0")
        if self.floor_hits:
            f.append(f"{self.floor_hits} floor hits")
        if not abs(self.energy_drift) <= b.energy_drift:
            f.append(f"|energy drift| {abs(self.energy_drift):.3g} > {b.energy_drift:g}")
        if not self.dt_ratio >= b.dt_ratio:
            f.append(f"dt_min/dt_0 {self.dt_ratio:.3g} < {b.dt_ratio:g}")
        if not self.inside:
            f.append("particles left the domain")
        if not self.pair_min >= b.pair_min:
            f.append(f"min pair distance / h {self.pair_min:.3g} < {b.pair_min:g}")
        self.failures = f
        return self

    def row(self) -> dict:
        d = asdict(self)
        d["passed"] = self.passed
        return d


def min_pair_over_h(x: np.ndarray, h: np.ndarray, box, periodic,
                    block: int | None = None) -> float:
    """min over pairs a != b of |x_a - x_b| / ((h_a + h_b) / 2), exact (blocked O(N^2))."""
    x = np.asarray(x, dtype=np.float64)
    h = np.asarray(h, dtype=np.float64)
    n, dim = x.shape
    block = block or max(1, 1_000_000 // n)          # ~24 MB of temporaries per block
    box = np.asarray(box, dtype=np.float64)[:dim]
    per = np.array([bool(p) for p in tuple(periodic)[:dim]])
    best = np.inf
    for s in range(0, n, block):
        d = x[s:s + block, None, :] - x[None, :, :]
        if per.any():
            d[..., per] -= box[per] * np.round(d[..., per] / box[per])
        r = np.sqrt((d * d).sum(axis=-1))
        q = r / (0.5 * (h[s:s + block, None] + h[None, :]))
        rows = np.arange(s, min(s + block, n))
        q[rows - s, rows] = np.inf
        best = min(best, float(q.min()))
    return best


def close_pair_over_h(x: np.ndarray, h: np.ndarray, box, periodic,
                      cutoff: float = 1.0) -> float:
    """min of r_ab / h_ab over the pairs a != b with r_ab / h_ab < `cutoff`, inf if none.

    Exact for those pairs (the same minimum image as `min_pair_over_h`), in about
    O(N) work.  Such a pair has r_ab < cutoff * max(h_a, h_b), so the particles are
    taken in classes of h a factor 2 wide: each class looks for its partners among
    the particles of no larger h, binned in cells as wide as cutoff times the
    class's largest h, in its own and the adjacent cells (one grid for all h would
    hold the dense region's particles by the hundred per cell where h spans
    orders of magnitude, as in Leblanc's tube).
    """
    x = np.asarray(x, dtype=np.float64)
    h = np.asarray(h, dtype=np.float64)
    n, dim = x.shape
    if n < 2:
        return np.inf
    box = np.asarray(box, dtype=np.float64)[:dim]
    per = np.array([bool(p) for p in tuple(periodic)[:dim]])
    klass = np.floor(np.log2(h / h.min())).astype(np.int64)
    best = np.inf
    for k in np.unique(klass):
        query = np.nonzero(klass == k)[0]
        pool = np.nonzero(klass <= k)[0]
        best = min(best, _close_in_cells(x, h, box, per, query, pool,
                                         cutoff * float(h[query].max())))
    return best if best < cutoff else np.inf


def _close_in_cells(x, h, box, per, query, pool, width) -> float:
    """min r_ab / h_ab over a in `query`, b in `pool`, b != a, r_ab < width (about)."""
    dim = x.shape[1]
    ncell = np.maximum(np.floor(np.minimum(box / width, 1e6)).astype(np.int64), 1)
    while np.prod(ncell) > 8 * len(pool) + 64:   # wider cells stay exact; keep the table small
        ncell = np.maximum(ncell // 2, 1)
    ncell[per & (ncell < 3)] = 1           # too few to tell -1, 0, +1 apart: one cell

    def cells(idx):
        c = np.floor(x[idx] / (box / ncell)).astype(np.int64)
        return np.clip(c, 0, ncell - 1)

    stride = np.cumprod(np.concatenate(([1], ncell[:-1])))
    lin = cells(pool) @ stride
    order = np.argsort(lin, kind="stable")
    starts = np.searchsorted(lin[order], np.arange(int(np.prod(ncell)) + 1))
    sorted_pool = pool[order]
    cq = cells(query)
    best = np.inf
    for off in np.array(np.meshgrid(*([[-1, 0, 1]] * dim), indexing="ij")).reshape(dim, -1).T:
        if np.any(off[ncell == 1] != 0):
            continue                        # a single cell along that axis: offset 0 only
        nb = cq + off
        ok = np.ones(len(query), dtype=bool)
        for k in range(dim):
            if per[k]:
                nb[:, k] %= ncell[k]
            else:
                ok &= (nb[:, k] >= 0) & (nb[:, k] < ncell[k])
        nl = nb[ok] @ stride
        first, count = starts[nl], starts[nl + 1] - starts[nl]
        total = int(count.sum())
        if total == 0:
            continue
        ai = np.repeat(query[ok], count)
        pos = np.arange(total) - np.repeat(np.cumsum(count) - count, count)
        bi = sorted_pool[np.repeat(first, count) + pos]
        keep = ai != bi
        ai, bi = ai[keep], bi[keep]
        if len(ai) == 0:
            continue
        d = x[ai] - x[bi]
        if per.any():
            d[:, per] -= box[per] * np.round(d[:, per] / box[per])
        q = np.sqrt((d * d).sum(axis=1)) / (0.5 * (h[ai] + h[bi]))
        best = min(best, float(q.min()))
    return best


class _Probe:
    """The runner's on_step hook: collects the per-step quantities."""

    def __init__(self, res: Result, scene):
        self.res = res
        self.box = np.asarray(scene.box, dtype=np.float64)
        self.periodic = scene.physics.periodic
        self.outputs = list(scene.output_times)
        self.dt_first = None
        self.dt_min = np.inf
        self.sim = None

    def sample(self, sim, pairs: bool) -> None:
        r = self.res
        s = sim.state
        x, rho, u, h, v = (s.get(k) for k in ("x", "rho", "u", "h", "v"))
        r.finite &= bool(np.all(np.isfinite(x)) and np.all(np.isfinite(v)) and
                         np.all(np.isfinite(rho)) and np.all(np.isfinite(u)) and
                         np.all(np.isfinite(h)))
        r.rho_min = min(r.rho_min, float(np.min(rho)))
        r.u_min = min(r.u_min, float(np.min(u)))
        box = self.box[: sim.dim]
        r.inside &= bool(np.all((x >= 0.0) & (x <= box)))
        if pairs:                       # the exact minimum over all pairs
            r.pair_min = min(r.pair_min, min_pair_over_h(x, h, box, self.periodic))
        else:                           # the pairs closer than one h_ab, which it bounds
            r.pair_min = min(r.pair_min, close_pair_over_h(x, h, box, self.periodic))

    def __call__(self, sim) -> None:
        self.sim = sim
        if self.dt_first is None:
            self.dt_first = sim.last_dt
        self.dt_min = min(self.dt_min, sim.dt_next)
        at_output = any(abs(sim.t - t) <= 1e-12 * max(1.0, abs(t)) for t in self.outputs)
        self.sample(sim, pairs=at_output)
        self.res.steps = sim.step_count
        self.res.t = sim.t


def check(scene, bounds: Bounds = Bounds(), max_steps: int | None = None) -> Result:
    """Run `scene` (a built `Scene`) and judge it against `bounds`."""
    from .runner import run
    res = Result(scene=scene.name, params=dict(scene.params), t_end=scene.t_end,
                 n_particles=scene.particles.n)
    probe = _Probe(res, scene)
    t0 = time.perf_counter()
    sim = None
    try:
        out = run(scene, None, progress=False, max_steps=max_steps, on_step=probe)
        sim = out.sim
        rec = out.record
        res.energy_drift = float(rec["conservation"]["energy_rel"])
        res.dt_ratio = float(probe.dt_min / rec["dt_first"])
        probe.sample(sim, pairs=sim.t < scene.t_end)    # t_end is an output time: done
        if sim.t < scene.t_end * (1.0 - 1e-9):
            res.error = f"stopped at t={sim.t:.4g} after {res.steps} steps (step cap)"
    except RunGuardError as err:
        res.finite = res.finite and "non-finite value" not in err.report["problems"]
        res.inside = res.inside and "outside the domain" not in err.report["problems"]
        for p in err.report["particles"]:
            res.rho_min = min(res.rho_min, p["rho"])
            res.u_min = min(res.u_min, p["u"])
        res.error = str(err).split(" -- ")[0]
        if probe.dt_first:
            res.dt_ratio = float(probe.dt_min / probe.dt_first)
    except FloatingPointError as err:
        res.error = f"run failed: {err}"
    finally:
        res.wall_s = time.perf_counter() - t0
        sim = sim or probe.sim          # a failed run is closed as well
        if sim is not None:
            sim.close()
    return res.judge(bounds)


def check_case(name: str, overrides: dict, bounds: Bounds = Bounds(),
               max_steps: int | None = None) -> Result:
    """Build scene `name` with `overrides` and `check` it."""
    from .scene import build_scene
    try:
        sc = build_scene(name, overrides)
    except ConfigError as err:
        res = Result(scene=name, params=dict(overrides), error=f"bad case: {err}")
        return res.judge(bounds)
    return check(sc, bounds, max_steps=max_steps)


_COLLISIONS = (
    ("Colliding flows 2D Mach 10", "colliding_flows", dict(dim=2, n=40, rows=8, mach=10.0)),
    ("Colliding flows 2D Mach 100", "colliding_flows", dict(dim=2, n=40, rows=8, mach=100.0)),
)

# The stability matrix: every hard case with every viscosity model meant for shocks.
# Sizes are what `make stress` affords on a 2-core machine (about 27 minutes for the
# 121 runs of eleven models); (label, scene, overrides).
STRESS_CASES = (
    ("Leblanc 1D", "leblanc", dict(n=2000, t_end=1.0)),
    ("Toro 123 1D", "toro123", dict(n=200)),
    ("Woodward-Colella 1D", "woodward_colella", dict(n=200)),
    ("Noh 2D", "noh", dict(dim=2, n=24)),
    ("Noh 3D", "noh", dict(dim=3, n=10)),
    ("Sedov 3D", "sedov", dict(dim=3, n=12)),
    *_COLLISIONS,
    # the same collisions with Price (2008) conductivity, as a user adds it against wall
    # heating: with the contact's excess heat taken away some models' streams pair
    *((f"{label}, price08", name, {**ov, "conductivity": "price08"})
      for label, name, ov in _COLLISIONS),
    ("Kelvin-Helmholtz 2D", "kelvin_helmholtz", dict(n=24, t_end=1.0)),
)


# Controls: the same set-ups without viscosity, which must fail the checks (it shows
# that the checks can fail: interpenetration pairs particles, Noh's wall goes u < 0).
CONTROL_CASES = (
    ("Colliding flows 2D Mach 100", "colliding_flows",
     dict(dim=2, n=40, rows=8, mach=100.0, viscosity="none")),
    ("Noh 2D", "noh", dict(dim=2, n=24, viscosity="none")),
)


# (case label, model) -> what the matrix found; `make stress` expects these to fail
# (strict: a fix shows up as an unexpected pass) and the README reports them.  Every
# one is a pair closing below the bound, read at every step (several of them pass a
# reading at output times only); in the colliding flows recon_ws's first particles
# cross at first contact, cd10's and m97's pairs close near the contact.  All three
# models use the signal pair form, whose pair term does not grow as r_ab -> 0
# (docs/viscosity.md); each remedy named was run through the same case.
_SIGNAL_PAIRS = "particles pair near the contact (min r/h {}); {}"
KNOWN_FAILURES = {
    ("Sedov 3D", "cd10"):
        "a pair closes to min r/h 0.041 between outputs; passes with initial=alpha_max "
        "or pair_form=mu",
    ("Colliding flows 2D Mach 10", "cd10"):
        _SIGNAL_PAIRS.format("3.0e-4", "passes with initial=alpha_max"),
    ("Colliding flows 2D Mach 100", "cd10"):
        _SIGNAL_PAIRS.format("0.0094", "passes with initial=alpha_max"),
    ("Colliding flows 2D Mach 10", "m97"):
        _SIGNAL_PAIRS.format("2.5e-4", "passes at alpha=1.5 or beta=4"),
    ("Colliding flows 2D Mach 100", "m97"):
        _SIGNAL_PAIRS.format("0.0018", "passes at alpha=1.5 or beta=4"),
    ("Colliding flows 2D Mach 10", "recon_ws"):
        _SIGNAL_PAIRS.format("3.7e-4", "passes with initial=alpha_max or pair_form=mu"),
    ("Colliding flows 2D Mach 100", "recon_ws"):
        _SIGNAL_PAIRS.format("0.0047", "passes with initial=alpha_max or pair_form=mu"),
    ("Colliding flows 2D Mach 10, price08", "cd10"):
        _SIGNAL_PAIRS.format("5.3e-5", "passes with initial=alpha_max"),
    ("Colliding flows 2D Mach 100, price08", "cd10"):
        _SIGNAL_PAIRS.format("0.018", "passes with initial=alpha_max"),
    ("Colliding flows 2D Mach 10, price08", "m97"):
        _SIGNAL_PAIRS.format("0.0016", "passes at alpha=1.5 or beta=4"),
    ("Colliding flows 2D Mach 100, price08", "m97"):
        _SIGNAL_PAIRS.format("0.0017", "passes at alpha=1.5 or beta=4"),
    ("Colliding flows 2D Mach 10, price08", "recon_ws"):
        _SIGNAL_PAIRS.format("2.8e-4", "passes with initial=alpha_max or pair_form=mu"),
    ("Colliding flows 2D Mach 100, price08", "recon_ws"):
        _SIGNAL_PAIRS.format("0.0013", "passes with initial=alpha_max or pair_form=mu"),
    ("Kelvin-Helmholtz 2D", "cd10"):
        "a pair closes to min r/h 0.046 between outputs; passes with initial=alpha_max "
        "or pair_form=mu",
}


def matrix(cases=STRESS_CASES, models=VISCOSITIES_FOR_SHOCKS):
    """(label, scene, overrides with the model) for every case and model."""
    return [(label, name, {**ov, "viscosity": model})
            for label, name, ov in cases for model in models]


def markdown_table(rows: list[dict], bounds: Bounds = Bounds()) -> str:
    """The stability matrix as Markdown: one row per case and model."""
    lines = [
        f"Bounds: |energy drift| <= {bounds.energy_drift:g}, min dt / first dt >= "
        f"{bounds.dt_ratio:g}, min pair distance / h >= {bounds.pair_min:g} at every step; "
        "every step finite, "
        "rho > 0, u >= 0, all particles inside the box. Floor hits: the engine has no density "
        "or energy floors (the run guard stops a run instead), so the column is 0 by "
        "construction. Control rows run without viscosity and must fail.",
        "",
        "| case | model | result | energy drift | min dt / dt0 | floor hits | min pair dist / h "
        "| N | steps | wall (s) | notes |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        notes = "; ".join(r["failures"]).replace("|", "\\|")
        drift = (f"{r['energy_drift']:.2e}" if np.isfinite(r["energy_drift"])
                 else "(stopped)")
        if r.get("control"):
            verdict = "fail (control)" if not r["passed"] else "**pass (control must fail)**"
        else:
            verdict = "pass" if r["passed"] else "**FAIL**"
        lines.append(
            f"| {r['label']} | {r['params'].get('viscosity', '')} | "
            f"{verdict} | {drift} | "
            f"{r['dt_ratio']:.3g} | {r['floor_hits']} | {r['pair_min']:.3g} | "
            f"{r['n_particles']:,} | {r['steps']} | {r['wall_s']:.0f} | {notes} |")
    return "\n".join(lines) + "\n"
