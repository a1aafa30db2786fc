"""Host transfers of a run's particle fields (`State.get_many` / `set_many`): every kind of
field (scalar, vector, matrix, int) round-trips exactly in f32 and f64, in one launch or in
several, a permutation moves them all together, and bad names and shapes are refused."""
import numpy as np
import pytest
import taichi as ti

from taichi_sph.state import State


def _state(real, n=37, dim=3, serial=False):
    st = State(n, dim, real, adaptive_h=True, has_frozen=True, serial=serial)
    st.add("grad_v", shape=(dim, dim))
    st.add("alpha")
    st.tune = st.scalar(value=0.3)
    st.cells = st.scalar(ti.i32, shape=(dim,), value=[4, 5, 6])
    return st


def _values(st, rng):
    out = {}
    for name, info in st.fields.items():
        shape = (st.n,) + info.shape
        if info.dtype == ti.i32:
            out[name] = rng.integers(-1000, 1000, size=shape).astype(np.int32)
        else:
            out[name] = rng.standard_normal(shape)
    return out


@pytest.mark.parametrize("precision", ["f64", "f32"])
@pytest.mark.parametrize("serial", [False, True])
def test_every_field_round_trips_exactly(precision, serial, ti_cpu):
    real = ti.f64 if precision == "f64" else ti.f32
    np_real = np.float64 if precision == "f64" else np.float32
    st = _state(real, serial=serial)
    vals = _values(st, np.random.default_rng(1))
    st.set_many(vals)
    got = st.get_many(st.fields)
    for name, info in st.fields.items():
        want = vals[name].astype(np.int32 if info.dtype == ti.i32 else np_real)
        assert got[name].dtype == want.dtype, name
        assert got[name].shape == want.shape, name
        np.testing.assert_array_equal(got[name], want, err_msg=name)
        np.testing.assert_array_equal(st.get(name), want, err_msg=name)
    # the 0-d fields' start values, written in one launch with the tree
    assert st.tune[None] == np.float64(0.3).astype(np_real)
    assert [st.cells[None][k] for k in range(3)] == [4, 5, 6]
    st.destroy()


def test_small_buffers_split_the_transfer_without_changing_it(ti_cpu, monkeypatch):
    st = _state(ti.f64)
    vals = _values(st, np.random.default_rng(2))
    # room for one vector (three f64 columns) per launch
    limit = st.n * 8 * 3
    monkeypatch.setattr(State, "TRANSFER_BYTES", limit)
    chunks = st._chunks(list(st.fields))
    assert len(chunks) > 1
    for chunk in chunks:
        size = sum(st.n * (4 if st.fields[k].dtype == ti.i32 else 8)
                   * max(1, int(np.prod(st.fields[k].shape))) for k in chunk)
        assert size <= limit or len(chunk) == 1, chunk
    assert ["grad_v"] in chunks                # bigger than the limit: alone
    st.set_many(vals)
    got = st.get_many(st.fields)
    for name in st.fields:
        np.testing.assert_array_equal(got[name], vals[name].astype(got[name].dtype))
    st.destroy()


def test_scalars_broadcast_and_a_set_leaves_other_fields_alone(ti_cpu):
    st = _state(ti.f64)
    vals = _values(st, np.random.default_rng(3))
    st.set_many(vals)
    st.set("alpha", 0.25)                      # broadcast to every particle
    st.set_many({"v": [1.0, 2.0, 3.0]})        # one row broadcast to [n, 3]
    got = st.get_many(["alpha", "v", "x", "pid"])
    assert np.all(got["alpha"] == 0.25)
    assert np.all(got["v"] == np.array([1.0, 2.0, 3.0]))
    np.testing.assert_array_equal(got["x"], vals["x"])
    np.testing.assert_array_equal(got["pid"], vals["pid"])
    st.destroy()


def test_permutation_moves_every_field_together(ti_cpu):
    st = _state(ti.f64)
    vals = _values(st, np.random.default_rng(4))
    st.set_many(vals)
    perm = np.random.default_rng(5).permutation(st.n).astype(np.int32)
    p = ti.field(ti.i32, shape=st.n)
    p.from_numpy(perm)
    st.permute(p)
    got = st.get_many(st.fields)
    for name in st.fields:
        np.testing.assert_array_equal(got[name], vals[name][perm].astype(got[name].dtype))
    st.destroy()


def test_unknown_fields_and_bad_shapes_are_refused(ti_cpu):
    st = _state(ti.f64)
    with pytest.raises(KeyError, match="no particle field 'nope'.*alpha"):
        st.get("nope")
    with pytest.raises(KeyError, match="no particle field 'nope'"):
        st.set_many({"nope": 1.0})
    with pytest.raises(ValueError, match=r"field 'x' takes values of shape \(37, 3\)"):
        st.set("x", np.zeros((36, 3)))
    st.destroy()
