"""The harness's C3D reader (`harness c3d FILE --output DIR`) against ezc3d, the reference C3D
library: every figure the reader writes (points, residual flags and bytes, scaled analogs, events,
the subject's mass, force-plate reaction, moment, centre of pressure and free moment) on the
c3d.org samples (Intel integer, DEC float, DEC integer with TYPE 2/3/4 plates) and on
kineticstoolkit's walk.c3d (Vicon Nexus, Intel float, four AMTI TYPE 2 plates).

Conventions compared (see gait/src/c3d/plates.rs):
- Both give the reaction on the foot in the lab frame (the plate channels rotated by the CORNERS
  axes point up during stance in every file here): force, moment (about the plate centre), free
  moment and centre of pressure are ezc3d's `force`, `moment`, `Tz`, `center_of_pressure`, in the
  file's units (N, N.mm, mm).
- The harness gives the CoP and free moment only where |Fz| (plate frame) exceeds 20 N; ezc3d
  everywhere: compared where the harness has them, and NaN checked exactly where |Fz| <= 20 N.
- Residuals: the C3D specification puts the camera mask in the high byte of the fourth word and
  the residual in the low byte; ezc3d 1.7.2 reads them the other way round. So the harness's
  residual bits are ezc3d's camera-mask bits, and ezc3d's residual is the harness's camera mask
  times |POINT:SCALE|; invalid points (negative fourth word) agree.
- ezc3d 1.7.2 refuses SGI/MIPS files, so Eb015sr.c3d is compared with Eb015pi.c3d instead.
"""

import subprocess
import zipfile

import ezc3d
import numpy as np
import pytest

from conftest import ROOT

SAMPLES = ROOT / "data" / "c3d-samples" / "c3d-samples.zip"
WALK = ROOT / "data" / "kineticstoolkit-c3d" / "walk.c3d.zip"
FILES = ["walk.c3d", "Eb015pi.c3d", "Eb015vr.c3d", "TYPE-2.C3D", "TYPE-3.c3d", "TYPE-4.C3D"]
THRESHOLD = 20.0




@pytest.fixture(scope="session")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("c3d")
    for archive in (SAMPLES, WALK):
        with zipfile.ZipFile(archive) as z:
            z.extractall(folder)
    return folder


def table(path):
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", dtype=np.float64,
                         encoding="utf-8", ndmin=1)
    return data


def matrix(path):
    """All columns of a CSV as a float matrix (header skipped), with the header."""
    with open(path, encoding="utf-8") as f:
        header = f.readline().rstrip("\n").split(",")
    values = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2, dtype=np.float64)
    return header, values


@pytest.fixture(scope="session")
def read(harness, files, tmp_path_factory):
    cache = {}

    def run(name):
        if name not in cache:
            out = tmp_path_factory.mktemp("out")
            done = subprocess.run([harness, "c3d", str(files / name), "--output", str(out)],
                                  capture_output=True, text=True)
            assert done.returncode == 0, done.stderr
            info = dict(line.split(",", 1) for line in (out / "info.csv").read_text().splitlines()[1:])
            cache[name] = (out, info)
        return cache[name]

    run.files = files
    return run


@pytest.fixture(scope="session")
def reference(files):
    cache = {}

    def load(name):
        if name not in cache:
            cache[name] = ezc3d.c3d(str(files / name), extract_forceplat_data=True)
        return cache[name]

    return load


DIFFERENCES = {}


def record(name, quantity, difference, scale):
    DIFFERENCES[(name, quantity)] = (difference, scale)
    print(f"{name}: {quantity}: largest difference {difference:.3g} (largest value {scale:.3g})")


def close(name, quantity, ours, theirs, relative=1e-6):
    ours = np.asarray(ours, dtype=float)
    theirs = np.asarray(theirs, dtype=float)
    assert ours.shape == theirs.shape, f"{quantity}: shape {ours.shape} vs {theirs.shape}"
    assert np.array_equal(np.isnan(ours), np.isnan(theirs)), f"{quantity}: NaN in other places"
    finite = ~np.isnan(ours)
    scale = float(np.max(np.abs(theirs[finite]))) if finite.any() else 0.0
    difference = float(np.max(np.abs(ours[finite] - theirs[finite]))) if finite.any() else 0.0
    record(name, quantity, difference, scale)
    assert difference <= relative * max(scale, 1.0), f"{name}: {quantity}: {difference} > {relative} x {scale}"


@pytest.mark.parametrize("name", FILES)
def test_points_against_ezc3d(read, reference, name):
    out, info = read(name)
    c = reference(name)
    header, values = matrix(out / "points.csv")
    labels = c["parameters"]["POINT"]["LABELS"]["value"]
    n = int(info["points"])
    assert n == c["data"]["points"].shape[1]
    assert [h.rsplit(".", 1)[0] for h in header[2::5]] == [label.strip() for label in labels][:n]
    frames = values.shape[0]
    assert frames == c["data"]["points"].shape[2]
    xyz = values[:, 2:].reshape(frames, n, 5)
    ours = np.transpose(xyz[:, :, :3], (2, 1, 0))  # (3, n, frames) as ezc3d
    close(name, "points", ours, c["data"]["points"][:3])
    # residuals: validity agrees; the bytes are swapped in ezc3d (see the module docstring)
    scale = abs(float(c["parameters"]["POINT"]["SCALE"]["value"][0]))
    theirs = c["data"]["meta_points"]["residuals"][0]
    residual = xyz[:, :, 3].T
    cameras = xyz[:, :, 4].T
    assert np.array_equal(np.isnan(residual), theirs < 0)
    valid = ~np.isnan(residual)
    close(name, "ezc3d residual = our camera byte x |scale|", cameras[valid] * scale, theirs[valid])
    masks = c["data"]["meta_points"]["camera_masks"]  # (7, n, frames) booleans
    bits = sum(masks[k].astype(int) << k for k in range(7))
    residual_byte = np.rint(residual / scale)
    assert np.array_equal((residual_byte[valid].astype(int) & 0x7F), bits[valid])
    # first frame and rate
    assert int(info["first_frame"]) == c["header"]["points"]["first_frame"] + 1
    assert float(info["point_rate_hz"]) == pytest.approx(c["header"]["points"]["frame_rate"], rel=1e-6)
    t = values[:, 1]
    assert t[0] == pytest.approx(c["header"]["points"]["first_frame"] / c["header"]["points"]["frame_rate"])


@pytest.mark.parametrize("name", FILES)
def test_analogs_against_ezc3d(read, reference, name):
    out, info = read(name)
    c = reference(name)
    header, values = matrix(out / "analogs.csv")
    theirs = c["data"]["analogs"][0]
    assert values.shape[1] - 2 == theirs.shape[0]
    close(name, "analogs", values[:, 2:].T, theirs)
    assert float(info["analog_rate_hz"]) == pytest.approx(c["header"]["analogs"]["frame_rate"], rel=1e-6)


@pytest.mark.parametrize("name", FILES)
def test_events_and_mass_against_ezc3d(read, reference, name):
    out, info = read(name)
    c = reference(name)
    events = (out / "events.csv").read_text().splitlines()[1:]
    group = c["parameters"].get("EVENT", {})
    used = int(group["USED"]["value"][0]) if "USED" in group else 0
    assert len(events) == used
    if used:
        times = np.asarray(group["TIMES"]["value"]).reshape(-1, 2) if np.ndim(group["TIMES"]["value"]) == 1 \
            else np.asarray(group["TIMES"]["value"]).T
        for i, line in enumerate(events):
            context, label, time = line.rsplit(",", 2)
            assert context == group["CONTEXTS"]["value"][i].strip()
            assert label == group["LABELS"]["value"][i].strip()
            assert float(time) == pytest.approx(times[i, 0] * 60 + times[i, 1], abs=1e-6)
        record(name, "events", 0.0, float(max(times[:, 1])))
    processing = c["parameters"].get("PROCESSING", {})
    if "Bodymass" in processing:
        assert float(info["mass_kg"]) == pytest.approx(float(processing["Bodymass"]["value"][0]), rel=1e-7)
        assert info["mass_parameter"] == "PROCESSING:Bodymass"
    if name == "walk.c3d":
        assert float(info["mass_kg"]) == pytest.approx(73.4, abs=1e-5)
        assert [e.rsplit(",", 2)[1] for e in events].count("Foot Strike") >= 2


@pytest.mark.parametrize("name", FILES)
def test_plates_against_ezc3d(read, reference, name):
    out, info = read(name)
    c = reference(name)
    platforms = c["data"]["platform"]
    assert int(info["plates"]) == len(platforms)
    header, values = matrix(out / "plates.csv")
    column = {h: i for i, h in enumerate(header)}
    for k, platform in enumerate(platforms, start=1):
        def ours(quantity):
            return np.stack([values[:, column[f"fp{k}.{quantity}.{axis}"]] for axis in "xyz"])

        force = ours("force")
        close(name, f"plate {k} force", force, platform["force"])
        close(name, f"plate {k} moment", ours("moment"), platform["moment"])
        # the force normal to the plate (plate frame z) decides where the CoP is given
        corners = np.asarray(platform["corners"])
        x = corners[:, 0] - corners[:, 1]
        y = corners[:, 0] - corners[:, 3]
        z = np.cross(x, y)
        z /= np.linalg.norm(z)
        normal = np.abs(z @ platform["force"])
        loaded = normal > THRESHOLD
        cop = ours("cop")
        assert np.array_equal(~np.isnan(cop[0]), loaded), f"plate {k}: CoP given where |Fz| <= {THRESHOLD} N"
        theirs_cop = np.where(loaded, platform["center_of_pressure"], np.nan)
        close(name, f"plate {k} centre of pressure", cop, theirs_cop)
        theirs_tz = np.where(loaded, platform["Tz"], np.nan)
        close(name, f"plate {k} free moment", ours("free_moment"), theirs_tz)


def test_walk_plates_carry_the_body(read):
    """walk.c3d, 73.4 kg: plates 1, 2 and 4 are loaded; each one's peak vertical reaction (lab z
    up) is about body weight (0.9-1.5 BW in walking), it never pulls the foot down, and its CoP
    lies inside the plate's corners."""
    out, info = read("walk.c3d")
    header, values = matrix(out / "plates.csv")
    column = {h: i for i, h in enumerate(header)}
    weight = float(info["mass_kg"]) * 9.81
    corners = ezc3d.c3d(str(read.files / "walk.c3d"))["parameters"]["FORCE_PLATFORM"]["CORNERS"]["value"]
    corners = np.asarray(corners, dtype=float).reshape(3, 4, -1)  # (xyz, corner, plate)
    bounds = {k + 1: (corners[:2, :, k].min(axis=1), corners[:2, :, k].max(axis=1)) for k in range(corners.shape[2])}
    loaded = 0
    for k in range(1, int(info["plates"]) + 1):
        fz = values[:, column[f"fp{k}.force.z"]]
        if np.nanmax(fz) < 100:
            continue
        loaded += 1
        assert 0.9 * weight < np.nanmax(fz) < 1.5 * weight, f"plate {k}: peak {np.nanmax(fz)} N"
        assert np.nanmin(fz) > -50, f"plate {k}: pulls the foot down ({np.nanmin(fz)} N)"
        # the CoP inside the plate's corners (x and y, lab frame) while loaded
        cop = np.stack([values[:, column[f"fp{k}.cop.{a}"]] for a in "xy"])
        # (within 5 mm of the edges above 20 N: 2.6 mm past the toe edge at 40 N near foot-off;
        # strictly inside above 50 N)
        for margin, given in ((5.0, ~np.isnan(cop[0])), (0.0, fz > 50.0)):
            assert given.any()
            low, high = bounds[k][0] - margin, bounds[k][1] + margin
            for axis in range(2):
                assert np.all((cop[axis, given] >= low[axis]) & (cop[axis, given] <= high[axis])), \
                    f"plate {k}: CoP {'xy'[axis]} outside the plate by more than {margin} mm"
    assert loaded == 3


def test_sgi_file_matches_intel_and_dec(read):
    """ezc3d cannot read SGI/MIPS: the SGI float file gives the numbers of the Intel integer and
    DEC float files (points to the integer file's resolution, analogs exactly)."""
    tables = {name: read(name)[0] for name in ["Eb015pi.c3d", "Eb015vr.c3d", "Eb015sr.c3d"]}
    _, sgi = matrix(tables["Eb015sr.c3d"] / "points.csv")
    _, dec = matrix(tables["Eb015vr.c3d"] / "points.csv")
    _, intel = matrix(tables["Eb015pi.c3d"] / "points.csv")
    assert np.array_equal(np.isnan(sgi), np.isnan(intel))
    assert np.nanmax(np.abs(sgi - dec)) == 0.0
    assert np.nanmax(np.abs(sgi - intel)) < 0.1  # mm; the integer file has POINT:SCALE 0.083
    _, sgi_a = matrix(tables["Eb015sr.c3d"] / "analogs.csv")
    _, intel_a = matrix(tables["Eb015pi.c3d"] / "analogs.csv")
    assert np.nanmax(np.abs(sgi_a - intel_a)) < 1e-9 * max(1.0, np.nanmax(np.abs(intel_a)))
