"""Error metrics against exact solutions (PHYSICS.md, "Metrics"; the thesis's ch. 4).

L1(f) = (1/N) sum_a |f_a - f_exact(x_a)| over the particles of a region.
"""
from __future__ import annotations

import numpy as np


def l1_errors(arrays: dict, exact: dict, mask: np.ndarray) -> dict:
    """L1 errors of rho, v, P and u over `mask`.

    exact["v"] is either a vector field [N, d] (L1_v is then the mean norm
    |v - v_exact|, e.g. radial flows) or one component [N] (compared with v_x,
    the tubes)."""
    out = {}
    v = arrays["v"]
    vx = v[:, 0] if v.ndim == 2 else v
    ours = {"rho": arrays["rho"], "v": vx, "P": arrays["P"], "u": arrays["u"]}
    for key, val in ours.items():
        ref = exact.get(key, exact.get(key.lower()))
        if ref is None or not np.any(mask):
            continue
        ref = np.asarray(ref)
        if key == "v" and ref.ndim == 2:
            vv = v.reshape(len(v), -1)
            diff = np.linalg.norm(vv[mask] - ref[mask].reshape(np.count_nonzero(mask), -1),
                                  axis=1)
        else:
            diff = np.abs(val[mask] - ref[mask])
        out[f"L1_{key}"] = float(np.mean(diff))
    out["L1_particles"] = int(np.count_nonzero(mask))
    return out


def convergence_order(n, err) -> float:
    """Least-squares slope of log(err) against log(1/n): err ~ n^-order."""
    n = np.asarray(n, dtype=np.float64)
    err = np.asarray(err, dtype=np.float64)
    slope = np.polyfit(np.log(n), np.log(err), 1)[0]
    return float(-slope)
