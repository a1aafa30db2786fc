"""Artificial viscosity models: one module per model, one registry.

Every model is one file `NAME.py` here defining `MODEL = <class>`, a subclass of
`base.ViscosityModel` (`taichi_sph.models.ModelBase`) whose `name` is NAME, and supplies
  params    {name: Param}: numeric entries are run-time tunables (0-d fields,
            read in kernels as `self.<name>[None]`); bool/str entries are
            compile-time options;
  needs     the velocity-derivative products the density pass must compute
            ("div_v", "curl_v", "grad_v", "div_a");
  allocate  registers its per-particle fields with the `State`;
  pair      Pi_ab and the signal speed it implies, for one interacting pair;
  update    (optional) a per-particle hook after the density pass (e.g. the
            evolution of alpha_a), with the step's dt;
  density_* (optional) neighbour sums gathered in the density pass: with
            `density_slots` > 0 (set by the class, or by `allocate` where it
            depends on the options), `density_pair(i, j, dx, r, ir, dv, f, df, acc)`
            adds into acc.hk[hook_base + k] (ir = 1/r, 0 for the particle itself;
            dv = v_a - v_b; f, df: the kernel's f(q), f'(q) at the pair, before the
            normalisation sigma / h^d, resp. sigma / h^(d+1)) and
            `density_store(i, acc)` keeps the result (e.g. a limiter), after the
            velocity derivatives of particle i are written; neighbours' values read
            there are the previous step's.
The force pass owns the neighbour loop: it applies Pi_ab, which must equal Pi_ba (serial
runs evaluate each pair once, for both particles), with the mean kernel gradient
(Monaghan 1992, ARA&A 30, 543, eqs. 4.1-4.2):
  dv_a/dt -= sum_b m_b Pi_ab gradW_ab,   du_a/dt += 1/2 sum_b m_b Pi_ab v_ab . gradW_ab.
"""
from ..registry import Registry

SWITCHES = ("balsara",)        # modules here that are switches, not models
VISCOSITIES = Registry("viscosity", __name__, __path__, skip=SWITCHES, first=("none", "mg83"))


def viscosity_class(name: str) -> type:
    """The model class registered as `name`; a miss lists the valid names."""
    return VISCOSITIES.get_class(name)


def __getattr__(name):
    if name == "ViscosityModel":           # the base class, imported only when asked for
        from .base import ViscosityModel
        return ViscosityModel
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
