"""What a study sweeps: `Case` (one run), `Sweep` (a product of choices), the default
and quick studies, and `plan` (sweeps -> validated, de-duplicated cases).
"""
from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import warnings
from dataclasses import dataclass

import numpy as np

from ..argtypes import arch, precision
from ..conduction import CONDUCTIVITIES as _CONDUCTIVITY_REGISTRY
from ..config import ConfigError
from ..viscosity import VISCOSITIES


# every registered model (a new model file is swept without editing this file)
AV_MODELS = VISCOSITIES.names()
MODELS = ("none",) + AV_MODELS
KERNELS = ("cubic", "wendland_c2")
CONDUCTIVITIES = tuple(_CONDUCTIVITY_REGISTRY)


class StudyError(RuntimeError):
    """The study cannot go on (no dask, a worker process died, ...)."""


class StudyWarning(UserWarning):
    """Something the study left out (a scene that is not there)."""


def _canon(value):
    """A parameter value in one canonical type, so "10", 10 and 10.0 give one case key."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        return int(f) if f.is_integer() and abs(f) < 2**53 else f
    if isinstance(value, str):
        s = value.strip()
        if s.lower() in ("true", "false"):
            return s.lower() == "true"
        for kind in (int, float):
            try:
                return _canon(kind(s))
            except ValueError:
                pass
        return s
    raise ConfigError(f"study parameter value {value!r} is not a number, bool or string")


@dataclass(frozen=True)
class Case:
    """One run of the study: a scene and the settings it is run with.

    n: the scene's resolution keyword (particles per unit length; None: its default);
    dim: the scene's dimension keyword (None: its default, or a scene without one);
    extra: further scene keywords / physics tunables, sorted (key, value) pairs.
    """

    scene: str
    n: int | None = None
    viscosity: str = "mg83"
    balsara: bool = False
    conductivity: str = "none"
    kernel: str = "cubic"
    precision: str = "f64"
    arch: str = "cpu"
    dim: int | None = None
    extra: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, "extra",
                           tuple(sorted((str(k), _canon(v)) for k, v in dict(self.extra).items())))
        object.__setattr__(self, "balsara", bool(_canon(self.balsara)))
        if self.n is not None:
            object.__setattr__(self, "n", int(self.n))
        if self.dim is not None:
            object.__setattr__(self, "dim", int(self.dim))
        fields = {"n", "dim", "viscosity", "balsara", "conductivity", "kernel"}
        clash = fields & dict(self.extra).keys()
        if clash:
            raise ConfigError(f"case extra may not set {sorted(clash)}: they are case fields")

    def params(self) -> dict:
        """The case as a plain dict (what the key hashes, what workers receive)."""
        d = dataclasses.asdict(self)
        d["extra"] = dict(self.extra)
        return d

    @classmethod
    def from_params(cls, d: dict) -> "Case":
        return cls(**{**d, "extra": tuple(dict(d.get("extra") or {}).items())})

    @property
    def key(self) -> str:
        """A stable 12-hex-digit hash of the case parameters (the CSV's `case_key`)."""
        blob = json.dumps(self.params(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha1(blob.encode()).hexdigest()[:12]

    @property
    def variant(self) -> str:
        """mg83, mg83+B (Balsara), mg83+C (conductivity price08), mg83+B+C, ..."""
        tag = self.viscosity + ("+B" if self.balsara else "")
        if self.conductivity != "none":
            tag += "+C" if self.conductivity == "price08" else f"+C:{self.conductivity}"
        return tag

    @property
    def problem(self) -> str:
        return self.scene + (f" {self.dim}D" if self.dim else "")

    def overrides(self) -> dict:
        """Keywords for `scene.build_scene`; switches are passed only when on, so a case
        with the defaults is exactly `taichi-sph run SCENE --set n=.. viscosity=..`."""
        ov = {"viscosity": self.viscosity, "kernel": self.kernel, **dict(self.extra)}
        if self.n is not None:
            ov["n"] = self.n
        if self.dim is not None:
            ov["dim"] = self.dim
        if self.balsara:
            ov["balsara"] = True
        if self.conductivity != "none":
            ov["conductivity"] = self.conductivity
        return ov


@dataclass(frozen=True)
class Sweep:
    """A block of cases: the product of its lists.

    switches: "factorial" runs every (balsara, conductivity) pair of the two lists;
    "single" runs the base (first of each list) and then each other value alone.
    viscosity=none is run only without Balsara (which scales the AV: nothing to scale)
    and without conductivity, and only if `models` names it.
    """

    scene: str
    ns: tuple = (None,)
    models: tuple = MODELS
    balsara: tuple = (False, True)
    conductivity: tuple = CONDUCTIVITIES
    kernels: tuple = ("cubic",)
    precisions: tuple = ("f64",)
    archs: tuple = ("cpu",)
    dim: int | None = None
    extra: tuple = ()
    switches: str = "factorial"

    def switch_pairs(self) -> list:
        if self.switches == "factorial":
            return list(itertools.product(self.balsara, self.conductivity))
        if self.switches == "single":
            base = (self.balsara[0], self.conductivity[0])
            return ([base] + [(b, base[1]) for b in self.balsara[1:]]
                    + [(base[0], c) for c in self.conductivity[1:]])
        raise ConfigError(f"switches={self.switches!r}; choose factorial or single")

    def cases(self) -> list:
        out = []
        for model, (bal, cond), kernel, prec, arch, n in itertools.product(
                self.models, self.switch_pairs(), self.kernels, self.precisions, self.archs,
                self.ns):
            if model == "none" and (bal or cond != "none"):
                continue
            out.append(Case(self.scene, n=n, viscosity=model, balsara=bal, conductivity=cond,
                            kernel=kernel, precision=prec, arch=arch, dim=self.dim,
                            extra=self.extra))
        return out


def default_sweeps() -> list:
    """The default study: 414 cases with the nine models registered now (docs/study.md).

    Every model, two kernels, and each switch alone (base, +Balsara, +conductivity) on
    Sod 1D at four resolutions (the convergence orders), the thesis tube 1D, Noh 2D,
    Sedov 2D and the Mach 10 colliding flows 2D (slab, 8 rows) at one resolution each;
    Sod 1D at n = 200 also with both switches together.
    viscosity=none runs everywhere but Noh: there the cold gas streams through the
    centre, the time step collapses (30 times the steps of mg83) and the wall-heating
    metrics turn meaningless (rho 7.6 times the post-shock value at the centre, no
    heat).  On Sedov and the colliding flows it shows what AV is for: no shock heating
    (the blast 30 % short of R(t)), streams that pass through each other.
    """
    return [
        Sweep("sod", ns=(50, 100, 200, 400), dim=1, kernels=KERNELS, switches="single"),
        Sweep("sod", ns=(200,), dim=1, kernels=KERNELS),              # + Balsara and conductivity
        Sweep("shock_tube_thesis", ns=(100,), dim=1, kernels=KERNELS, switches="single"),
        Sweep("noh", ns=(20,), dim=2, models=AV_MODELS, kernels=KERNELS, switches="single"),
        Sweep("sedov", ns=(32,), dim=2, kernels=KERNELS, switches="single"),
        Sweep("colliding_flows", ns=(30,), dim=2, kernels=KERNELS,
              switches="single", extra=(("mach", 10.0), ("rows", 8))),
    ]


def quick_sweeps() -> list:
    """`--quick`: Sod 1D at three resolutions x three models, cubic kernel (about 1 minute)."""
    return [Sweep("sod", ns=(50, 100, 200), dim=1, models=("mg83", "m97", "cd10"),
                  balsara=(False,), conductivity=("none",))]


# the production ladders: Sod 1D to n = 3200, the 2D problems to n = 128, Sedov 3D
PRODUCTION_NS = {"tube": (100, 200, 400, 800, 1600, 3200), "2D": (32, 64, 128),
                 "3D": (16, 24, 32)}


def production_sweeps() -> list:
    """`--plan production`: what accuracy costs at the sizes people run.

    Every model at its defaults (no Balsara, no conductivity), f64 and f32, on the
    convergence ladders of PRODUCTION_NS: Sod 1D (both kernels) and the thesis tube 1D
    at n = 100 ... 3200, Sedov 2D, Noh 2D and the Mach 10 colliding flows 2D (slab,
    n / 2 rows across) at n = 32, 64, 128, Sedov 3D at n = 16, 24, 32 (cubic kernel);
    and each switch alone (+Balsara, +conductivity) on the Sod ladder (f64, cubic).  Noh runs without
    viscosity=none (see `default_sweeps`).  Hours of CPU time: docs/study.md says how
    to run it and how to estimate its time first.
    """
    base = {"balsara": (False,), "conductivity": ("none",), "precisions": ("f64", "f32")}
    tube, two, three = PRODUCTION_NS["tube"], PRODUCTION_NS["2D"], PRODUCTION_NS["3D"]
    return [
        Sweep("sod", ns=tube, dim=1, kernels=KERNELS, **base),
        Sweep("sod", ns=tube, dim=1, switches="single"),               # + Balsara, + conductivity
        Sweep("shock_tube_thesis", ns=tube, dim=1, **base),
        Sweep("sedov", ns=two, dim=2, **base),
        Sweep("noh", ns=two, dim=2, models=AV_MODELS, **base),
        # the slab's periodic width fixed at 0.5 (rows = n / 2): h stays well below the
        # half-width cap at every n, and every rung gets the same eta (the scene widens
        # eta from 11 rows on)
        *(Sweep("colliding_flows", ns=(n,), dim=2, extra=(("mach", 10.0), ("rows", n // 2)),
                **base) for n in two),
        Sweep("sedov", ns=three, dim=3, **base),
    ]


# the named plans of `taichi-sph study --plan NAME`
PLANS = {"default": default_sweeps, "quick": quick_sweeps, "production": production_sweeps}


def named_plan(name: str) -> list:
    """The sweeps of the plan called `name`; an unknown name lists the plans."""
    if name not in PLANS:
        raise ConfigError(f"unknown study plan {name!r}; choose one of {', '.join(PLANS)}")
    return PLANS[name]()


def _scene_fn(name: str):
    from ..scene import load_scene_function
    return load_scene_function(name)


def plan(sweeps, *, skip_missing: bool = False, validate: bool = True) -> list:
    """The cases of `sweeps`, duplicates removed, sorted by case key.

    skip_missing: a sweep whose scene cannot be loaded is dropped with a warning
    (otherwise a ConfigError).  validate: build every distinct set-up once (smallest n)
    and range-check each n, so a bad value fails here, before anything runs.
    """
    cases = {}
    for sw in sweeps:
        try:
            fn = _scene_fn(sw.scene)
        except Exception as err:          # a missing or broken scene script
            if not skip_missing:
                raise ConfigError(f"scene {sw.scene!r}: {err}") from None
            warnings.warn(f"skipping scene {sw.scene!r} ({err})", StudyWarning, stacklevel=2)
            continue
        for case in sw.cases():
            if validate and case.n is not None and "n" in fn.params:
                fn.params["n"].check("n", case.n)
            cases.setdefault(case.key, case)
    if validate:
        from ..scene import build_scene
        groups = {}
        for case in cases.values():
            shape = dataclasses.replace(case, n=None)
            groups.setdefault(shape, []).append(case)
        for group in groups.values():
            smallest = min(group, key=lambda c: (c.n is not None, c.n or 0))
            try:
                build_scene(smallest.scene, smallest.overrides())
            except ConfigError as err:
                raise ConfigError(f"case {smallest.problem} {smallest.variant} "
                                  f"{smallest.kernel}: {err}") from None
    return [cases[k] for k in sorted(cases)]
