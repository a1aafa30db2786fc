"""Hard cases stay numerically stable: finite, rho > 0, u >= 0, bounded energy drift,
no time-step collapse, particles in the box, no pairing.

CI runs a few of the cases at tiny resolution; `make stress` runs the whole matrix
(`taichi_sph.stability.STRESS_CASES` x every viscosity model meant for shocks) and,
with STABILITY_RESULTS=FILE, appends each result to FILE for
`tools/stability_matrix.py --from FILE`.
"""
import json
import os

import numpy as np
import pytest

from taichi_sph import stability
from taichi_sph.stability import (Bounds, check, check_case, close_pair_over_h,
                                  min_pair_over_h)

from test_guard import broken_scene


def assert_stable(res):
    assert res.passed, f"{res.scene} {res.params}: {'; '.join(res.failures)}"
    assert res.t == pytest.approx(res.t_end, rel=1e-9)
    assert res.finite and res.inside and res.rho_min > 0 and res.u_min >= 0


# ---- the measuring stick itself ----

def test_min_pair_distance_exact_with_periodic_images():
    # a 10 x 10 lattice of spacing 0.1 in the periodic unit box, h = 0.12
    g = (np.arange(10) + 0.5) / 10
    x = np.stack(np.meshgrid(g, g, indexing="ij"), axis=-1).reshape(-1, 2)
    h = np.full(len(x), 0.12)
    assert min_pair_over_h(x, h, [1, 1], (True, True), block=7) == pytest.approx(0.1 / 0.12)
    # two particles across the periodic boundary, 0.01 apart through it
    x[0] = [0.004, 0.5]
    x[1] = [0.994, 0.5]
    x[2:, 0] = 0.2 + 0.6 * x[2:, 0]           # move the rest out of the way
    assert min_pair_over_h(x, h, [1, 1], (True, True)) == pytest.approx(0.01 / 0.12)
    # without periodicity they are 0.99 apart
    assert min_pair_over_h(x, h, [1, 1], (False, False)) > 0.05 / 0.12
    # h_ab is the pair mean
    h[0], h[1] = 0.02, 0.18
    assert min_pair_over_h(x, h, [1, 1], (True, True)) == pytest.approx(0.01 / 0.1)


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_close_pairs_from_the_cell_list_match_the_brute_force_minimum(dim):
    rng = np.random.default_rng(dim)
    for trial in range(40):
        n = int(rng.integers(2, 300))
        box = rng.uniform(0.3, 2.0, dim)
        periodic = tuple(bool(p) for p in rng.integers(0, 2, dim))
        x = rng.uniform(0.0, 1.0, (n, dim)) * box
        h = rng.uniform(0.01, 0.2, n)
        if trial % 2:
            x[1] = x[0] + 1e-3              # a planted close pair
        exact = min_pair_over_h(x, h, box, periodic)
        for cutoff in (0.3, 1.0, 3.0):
            got = close_pair_over_h(x, h, box, periodic, cutoff=cutoff)
            if exact < cutoff:
                assert got == pytest.approx(exact, rel=1e-12)
            else:
                assert got == np.inf


def test_close_pair_found_through_the_periodic_boundary():
    x = np.array([[0.004, 0.5], [0.994, 0.5], [0.5, 0.5]])
    h = np.full(3, 0.12)
    assert close_pair_over_h(x, h, [1, 1], (True, True)) == pytest.approx(0.01 / 0.12)
    assert close_pair_over_h(x, h, [1, 1], (False, False)) == np.inf


def test_judge_flags_every_bound():
    r = stability.Result(scene="s", params={}, energy_drift=0.5, dt_ratio=1e-6, pair_min=0.01,
                         rho_min=-1.0, u_min=-1.0, inside=False, finite=False)
    text = "; ".join(r.judge(Bounds()).failures)
    for word in ("energy drift", "dt_min/dt_0", "pair distance", "rho_min", "u_min",
                 "left the domain", "non-finite"):
        assert word in text
    ok = stability.Result(scene="s", params={}, energy_drift=1e-4, dt_ratio=0.5, pair_min=0.5,
                          rho_min=1.0, u_min=1.0).judge(Bounds())
    assert ok.passed


def test_a_broken_run_fails_the_check_with_the_guard_message(ti_cpu):
    res = check(broken_scene())
    assert not res.passed
    assert res.error.startswith("run guard: step")
    assert res.t < res.t_end


# ---- tiny versions of the hard cases (CI) ----

# (Toro 123 is left to the matrix: at n = 50 its frozen walls already cost 1.3 % of the
# energy with cd10, above the bound, while n = 200 stays within it.)
CI_CASES = [
    ("colliding_flows", dict(n=50, mach=100.0, t_end=0.1, viscosity="mm97")),
    ("noh", dict(dim=2, n=12, t_end=0.3, viscosity="rosswog15")),
]


@pytest.mark.parametrize("name,overrides", CI_CASES, ids=lambda v: v if isinstance(v, str)
                         else v["viscosity"])
def test_hard_case_tiny(ti_cpu, name, overrides):
    assert_stable(check_case(name, overrides))


def test_a_crossing_between_output_times_fails_the_check(ti_cpu):
    # m97 (signal form) at Mach 10: the streams' first particles meet head-on and pass
    # through each other between two output times, where a reading at outputs sees
    # nothing near the bound
    from taichi_sph.runner import run
    from taichi_sph.scene import build_scene
    case = dict(dim=2, n=40, rows=8, mach=10.0, viscosity="m97", t_end=0.1)
    res = check_case("colliding_flows", case)
    sc = build_scene("colliding_flows", case)
    at_outputs = []

    def at_output(sim):
        if any(abs(sim.t - t) <= 1e-12 for t in sc.output_times):
            st = sim.state
            at_outputs.append(min_pair_over_h(st.get("x"), st.get("h"), sc.box,
                                              sc.physics.periodic))
    run(sc, None, progress=False, on_step=at_output).sim.close()
    assert len(at_outputs) == len(sc.output_times) - 1        # t = 0 is not a step
    assert not res.passed and any("pair distance" in f for f in res.failures)
    assert res.pair_min < 0.2 * min(at_outputs)


# ---- the full matrix (make stress) ----

def _matrix_params():
    out = []
    for lab, name, ov in stability.matrix():
        known = stability.KNOWN_FAILURES.get((lab, ov["viscosity"]))
        marks = [pytest.mark.xfail(strict=True, reason=known)] if known else []
        out.append(pytest.param(lab, name, ov, marks=marks,
                                id=f"{lab}-{ov['viscosity']}".replace(" ", "_")))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("label,name,overrides", _matrix_params())
def test_stability_matrix(ti_cpu, label, name, overrides):
    res = check_case(name, overrides)
    _record(res, label, overrides, control=False)
    assert_stable(res)


@pytest.mark.slow
@pytest.mark.parametrize("label,name,overrides", stability.CONTROL_CASES,
                         ids=[lab.replace(" ", "_") for lab, _, _ in stability.CONTROL_CASES])
def test_controls_without_viscosity_fail(ti_cpu, label, name, overrides):
    res = check_case(name, overrides)
    _record(res, label, overrides, control=True)
    assert not res.passed and res.failures


def _record(res, label, overrides, control):
    path = os.environ.get("STABILITY_RESULTS")
    if path:
        with open(path, "a") as f:
            f.write(json.dumps({**res.row(), "label": label, "overrides": overrides,
                                "control": control}, default=float) + "\n")
