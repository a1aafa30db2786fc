"""Initial-condition building blocks: lattices and equal-mass shock tubes.

Density contrasts are made by spacing, never by mass, so every particle of a
tube has the same mass (Price 2012, JCP 231, 759, sec. 5.1 advises this for
contact discontinuities).
"""
from __future__ import annotations

import numpy as np

CLOSE_PACKED = ("fcc", "hcp")      # the 3D close-packed lattices of `close_packed_lattice`


def cubic_lattice(counts, spacing, origin=None) -> np.ndarray:
    """Cell-centred lattice: counts[k] points along axis k, spacing[k] apart.

    Returns [prod(counts), len(counts)] positions starting half a spacing from origin.
    """
    counts = [int(c) for c in counts]
    spacing = np.broadcast_to(np.asarray(spacing, dtype=np.float64), (len(counts),))
    origin = np.zeros(len(counts)) if origin is None else np.asarray(origin, dtype=np.float64)
    axes = [origin[k] + (np.arange(c) + 0.5) * spacing[k] for k, c in enumerate(counts)]
    grid = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grid], axis=1)


def tube(dim: int, n_left: int, rho_left: float, rho_right: float, x0: float = 0.5,
         length: float = 1.0, rows: int = 0):
    """Equal-mass particles for a tube along x with a density jump at x0.

    n_left particles span the left state [0, x0] along x; in 2D/3D the left
    state has `rows` lattice rows across (y, z), the right state the row count
    closest to the density ratio, its x spacing set so that the masses match.
    Returns (x [n, dim], mass, box [dim], is_left [n] bool).
    """
    dx_l = x0 / n_left
    if dim == 1:
        m = rho_left * dx_l
        n_right = max(1, int(round((length - x0) * rho_right / m)))
        dx_r = (length - x0) / n_right
        xl = cubic_lattice([n_left], dx_l)
        xr = cubic_lattice([n_right], dx_r, [x0])
        box = np.array([length])
    else:
        if rows < 1:
            raise ValueError("a 2D/3D tube needs rows >= 1 across the tube")
        width = rows * dx_l
        m = rho_left * dx_l**dim
        rows_r = max(1, int(round(rows * (rho_right / rho_left) ** (1.0 / dim))))
        dy_r = width / rows_r
        dx_r = m / (rho_right * dy_r ** (dim - 1))
        n_right = max(1, int(round((length - x0) / dx_r)))
        xl = cubic_lattice([n_left] + [rows] * (dim - 1), [dx_l] * dim)
        xr = cubic_lattice([n_right] + [rows_r] * (dim - 1), [dx_r] + [dy_r] * (dim - 1),
                           [x0] + [0.0] * (dim - 1))
        box = np.array([x0 + n_right * dx_r] + [width] * (dim - 1))
    x = np.concatenate([xl, xr])
    is_left = np.arange(len(x)) < len(xl)
    return x, m, box, is_left


def smoothing_length(m, rho, eta: float, dim: int) -> np.ndarray:
    """h = eta (m / rho)^(1/d) (Price 2012, eq. 10)."""
    return eta * (np.asarray(m) / np.asarray(rho)) ** (1.0 / dim)


def _wrap_to_site(x: np.ndarray, box: np.ndarray, centre) -> np.ndarray:
    """Translate a periodic lattice so that its site nearest `centre` sits on it;
    positions are wrapped back into [0, box)."""
    if centre is None:
        return x
    centre = np.asarray(centre, dtype=np.float64)
    k = np.argmin(np.sum((x - centre) ** 2, axis=1))
    x = x + (centre - x[k])
    return x - box * np.floor(x / box)


def fcc_lattice(ncell: int, box, centre=None) -> np.ndarray:
    """3D face-centred cubic (close-packed) lattice filling the periodic box.

    ncell cubic cells along each axis (cells of box_k / ncell, 4 sites each, so
    4 ncell^3 sites; cubic when the box is).  Returns [n, 3] positions.
    """
    box = np.asarray(box[:3], dtype=np.float64)
    a = box / ncell
    basis = np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]])
    corners = cubic_lattice([ncell] * 3, 1.0) - 0.5         # integer cell corners
    x = (corners[:, None, :] + basis[None, :, :] + 0.25).reshape(-1, 3) * a
    return _wrap_to_site(x, box, centre)


def hexagonal_lattice(n_x: int, box, rows: int = 0, centre=None) -> np.ndarray:
    """2D hexagonal (triangular) lattice filling the periodic box [0, Lx) x [0, Ly).

    n_x sites per row, dx = Lx / n_x apart; `rows` rows (even, so the half-dx
    offset of alternate rows is periodic), dy = Ly / rows apart.  rows = 0
    takes the even number closest to the equilateral Ly / (dx sqrt(3)/2); the
    lattice is then equilateral up to a stretch of y by at most ~1/rows.
    `centre`: translate the lattice (periodically) so that a site sits there,
    e.g. at the centre of a blast.  Returns [n_x * rows, 2] positions.
    """
    lx, ly = (float(b) for b in np.asarray(box, dtype=np.float64)[:2])
    if n_x < 1:
        raise ValueError(f"n_x must be >= 1, got {n_x}")
    dx = lx / n_x
    if rows == 0:
        rows = max(2, 2 * int(round(ly / (dx * np.sqrt(3.0)))))
    if rows < 2 or rows % 2:
        raise ValueError(f"a periodic hexagonal lattice needs an even number of rows, got {rows}")
    dy = ly / rows
    i, j = np.meshgrid(np.arange(n_x), np.arange(rows), indexing="ij")
    x = (i + 0.25 + 0.5 * (j % 2)) * dx
    y = (j + 0.5) * dy
    return _wrap_to_site(np.stack([x.ravel(), y.ravel()], axis=1), np.array([lx, ly]), centre)


def hexagonal_stretch(n_x: int, rows: int, box) -> float:
    """dy / (dx sqrt(3)/2) - 1: how far a hexagonal lattice is from equilateral."""
    lx, ly = (float(b) for b in np.asarray(box, dtype=np.float64)[:2])
    return (ly / rows) / (lx / n_x * np.sqrt(3.0) / 2.0) - 1.0


def close_packed_lattice(n_x: int, box, kind: str = "fcc") -> np.ndarray:
    """3D close-packed lattice filling the periodic box [0, box_k) on each axis.

    kind "fcc": face-centred cubic, n_x cubic cells of side a = Lx / n_x along
    x (4 sites each; the cells along y and z are as many as fit, the lattice
    stretched to fill the box, cubic when the box is).  kind "hcp": hexagonal
    close packing, AB-stacked triangular layers in the x-y plane, in
    orthorhombic cells a x a sqrt(3) x c with c = a sqrt(8/3) (two layers,
    4 sites each); the counts along y and z are rounded to fit the box, z to
    an even number of layers.  Nearest-neighbour distance a/sqrt(2) (fcc) or
    a (hcp).  Returns [n, 3] positions.
    """
    box = np.asarray(box, dtype=np.float64)[:3]
    if kind not in CLOSE_PACKED:
        raise ValueError(f"unknown close-packed lattice {kind!r}; choose one of "
                         f"{', '.join(CLOSE_PACKED)}")
    if kind == "fcc":
        if np.allclose(box, box[0]):
            return fcc_lattice(n_x, box)
        a = box[0] / n_x
        counts = [n_x] + [max(1, int(round(b / a))) for b in box[1:]]
        basis = np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]])
        cells = np.stack(np.meshgrid(*[np.arange(c) for c in counts], indexing="ij"),
                         axis=-1).reshape(-1, 3)
        return ((cells[:, None, :] + basis[None] + 0.25).reshape(-1, 3)
                * (box / np.array(counts)))
    a = box[0] / n_x
    ny = max(1, int(round(box[1] / (a * np.sqrt(3.0)))))
    nz = max(1, int(round(box[2] / (a * np.sqrt(8.0 / 3.0)))))
    # orthorhombic hcp cell in units of its sides: layer A at z = 0, layer B at z = 1/2
    basis = np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.0],
                      [0.5, 5.0 / 6.0, 0.5], [0.0, 1.0 / 3.0, 0.5]])
    cells = np.stack(np.meshgrid(np.arange(n_x), np.arange(ny), np.arange(nz), indexing="ij"),
                     axis=-1).reshape(-1, 3)
    shift = np.array([0.25, 1.0 / 12.0, 0.25])     # keep every site off the box faces
    return (cells[:, None, :] + basis[None] + shift).reshape(-1, 3) * (box / [n_x, ny, nz])
