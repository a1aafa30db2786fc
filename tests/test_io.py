"""Tests of the SWIFT-layout snapshot I/O (taichi_sph.io): pure numpy + h5py."""

from __future__ import annotations

import os

import h5py
import numpy as np
import pytest

from taichi_sph import io as sio
from taichi_sph.io import (
    Snapshot,
    SnapshotError,
    list_snapshots,
    read_ics,
    read_snapshot,
    snapshot_path,
    write_snapshot,
)


def make_snapshot(dim: int, n: int = 50, seed: int = 0, **overrides) -> Snapshot:
    """A snapshot with awkward float64 values (not round in decimal)."""
    rng = np.random.default_rng(seed + dim)
    box = np.array([1.0, 0.5, 0.25])[:dim] * np.pi
    coords = rng.uniform(0.0, 1.0, size=(n, dim)) * box
    coords[0] = 0.0          # on the lower faces
    coords[1] = box          # on the upper faces
    fields = {
        "Coordinates": coords,
        "Velocities": rng.normal(size=(n, dim)),
        "Accelerations": rng.normal(size=(n, dim)),
        "Masses": rng.uniform(0.5, 1.5, size=n),
        "ParticleIDs": np.arange(1, n + 1, dtype=np.uint64),
        "SmoothingLengths": rng.uniform(0.01, 0.1, size=n),
        "Densities": rng.uniform(0.1, 2.0, size=n),
        "InternalEnergies": rng.uniform(1.0, 3.0, size=n),
        "Pressures": rng.uniform(0.1, 1.0, size=n),
        "ViscosityParameters": rng.uniform(0.0, 1.0, size=n),
        "ViscousHeatingRates": rng.normal(size=n),
        "ViscousHeat": rng.uniform(0.0, 1.0, size=n),
        "VelocityDivergences": rng.normal(size=n),
        "SinglePrecisionThing": rng.normal(size=n).astype(np.float32),
    }
    kwargs = dict(
        time=0.1 + 1e-17 * 3 + 1.0 / 3.0,
        dim=dim,
        box_size=box,
        periodic=tuple([True, False, True][:dim]),
        fields=fields,
        parameters={"n": 400, "gamma": 5.0 / 3.0, "viscosity": "cullen_dehnen",
                    "use_switch": True, "off": False, "label": "Sod – ρ jump"},
        hydro_scheme={"Kernel function": "Wendland C2", "Viscosity Model": "Monaghan 1997",
                      "Alpha viscosity": 1.0, "Beta viscosity": 2.0,
                      "Adiabatic index": 5.0 / 3.0, "Switch": False},
        units=None,
        extra={"step": 1234, "dt": 1.0e-4 / 3.0, "t_next_output": 0.2, "resumed": False},
    )
    kwargs.update(overrides)
    return Snapshot(**kwargs)


def assert_same_python(a: dict, b: dict):
    assert a.keys() == b.keys()
    for key in a:
        assert type(a[key]) is type(b[key]), key
        assert a[key] == b[key], key


# ---------------------------------------------------------------------------
# round trip


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_round_trip_is_exact(tmp_path, dim):
    snap = make_snapshot(dim)
    path = write_snapshot(snapshot_path(tmp_path, 3), snap)
    assert path == tmp_path / "snapshot_0003.hdf5"
    back = read_snapshot(path)

    assert back.dim == dim
    assert back.time == snap.time
    assert back.box_size.shape == (3,) and back.box_size.dtype == np.float64
    np.testing.assert_array_equal(back.box_size[:dim], snap.box_size[:dim])
    np.testing.assert_array_equal(back.box_size[dim:], 1.0)
    assert back.periodic == snap.periodic
    assert back.units is None
    assert back.fields.keys() == snap.fields.keys()
    for name, data in snap.fields.items():
        got = back.fields[name]
        assert got.shape == data.shape, name
        assert got.dtype == data.dtype, name
        assert got.tobytes() == np.ascontiguousarray(data).tobytes(), name  # bitwise
    assert back.fields["ParticleIDs"].dtype == np.uint64
    assert_same_python(back.parameters, snap.parameters)
    assert_same_python(back.hydro_scheme, snap.hydro_scheme)
    assert_same_python(back.extra, snap.extra)


@pytest.mark.parametrize("dim", [1, 2])
def test_vectors_are_zero_padded_in_the_file(tmp_path, dim):
    snap = make_snapshot(dim)
    path = write_snapshot(tmp_path / "s.hdf5", snap)
    with h5py.File(path, "r") as f:
        for name in ("Coordinates", "Velocities", "Accelerations"):
            stored = f["PartType0"][name][()]
            assert stored.shape == (snap.n_particles, 3)
            np.testing.assert_array_equal(stored[:, :dim], snap.fields[name])
            np.testing.assert_array_equal(stored[:, dim:], 0.0)
        assert f["PartType0/Masses"].shape == (snap.n_particles,)
        np.testing.assert_array_equal(f["Header"].attrs["BoxSize"][dim:], 1.0)


def test_int64_ids_and_float32_positions(tmp_path):
    snap = make_snapshot(3)
    snap.fields["ParticleIDs"] = np.arange(snap.n_particles, dtype=np.int64)
    snap.fields["Coordinates"] = snap.fields["Coordinates"].astype(np.float32)
    snap.fields["Coordinates"][1] = np.float32(0.0)  # keep inside after rounding
    back = read_snapshot(write_snapshot(tmp_path / "s.hdf5", snap))
    assert back.fields["ParticleIDs"].dtype == np.int64
    # positions are always stored as float64 (SWIFT writes doubles); exact upcast
    assert back.fields["Coordinates"].dtype == np.float64
    np.testing.assert_array_equal(back.fields["Coordinates"],
                                  snap.fields["Coordinates"].astype(np.float64))


def test_units_round_trip_and_conversion_factors(tmp_path):
    units = {"mass": 1.989e33, "length": 3.0857e21, "time": 3.156e13}
    snap = make_snapshot(3, units=units)
    path = write_snapshot(tmp_path / "s.hdf5", snap)
    back = read_snapshot(path)
    assert back.units == {**units, "current": 1.0, "temperature": 1.0}
    with h5py.File(path, "r") as f:
        for group in ("Units", "InternalCodeUnits"):
            attrs = f[group].attrs
            assert attrs["Unit mass in cgs (U_M)"].shape == (1,)
            assert attrs["Unit length in cgs (U_L)"][0] == units["length"]
            assert attrs["Unit current in cgs (U_I)"][0] == 1.0
        rho = f["PartType0/Densities"].attrs
        expected = units["mass"] * units["length"] ** -3
        factor = rho["Conversion factor to CGS (not including cosmological corrections)"]
        assert factor.shape == (1,)
        assert factor[0] == pytest.approx(expected, rel=1e-12)
        assert rho["Expression for physical CGS units"] == b"U_M U_L^-3 [ g cm^-3 ]"


def test_field_unit_exponents(tmp_path):
    snap = make_snapshot(2)
    snap.fields["Entropies"] = np.ones(snap.n_particles)
    path = write_snapshot(tmp_path / "s.hdf5", snap,
                          field_units={"Entropies": (-0.6666, 1, -2)},
                          field_descriptions={"Entropies": "Entropic function"})
    expected = {  # (M, L, t)
        "Coordinates": (0, 1, 0), "Velocities": (0, 1, -1), "Masses": (1, 0, 0),
        "ParticleIDs": (0, 0, 0), "SmoothingLengths": (0, 1, 0), "Densities": (1, -3, 0),
        "InternalEnergies": (0, 2, -2), "Pressures": (1, -1, -2),
        "ViscosityParameters": (0, 0, 0), "ViscousHeatingRates": (0, 2, -3),
        "ViscousHeat": (0, 2, -2), "VelocityDivergences": (0, 0, -1),
        "Accelerations": (0, 1, -2), "SinglePrecisionThing": (0, 0, 0),
        "Entropies": (np.float32(-0.6666), 1, -2),
    }
    with h5py.File(path, "r") as f:
        part = f["PartType0"]
        assert set(part.keys()) == set(expected)
        for name, (m, l, t) in expected.items():
            attrs = part[name].attrs
            for attr in ("U_M exponent", "U_L exponent", "U_t exponent", "U_I exponent",
                         "U_T exponent", "h-scale exponent", "a-scale exponent"):
                assert attrs[attr].shape == (1,), (name, attr)
            assert (attrs["U_M exponent"][0], attrs["U_L exponent"][0],
                    attrs["U_t exponent"][0]) == (m, l, t), name
            assert attrs["U_I exponent"][0] == 0 and attrs["U_T exponent"][0] == 0
            assert attrs["a-scale exponent"][0] == 0 and attrs["h-scale exponent"][0] == 0
            assert attrs["Conversion factor to CGS (not including cosmological "
                         "corrections)"][0] == 1.0
            assert attrs["Conversion factor to physical CGS (including cosmological "
                         "corrections)"][0] == 1.0
            assert isinstance(attrs["Description"], bytes) and attrs["Description"]
        assert part["Entropies"].attrs["Description"] == b"Entropic function"


def test_bad_field_units_rejected(tmp_path):
    with pytest.raises(ValueError, match="exponents"):
        write_snapshot(tmp_path / "s.hdf5", make_snapshot(1),
                       field_units={"Masses": (1, 0)})
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------------------
# layout


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_header_attributes_have_swift_shapes(tmp_path, dim):
    snap = make_snapshot(dim, n=17)
    path = write_snapshot(tmp_path / "s.hdf5", snap, code_version="9.8.7")
    with h5py.File(path, "r") as f:
        h = f["Header"].attrs
        assert h["BoxSize"].shape == (3,) and h["BoxSize"].dtype == np.float64
        assert h["Time"].shape == (1,) and h["Time"].dtype == np.float64
        assert h["Time"][0] == snap.time
        assert h["Dimension"].shape == (1,) and h["Dimension"].dtype == np.int32
        assert h["Dimension"][0] == dim
        for name in ("NumPart_ThisFile", "NumPart_Total", "NumPart_Total_HighWord"):
            assert h[name].shape == (6,) and h[name].dtype.kind in "iu", name
        assert h["NumPart_ThisFile"].tolist() == [17, 0, 0, 0, 0, 0]
        assert h["NumPart_Total"].tolist() == [17, 0, 0, 0, 0, 0]
        assert h["NumPart_Total_HighWord"].tolist() == [0] * 6
        assert h["MassTable"].shape == (6,) and h["MassTable"].dtype == np.float64
        assert not h["MassTable"].any()
        assert h["Flag_Entropy_ICs"].shape == (6,) and not h["Flag_Entropy_ICs"].any()
        assert h["NumFilesPerSnapshot"].tolist() == [1]
        assert h["Redshift"].tolist() == [0.0]
        assert h["Scale-factor"].tolist() == [1.0]
        # yt's SWIFT frontend: Header.attrs["Code"].decode("utf-8") == "SWIFT"
        assert isinstance(h["Code"], bytes)
        assert h["Code"].decode("utf-8") == "SWIFT"
        assert f["Header"].attrs.get_id("Code").get_type().is_variable_str() is False

        code = f["Code"].attrs
        assert code["Code"] == b"taichi_sph"
        assert code["Code Version"] == b"9.8.7"
        for group in ("Units", "InternalCodeUnits", "Cosmology", "Policy", "Parameters",
                      "HydroScheme", "SubgridScheme", "Code", "RuntimeState", "PartType0"):
            assert isinstance(f[group], h5py.Group), group
        assert f["Cosmology"].attrs["Cosmological run"].tolist() == [0]
        assert f["Policy"].attrs["cosmological integration"].tolist() == [0]
        assert f["Policy"].attrs["hydro"].tolist() == [1]
        assert f["Parameters"].attrs["InitialConditions:periodic"].tolist() == \
            [int(all(snap.periodic))]
        assert f["HydroScheme"].attrs["Kernel function"] == b"Wendland C2"
        assert f["HydroScheme"].attrs["Alpha viscosity"].tolist() == [1.0]
        assert f["RuntimeState"].attrs["step"].tolist() == [1234]


def test_periodic_flag_all_or_nothing(tmp_path):
    snap = make_snapshot(2, periodic=(True, True))
    path = write_snapshot(tmp_path / "s.hdf5", snap)
    with h5py.File(path, "r") as f:
        assert f["Parameters"].attrs["InitialConditions:periodic"].tolist() == [1]
    back = read_snapshot(path)
    assert back.periodic == (True, True)
    assert "InitialConditions:periodic" not in back.parameters


def test_reserved_parameter_rejected(tmp_path):
    snap = make_snapshot(1, parameters={"InitialConditions:periodic": 1})
    with pytest.raises(ValueError, match="InitialConditions:periodic"):
        write_snapshot(tmp_path / "s.hdf5", snap)
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("bad", [None, [1, 2], {"a": 1}, np.ones(3), 2**70])
def test_unsupported_parameter_values_rejected(tmp_path, bad):
    snap = make_snapshot(1, extra={"step": 3, "bad": bad})
    with pytest.raises((TypeError, ValueError), match="bad"):
        write_snapshot(tmp_path / "s.hdf5", snap)
    assert not list(tmp_path.iterdir())


def test_numpy_scalars_become_python_values(tmp_path):
    snap = make_snapshot(1, parameters={"a": np.float32(0.5), "b": np.int16(7),
                                        "c": np.bool_(True), "d": np.str_("x"), "e": ""})
    back = read_snapshot(write_snapshot(tmp_path / "s.hdf5", snap))
    assert_same_python(back.parameters, {"a": 0.5, "b": 7, "c": True, "d": "x", "e": ""})


# ---------------------------------------------------------------------------
# validation


@pytest.mark.parametrize("dim", [1, 2, 3])
@pytest.mark.parametrize("where", ["below", "above", "nan"])
def test_coordinates_outside_box_rejected(tmp_path, dim, where):
    snap = make_snapshot(dim)
    coords = snap.fields["Coordinates"]
    axis = dim - 1
    coords[7, axis] = {"below": -1e-12, "above": snap.box_size[axis] * (1 + 1e-12),
                       "nan": np.nan}[where]
    coords[9, axis] = -5.0
    with pytest.raises(ValueError, match=r"particle 7 lies outside the box"):
        write_snapshot(tmp_path / "s.hdf5", snap)
    assert not list(tmp_path.iterdir())


def test_mismatched_rows_rejected(tmp_path):
    snap = make_snapshot(2)
    snap.fields["Masses"] = snap.fields["Masses"][:-1]
    with pytest.raises(ValueError, match="Masses"):
        write_snapshot(tmp_path / "s.hdf5", snap)


def test_missing_coordinates_rejected(tmp_path):
    snap = make_snapshot(2)
    del snap.fields["Coordinates"]
    with pytest.raises(ValueError, match="Coordinates"):
        write_snapshot(tmp_path / "s.hdf5", snap)


def test_padded_three_column_vectors_accepted_and_checked(tmp_path):
    snap = make_snapshot(2)
    v2 = snap.fields["Velocities"]
    snap.fields["Velocities"] = np.column_stack([v2, np.zeros(len(v2))])
    back = read_snapshot(write_snapshot(tmp_path / "s.hdf5", snap))
    np.testing.assert_array_equal(back.fields["Velocities"], v2)
    snap.fields["Velocities"][3, 2] = 1.0
    with pytest.raises(ValueError, match="must be zero"):
        write_snapshot(tmp_path / "t.hdf5", snap)


def test_snapshot_validates_its_header():
    with pytest.raises(ValueError, match="dim"):
        Snapshot(time=0.0, dim=4, box_size=np.ones(3), periodic=(False,) * 4,
                 fields={}, parameters={}, hydro_scheme={})
    with pytest.raises(ValueError, match="periodic"):
        make_snapshot(2, periodic=(True,))
    with pytest.raises(ValueError, match="box_size"):
        make_snapshot(2, box_size=[1.0, -1.0])
    snap = make_snapshot(2, box_size=[2.0, 3.0])
    assert snap.box_size.tolist() == [2.0, 3.0, 1.0]


# ---------------------------------------------------------------------------
# atomicity


def test_failure_mid_write_keeps_old_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    path = snapshot_path(tmp_path, 0)
    old = make_snapshot(2, seed=1)
    write_snapshot(path, old)
    old_bytes = path.read_bytes()

    real = sio._write_particle_field
    calls = []

    def failing(group, name, *args, **kwargs):
        calls.append(name)
        if len(calls) == 4:
            raise RuntimeError("simulated crash while writing " + name)
        return real(group, name, *args, **kwargs)

    monkeypatch.setattr(sio, "_write_particle_field", failing)
    with pytest.raises(RuntimeError, match="simulated crash"):
        write_snapshot(path, make_snapshot(2, seed=2))
    assert len(calls) == 4

    assert path.read_bytes() == old_bytes
    assert sorted(p.name for p in tmp_path.iterdir()) == [path.name]
    back = read_snapshot(path)
    np.testing.assert_array_equal(back.fields["Masses"], old.fields["Masses"])


def test_failure_in_rename_leaves_no_temporary(tmp_path, monkeypatch):
    path = snapshot_path(tmp_path, 1)

    def no_replace(src, dst):
        assert os.path.basename(src).startswith(".snapshot_0001.hdf5.tmp-")
        assert os.path.dirname(src) == os.path.dirname(dst)
        raise OSError("disk went away")

    monkeypatch.setattr(sio.os, "replace", no_replace)
    with pytest.raises(OSError, match="disk went away"):
        write_snapshot(path, make_snapshot(1))
    assert list(tmp_path.iterdir()) == []


def test_overwrite_replaces_content(tmp_path):
    path = snapshot_path(tmp_path, 5)
    write_snapshot(path, make_snapshot(3, seed=1))
    second = make_snapshot(3, seed=2)
    write_snapshot(path, second)
    np.testing.assert_array_equal(read_snapshot(path).fields["Masses"],
                                  second.fields["Masses"])


# ---------------------------------------------------------------------------
# paths


def test_snapshot_path_and_listing(tmp_path):
    assert snapshot_path(tmp_path, 7) == tmp_path / "snapshot_0007.hdf5"
    assert snapshot_path(tmp_path, 12345).name == "snapshot_12345.hdf5"
    with pytest.raises(ValueError):
        snapshot_path(tmp_path, -1)
    assert list_snapshots(tmp_path / "missing") == []
    for index in (10, 2, 0):
        write_snapshot(snapshot_path(tmp_path, index), make_snapshot(1, n=4))
    (tmp_path / ".snapshot_0003.hdf5.tmp-999").write_bytes(b"partial")
    (tmp_path / "snapshot_0004.hdf5.tmp").write_bytes(b"partial")
    (tmp_path / "snapshot_12.hdf5").write_bytes(b"")
    (tmp_path / "run.json").write_text("{}")
    (tmp_path / "snapshot_0020.hdf5").mkdir()
    assert list_snapshots(tmp_path) == [snapshot_path(tmp_path, i) for i in (0, 2, 10)]


def test_write_creates_missing_directory(tmp_path):
    path = snapshot_path(tmp_path / "a" / "b", 0)
    assert write_snapshot(path, make_snapshot(1, n=3)) == path
    assert path.is_file()


# ---------------------------------------------------------------------------
# read errors


def test_missing_file(tmp_path):
    path = tmp_path / "snapshot_0009.hdf5"
    with pytest.raises(SnapshotError, match="does not exist") as info:
        read_snapshot(path)
    assert str(path) in str(info.value)
    assert info.value.path == path


def test_garbage_file(tmp_path):
    path = tmp_path / "snapshot_0000.hdf5"
    path.write_bytes(b"this is not an HDF5 file\n" * 100)
    with pytest.raises(SnapshotError, match="not a readable HDF5 file") as info:
        read_snapshot(path)
    assert str(path) in str(info.value)


def test_truncated_file(tmp_path):
    path = write_snapshot(tmp_path / "snapshot_0000.hdf5", make_snapshot(3, n=2000))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(SnapshotError) as info:
        read_snapshot(path)
    message = str(info.value)
    assert str(path) in message
    assert "not a readable HDF5 file" in message or "corrupt" in message


def test_empty_file(tmp_path):
    path = tmp_path / "snapshot_0000.hdf5"
    path.write_bytes(b"")
    with pytest.raises(SnapshotError, match="not a readable HDF5 file"):
        read_snapshot(path)


def test_foreign_hdf5_without_header(tmp_path):
    path = tmp_path / "other.hdf5"
    with h5py.File(path, "w") as f:
        f["data"] = np.arange(3)
    with pytest.raises(SnapshotError, match=r"/Header is missing") as info:
        read_snapshot(path)
    assert str(path) in str(info.value)


def test_foreign_hdf5_without_particles(tmp_path):
    path = tmp_path / "other.hdf5"
    with h5py.File(path, "w") as f:
        f.create_group("Header").attrs["BoxSize"] = np.ones(3)
    with pytest.raises(SnapshotError, match=r"/PartType0 is missing"):
        read_snapshot(path)


def test_header_without_time(tmp_path):
    path = write_snapshot(tmp_path / "s.hdf5", make_snapshot(1, n=3))
    with h5py.File(path, "a") as f:
        del f["Header"].attrs["Time"]
    with pytest.raises(SnapshotError, match=r"/Header/Time is missing"):
        read_snapshot(path)


def test_inconsistent_particle_count(tmp_path):
    path = write_snapshot(tmp_path / "s.hdf5", make_snapshot(1, n=3))
    with h5py.File(path, "a") as f:
        f["Header"].attrs["NumPart_ThisFile"] = np.array([4, 0, 0, 0, 0, 0], dtype=np.int64)
    with pytest.raises(SnapshotError, match="NumPart_ThisFile"):
        read_snapshot(path)


def test_directory_is_not_a_snapshot(tmp_path):
    with pytest.raises(SnapshotError, match="not a regular file"):
        read_snapshot(tmp_path)


# ---------------------------------------------------------------------------
# third-party readers (optional: skipped unless installed)


def test_swiftsimio_opens_3d_snapshot(tmp_path):
    swiftsimio = pytest.importorskip("swiftsimio")
    snap = make_snapshot(3, n=64)
    path = write_snapshot(tmp_path / "snapshot_0000.hdf5", snap)
    data = swiftsimio.load(str(path))
    assert float(data.metadata.time) == pytest.approx(snap.time)
    np.testing.assert_array_equal(np.asarray(data.gas.coordinates),
                                  snap.fields["Coordinates"])
    np.testing.assert_array_equal(np.asarray(data.gas.densities), snap.fields["Densities"])


@pytest.mark.filterwarnings("ignore:Conversion of an array with ndim > 0:DeprecationWarning")
def test_yt_opens_3d_snapshot(tmp_path):
    yt = pytest.importorskip("yt")
    if tuple(int(x) for x in np.__version__.split(".")[:2]) >= (2, 4):
        pytest.skip("yt's SWIFT frontend calls float() on 1-element arrays, "
                    "which numpy >= 2.4 refuses")
    snap = make_snapshot(3, n=64)
    path = write_snapshot(tmp_path / "snapshot_0000.hdf5", snap)
    ds = yt.load(str(path))
    assert type(ds).__name__ == "SwiftDataset"
    assert ds.dimensionality == 3
    assert float(ds.current_time.to("code_time")) == pytest.approx(snap.time)
    ad = ds.all_data()
    dens = np.sort(np.asarray(ad["PartType0", "Densities"]))
    np.testing.assert_allclose(dens, np.sort(snap.fields["Densities"]))


# ---------------------------------------------------------------------------
# initial conditions for SWIFT (--write-ics) and reading them back

# SWIFT's documentation, "Initial Conditions": what its reader requires
SWIFT_REQUIRED_HEADER = ("BoxSize", "NumPart_Total", "NumPart_Total_HighWord",
                         "Flag_Entropy_ICs")
SWIFT_REQUIRED_GAS = ("Coordinates", "Velocities", "Masses", "SmoothingLength",
                      "InternalEnergy", "ParticleIDs")


@pytest.mark.parametrize("dim", [1, 3])
def test_write_ics_has_swifts_required_fields(tmp_path, dim):
    snap = make_snapshot(dim, n=33, units={"mass": 2e33, "length": 3e18, "time": 3e13})
    snap.fields["ParticleIDs"] = np.arange(33, dtype=np.int64)      # 0-based, as ours
    path = sio.write_ics(tmp_path / "ics.hdf5", snap, code_version="1.2.3")
    with h5py.File(path, "r") as f:
        h = f["Header"].attrs
        for name in SWIFT_REQUIRED_HEADER:
            assert name in h, name
        assert h["BoxSize"].shape == (3,) and h["BoxSize"].dtype == np.float64
        assert h["NumPart_Total"].tolist() == [33, 0, 0, 0, 0, 0]
        assert h["NumPart_Total_HighWord"].tolist() == [0] * 6
        assert not np.any(h["Flag_Entropy_ICs"])            # internal energies, not entropies
        assert h["Dimension"].tolist() == [dim]
        assert h["NumFilesPerSnapshot"].tolist() == [1]
        units = f["Units"].attrs
        assert units["Unit mass in cgs (U_M)"].tolist() == [2e33]
        assert units["Unit length in cgs (U_L)"].tolist() == [3e18]
        assert units["Unit time in cgs (U_t)"].tolist() == [3e13]
        assert units["Unit current in cgs (U_I)"].tolist() == [1.0]
        assert units["Unit temperature in cgs (U_T)"].tolist() == [1.0]
        gas = f["PartType0"]
        assert set(SWIFT_REQUIRED_GAS) <= set(gas) and "Density" in gas
        assert "SmoothingLengths" not in gas and "InternalEnergies" not in gas
        for name in ("Coordinates", "Velocities"):
            assert gas[name].shape == (33, 3) and gas[name].dtype == np.float64
            assert not gas[name][:, dim:].any()
        for name in ("Masses", "SmoothingLength", "InternalEnergy", "Density"):
            assert gas[name].shape == (33,) and gas[name].dtype == np.float64
        assert gas["ParticleIDs"].dtype == np.uint64
        assert gas["ParticleIDs"][:].tolist() == list(range(1, 34))   # SWIFT reserves 0
        np.testing.assert_array_equal(gas["SmoothingLength"][:], snap.fields["SmoothingLengths"])
        assert f["Code"].attrs["Code"] == b"taichi_sph"
    back = read_ics(path)
    assert back.dim == dim and back.units["length"] == 3e18
    np.testing.assert_array_equal(back.fields["Coordinates"], snap.fields["Coordinates"])
    np.testing.assert_array_equal(back.fields["InternalEnergies"], snap.fields["InternalEnergies"])


def test_read_ics_accepts_a_swift_style_file(tmp_path):
    """A file as SWIFT's examples write them: no Time, no Dimension, singular names."""
    rng = np.random.default_rng(3)
    n = 20
    path = tmp_path / "swift_ics.hdf5"
    with h5py.File(path, "w") as f:
        h = f.create_group("Header").attrs
        h["BoxSize"] = 2.0
        h["NumPart_Total"] = [n, 0, 0, 0, 0, 0]
        h["NumPart_Total_HighWord"] = [0] * 6
        h["Flag_Entropy_ICs"] = 0
        g = f.create_group("PartType0")
        g["Coordinates"] = rng.uniform(0, 2.0, (n, 3))
        g["Velocities"] = np.zeros((n, 3))
        g["Masses"] = np.full(n, 0.1)
        g["SmoothingLength"] = np.full(n, 0.3)
        g["InternalEnergy"] = np.full(n, 1.5)
        g["ParticleIDs"] = np.arange(1, n + 1)
    snap = read_ics(path)
    assert snap.time == 0.0 and snap.dim == 3 and snap.box_size.tolist() == [2.0] * 3
    assert snap.periodic == (False,) * 3 and snap.units is None
    assert snap.fields["SmoothingLengths"].tolist() == [0.3] * n
    assert snap.fields["InternalEnergies"].tolist() == [1.5] * n
    with pytest.raises(SnapshotError, match="initial-conditions file does not exist"):
        read_ics(tmp_path / "missing.hdf5")
