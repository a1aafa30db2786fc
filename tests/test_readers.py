"""The field's readers on real runs: yt (SWIFT frontend) and swiftsimio open 1D/2D/3D
snapshots, their slices and projections of density and AV heating agree with our particle
data, and physical units come out right."""

import h5py
import numpy as np
import pytest

from conftest import use_runtime
from taichi_sph import io
from taichi_sph.units import SOLAR_MASS, PARSEC, KM_PER_S

yt = pytest.importorskip("yt")
sw = pytest.importorskip("swiftsimio")

NUMPY_OK = tuple(int(x) for x in np.__version__.split(".")[:2]) < (2, 4)
needs_yt = pytest.mark.skipif(not NUMPY_OK, reason="yt's SWIFT frontend needs numpy < 2.4")
pytestmark = [pytest.mark.filterwarnings("ignore::DeprecationWarning"),
              pytest.mark.filterwarnings("ignore::UserWarning"),
              pytest.mark.filterwarnings("ignore::RuntimeWarning")]

# 2D in astro units (M_sun, pc, pc/(km/s)), 3D and 1D in code units
RUNS = {1: ("sod", dict(n=50, t_end=0.02)),
        2: ("sedov", dict(dim=2, n=32, t_end=0.005, units="astro")),
        3: ("sedov", dict(dim=3, n=16, t_end=0.005))}
ASTRO = {"mass": SOLAR_MASS, "length": PARSEC, "time": PARSEC / KM_PER_S}


@pytest.fixture(scope="module")
def snaps(tmp_path_factory):
    """dim -> (final snapshot path, our Snapshot), from short real runs."""
    from taichi_sph.runner import run
    from taichi_sph.scene import build_scene
    use_runtime("cpu", "f64")
    yt.set_log_level(40)
    out = {}
    for dim, (name, kw) in RUNS.items():
        d = tmp_path_factory.mktemp(f"run{dim}d")
        run(build_scene(name, kw), d, progress=False)
        path = io.list_snapshots(d)[-1]
        out[dim] = (path, io.read_snapshot(path))
    return out


def cgs_factor(snap, m, l, t):
    u = snap.units or {"mass": 1.0, "length": 1.0, "time": 1.0}
    return u["mass"] ** m * u["length"] ** l * u["time"] ** t


def test_runs_record_units_and_true_producer(snaps):
    path, snap = snaps[2]
    assert snap.units["mass"] == SOLAR_MASS and snap.units["length"] == PARSEC
    assert snap.units["time"] == pytest.approx(PARSEC / KM_PER_S, rel=1e-15)
    assert snaps[3][1].units is None
    with h5py.File(path, "r") as f:
        assert f["Code"].attrs["Code"] == b"taichi_sph"
        assert f["Header"].attrs["Code"] == b"SWIFT"       # the layout, for yt
        d = f["PartType0/Densities"].attrs
        assert d["Conversion factor to CGS (not including cosmological corrections)"][0] == \
            pytest.approx(SOLAR_MASS / PARSEC ** 3, rel=1e-14)
    # AV heats the blast: the field the readers must carry is not trivially zero
    for dim in (2, 3):
        assert np.abs(snaps[dim][1].fields["ViscousHeatingRates"]).max() > 1.0


# ---------------------------------------------------------------------------
# yt


def shepard_cubic(snap, field, points):
    """yt's normalised SPH interpolation at `points` [P, 3]: sum (m/rho) f W / sum (m/rho) W,
    with its cubic kernel reaching zero at r = SmoothingLengths, in a periodic box."""
    f = snap.fields
    x = np.zeros((snap.n_particles, 3))
    x[:, :snap.dim] = f["Coordinates"]
    h = f["SmoothingLengths"]
    d = points[:, None, :] - x[None, :, :]
    box = snap.box_size
    for k in range(snap.dim):
        if snap.periodic[k]:
            d[..., k] -= box[k] * np.round(d[..., k] / box[k])
    q = np.sqrt((d ** 2).sum(-1)) / h
    w = np.where(q < 0.5, 1 - 6 * q ** 2 + 6 * q ** 3,
                 np.where(q < 1, 2 * (1 - q) ** 3, 0.0)) / h ** 3
    vol = f["Masses"] / f["Densities"]
    return (w * vol * field).sum(1) / (w * vol).sum(1)


@needs_yt
@pytest.mark.parametrize("dim", [1, 2, 3])
def test_yt_slices_of_density_and_av_heating_match_our_particles(snaps, dim):
    path, snap = snaps[dim]
    ds = io.yt_load(path)
    assert type(ds).__name__ == "SwiftDataset" and ds.dimensionality == dim
    assert float(ds.current_time.to("s")) == pytest.approx(snap.time * cgs_factor(snap, 0, 0, 1))
    zc = 0.5 if dim == 3 else 0.0
    res = 10
    lx, ly = snap.box_size[0], snap.box_size[1]
    px = (np.arange(res) + 0.5) / res
    if dim == 1:             # one row of pixels along the line y = z = 0
        shape = (1, res)
        frb = ds.slice(2, 0.0).to_frb(width=(lx, "code_length"), resolution=(res, 1),
                                      height=(1e-3 * lx, "code_length"),
                                      center=[0.5 * lx, 0.0, 0.0])
        X, Y = px[None, :] * lx, np.zeros(shape)
    else:
        shape = (res, res)
        frb = ds.slice(2, zc).to_frb(width=(lx, "code_length"), resolution=res,
                                     center=[0.5 * lx, 0.5 * ly, zc])
        X, Y = np.meshgrid(px * lx, px * ly, indexing="xy")
    pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, zc)])
    # yt attaches units to the fields it knows (density: in cgs from /Units); others,
    # like the AV heating rate, come as the numbers stored (code units)
    for field, ours, factor, unit in (
            (("gas", "density"), snap.fields["Densities"], cgs_factor(snap, 1, -3, 0),
             "g/cm**3"),
            (("PartType0", "ViscousHeatingRates"), snap.fields["ViscousHeatingRates"], 1.0,
             "dimensionless")):
        img = np.asarray(frb[field].to(unit))
        ref = shepard_cubic(snap, ours, pts).reshape(shape) * factor
        np.testing.assert_allclose(img, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
    if dim == 1:
        return
    # where the blast has not arrived the slice is the ambient density, in physical units
    corner = np.asarray(frb["gas", "density"].to("g/cm**3"))[0, 0]
    assert corner == pytest.approx(1.0 * cgs_factor(snap, 1, -3, 0), rel=2e-2)


@needs_yt
def test_yt_projections_integrate_to_our_totals(snaps):
    path, snap = snaps[3]
    ds = io.yt_load(path)
    res = 48
    prj = ds.proj(("gas", "density"), 2).to_frb(width=ds.domain_width[0], resolution=res)
    cell = (snap.box_size[0] / res) * (snap.box_size[1] / res)
    mass = np.asarray(prj["gas", "density"].to("g/cm**2")).sum() * cell
    assert mass == pytest.approx(snap.fields["Masses"].sum(), rel=2e-3)
    prj = ds.proj(("PartType0", "ViscousHeatingRates"), 2).to_frb(
        width=ds.domain_width[0], resolution=res)
    f = snap.fields
    vol_integral = (f["Masses"] / f["Densities"] * f["ViscousHeatingRates"]).sum()
    got = np.asarray(prj["PartType0", "ViscousHeatingRates"].to("cm")).sum() * cell
    assert got == pytest.approx(vol_integral, rel=2e-3)


# ---------------------------------------------------------------------------
# swiftsimio


@pytest.mark.parametrize("dim", [1, 2, 3])
def test_swiftsimio_reads_our_arrays_in_physical_units(snaps, dim):
    path, snap = snaps[dim]
    data = sw.load(str(path))
    # swiftsimio builds its time unit in single precision
    assert float(data.metadata.time.to("s")) == pytest.approx(
        snap.time * cgs_factor(snap, 0, 0, 1), rel=1e-5)
    g = data.gas
    np.testing.assert_array_equal(np.asarray(g.particle_ids), snap.fields["ParticleIDs"])
    # swiftsimio maps the file's cgs unit values onto unyt's named units (its solar mass,
    # 1.98841586e33 g, is 3e-6 above the IAU value used here): exact in code units only
    rtol = 1e-13 if snap.units is None else 1e-5
    for attr, name, (m, l, t), unit in (
            ("densities", "Densities", (1, -3, 0), "g/cm**3"),
            ("masses", "Masses", (1, 0, 0), "g"),
            ("internal_energies", "InternalEnergies", (0, 2, -2), "cm**2/s**2"),
            ("viscous_heating_rates", "ViscousHeatingRates", (0, 2, -3), "cm**2/s**3")):
        np.testing.assert_allclose(np.asarray(getattr(g, attr).to(unit)),
                                   snap.fields[name] * cgs_factor(snap, m, l, t), rtol=rtol)
    x = np.asarray(g.coordinates.to("cm"))
    assert x.shape == (snap.n_particles, 3)
    np.testing.assert_allclose(x[:, :dim], snap.fields["Coordinates"] * cgs_factor(snap, 0, 1, 0),
                               rtol=rtol)
    assert not x[:, dim:].any()
    v = np.asarray(g.velocities.to("km/s"))
    np.testing.assert_allclose(v[:, :dim], snap.fields["Velocities"]
                               * cgs_factor(snap, 0, 1, -1) / KM_PER_S, rtol=rtol)
    if snap.units is not None:         # astro units: code velocity 1 is 1 km/s
        np.testing.assert_allclose(v[:, :dim], snap.fields["Velocities"], rtol=rtol)


def wendland_sum(snap, field, points):
    """swiftsimio's slice: sum f W_C2(r, 1.936492 h) with its 3D Wendland C2 kernel."""
    f = snap.fields
    x = np.zeros((snap.n_particles, 3))
    x[:, :snap.dim] = f["Coordinates"]
    d = points[:, None, :] - x[None, :, :]
    d[..., :snap.dim] -= np.round(d[..., :snap.dim])          # periodic unit box
    H = 1.936492 * f["SmoothingLengths"]
    q = np.sqrt((d ** 2).sum(-1)) / H
    w = np.where(q < 1, (1 - q) ** 4 * (1 + 4 * q), 0.0) * 21.0 / (2.0 * np.pi) / H ** 3
    return (w * field).sum(1)


@pytest.mark.parametrize("dim", [2, 3])
def test_swiftsimio_slices_and_projections_match_our_particles(snaps, dim):
    from swiftsimio.visualisation.projection import project_gas
    from swiftsimio.visualisation.slice import slice_gas
    path, snap = snaps[dim]
    data = sw.load(str(path))
    f = snap.fields
    zc = 0.5 if dim == 3 else 0.0
    res = 10
    px = (np.arange(res) + 0.5) / res
    X, Y = np.meshgrid(px, px, indexing="ij")
    pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, zc)])
    for project, ours, (m, l, t) in (("masses", f["Masses"], (1, -3, 0)),
                                     ("viscous_heating_rates", f["ViscousHeatingRates"],
                                      (0, -1, -3))):
        img = slice_gas(data, resolution=res, z_slice=zc * data.metadata.boxsize[2],
                        project=project, periodic=True)
        ref = wendland_sum(snap, ours, pts).reshape(res, res)
        ref_cgs = ref * cgs_factor(snap, m, l, t)
        got = np.asarray(img.in_cgs())
        np.testing.assert_allclose(got, ref_cgs, rtol=0, atol=2e-5 * np.abs(ref_cgs).max())
    # projections conserve the totals: mass and AV heating power sum m du/dt
    data.gas.av_power = data.gas.masses * data.gas.viscous_heating_rates
    area = (snap.box_size[0] * snap.box_size[1]) * cgs_factor(snap, 0, 2, 0)
    for project, total, unit in (("masses", f["Masses"].sum() * cgs_factor(snap, 1, 0, 0),
                                  "g/cm**2"),
                                 ("av_power", (f["Masses"] * f["ViscousHeatingRates"]).sum()
                                  * cgs_factor(snap, 1, 2, -3), "g/s**3")):
        img = project_gas(data, resolution=64, project=project, periodic=True)
        assert np.asarray(img.to(unit)).mean() * area == pytest.approx(total, rel=1e-3)
