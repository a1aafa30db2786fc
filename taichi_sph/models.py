"""`ModelBase`: what every pluggable physics model (viscosity, conductivity) shares.

A model class declares, as class attributes,
  name, summary, reference   its registry name (= its file name), one line, the paper;
  params    {name: Param}: numeric entries are run-time tunables (0-d fields, read in
            kernels as `self.<name>[None]`); bool/str entries are compile-time options
            (kept as `self.opt_<name>`, selected with `ti.static`);
  needs     the velocity-derivative products the density pass must compute;
  n_fields  the per-particle fields `allocate` registers (`layout` refines both by
            parameter values, so the memory estimate asks the model, not a table);
  n_state_fields  how many of them carry a value from one step to the next
            (`restart=True`: what the guard's last good copy keeps);
  previous_products  the products it reads before the density pass rewrites them
            (the previous step's values: kept like its state fields);
  tuning_set  the runs its defaults were chosen on, each a dict of a scene and the
            keywords that pick the run ({"scene": "sod", "dim": 1, "n": 200}): the
            study marks the rows these match as in-sample (`study.declared`).
The family packages (`taichi_sph.viscosity`, `taichi_sph.conduction`) add the Taichi
hooks of their family and hold a `taichi_sph.registry.Registry` of their models.
"""
from __future__ import annotations

import taichi as ti

from .config import ConfigError, Param
from .registry import check_across


@ti.data_oriented
class ModelBase:
    family = "model"           # "viscosity" | "conductivity": the --set key that selects it
    name = "base"
    summary = ""
    reference = ""
    proposed = False           # True for a model this code proposes (not yet published)
    # settings that do not fit together: (({option: value, ...}, why), ...), checked with
    # the parameters before anything is built (`registry.check_across`)
    exclusions: tuple = ()
    # the runs this model's defaults were tuned on (() for a published model taken as
    # published): ({"scene": name, keyword: value, ...}, ...)
    tuning_set: tuple = ()
    params: dict[str, Param] = {}
    needs: frozenset = frozenset()
    n_fields = 0
    n_state_fields = 0
    previous_products: frozenset = frozenset()

    @classmethod
    def layout(cls, values: dict) -> tuple[frozenset, int]:
        """(derivative products needed, per-particle fields registered) for these
        parameter values: what `allocate` will do, known before anything is allocated."""
        return frozenset(cls.needs), cls.n_fields

    @classmethod
    def tunables(cls) -> list[str]:
        """The run-time tunables (numeric params): changeable without recompiling."""
        return [k for k, p in cls.params.items() if p.type_ in (int, float)]

    def __init__(self, state, physics, values: dict):
        self.s = state
        self.physics = physics
        self.dim = state.dim
        self.values = dict(values)
        for key, p in self.params.items():
            if p.type_ in (int, float):
                setattr(self, key, state.scalar(value=float(values[key])))
            else:
                setattr(self, "opt_" + key, values[key])
        self.allocate()

    @classmethod
    def validate(cls, values: dict) -> None:
        """Checks across parameters (each one's own range is checked by its Param)."""
        check_across(cls.family, cls.name, values, cls.exclusions)

    def allocate(self) -> None:
        """Register per-particle fields with `self.s.add(...)`."""

    def initialise(self) -> None:
        """Set initial values of the model's fields (after the state is loaded)."""

    def set_tunable(self, key: str, value) -> None:
        """Change a run-time tunable without recompiling."""
        p = self.params.get(key)
        if p is None or p.type_ not in (int, float):
            raise ConfigError(f"{key!r} is not a run-time tunable of {self.family}={self.name}; "
                              f"tunables: {', '.join(self.tunables()) or '(none)'}")
        value = p.check(key, value)
        self.validate({**self.values, key: value})
        getattr(self, key)[None] = float(value)
        self.values[key] = value

    def scheme(self) -> dict:
        """Record for /HydroScheme and run.json."""
        return {self.family: self.name,
                **{f"{self.family}:{k}": v for k, v in self.values.items()}}
