"""The HTML report of a C3D trial (`harness run --input walk.c3d.zip`: OUT/report.html) opens
in a browser: Debian's Chromium, headless, takes a screenshot of it from the folder as the
harness wrote it, and the screenshot shows the page's figures (the SVGs beside it) — the chart lines in their
colours (the gait-lab convention's right green and left red, the strain band's amber), in
six places down the page (three over stance, three over the trial with the stances shaded),
below the table — not broken-image boxes or a blank page."""
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

from conftest import ROOT

WALK = ROOT / "data" / "kineticstoolkit-c3d" / "walk.c3d.zip"
GREEN, RED, AMBER = (44, 160, 44), (214, 39, 40), (255, 225, 185)
# the stances shaded on the charts over the trial: the side's colour at 18 % over white
SHADE = {side: tuple(round(255 + 0.18 * (c - 255)) for c in colour)
         for side, colour in [("right", GREEN), ("left", RED)]}
CHARTS = ["stance_ankle_moment", "stance_tendon_force", "stance_tendon_strain",
          "time_ankle_moment", "time_tendon_force", "time_tendon_strain"]



@pytest.fixture(scope="module")
def report(harness, fmu_path, tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    done = subprocess.run([harness, "run", "--fmu", fmu_path, "--input", str(WALK),
                           "--out", str(out)], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    return out / "report.html"


def chromium():
    for name in ["chromium", "chromium-browser"]:
        if shutil.which(name):
            return shutil.which(name)
    pytest.fail("chromium is not installed (tests/all.sh installs Debian's chromium)")


def test_the_report_names_its_figures_and_they_are_beside_it(report):
    html = report.read_text()
    for chart in CHARTS:
        # the SVGs every run writes (the PNGs only with --plots png)
        assert f'<img src="{chart}.svg"' in html
        assert (report.parent / f"{chart}.svg").is_file()
        assert not (report.parent / f"{chart}.png").exists()
    assert "<td>right stance 1.661–2.364 s</td><td>4</td><td>1.351</td>" in html
    assert "struck by both feet" in html


def test_headless_chromium_renders_the_figures(report, tmp_path):
    shot = tmp_path / "report.png"
    done = subprocess.run(
        [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}", "--hide-scrollbars",
         "--window-size=1400,5600", f"--screenshot={shot}", report.as_uri()],
        capture_output=True, text=True, timeout=120)
    assert shot.is_file(), done.stdout + done.stderr
    pixels = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    assert pixels.shape == (5600, 1400, 3)

    def rows_with(colour, tolerance=10, at_least=3):
        """The screenshot's rows holding at least `at_least` pixels of `colour`."""
        near = np.all(np.abs(pixels - np.array(colour)) <= tolerance, axis=2)
        return np.flatnonzero(near.sum(axis=1) >= at_least)

    green, red, amber = rows_with(GREEN), rows_with(RED), rows_with(AMBER, at_least=200)
    print(f"screenshot: {len(green)} rows with the right foot's green, {len(red)} with the "
          f"left's red, {len(amber)} with the strain band")
    # six charts, each some 600 px tall with two curves: the lines span most of each
    assert len(green) > 1800 and len(red) > 1800
    # in six separate figures: gaps between the runs of rows (the space between charts)
    runs = np.split(green, np.flatnonzero(np.diff(green) > 40) + 1)
    assert len(runs) >= 6, [(int(r[0]), int(r[-1])) for r in runs]
    # the band is in the third figure, below the first two
    assert len(amber) > 100 and amber.min() > runs[1][-1]
    # and the figures are below the table at the top of the page
    assert green.min() > 300
    # the stances over the trial are shaded, each in its side's colour, in the last three
    # figures only (wide rows of the shade: a stance is some 15 % of the chart's width)
    for side, shade in SHADE.items():
        shaded = rows_with(shade, tolerance=6, at_least=150)
        print(f"{side} stances shaded in {len(shaded)} rows")
        assert len(shaded) > 600, side
        assert shaded.min() > runs[2][-1], side


def test_stance_curves_hold_the_labs_moment_as_ezc3d_reads_it(report, tmp_path):
    """`stance_curves.csv`'s lab column is the file's RAnkleMoment/LAnkleMoment X (N.mm/kg)
    / 1000, read by ezc3d, at 0..100 % of each stance (strike and off from stances.csv),
    linearly interpolated over the frames; the chart over stance names the lab's curves."""
    import zipfile
    import ezc3d
    with zipfile.ZipFile(WALK) as z:
        z.extractall(tmp_path)
    c3d = ezc3d.c3d(str(tmp_path / "walk.c3d"))
    labels = c3d["parameters"]["POINT"]["LABELS"]["value"]
    rate = c3d["header"]["points"]["frame_rate"]
    points = c3d["data"]["points"]
    time = (c3d["header"]["points"]["first_frame"] + np.arange(points.shape[2])) / rate
    out = report.parent
    with open(out / "stance_curves.csv", encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    curves = np.genfromtxt(out / "stance_curves.csv", delimiter=",", skip_header=1)
    stances = np.genfromtxt(out / "stances.csv", delimiter=",", names=True, dtype=None,
                            encoding="utf-8", usecols=(0, 1, 2, 7))
    measured = [s for s in stances if np.isfinite(s["lab_peak_Nm_per_kg"])]
    assert len(measured) == 2
    for s in measured:
        side = str(s["side"])
        lab = points[0, labels.index(("L" if side == "left" else "R") + "AnkleMoment")] / 1000
        at = s["strike_s"] + (s["off_s"] - s["strike_s"]) * np.arange(101) / 100
        expected = np.interp(at, time, lab)
        ours = curves[:, header.index(f"{side}1.lab_ankle_moment_Nm_per_kg")]
        print(f"{side}: lab peak {ours.max():.4f} N.m/kg at {ours.argmax()} % stance")
        np.testing.assert_allclose(ours, expected, rtol=1e-9, atol=1e-12)
    svg = (out / "stance_ankle_moment.svg").read_text()
    assert "lab (RAnkleMoment)" in svg and "lab (LAnkleMoment)" in svg
