"""Map frames of 2D/3D runs drawn on the device, from snapshots or live runs.

:class:`MapFrames` holds what stays the same for a whole movie: the panel
grid (one row per quantity -- or, for one model, the quantities side by side
or stacked, whichever gives larger maps -- and one column per model when
runs are compared), one :class:`.splat.DeviceMap` per column, the colour
maps and scales, and the :class:`.device.DeviceFrame`. Per frame a caller
splats each column's particles (:meth:`MapFrames.splat` from snapshot
fields; :meth:`MapFrames.splat_sim` from a live Simulation's own Taichi
fields, with no particle array copied to the host), settles the colour limits
(:meth:`MapFrames.limits`: given, or device percentiles, the same for every
column so that models compare on one scale) and draws (:meth:`MapFrames.draw`:
colour, bars and layout on the device (:meth:`MapFrames.paint`), one
read-back, text stamped on the host). The SPH maps are those of :mod:`.maps` (Price 2007, PASA 24, 159,
eqs. 2-5).
"""
from types import SimpleNamespace

import numpy as np

from . import maps
from .device import DeviceFrame, device_limits, grid_layout

__all__ = ["MapFrames", "sim_fields", "even"]


def even(n: int) -> int:
    n = max(int(n), 2)
    return n + (n % 2)


def _per_panel(value, names, what):
    """A per-quantity option: None, a scalar (one panel or all), list or dict."""
    if value is None:
        return [None] * len(names)
    if isinstance(value, dict):
        unknown = set(value) - set(names)
        if unknown:
            raise ValueError(f"{what}: unknown quantities {sorted(unknown)}; panels: {names}")
        return [value.get(n) for n in names]
    if isinstance(value, (list, tuple)):
        if len(value) != len(names):
            raise ValueError(f"{what}: {len(value)} values for {len(names)} quantities {names}")
        return list(value)
    return [value] * len(names)


def _fmt(v: float) -> str:
    return f"{v:.3g}"


class _SimFields(dict):
    """A live Simulation's fields under their SWIFT dataset names. Membership
    (which quantities exist) costs nothing; a value is copied to the host only
    when indexed, which the movie frames never do (:meth:`MapFrames.splat_sim`
    reads the fields on the device)."""

    def __init__(self, sim):
        super().__init__()
        self.sim = sim
        self.names = {info.snapshot: name for name, info in sim.state.fields.items()
                      if info.snapshot}

    def __contains__(self, key):
        return key in self.names or dict.__contains__(self, key)

    def __missing__(self, key):
        if key not in self.names:
            raise KeyError(key)
        value = np.asarray(self.sim.get(self.names[key]), dtype=np.float64)
        self[key] = value
        return value

    def __iter__(self):
        return iter(self.names)


def sim_fields(sim):
    """The fields of a running Simulation as a snapshot-like mapping (SWIFT names)."""
    return _SimFields(sim)


# a live movie's automatic colour limits widen at once and narrow towards the current
# frame's range by at most this fraction of their span per frame
NARROW_PER_FRAME = 0.15


def _follow(prev, now):
    """(lo, hi) after `prev` for a frame whose own range is `now`: wider at once where
    `now` is wider, narrower by at most NARROW_PER_FRAME of the span where it is not."""
    step = NARROW_PER_FRAME * (prev[1] - prev[0])
    lo = now[0] if now[0] <= prev[0] else min(now[0], prev[0] + step)
    hi = now[1] if now[1] >= prev[1] else max(now[1], prev[1] - step)
    return lo, hi


class MapFrames:
    """Panels of one or several runs of the same box, drawn on the device.

    dim, box, periodic: of the runs; quantities: names (``maps.QUANTITIES``
    or dataset names) checked against ``fields`` (a snapshot's, or
    :func:`sim_fields`); columns: how many runs side by side (models
    compared); vmin / vmax / scale / cmap: per quantity as in
    :func:`.movie.make_movie`; window: through GGUI (False: the image field
    is read directly, for machines without Vulkan).
    """

    def __init__(self, size, dim, box, periodic, quantities, fields, *, columns: int = 1,
                 projection=None, axis: int = 2, at=None, extent=None, layout="auto",
                 vmin=None, vmax=None, scale=None, cmap=None, percentiles=(0.5, 99.5),
                 normalise=False, kernel="cubic", window=True):
        self.width, self.height = even(size[0]), even(size[1])
        if isinstance(quantities, str):
            quantities = [q for q in quantities.split(",") if q]
        quantities = list(quantities)
        if not quantities:
            raise ValueError("no quantities to show")
        self.names = quantities
        self.qs = [maps.quantity(n, fields) for n in quantities]
        self.scales = [s or q.scale for s, q in zip(_per_panel(scale, quantities, "scale"),
                                                    self.qs)]
        for s in self.scales:
            if s not in ("linear", "log"):
                raise ValueError(f"scale must be linear or log, got {s!r}")
        self.cmaps = [c or q.cmap for c, q in zip(_per_panel(cmap, quantities, "cmap"),
                                                  self.qs)]
        for c in self.cmaps:
            maps.colormap_lut(c)                       # unknown names fail now
        self.vmins = _per_panel(vmin, quantities, "vmin")
        self.vmaxs = _per_panel(vmax, quantities, "vmax")
        self.percentiles = tuple(percentiles)
        self.dim, self.box = int(dim), [float(b) for b in box]
        self.periodic = [float(self.box[a]) if a < self.dim and periodic[a] else 0.0
                         for a in range(3)]
        box3 = self.box + [1.0] * (3 - len(self.box))
        self.spec = maps.map_spec_for(SimpleNamespace(dim=self.dim, box_size=box3), None,
                                      projection, axis, at, extent, normalise)
        ext = self.spec.extent
        aspect = (ext[1] - ext[0]) / (ext[3] - ext[2])
        self.columns = int(columns)
        nq = len(self.qs)
        if self.columns > 1:
            cols, rows = self.columns, nq
            if nq == 1:                        # one quantity: models side by side or stacked
                area = {}
                for cr in ((self.columns, 1), (1, self.columns)):
                    g = grid_layout(self.width, self.height, *cr, aspect)
                    area[cr] = g.maps[0][2] * g.maps[0][3]
                cols, rows = max(area, key=area.get)
        else:
            options = {"row": (nq, 1), "column": (1, nq)}
            if layout == "auto":
                def area(k):
                    g = grid_layout(self.width, self.height, *options[k], aspect)
                    return g.maps[0][2] * g.maps[0][3]
                layout = max(options, key=area)
            if layout not in options:
                raise ValueError(f"layout must be auto, row or column, got {layout!r}")
            cols, rows = options[layout]
        self.grid = grid_layout(self.width, self.height, cols, rows, aspect)
        mw, mh = self.grid.maps[0][2], self.grid.maps[0][3]
        self.spec.shape = (mh, mw)
        self.kernel = kernel
        self.frame = DeviceFrame(self.width, self.height, self.cmaps, window=window)
        try:
            self.dmaps = [maps.DeviceMap(nq, (mh, mw)) for _ in range(self.columns)]
        except Exception:
            self.frame.close()
            raise
        self._sticky = [None] * nq
        self._splatters: dict = {}

    # ---- geometry ----
    def panel(self, col: int, p: int) -> int:
        """Index into the grid of quantity ``p`` of column ``col``."""
        return p * self.columns + col if self.columns > 1 else p

    def rect(self, col: int, p: int) -> tuple:
        return self.grid.maps[self.panel(col, p)]

    # ---- per frame ----
    def splat_sim(self, col: int, sim) -> None:
        """The maps of column ``col`` straight from a running Simulation's own
        fields (:class:`.fieldsplat.FieldSplatter`): no particle array is
        copied to the host. The splatter is built (and compiled) once per run."""
        from .fieldsplat import FieldSplatter
        state = sim.state
        cached = self._splatters.get(col)
        if cached is None or cached[0] is not state:
            names = {info.snapshot: name for name, info in state.fields.items()
                     if info.snapshot}
            qs = []
            for q in self.qs:
                if q.field not in names:
                    raise KeyError(f"quantity {q.name!r} needs the dataset {q.field!r}, "
                                   f"which this run lacks")
                qs.append((names[q.field], q.component))
            spec, per = self.spec, self.periodic
            axes = ((0, 1, 2) if spec.projection == "map"
                    else tuple([a for a in range(3) if a != spec.axis] + [spec.axis]))
            lengths = [per[a] for a in axes]
            sp = FieldSplatter(state, qs, spec.projection, sim.kernel.name, spec.extent,
                               spec.shape, axes=axes, periodic=lengths,
                               zc=spec.at if spec.projection == "slice" else 0.0)
            cached = self._splatters[col] = (state, sp)
        cached[1].splat(self.dmaps[col], normalise=self.spec.normalise)

    def splat(self, col: int, fields, kernel=None) -> None:
        """The maps of column ``col`` from particle fields (SWIFT names)."""
        f = fields
        vals = np.stack([maps.particle_values(f, q) for q in self.qs], axis=1)
        pos = np.asarray(f["Coordinates"], dtype=np.float64)
        spec, per = self.spec, self.periodic
        args = (f["Masses"], f["Densities"], f["SmoothingLengths"], vals, spec.extent)
        kern = kernel or self.kernel
        if spec.projection == "map":
            maps.splat_device(self.dmaps[col], "map", pos[:, :2], *args, kern,
                              [per[0], per[1], 0.0], normalise=spec.normalise)
            return
        axes = [a for a in range(3) if a != spec.axis] + [spec.axis]
        lengths = [per[a] for a in axes]
        if spec.projection == "column":
            lengths[2] = 0.0
        maps.splat_device(self.dmaps[col], spec.projection, pos[:, axes], *args, kern,
                          lengths, zc=spec.at if spec.projection == "slice" else 0.0,
                          normalise=spec.normalise)

    def auto_limits(self, columns=None) -> list:
        """Device percentiles of each quantity over the given columns (default
        all): the widest (lo, hi) of them, or None per quantity without pixels."""
        out = []
        for p, q in enumerate(self.qs):
            lims = [device_limits(self.dmaps[c], p, q.sparse, self.scales[p],
                                  self.percentiles)
                    for c in (range(self.columns) if columns is None else columns)]
            lims = [lm for lm in lims if lm is not None]
            out.append((min(lm[0] for lm in lims), max(lm[1] for lm in lims))
                       if lims else None)
        return out

    def settle(self, auto=None, sticky: bool = False) -> list:
        """Final (lo, hi) per quantity: given limits win; the rest from ``auto``
        (a list from :meth:`auto_limits`); ``sticky`` makes them follow the limits
        of earlier frames (live movies, `_follow`): no flicker, and a quantity that
        fades, such as a blast's AV heating, stays visible."""
        out = []
        for p, q in enumerate(self.qs):
            a = auto[p] if auto is not None else None
            if sticky and a is not None and self._sticky[p] is not None:
                a = _follow(self._sticky[p], a)
            elif sticky and a is None:
                a = self._sticky[p]
            lo = self.vmins[p] if self.vmins[p] is not None else (a[0] if a else None)
            hi = self.vmaxs[p] if self.vmaxs[p] is not None else (a[1] if a else None)
            if lo is None or hi is None:
                lo = 1e-3 if self.scales[p] == "log" else 0.0
                hi = 1.0
            lo, hi = float(lo), float(hi)
            if self.scales[p] == "log" and not lo > 0:
                if self.vmins[p] is not None:
                    raise ValueError(f"{q.name}: a log scale needs vmin > 0, got {lo}")
                lo = hi * 1e-3
            if not hi > lo:
                if self.vmins[p] is not None and self.vmaxs[p] is not None:
                    raise ValueError(f"{q.name}: vmax ({hi}) must exceed vmin ({lo})")
                pad = max(abs(lo), 1e-30) * 1e-3
                lo, hi = (lo - pad, hi + pad) if self.scales[p] == "linear" else (lo, hi * 1.001)
            if sticky:
                self._sticky[p] = (lo, hi)
            out.append((lo, hi))
        return out

    def labels(self, limits) -> list:
        """The colour-bar label of each quantity."""
        spec = self.spec
        out = []
        for p, q in enumerate(self.qs):
            lab = (f"{q.label}  {_fmt(limits[p][0])} .. {_fmt(limits[p][1])}"
                   + ("  (log)" if self.scales[p] == "log" else ""))
            if spec.projection == "column":
                lab = f"column {lab}"
            elif spec.projection == "slice":
                lab = f"{lab}  [slice {'xyz'[spec.axis]}={spec.at:.3g}]"
            out.append(lab)
        return out

    def paint(self, header: str, limits, column_labels=None) -> list:
        """Colour every panel and its bar into the frame's image field, on the
        device; returns the text to stamp ((x, y), string[, rgb]) after the read-back."""
        fr, g = self.frame, self.grid
        fr.clear()
        labels = self.labels(limits)
        pad = max(2, g.font_px // 3)
        texts = [((pad, pad), header)]
        for c in range(self.columns):
            for p in range(len(self.qs)):
                k = self.panel(c, p)
                fr.map(g.maps[k], self.dmaps[c], p, limits[p][0], limits[p][1],
                       self.scales[p], self.cmaps[p])
                fr.bar(g.bars[k], self.cmaps[p])
                x, y = g.texts[k]
                texts.append(((x, y), labels[p]))
                if column_labels is not None:
                    texts.append(((x, y + g.font_px + pad), column_labels[c],
                                  (255, 210, 120)))
        return texts

    def draw(self, header: str, limits, column_labels=None) -> np.ndarray:
        """:meth:`paint`, the frame read back once, and the header, the bar
        labels and (comparisons) each column's label line stamped on the host."""
        texts = self.paint(header, limits, column_labels)
        return self.frame.finish(texts, self.grid.font_px)

    def geometry(self, limits, col: int = 0) -> list:
        """Per quantity (quantity, rect, extent, vmin, vmax, scale, cmap) of a column."""
        return [(q.name, self.rect(col, p), self.spec.extent, limits[p][0], limits[p][1],
                 self.scales[p], self.cmaps[p]) for p, q in enumerate(self.qs)]

    def close(self) -> None:
        self._splatters.clear()
        self.frame.close()
