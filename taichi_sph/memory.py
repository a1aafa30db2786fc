"""Memory of a run, estimated before anything is allocated.

`bytes_per_particle(physics, precision)` counts what `Simulation` will allocate
for each particle, field by field, the way `State.nbytes()` reports it once the
run exists: the particle fields (core set, velocity-derivative products the
models need, model fields, AV heat), one reordering buffer per field shape and
type, the neighbour grid (cell id, permutation, cell counts / starts / h for
about one cell per particle) and the run guard's copy of the fields a step
reads before writing them, with density and pressure (`guard.kept_fields`),
plus its flags.  `check_fits` refuses a run whose estimate exceeds the memory
available (`MemAvailable` of /proc/meminfo; on other systems psutil when
installed), before the first field is allocated.

The environment variable TAICHI_SPH_MEMORY_LIMIT (bytes; suffixes K, M, G
accepted) caps what runs may use, e.g. on a shared machine.
"""
from __future__ import annotations

import os

from .config import ConfigError



def _layouts(physics) -> list[tuple[frozenset, int]]:
    """(derivative products, per-particle fields) each model of `physics` declares."""
    from .conduction import conductivity_class
    from .viscosity import viscosity_class
    from .viscosity.balsara import BalsaraSwitch
    out = [viscosity_class(physics.viscosity).layout(physics.viscosity_params),
           conductivity_class(physics.conductivity).layout(physics.conductivity_params)]
    if physics.balsara:
        out.append((BalsaraSwitch.needs, BalsaraSwitch.n_fields))
    return out


def _needs(physics) -> set:
    return set().union(*(needs for needs, _ in _layouts(physics)))


def bytes_per_particle(physics, precision: str = "f64", has_frozen: bool = False,
                       guard: bool = True, n: int | None = None) -> float:
    """Bytes per particle a `Simulation` of `physics` with `n` particles will allocate
    (see the module doc); n only matters below 64 particles (the grid's minimum size)."""
    r = 8 if precision == "f64" else 4
    d = physics.dim
    shapes = {}                   # (element shape, is_int) -> number of fields
    kept = {}                     # the same for the guard's copy (`guard.kept_fields`)

    def add(count: int, shape: tuple = (), integer: bool = False, copied: int = 0):
        key = (shape, integer)
        shapes[key] = shapes.get(key, 0) + count
        kept[key] = kept.get(key, 0) + copied

    add(4, (d,), copied=3)        # x, v, vh, a (copied: x, v, a)
    add(10, copied=5)             # m, u, uh, du, h, rho, P, c, vsig, pterm (u, du, h, rho, P)
    add(1, integer=True)          # pid
    if physics.h_mode == "adaptive":
        add(1)                    # omega
        add(1, copied=1)          # h_prev, the previous step's h (density.py's first guess)
    if has_frozen:
        add(1, integer=True)      # frozen
    from .viscosity import viscosity_class
    visc = viscosity_class(physics.viscosity)
    needs = _needs(physics)
    carried = needs & visc.previous_products         # read before the density pass
    scalars = needs & {"div_v", "curl_v", "div_a"}
    add(len(scalars), copied=len(scalars & carried))
    if "grad_v" in needs:
        add(1, (d, d), copied=int("grad_v" in carried))
    if physics.viscosity != "none":
        add(2, copied=2)          # du_av, u_av
    add(sum(fields for _, fields in _layouts(physics)),      # the models' own fields
        copied=visc.n_state_fields)

    def size(shape, integer):
        elems = 1
        for k in shape:
            elems *= k
        return (4 if integer else r) * elems

    fields = sum(count * size(*key) for key, count in shapes.items())
    copy = sum(count * size(*key) for key, count in kept.items())
    scratch = sum(size(*key) for key in shapes)          # one buffer per shape and type
    from .neighbours import CELLS_PER_PARTICLE_INV
    if n:
        per_cell = max(64, n // CELLS_PER_PARTICLE_INV) / n     # grid cells per particle
    else:
        per_cell = 1.0 / CELLS_PER_PARTICLE_INV
    # cell id, perm; per cell: count, start, and three h bounds (cell, neighbourhood, scratch)
    grid = 4 + 4 + (4 + 4 + 3 * r) * per_cell
    total = fields + scratch + grid
    if guard:
        total += copy + 4                                # last good copy + flags
    return total


def _parse_bytes(text: str) -> int:
    t = text.strip().upper().rstrip("B")
    mult = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30, "T": 1 << 40}.get(t[-1:], 1)
    if t[-1:] in "KMGT":
        t = t[:-1]
    try:
        return int(float(t) * mult)
    except ValueError:
        raise ConfigError(f"TAICHI_SPH_MEMORY_LIMIT={text!r} is not a size in bytes "
                          f"(e.g. 4000000000 or 4G)") from None


def available_bytes() -> int | None:
    """Memory a run may use now: MemAvailable (or psutil), capped by TAICHI_SPH_MEMORY_LIMIT."""
    avail = None
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    avail = int(line.split()[1]) * 1024
                    break
    except OSError:
        pass
    if avail is None:
        try:
            import psutil
            avail = int(psutil.virtual_memory().available)
        except ImportError:
            pass
    limit = os.environ.get("TAICHI_SPH_MEMORY_LIMIT")
    if limit:
        cap = _parse_bytes(limit)
        avail = cap if avail is None else min(avail, cap)
    return avail


def _gib(b: float) -> str:
    return f"{b / (1 << 30):.3g} GiB" if b >= (1 << 28) else f"{b / (1 << 20):.3g} MiB"


def check_fits(physics, n: int, precision: str, has_frozen: bool = False,
               guard: bool = True, available: int | None = None) -> int:
    """Raise ConfigError if `n` particles of `physics` need more memory than is
    available; returns the estimate in bytes.  On GPU backends the fields live in
    device memory, which Taichi's own allocator polices: only the CPU is checked
    (unless `available` is given)."""
    from .runtime import current
    per = bytes_per_particle(physics, precision, has_frozen, guard, n)
    need = int(per * int(n))
    if available is None and current().get("arch", "cpu") != "cpu":
        return need
    avail = available_bytes() if available is None else available
    if avail is not None and need > avail:
        fit = max(int(avail // per), 0)
        raise ConfigError(
            f"{n:,} particles need about {_gib(need)} ({per:.0f} bytes per particle: "
            f"{physics.dim}D, {precision}, viscosity={physics.viscosity}, "
            f"conductivity={physics.conductivity}) but only {_gib(avail)} is available; "
            f"at most about {fit:,} particles fit: lower the resolution (n, rows)"
            + (" or use --precision f32" if precision == "f64" else ""))
    return need
