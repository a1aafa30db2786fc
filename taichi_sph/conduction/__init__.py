"""Artificial conductivity: one module per model, one registry.

Every model is one file `NAME.py` here defining `MODEL = <class>`, a subclass of
`base.ConductivityModel` (`taichi_sph.models.ModelBase`) whose `name` is NAME; it
supplies `params`, `needs`, and `pair(i, j, dx, r, dv, gradW_bar)` giving the pair's
heat flux per unit mass q_ab, antisymmetric (q_ba = -q_ab): neighbour j adds m_j q_ab
to du_i/dt and i adds -m_i q_ab to du_j/dt.  The force pass owns the loop.
"""
from __future__ import annotations

from ..registry import Registry

CONDUCTIVITIES = Registry("conductivity", __name__, __path__, first=("none",))


def conductivity_class(name: str) -> type:
    """The conductivity class registered as `name`; a miss lists the valid names."""
    return CONDUCTIVITIES.get_class(name)


def __getattr__(name):
    if name == "ConductivityModel":        # the base class, imported only when asked for
        from .base import ConductivityModel
        return ConductivityModel
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
