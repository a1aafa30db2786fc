"""Unit systems: what one code unit of mass, length and time is in cgs.

Ideal-gas hydrodynamics without gravity or cooling has no scale of its own:
a run in code units is a run in any units whose mass, length and time units
are the code's. So a scene is computed in code units, and its unit system
only says what those units are. It goes into every snapshot (``/Units``,
``/InternalCodeUnits`` and the per-dataset conversion factors, as SWIFT
writes them), so that yt and swiftsimio report values in physical units,
and into ``run.json``.

Choose a unit system with the ``units`` run parameter (``--set units=astro``
or ``units = "astro"`` in a parameter file), or give a scene one with
``Scene(units=...)``. Presets:

``code``
    every unit 1 (the default; the cgs values written are 1.0, so readers
    show "g", "cm", "s" for what are really pure code numbers);
``cgs``
    1 g, 1 cm, 1 s (the same numbers, declared physical);
``si``
    1 kg, 1 m, 1 s;
``astro``
    1 M_sun, 1 pc, and 1 pc / (km/s) (about 0.978 Myr), so velocities are
    in km/s and specific energies in (km/s)^2.

A :class:`UnitSystem` built from any three cgs values works the same way.
The constants below (cgs) help a scene written in physical units convert
its inputs: ``UnitSystem.astro().to_code(1e4 * YEAR, time=1)``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

from .config import ConfigError

#: Physical constants and units in cgs (IAU 2015 / CODATA 2018 values).
GRAM = 1.0
CENTIMETRE = 1.0
SECOND = 1.0
KILOGRAM = 1.0e3
METRE = 1.0e2
KM = 1.0e5
AU = 1.495978707e13
PARSEC = 3.0856775814913673e18
KILOPARSEC = 1.0e3 * PARSEC
SOLAR_MASS = 1.98841e33
YEAR = 3.15576e7                 # Julian year
MYR = 1.0e6 * YEAR
KM_PER_S = 1.0e5
BOLTZMANN = 1.380649e-16         # erg / K
PROTON_MASS = 1.67262192369e-24  # g

PRESETS = ("code", "cgs", "si", "astro")


@dataclass(frozen=True)
class UnitSystem:
    """cgs values of the code's units of mass (g), length (cm) and time (s).

    Current and temperature units are 1 (A, K): nothing in the code carries
    them. Derived units follow: velocity ``length / time`` (cm/s), density
    ``mass / length**dim`` (g cm^-dim), specific energy ``velocity**2``.
    """

    mass: float = 1.0
    length: float = 1.0
    time: float = 1.0
    name: str = "custom"

    def __post_init__(self):
        for key in ("mass", "length", "time"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value <= 0:
                raise ConfigError(f"unit {key} must be a positive number of cgs units, "
                                  f"got {value!r}")
            object.__setattr__(self, key, float(value))

    @classmethod
    def code(cls) -> "UnitSystem":
        """All units 1 (pure code numbers)."""
        return cls(1.0, 1.0, 1.0, "code")

    @classmethod
    def cgs(cls) -> "UnitSystem":
        """Gram, centimetre, second."""
        return cls(GRAM, CENTIMETRE, SECOND, "cgs")

    @classmethod
    def si(cls) -> "UnitSystem":
        """Kilogram, metre, second."""
        return cls(KILOGRAM, METRE, SECOND, "si")

    @classmethod
    def astro(cls) -> "UnitSystem":
        """Solar mass, parsec, and the time a km/s covers a parsec in (~0.978 Myr)."""
        return cls(SOLAR_MASS, PARSEC, PARSEC / KM_PER_S, "astro")

    @classmethod
    def preset(cls, name: str) -> "UnitSystem":
        """The preset `name` (one of :data:`PRESETS`)."""
        if name not in PRESETS:
            raise ConfigError(f"units={name!r} is not valid; choose one of: "
                              + ", ".join(PRESETS))
        return getattr(cls, name)()

    @property
    def velocity(self) -> float:
        """cgs value (cm/s) of the code unit of velocity."""
        return self.length / self.time

    @property
    def is_code(self) -> bool:
        """True when every unit is 1."""
        return self.mass == self.length == self.time == 1.0

    def factor(self, mass: float = 0, length: float = 0, time: float = 0) -> float:
        """cgs value of the code unit of a quantity of dimension M^mass L^length t^time."""
        return self.mass ** mass * self.length ** length * self.time ** time

    def to_code(self, value_cgs: float, mass: float = 0, length: float = 0,
                time: float = 0):
        """A cgs value (scalar or array) of dimension M^mass L^length t^time in code units."""
        return value_cgs / self.factor(mass, length, time)

    def to_cgs(self, value_code, mass: float = 0, length: float = 0, time: float = 0):
        """A code value (scalar or array) of dimension M^mass L^length t^time in cgs."""
        return value_code * self.factor(mass, length, time)

    def snapshot_units(self) -> dict | None:
        """The ``units`` mapping of :class:`taichi_sph.io.Snapshot` (None: code units)."""
        if self.is_code:
            return None
        return {"mass": self.mass, "length": self.length, "time": self.time}

    def describe(self) -> dict:
        """A JSON-friendly record: name and the three cgs values."""
        return {"name": self.name, "mass_g": self.mass, "length_cm": self.length,
                "time_s": self.time}


def resolve_units(spec) -> UnitSystem:
    """A :class:`UnitSystem` from None (code units), a preset name, a
    ``{"mass", "length", "time"}`` mapping of cgs values, or a UnitSystem."""
    if spec is None:
        return UnitSystem.code()
    if isinstance(spec, UnitSystem):
        return spec
    if isinstance(spec, str):
        return UnitSystem.preset(spec.strip())
    if isinstance(spec, Mapping):
        unknown = sorted(set(spec) - {"mass", "length", "time", "name"})
        if unknown:
            raise ConfigError(f"unknown unit key(s) {', '.join(unknown)}; valid: mass, "
                              "length, time (cgs values)")
        return UnitSystem(**{"name": "custom", **spec})
    raise ConfigError(f"units must be a preset name ({', '.join(PRESETS)}), a mapping of cgs "
                      f"values or a UnitSystem, got {spec!r}")
