"""`harness emg` against scipy: the same raw EMG through scipy's `butter` and its forward-backward
filters (band-pass, full-wave rectification, low-pass, normalisation), compared with the
envelope CSV the harness writes.

The raw signal: walk.c3d's eight live Delsys channels `Sensor n.IM EMG n` (n = 1..8, volts,
2000 Hz, 4420 samples; the muscles are not named in the file), as the harness's C3D reader
exports them (`harness c3d`; tests/python/test_c3d.py checks those analogs equal ezc3d's).

What is compared, and the margins:
- scipy's `sosfiltfilt` (second-order sections, the form the harness runs, with scipy's default
  padding 3 * (poles + 1) and `sosfilt_zi` start): the same numbers to rounding. Measured on
  2026-12-16: at most 3.4e-13 of the envelope's peak with the defaults, 1.1e-12 with the thesis'
  5 Hz 5th-order envelope; asserted 1e-11.
- scipy's `filtfilt` on the polynomial (b, a) form, which pads the same way and starts from
  `lfilter_zi`: the same transfer function, but its coefficients lose digits when the poles crowd
  near z = 1. Measured 1.7e-9 (defaults) and 1.8e-6 (thesis) of the peak; asserted 1e-8 and 1e-5,
  and asserted to be scipy's own (b, a)-versus-sections difference (ours minus filtfilt is within
  1 % + 1e-11 of sosfiltfilt minus filtfilt), i.e. the rounding of the (b, a) form, not ours.
"""
import subprocess
import zipfile

import numpy as np
import pytest
from scipy.signal import butter, filtfilt, sosfiltfilt

from conftest import ROOT

WALK = ROOT / "data" / "kineticstoolkit-c3d" / "walk.c3d.zip"
CHANNELS = [f"Sensor {n}.IM EMG{n}" for n in range(1, 9)]
RATE = 2000.0




def read_csv(path):
    with open(path, encoding="utf-8") as f:
        header = f.readline().rstrip("\n").split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)


@pytest.fixture(scope="module")
def walk(harness, tmp_path_factory):
    """The unzipped walk.c3d and its raw analogs (time, {label: values})."""
    folder = tmp_path_factory.mktemp("emg")
    with zipfile.ZipFile(WALK) as z:
        z.extractall(folder)
    done = subprocess.run([harness, "c3d", str(folder / "walk.c3d"), "--output", str(folder / "c3d")],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    header, values = read_csv(folder / "c3d" / "analogs.csv")
    raw = {name: values[:, header.index(name)] for name in CHANNELS}
    return folder, values[:, header.index("time")], raw


def emg(harness, source, out, *options):
    arguments = [harness, "emg", str(source), "--output", str(out)]
    for name in CHANNELS:
        arguments += ["--channel", name]
    done = subprocess.run(arguments + list(options), capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    header, values = read_csv(out)
    assert header == ["time"] + CHANNELS
    return values


def relative(ours, theirs):
    return float(np.max(np.abs(ours - theirs)) / np.max(np.abs(theirs)))


def check(name, ours, by_sections, by_polynomials, sections_margin, polynomial_margin):
    sos_error = relative(ours, by_sections)
    ba_error = relative(ours, by_polynomials)
    scipy_own = relative(by_sections, by_polynomials)
    print(f"{name}: vs sosfiltfilt {sos_error:.2e}, vs filtfilt(b, a) {ba_error:.2e} "
          f"(scipy's sosfiltfilt vs filtfilt {scipy_own:.2e})")
    assert sos_error <= sections_margin, f"{name}: {sos_error:.3g} of the peak from sosfiltfilt"
    assert ba_error <= polynomial_margin, f"{name}: {ba_error:.3g} of the peak from filtfilt"
    assert abs(ba_error - scipy_own) <= 0.01 * scipy_own + 1e-11, (
        f"{name}: ours differs from filtfilt by {ba_error:.3g}, scipy's sections by {scipy_own:.3g}")


def test_default_pipeline_with_peak_normalisation_matches_scipy(harness, walk):
    folder, time, raw = walk
    out = emg(harness, folder / "walk.c3d", folder / "default.csv", "--peak")
    assert np.array_equal(out[:, 0], time), "the analog sample times, unchanged"
    band_sos = butter(4, [20, 450], "bandpass", fs=RATE, output="sos")
    band_b, band_a = butter(4, [20, 450], "bandpass", fs=RATE)
    low_sos = butter(4, 6, fs=RATE, output="sos")
    low_b, low_a = butter(4, 6, fs=RATE)
    for k, name in enumerate(CHANNELS, start=1):
        x = raw[name]
        by_sections = sosfiltfilt(low_sos, np.abs(sosfiltfilt(band_sos, x)))
        by_polynomials = filtfilt(low_b, low_a, np.abs(filtfilt(band_b, band_a, x)))
        ours = out[:, k]
        assert ours.max() == 1.0, f"{name}: the peak is 1 after --peak"
        check(name, ours, by_sections / by_sections.max(), by_polynomials / by_polynomials.max(),
              1e-11, 1e-8)


def test_thesis_envelope_with_mvc_matches_scipy(harness, walk):
    """docs/model.md section 3: rectified, 5 Hz 5th-order zero-phase Butterworth, no band-pass;
    an MVC value of 0.1 mV for every channel."""
    folder, _, raw = walk
    mvc = 1e-4
    out = emg(harness, folder / "walk.c3d", folder / "thesis.csv",
              "--band", "off", "--envelope", "5", "--envelope-order", "5", "--mvc", str(mvc))
    low_sos = butter(5, 5, fs=RATE, output="sos")
    low_b, low_a = butter(5, 5, fs=RATE)
    for k, name in enumerate(CHANNELS, start=1):
        x = np.abs(raw[name])
        check(name, out[:, k], sosfiltfilt(low_sos, x) / mvc, filtfilt(low_b, low_a, x) / mvc,
              1e-11, 1e-5)


def test_a_csv_recording_of_known_content(harness, tmp_path):
    """A 1 kHz CSV: a 73.3 Hz carrier amplitude-modulated at 1 Hz, plus a 2 Hz artefact the
    band-pass removes. The envelope follows the modulation: the rectified carrier's mean is
    2/pi of its amplitude, so the envelope is (2/pi)(1 + 0.5 sin 2 pi t) away from the ends.
    (The carrier is no simple fraction of the rate: at 100 Hz the ten samples per period of
    |sin| average 0.616, not 2/pi = 0.637.)"""
    t = np.arange(4000) / 1000.0
    amplitude = 1.0 + 0.5 * np.sin(2 * np.pi * t)
    x = amplitude * np.sin(2 * np.pi * 73.3 * t) + 0.8 * np.sin(2 * np.pi * 2 * t)
    source = tmp_path / "raw.csv"
    np.savetxt(source, np.column_stack([t, x]), delimiter=",", header="time,emg", comments="",
               fmt="%.17g")
    done = subprocess.run([harness, "emg", str(source), "--channel", "emg", "--output",
                           str(tmp_path / "env.csv")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    header, out = read_csv(tmp_path / "env.csv")
    assert header == ["time", "emg"]
    np.testing.assert_allclose(out[:, 0], t, rtol=0, atol=1e-12)
    sos = butter(4, [20, 450], "bandpass", fs=1000.0, output="sos")
    low = butter(4, 6, fs=1000.0, output="sos")
    reference = sosfiltfilt(low, np.abs(sosfiltfilt(sos, x)))
    error = relative(out[:, 1], reference)
    print(f"csv: vs sosfiltfilt {error:.2e}")
    assert error <= 1e-11
    # the closed form, 0.5 s from the ends: the 6 Hz low-pass passes the 1 Hz modulation at
    # |H|^2 = 1/(1 + (1/6)^8) and removes |sin|'s harmonics at 2k x 73.3 Hz. Measured 1.2e-4:
    # what is left of the ends' transient (its slowest pole decays as exp(-2 pi 6 sin(pi/8) t)
    # = exp(-14.4 t), 7e-4 at 0.5 s) and the harmonics that fold back near 0 Hz at this rate
    # (k = 75: 10,995 Hz -> 5 Hz, amplitude 6e-5).
    middle = (t > 0.5) & (t < 3.5)
    expected = 2 / np.pi * amplitude[middle]
    deviation = float(np.max(np.abs(out[middle, 1] - expected)))
    print(f"csv: envelope vs (2/pi)(1 + 0.5 sin 2 pi t): max {deviation:.2e}")
    assert deviation <= 1e-3


@pytest.mark.parametrize("options,message", [
    (["--channel", "Sensor 7.IM EMG 7"], "no analog channel 'Sensor 7.IM EMG 7'; close names: 'Sensor 7.IM EMG7'"),
    (["--channel", "Sensor 7.IM EMG7", "--band", "20,1000"], "the Nyquist frequency 1000 Hz"),
    (["--channel", "Sensor 7.IM EMG7", "--envelope", "1000"], "cutoff 1000 Hz must be above 0 and below"),
    (["--channel", "Sensor 7.IM EMG7", "--mvc=-1"], "--mvc -1 for channel 'Sensor 7.IM EMG7'"),
    (["--channel", "Sensor 9.IM EMG9", "--peak"], "channel 'Sensor 9.IM EMG9': cannot normalise to the peak"),
    (["--channel", "Sensor 7.IM EMG7", "--band", "450"], "--band 450: expected LOW,HIGH"),
])
def test_bad_requests_exit_1_naming_what_is_wrong(harness, walk, tmp_path, options, message):
    folder, _, _ = walk
    out = tmp_path / "env.csv"
    done = subprocess.run([harness, "emg", str(folder / "walk.c3d"), "--output", str(out)] + options,
                          capture_output=True, text=True)
    assert done.returncode == 1, done.stderr
    assert message in done.stderr, done.stderr
    assert not out.exists()
