"""Quiet standing (examples/quiet-standing, packaged as target/ssp/QuietStanding.ssp): the
body as an inverted pendulum on the ankles (AnkleSegment.fmu), both calves as one Achilles.fmu
whose tendon moment is doubled on the way to the body (the SSD's LinearTransformation factor 2,
which only `harness cosim` applies), and Peterka's delayed PD controller (BalanceController.fmu)
driving the calves' contractile force. Run by `harness cosim`.

Independent references:
- the operating point (the controller's force.bias) in closed form: at rest dx2/dt = 0,
  F_AT = k1/(k1+k2) F_CE + k_s r theta0, and 2 r F_AT = m g d sin(theta0);
- the same equations as one delay differential equation, integrated by the method of steps
  (on each interval [k tau, (k+1) tau] the delayed angle is the previous interval's dense
  output, so the delay is exact) with scipy's DOP853 at rtol 1e-10;
- the linearization's characteristic equation about theta0,
  (J s^2 - m g d cos theta0)(b s + k1 + k2) + 2 r k1 (r (b s + k2) + (kp + kd s) e^{-s tau}) = 0,
  whose rightmost root gives stability, sway frequency and damping ratio.

No noise: the body starts 0.01 rad ahead of theta0 and the sway is a damped oscillation; we
report its frequency and damping ratio."""
import csv
import math
import os
import pathlib
import re
import shutil
import subprocess
import time
import xml.etree.ElementTree as ET
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description
from scipy.integrate import solve_ivp

from conftest import ROOT, max_relative_error

EXAMPLE = ROOT / "examples" / "quiet-standing"
SCHEMA = pathlib.Path(fmpy.__file__).parent / "ssp" / "schema"
THETA0 = 0.02  # rad, the forward lean of quiet standing the controller holds
STOP = 30.0  # s, the SSD's DefaultExperiment
H = 1e-3  # s, communication step
UPRIGHT = 0.2  # rad: beyond it the centre of mass is 0.9 sin(0.2) = 18 cm ahead of the ankle
SSV = "{http://ssp-standard.org/SSP1/SystemStructureParameterValues}"
SSC = "{http://ssp-standard.org/SSP1/SystemStructureCommon}"
SSD = "{http://ssp-standard.org/SSP1/SystemStructureDescription}"


def target_dir():
    return pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


def read_ssv(path):
    """{component.variable: value}, Reals and Integers as floats, Enumerations as item names."""
    values = {}
    for p in ET.parse(path).getroot().iter(SSV + "Parameter"):
        [v] = list(p)
        values[p.get("name")] = v.get("value") if v.tag == SSV + "Enumeration" else float(v.get("value"))
    return values


P = read_ssv(EXAMPLE / "resources" / "parameters.ssv")


def physics(p=P):
    m, d, g = p["body.segment.mass"], p["body.segment.comDistance"], p["body.gravity"]
    return dict(m=m, d=d, g=g, J=p["body.segment.inertia"], mgh=m * g * d,
                b=p["calves.muscle.b"], k1=p["calves.tendon.k1"], k2=p["calves.muscle.k2"],
                r=p["calves.tendon.momentArm"], tau=p["controller.delay"],
                theta0=p["controller.angle.reference"], bias=p["controller.force.bias"])


def holding_force(q):
    """(F_AT, F_CE) at rest at theta0, the tendon of one calf carrying half the body's moment."""
    ks = q["k1"] * q["k2"] / (q["k1"] + q["k2"])
    f_at = q["mgh"] * math.sin(q["theta0"]) / (2 * q["r"])
    return f_at, (q["k1"] + q["k2"]) / q["k1"] * (f_at - ks * q["r"] * q["theta0"])


def stiffness(q, kp):
    """The ankle stiffness of both calves at rest [N.m/rad]: the tendon in series with the
    muscle, 2 k_s r^2, plus the controller's kp through the muscle, 2 r k1/(k1+k2) kp."""
    k12 = q["k1"] + q["k2"]
    return 2 * q["r"] ** 2 * q["k1"] * q["k2"] / k12 + 2 * q["r"] * q["k1"] / k12 * kp


def rightmost_root(q, kp, kd):
    """The rightmost root (Im >= 0) of the linearization's characteristic quasi-polynomial, by
    complex Newton from a grid of seeds (a retarded equation: its roots go to Re -> -inf, so the
    rightmost ones lie in a bounded region, covered by the seeds)."""
    J, b, k1, k2, r, tau = q["J"], q["b"], q["k1"], q["k2"], q["r"], q["tau"]
    a = q["mgh"] * math.cos(q["theta0"])

    def f(s):
        e = np.exp(-s * tau)
        return (J * s * s - a) * (b * s + k1 + k2) + 2 * r * k1 * (r * (b * s + k2) + (kp + kd * s) * e)

    def df(s):
        e = np.exp(-s * tau)
        return (2 * J * s * (b * s + k1 + k2) + b * (J * s * s - a)
                + 2 * r * k1 * (r * b + kd * e - tau * (kp + kd * s) * e))

    re, im = np.meshgrid(np.linspace(-10, 6, 33), np.linspace(0, 40, 41))
    s = (re + 1j * im).ravel()
    for _ in range(100):
        s = s - f(s) / df(s)
    ok = np.isfinite(s) & (np.abs(f(s)) < 1e-8 * np.abs(J * b * s ** 3) + 1e-6) & (s.imag > -1e-9)
    return complex(s[ok][np.argmax(s[ok].real)])


def delayed_reference(q, kp, kd, theta_start, stop=STOP):
    """theta(t) of the monolithic system (states theta, omega, x2):
    J theta'' = m g d sin(theta) - 2 r F,  F = k1 max(r theta - x2, 0),
    b dx2/dt = F - F_CE - k2 x2,  F_CE = clamp(bias + kp (theta(t-tau) - theta0) + kd omega(t-tau), 0, 1e5),
    constant pre-history (the start values), x2(0) = 0 (as the FMU starts);
    by the method of steps, each delay interval one DOP853 solve."""
    J, b, k1, k2, r, tau = q["J"], q["b"], q["k1"], q["k2"], q["r"], q["tau"]
    pieces = []

    def delayed(t):
        s = t - tau
        if s <= 0:
            return theta_start, 0.0
        y = pieces[min(int(s / tau), len(pieces) - 1)](s)
        return y[0], y[1]

    def rhs(t, y):
        theta, omega, x2 = y
        angle, rate = delayed(t)
        f_ce = min(max(q["bias"] + kp * (angle - q["theta0"]) + kd * rate, 0.0), 1e5)
        force = k1 * max(r * theta - x2, 0.0)
        return [omega, (q["mgh"] * math.sin(theta) - 2 * r * force) / J, (force - f_ce - k2 * x2) / b]

    y, k = [theta_start, 0.0, 0.0], 0
    while k * tau < stop - 1e-12:
        t0, t1 = k * tau, min((k + 1) * tau, stop)
        sol = solve_ivp(rhs, (t0, t1), y, method="DOP853", rtol=1e-10, atol=1e-13, dense_output=True)
        assert sol.success, sol.message
        pieces.append(sol.sol)
        y, k = sol.y[:, -1], k + 1

    def theta(t):
        return np.array([pieces[min(int(x / tau), len(pieces) - 1)](x)[0] for x in np.atleast_1d(t)])

    return theta


def sway(t, theta, theta0, start=5.0, end=25.0):
    """Frequency [Hz] from the zero crossings of theta - theta0 in [start, end], and the decay
    rate sigma [1/s] from a line through log|extremum| of each half-period."""
    e = theta - theta0
    w = (t >= start) & (t <= end)
    i = np.where(w[:-1] & w[1:] & (np.sign(e[:-1]) != np.sign(e[1:])))[0]
    crossings = t[i] - e[i] * (t[i + 1] - t[i]) / (e[i + 1] - e[i])
    frequency = (len(crossings) - 1) / (2 * (crossings[-1] - crossings[0]))
    peaks = []
    for lo, hi in zip(i[:-1], i[1:]):
        j = lo + 1 + np.argmax(np.abs(e[lo + 1:hi + 1]))
        peaks.append((t[j], abs(e[j])))
    tp, ap = np.array(peaks).T
    sigma = np.polyfit(tp, np.log(ap), 1)[0]
    return frequency, sigma, crossings


# ---- fixtures -----------------------------------------------------------------------------

@pytest.fixture(scope="session")
def ssp_path():
    path = target_dir() / "ssp" / "QuietStanding.ssp"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p fmu` first (tests/all.sh does)")
    return path


@pytest.fixture(scope="session")
def unpacked(ssp_path, tmp_path_factory):
    folder = tmp_path_factory.mktemp("standing")
    with zipfile.ZipFile(ssp_path) as z:
        z.extractall(folder)
    return folder


@pytest.fixture(scope="session")
def harness():
    """target/release/harness, built when missing."""
    path = target_dir() / "release" / "harness"
    if not path.is_file():
        subprocess.run(["cargo", "build", "--release", "-p", "harness"], cwd=ROOT, check=True)
    done = subprocess.run([str(path), "cosim", "--help"], capture_output=True, text=True)
    assert done.returncode == 0, f"`harness cosim --help` fails: {done.stderr}"
    return str(path)


def read_results(path):
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", dtype=np.float64)
    return {name: data[name] for name in data.dtype.names}


@pytest.fixture(scope="session")
def cosim(harness, unpacked, tmp_path_factory):
    """cosim(**overrides): harness cosim's results.csv for 30 s at h = 1e-3 with some of the
    .ssv's values replaced (the unpacked system, its .ssv rewritten), and the wall time."""
    runs = {}
    ssv = (unpacked / "resources" / "parameters.ssv").read_text()

    def run(**overrides):
        key = tuple(sorted(overrides.items()))
        if key not in runs:
            system = tmp_path_factory.mktemp("system")
            shutil.copytree(unpacked, system, dirs_exist_ok=True)
            text = ssv
            for name, value in overrides.items():
                pattern = rf'(name="{re.escape(name)}"><ssv:Real value=")[^"]*'
                text, n = re.subn(pattern, rf"\g<1>{value!r}", text)
                assert n == 1, name
            (system / "resources" / "parameters.ssv").write_text(text)
            out = system / "out"
            started = time.perf_counter()
            done = subprocess.run([harness, "cosim", str(system), "--step", str(H), "--stop-time",
                                   str(STOP), "--output", str(out)], capture_output=True, text=True)
            elapsed = time.perf_counter() - started
            assert done.returncode == 0, done.stdout + done.stderr
            runs[key] = read_results(out / "results.csv"), elapsed
        return runs[key]

    return run


# ---- the sources and the archive ---------------------------------------------------------

@pytest.mark.parametrize("document,schema", [("SystemStructure.ssd", "SystemStructureDescription.xsd"),
                                             ("resources/parameters.ssv", "SystemStructureParameterValues.xsd")])
def test_the_system_validates_against_the_ssp_1_0_schemas(document, schema, unpacked):
    if shutil.which("xmllint") is None:
        pytest.fail("xmllint is not installed (tests/all.sh installs libxml2-utils)")
    for path in (EXAMPLE / document, unpacked / document):  # the source, the packaged copy
        done = subprocess.run(["xmllint", "--noout", "--schema", str(SCHEMA / schema), str(path)],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr


def test_the_archive_holds_the_sources_and_the_packaged_fmus(ssp_path, fmu_path, segment_path, controller_path):
    with zipfile.ZipFile(ssp_path) as z:
        assert sorted(z.namelist()) == sorted(["SystemStructure.ssd", "resources/parameters.ssv",
                                               "resources/AnkleSegment.fmu", "resources/Achilles.fmu",
                                               "resources/BalanceController.fmu"])
        assert z.read("SystemStructure.ssd") == (EXAMPLE / "SystemStructure.ssd").read_bytes()
        assert z.read("resources/parameters.ssv") == (EXAMPLE / "resources/parameters.ssv").read_bytes()
        for name, path in [("Achilles", fmu_path), ("AnkleSegment", segment_path),
                           ("BalanceController", controller_path)]:
            assert z.read(f"resources/{name}.fmu") == pathlib.Path(path).read_bytes(), name


def test_the_loop_and_the_doubled_moment():
    """body -> controller -> calves -> body; only the moment is transformed, by 2 (two legs)."""
    system = ET.parse(EXAMPLE / "SystemStructure.ssd").getroot().find(SSD + "System")
    connections = {}
    for c in system.iter(SSD + "Connection"):
        t = c.find(SSC + "LinearTransformation")
        factor = float(t.get("factor", 1)) if t is not None else 1.0
        assert t is None or float(t.get("offset", 0)) == 0.0
        connections[(c.get("startElement"), c.get("startConnector"), c.get("endElement"),
                     c.get("endConnector"))] = factor
    assert connections == {("body", "ankle.angle", "controller", "angle"): 1.0,
                           ("body", "ankle.omega", "controller", "omega"): 1.0,
                           ("body", "ankle.angle", "calves", "ankle.angle"): 1.0,
                           ("controller", "force", "calves", "muscle.activeForce"): 1.0,
                           ("calves", "tendon.ankleMoment", "body", "ankle.torque"): 2.0}


def test_the_parameters_are_the_body_defaults_and_the_thesis_calf(segment_path):
    md = read_model_description(segment_path)
    start = {v.name: float(v.start) for v in md.modelVariables if v.start is not None}
    for name in ["segment.mass", "segment.comDistance", "segment.inertia", "gravity", "joint.stiffness"]:
        assert P[f"body.{name}"] == start[name], name
    assert P["body.ankle.angleStart"] == THETA0 + 0.01 and P["controller.angle.reference"] == THETA0
    with open(ROOT / "data" / "thesis" / "fitted_parameters.csv") as f:
        [v1] = [r for r in csv.DictReader(f)
                if (r["volunteer"], r["foot"], r["movement"]) == ("1", "right", "plantarflexion")]
    assert P["calves.muscle.b"] == float(v1["b_Ns_per_mm"]) * 1e3
    assert P["calves.muscle.k2"] == float(v1["k2_N_per_mm"]) * 1e3
    assert P["calves.tendon.k1"] == float(v1["k1_N_per_mm"]) * 1e3
    assert (P["calves.drive"], P["calves.mtu.geometry"], P["calves.preset"]) == ("joint", "momentArm", "custom")


def test_the_bias_is_the_closed_form_operating_point(cosim):
    """force.bias holds the body at rest at theta0; the co-simulation settles there, with the
    tendon force and muscle length of that rest state."""
    q = physics()
    f_at, f_ce = holding_force(q)
    print(f"\noperating point: F_AT = {f_at!r} N per calf, F_CE = {f_ce!r} N (.ssv: {q['bias']!r})")
    assert q["bias"] == pytest.approx(f_ce, rel=1e-15, abs=0)
    result, _ = cosim()
    x2 = q["r"] * THETA0 - f_at / q["k1"]
    last = result["time"] >= STOP - 1.0
    assert np.max(np.abs(result["calves.tendon.force"][last] - f_at)) <= 1e-3 * f_at
    assert np.max(np.abs(result["calves.muscle.elongation"][last] - x2)) <= 1e-3 * abs(x2)


def test_the_start_is_the_fmus_initial_state(cosim):
    """At t = 0 the muscle is at its own rest length (x2 = 0, the FMU's start, Eqn 4.12), not at
    the operating point's x2* = r theta0 - F_AT/k1: the tendon carries only k1 r theta_start,
    the controller (constant pre-history) asks bias + kp 0.01 rad; the body first leans further
    while the muscle shortens (time constant b/(k1+k2)), then sways back."""
    q = physics()
    result, _ = cosim()
    theta_start = P["body.ankle.angleStart"]
    assert result["calves.muscle.elongation"][0] == 0.0
    assert result["calves.tendon.force"][0] == pytest.approx(q["k1"] * q["r"] * theta_start, rel=1e-12)
    assert result["body.ankle.torque"][0] == pytest.approx(-2 * q["r"] * q["k1"] * q["r"] * theta_start, rel=1e-12)
    assert result["controller.force"][0] == pytest.approx(q["bias"] + P["controller.kp"] * 0.01, rel=1e-12)
    i = np.argmax(result["body.ankle.angle"])
    print(f"\nstart: tendon {result['calves.tendon.force'][0]:.3f} N, controller {result['controller.force'][0]:.3f} N, "
          f"muscle time constant {q['b'] / (q['k1'] + q['k2']) * 1e3:.1f} ms, x2* = "
          f"{(q['r'] * THETA0 - holding_force(q)[0] / q['k1']) * 1e3:.3f} mm; "
          f"theta peaks at {result['body.ankle.angle'][i]:.5f} rad at {result['time'][i]:.3f} s")


def test_the_ankle_stiffness_of_the_tendon_is_below_the_toppling_stiffness():
    """Physiologist's question 1: 2 k1 r^2 (and 2 k_s r^2 with the series muscle) against m g h."""
    q = physics()
    mgh = q["mgh"]
    assert mgh == pytest.approx(600.167, abs=1e-3)
    tendon = 2 * q["k1"] * q["r"] ** 2 / mgh
    series = stiffness(q, 0.0) / mgh
    rows = list(csv.DictReader(open(ROOT / "data" / "thesis" / "fitted_parameters.csv")))
    k1s = np.array([float(r["k1_N_per_mm"]) for r in rows]) * 1e3
    k2s = np.array([float(r["k2_N_per_mm"]) for r in rows]) * 1e3
    tendons = 2 * k1s * q["r"] ** 2 / mgh
    serieses = 2 * k1s * k2s / (k1s + k2s) * q["r"] ** 2 / mgh
    print(f"\nm g h = {mgh:.2f} N.m/rad; this calf: tendon 2 k1 r^2 = {tendon:.4f} m g h, "
          f"with the series muscle 2 k_s r^2 = {series:.4f} m g h; the 20 thesis fits: tendon "
          f"{tendons.min():.3f}-{tendons.max():.3f} (median {np.median(tendons):.3f}), with the "
          f"muscle {serieses.min():.3f}-{serieses.max():.3f} (median {np.median(serieses):.3f})")
    assert tendon == pytest.approx(0.2999, abs=1e-4) and series == pytest.approx(0.2142, abs=1e-4)
    assert (tendons.min(), tendons.max()) == pytest.approx((0.2583, 1.2122), abs=1e-4)
    assert np.median(tendons) < 0.91  # Loram and Lakie 2002 measured 91 % of m g h
    assert (serieses.min(), serieses.max()) == pytest.approx((0.0849, 0.8302), abs=1e-4)
    assert np.all(serieses < tendons) and np.all(serieses < 0.91)  # the series muscle: every fit below


def test_the_default_gains_hold_the_body_and_match_the_delayed_reference(cosim):
    q = physics()
    result, elapsed = cosim()
    t, theta = result["time"], result["body.ankle.angle"]
    reference = delayed_reference(q, P["controller.kp"], P["controller.kd"], P["body.ankle.angleStart"])
    error = max_relative_error(theta, reference(t))
    tail = np.max(np.abs(theta[t >= STOP - 5] - THETA0))
    print(f"\ndefault gains: 30 s in {elapsed:.3f} s wall, theta {theta.min():.5f}..{theta.max():.5f} rad, "
          f"against the method-of-steps reference {error:.2e} of range, |theta - theta0| <= {tail:.2e} "
          f"in the last 5 s, force {result['controller.force'].min():.1f}..{result['controller.force'].max():.1f} N, "
          f"tendon {result['calves.tendon.force'].min():.1f}..{result['calves.tendon.force'].max():.1f} N")
    assert np.max(np.abs(theta)) < UPRIGHT
    assert error <= 5e-5  # measured 7.9e-6 (h = 1e-3)
    assert tail <= 1e-4  # measured 3.2e-5: the sway decays to theta0
    # the tendon never goes slack and the controller never clamps: the linearization holds
    assert result["calves.tendon.force"].min() > 0 and result["controller.force"].min() > 0


def test_the_sway_is_the_characteristic_root(cosim):
    """Physiologist's question 3: the damped sway's frequency and damping ratio, measured on
    t = 5-25 s, against the rightmost root of the characteristic equation."""
    q = physics()
    result, _ = cosim()
    t, theta = result["time"], result["body.ankle.angle"]
    frequency, sigma, crossings = sway(t, theta, THETA0)
    s = rightmost_root(q, P["controller.kp"], P["controller.kd"])
    zeta, zeta_ref = -sigma / math.hypot(sigma, 2 * math.pi * frequency), -s.real / abs(s)
    early = (t >= 1) & (t <= 6)
    p2p = np.ptp(theta[early])
    print(f"\nsway: {frequency:.6f} Hz (root {s.imag / (2 * math.pi):.6f} Hz), decay {sigma:.5f}/s "
          f"(root {s.real:.5f}/s), damping ratio {zeta:.5f} (root {zeta_ref:.5f}), "
          f"{len(crossings)} crossings; peak-to-peak {p2p * 1e3:.2f} mrad in 1-6 s, "
          f"{np.ptp(theta[t >= 10]) * 1e3:.3f} mrad in the last 20 s")
    assert frequency == pytest.approx(s.imag / (2 * math.pi), rel=1e-4)  # measured 6e-6
    assert sigma == pytest.approx(s.real, rel=1e-3)  # measured < 1e-4
    # the undelayed, muscle-free estimate sqrt((K - m g h)/J) is off: delay and muscle matter
    undelayed = math.sqrt((stiffness(q, P["controller.kp"]) - q["mgh"]) / q["J"]) / (2 * math.pi)
    print(f"undelayed quasi-static estimate sqrt((K - m g h)/J)/2pi = {undelayed:.4f} Hz")


KP = [14000, 18000, 24000, 30000, 38000]  # N/rad
KD = [2000, 4000, 6000, 9000, 12000]  # N.s/rad


def outcome(t, theta):
    """falls (|theta| > 0.2 rad), settles (the sway's amplitude in the last 5 s below half of
    that in 5-10 s) or sways (upright, not decaying)."""
    if np.max(np.abs(theta)) > UPRIGHT:
        return "falls"
    e = np.abs(theta - THETA0)
    return "settles" if e[t >= STOP - 5].max() < 0.5 * e[(t >= 5) & (t < 10)].max() else "sways"


def test_the_gain_grid_falls_below_the_toppling_stiffness(cosim):
    """Physiologist's question 2: which (kp, kd) keep the body upright for 30 s with the 0.1 s
    delay; every run against the sign of the rightmost characteristic root."""
    q = physics()
    rows, walls = [], []
    for kp in KP:
        for kd in KD:
            result, elapsed = cosim(**{"controller.kp": float(kp), "controller.kd": float(kd)})
            walls.append(elapsed)
            t, theta = result["time"], result["body.ankle.angle"]
            s = rightmost_root(q, kp, kd)
            rows.append((kp, kd, stiffness(q, kp) / q["mgh"], s, outcome(t, theta), np.ptp(theta[t >= 10])))
    # wall time is printed, not asserted: a speed figure, not a pass/fail (it ran 0.75-1.46 s per
    # run on the shared CI machine)
    print(f"\n{len(rows)} runs of 30 s, {min(walls):.3f}-{max(walls):.3f} s wall each")
    print("| kp N/rad | kd N.s/rad | K/mgh | Kd N.m.s/rad | root 1/s | 30 s | p-p last 20 s mrad |")
    print("|---|---|---|---|---|---|---|")
    for kp, kd, ratio, s, what, p2p in rows:
        kd_torque = 2 * q["r"] * q["k1"] / (q["k1"] + q["k2"]) * kd
        print(f"| {kp} | {kd} | {ratio:.2f} | {kd_torque:.0f} | {s.real:+.3f} {s.imag:+.3f}i | {what} | "
              f"{'–' if what == 'falls' else f'{p2p * 1e3:.3g}'} |")
    for kp, kd, ratio, s, what, _ in rows:
        if ratio < 1:  # below the toppling stiffness: no damping saves it
            assert what == "falls", (kp, kd)
        if s.real < -0.05:
            assert what == "settles", (kp, kd, s)
        if s.real > 0.05:
            assert what != "settles", (kp, kd, s)
    # the controller FMU's own defaults (kp 16000, kd 4000) are below the threshold with this calf
    assert stiffness(q, 16000) / q["mgh"] == pytest.approx(0.976, abs=1e-3)
    result, _ = cosim(**{"controller.kp": 16000.0, "controller.kd": 4000.0})
    assert outcome(result["time"], result["body.ankle.angle"]) == "falls"
