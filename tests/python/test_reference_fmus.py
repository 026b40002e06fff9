"""`harness run` as an importer of FMUs nobody here wrote: the Modelica Association's
Reference FMUs (tests/fixtures/reference-fmus/, SOURCE.md), built for FMI 2.0 and for FMI
3.0 with cmake (every test runs on both: the `reference_fmus` fixture is parametrised),
must give the results.csv fmpy's simulate_fmu gives on the same communication step, to
1e-9 of each output's range.

Both step on t_k = start + k*step and record every output at every point, t = 0
included; BouncingBall's bounces are events inside its doStep, so the same steps give
the same values.
"""
import csv
import os
import shutil
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import ROOT, max_relative_error, target_dir

SOURCE = ROOT / "tests" / "fixtures" / "reference-fmus"
MODELS = ["BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol"]
# StateSpace (arrays and structural parameters) is FMI 3.0 only, upstream too.
MODELS3 = MODELS + ["StateSpace"]


class ReferenceFmus(dict):
    """Model name to .fmu path, and the FMI `version` they were built for."""

    def __init__(self, fmus, version):
        super().__init__(fmus)
        self.version = version


def build_reference_fmus(version):
    """The FMUs for FMI `version` (2 or 3: MODELS, MODELS3), built once into
    <target>/reference-fmus (FMI 2.0) or <target>/reference-fmus-3 (skipped when there)."""
    build = target_dir() / ("reference-fmus" if version == 2 else f"reference-fmus-{version}")
    fmus = {name: build / "fmus" / f"{name}.fmu" for name in (MODELS if version == 2 else MODELS3)}
    if not all(path.is_file() for path in fmus.values()):
        if shutil.which("cmake") is None:
            pytest.fail("cmake is not installed (tests/all.sh installs it with apt-get)")
        subprocess.run(
            ["cmake", "-S", str(SOURCE), "-B", str(build), f"-DFMI_VERSION={version}",
             "-DCMAKE_BUILD_TYPE=Release"],
            check=True, capture_output=True,
        )
        subprocess.run(["cmake", "--build", str(build), "-j2"], check=True, capture_output=True)
    return ReferenceFmus({name: str(path) for name, path in fmus.items()}, version)


@pytest.fixture(scope="session", params=[2, 3], ids=["fmi2", "fmi3"])
def reference_fmus(request):
    """The FMUs of FMI 2.0, then of FMI 3.0."""
    return build_reference_fmus(request.param)



def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    names = rows[0]
    values = np.array([[float(v) for v in row] for row in rows[1:]])
    return {name: values[:, i] for i, name in enumerate(names)}


def run_harness(harness, fmu, out, *args):
    result = subprocess.run(
        [harness, "run", "--fmu", fmu, "--out", str(out), *args],
        capture_output=True, text=True,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return read_csv(out / "results.csv"), result


def assert_same(ours, theirs, label):
    assert len(ours["time"]) == len(theirs["time"]), (
        f"{label}: {len(ours['time'])} rows, fmpy {len(theirs['time'])}")
    assert max_relative_error(ours["time"], theirs["time"]) < 1e-12, label
    names = [n for n in theirs.dtype.names if n != "time"]
    assert set(names) == set(ours) - {"time"}, (label, names, list(ours))
    for name in names:
        error = max_relative_error(ours[name], theirs[name].astype(float))
        assert error <= 1e-9, f"{label} {name}: {error:.2e} of its range"


# (model, stop time, step): the DefaultExperiment's, and one stop time off the grid
# (fmpy and the harness then shorten the last step to end at it).
CASES = [
    ("BouncingBall", 3.0, 0.01),
    ("Dahlquist", 10.0, 0.1),
    ("Dahlquist", 1.05, 0.1),
    ("Feedthrough", 2.0, 0.1),
    ("Resource", 1.0, 0.25),
    ("Stair", 10.0, 0.2),
    ("VanDerPol", 20.0, 0.01),
]


@pytest.mark.parametrize("model,stop,step", CASES)
def test_reference_fmu_matches_fmpy(reference_fmus, harness, tmp_path, model, stop, step):
    fmu = reference_fmus[model]
    ours, _ = run_harness(harness, fmu, tmp_path, "--stop-time", str(stop), "--step", str(step))
    theirs = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=stop, output_interval=step)
    # Stair ends itself at 9 s (FMI 2.0: a discarded step with fmi2Terminated; 3.0:
    # fmi3DoStep's terminateSimulation): so do both.
    end = 9.0 if model == "Stair" else stop
    assert ours["time"][-1] == pytest.approx(end, rel=1e-12)
    assert_same(ours, theirs, f"{model} to {stop} s every {step} s")


def test_bouncing_ball_bounces(reference_fmus, harness, tmp_path):
    """Not a constant: the ball falls from 1 m and bounces (the comparison is not vacuous)."""
    ours, _ = run_harness(harness, reference_fmus["BouncingBall"], tmp_path,
                          "--stop-time", "3", "--step", "0.01")
    h, v = ours["h"], ours["v"]
    assert h[0] == 1.0 and np.min(h) < 0.01
    assert np.any(np.diff(np.sign(v[v != 0])) > 0), "v turns from falling to rising"


def test_default_experiment_is_the_default(reference_fmus, harness, tmp_path):
    """Without --input and --stop-time, the FMU's DefaultExperiment: BouncingBall 0..3 s,
    step 0.01 s, as fmpy's defaults."""
    ours, _ = run_harness(harness, reference_fmus["BouncingBall"], tmp_path)
    theirs = simulate_fmu(reference_fmus["BouncingBall"], fmi_type="CoSimulation",
                          output_interval=0.01)
    assert len(ours["time"]) == 301
    assert_same(ours, theirs, "BouncingBall default experiment")


def test_feedthrough_with_an_input_file(reference_fmus, harness, tmp_path):
    """Feedthrough driven by a CSV of its Real inputs, as fmpy does: the inputs at t_k
    are set before the step from t_k, so the output at t_k+1 is the input at t_k (in
    Co-Simulation, asked for: with continuous inputs the default is Model Exchange)."""
    path = tmp_path / "in.csv"
    t = np.linspace(0.0, 2.0, 21)
    with open(path, "w") as f:
        f.write("time,Float64_continuous_input,Float64_discrete_input\n")
        for ti in t:
            f.write(f"{float(ti)!r},{float(np.sin(3 * ti))!r},{float(ti >= 1.0)!r}\n")
    out = tmp_path / "out"
    ours, _ = run_harness(harness, reference_fmus["Feedthrough"], out, "--input", str(path),
                          "--interface", "co-simulation")
    signals = np.genfromtxt(path, delimiter=",", names=True)
    theirs = simulate_fmu(reference_fmus["Feedthrough"], fmi_type="CoSimulation", stop_time=2.0,
                          output_interval=0.1, input=signals)
    assert_same(ours, theirs, "Feedthrough with in.csv")
    output = ours["Float64_continuous_output"]
    assert max_relative_error(output[1:], np.sin(3 * t[:-1])) < 1e-12


def test_no_input_and_no_stop_time_is_a_clear_error(reference_fmus, harness, tmp_path):
    """Feedthrough has a DefaultExperiment stopTime but no stepSize: ask for --step
    (never the default trial's 'grf.x: no such variable')."""
    result = subprocess.run(
        [harness, "run", "--fmu", reference_fmus["Feedthrough"], "--out", str(tmp_path)],
        capture_output=True, text=True,
    )
    assert result.returncode == 1
    assert "needs --step" in result.stderr and "grf.x" not in result.stderr, result.stderr


@pytest.mark.parametrize("step", ["0.1", "0.25"])
def test_feedthrough_with_its_integer_input_file(reference_fmus, harness, tmp_path, step):
    """Feedthrough_in.csv feeds Int32_input (the FMI 2.0 one of its columns), from
    -2147483648 to 2147483647 at t = 1 s: an Integer input is held, as fmpy holds it. (For
    FMI 3.0 it also feeds Int64/UInt64 extremes beyond 2^53, which the harness refuses by
    name: it reads recordings as doubles; test_feedthrough3.py runs every 3.0 type.)"""
    from fmpy import read_csv as fmpy_read_csv

    path = SOURCE / "Feedthrough" / "Feedthrough_in.csv"
    if reference_fmus.version == 3:
        result = subprocess.run([harness, "run", "--fmu", reference_fmus["Feedthrough"], "--out",
                                 str(tmp_path), "--input", str(path), "--step", step],
                                capture_output=True, text=True)
        assert result.returncode == 1
        assert (f"{path} column Int64_input: -9223372036854776000 at t = 0 s is beyond "
                "±9007199254740991 (2^53 − 1)") in result.stderr, result.stderr
        return
    ours, _ = run_harness(harness, reference_fmus["Feedthrough"], tmp_path, "--input", str(path),
                          "--step", step)
    theirs = simulate_fmu(reference_fmus["Feedthrough"], fmi_type="CoSimulation", stop_time=1.0,
                          output_interval=float(step), input=fmpy_read_csv(str(path)))
    assert_same(ours, theirs, f"Feedthrough with Feedthrough_in.csv every {step} s")
    assert ours["Int32_output"][-1] == -2147483648.0, "the input at t_k is the output at t_k+1"


@pytest.mark.parametrize("interface", ["co-simulation", "model-exchange"])
def test_resource_reads_its_file_from_the_resources_folder(reference_fmus, harness, tmp_path,
                                                           interface, monkeypatch):
    """Resource opens resources/y.txt from the location the harness passes (FMI 2.0: the
    fmuResourceLocation file URI, which it percent-decodes; 3.0: the resourcePath, to which
    it appends "y.txt"): its output y is the file's first character, 97 ('a'), as fmpy
    gives it. The FMU is unzipped under a TMPDIR with a space, a non-ASCII letter, "%20"
    and "#" in its name: a URI not percent-encoded, or a path without its trailing
    separator, names another file."""
    awkward = tmp_path / "tmp dir é%20#"
    awkward.mkdir()
    monkeypatch.setenv("TMPDIR", str(awkward))
    fmu = reference_fmus["Resource"]
    ours, _ = run_harness(harness, fmu, tmp_path / "out", "--interface", interface,
                          "--step", "0.25")
    first = (SOURCE / "Resource" / "y.txt").read_bytes()[0]
    assert first == 97
    assert list(ours["y"]) == [float(first)] * 5
    fmi_type = "CoSimulation" if interface == "co-simulation" else "ModelExchange"
    theirs = simulate_fmu(fmu, fmi_type=fmi_type, output_interval=0.25)
    assert list(theirs["y"]) == [first] * 5
    assert list(os.listdir(awkward)) == [], "the harness removes what it unzipped"


def state_space_input(path):
    """A CSV of StateSpace's array input u, one column per element (u[1], u[2], u[3]),
    0..3 s every 0.25 s: each element its own curve, so an element fed to another's
    place, or held instead of interpolated in ME, changes y."""
    t = np.linspace(0.0, 3.0, 13)
    u = np.stack([np.sin(2 * t), 1 + t * t / 4, np.cos(3 * t) - 0.5], axis=1)
    with open(path, "w") as f:
        f.write("time,u[1],u[2],u[3]\n")
        for ti, ui in zip(t, u):
            f.write(",".join(repr(float(v)) for v in (ti, *ui)) + "\n")
    signals = np.zeros(len(t), dtype=[("time", float), ("u", float, (3,))])
    signals["time"], signals["u"] = t, u
    return signals


@pytest.mark.parametrize("interface", ["co-simulation"])
def test_state_space_arrays_match_fmpy(harness, tmp_path, interface):
    """FMI 3.0's StateSpace (structural parameters m = n = r = 3 sizing the arrays A, B,
    C, D, x0, u, y, x) through `harness run` with its array input u[1..3] from a CSV:
    results.csv has y as y[1], y[2], y[3], each the column of fmpy's result['y'] (an
    array field) on the same grid, to 1e-9 of its range in CS (measured 0). (In ME fmpy
    holds the inputs over each interval, the harness follows their lines: the test below
    checks ME against the closed form instead.)"""
    fmu = build_reference_fmus(3)["StateSpace"]
    signals = state_space_input(tmp_path / "u.csv")
    ours, result = run_harness(harness, fmu, tmp_path / "out", "--input",
                               str(tmp_path / "u.csv"), "--interface", interface)
    fmi_type = "CoSimulation" if interface == "co-simulation" else "ModelExchange"
    theirs = simulate_fmu(fmu, fmi_type=fmi_type, stop_time=3.0, output_interval=0.25,
                          input=signals)
    assert theirs["y"].shape == (13, 3)
    assert set(ours) == {"time", "y[1]", "y[2]", "y[3]"}, list(ours)
    assert max_relative_error(ours["time"], theirs["time"]) < 1e-12
    for i in range(3):
        error = max_relative_error(ours[f"y[{i + 1}]"], theirs["y"][:, i])
        assert error <= 1e-9, f"{interface} y[{i + 1}]: {error:.2e} of its range"
    # A = B = C = D = I: y = x + u, so y(0) = u(0) (x0 = 0): the elements in order
    assert [ours[f"y[{i}]"][0] for i in (1, 2, 3)] == list(signals["u"][0])
    assert "(3 inputs, 3 outputs)" in result.stdout
    # the fmpy command the summary gives reads fmpy_input.csv's u as fmpy's array field
    from fmpy.util import read_csv as fmpy_read_csv
    fed = fmpy_read_csv(tmp_path / "out" / "fmpy_input.csv")
    assert fed.dtype.names == ("time", "u") and fed["u"].shape == (13, 3)
    assert np.array_equal(fed["u"], signals["u"]) and np.array_equal(fed["time"], signals["time"])


def state_space_closed_form(t, u):
    """StateSpace's y at the rows of `t` (A = B = C = D = I, x0 = 0: x' = x + u, y = x + u)
    with each element of u the line between its rows, as the harness interpolates it: over
    an interval of length h from x_k, x = e^h x_k + u_k (e^h - 1) + s_k (e^h - 1 - h)."""
    x, ys = np.zeros(u.shape[1]), [u[0].copy()]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        e, s = np.exp(h), (u[k + 1] - u[k]) / h
        x = e * x + u[k] * (e - 1) + s * (e - 1 - h)
        ys.append(x + u[k + 1])
    return np.array(ys)


@pytest.mark.parametrize("tolerance,bound", [(None, 1e-3), ("1e-8", 1e-5)])
def test_state_space_model_exchange_integrates_the_input_lines(harness, tmp_path, tolerance,
                                                               bound):
    """StateSpace in Model Exchange with its array input u[1..3] from a CSV: y is the
    closed form of the interpolated lines to a bound that shrinks with CVODE's tolerance
    (measured 1.1e-4 of y's range at the default 1e-5, 7.2e-7 at 1e-8). Before CVODE
    stopped at each grid point it stepped past them on the line of the interval before:
    2.0e-3 and 4.4e-4, and 2.5e-4 still at 1e-10."""
    fmu = build_reference_fmus(3)["StateSpace"]
    signals = state_space_input(tmp_path / "u.csv")
    args = ["--input", str(tmp_path / "u.csv"), "--interface", "model-exchange"]
    if tolerance:
        args += ["--relative-tolerance", tolerance]
    ours, result = run_harness(harness, fmu, tmp_path / "out", *args)
    assert "Model Exchange (--interface)" in result.stdout, result.stdout
    exact = state_space_closed_form(signals["time"], signals["u"])
    assert max_relative_error(ours["time"], signals["time"]) < 1e-12
    for i in range(3):
        error = max_relative_error(ours[f"y[{i + 1}]"], exact[:, i])
        assert error <= bound, f"y[{i + 1}] at tolerance {tolerance}: {error:.2e} of its range"


@pytest.mark.parametrize("interface", ["co-simulation", "model-exchange"])
def test_state_space_without_inputs_matches_fmpy(harness, tmp_path, interface):
    """Without --input, u keeps its start "1 2 3" (the FMU's): y = u e^t as fmpy gives
    it in CS and ME (3 array states), 0..10 s every 1 s (the DefaultExperiment's stop);
    measured 0."""
    fmu = build_reference_fmus(3)["StateSpace"]
    ours, _ = run_harness(harness, fmu, tmp_path, "--step", "1", "--interface", interface)
    fmi_type = "CoSimulation" if interface == "co-simulation" else "ModelExchange"
    theirs = simulate_fmu(fmu, fmi_type=fmi_type, output_interval=1.0)
    assert theirs["y"].shape == (11, 3)
    for i in range(3):
        error = max_relative_error(ours[f"y[{i + 1}]"], theirs["y"][:, i])
        assert error <= 1e-9, f"y[{i + 1}]: {error:.2e} of its range"
    assert [ours[f"y[{i}]"][0] for i in (1, 2, 3)] == [1.0, 2.0, 3.0]


def test_state_space_refusals_name_the_variable(harness, tmp_path):
    """What the harness cannot do with StateSpace's arrays is refused by name: a
    structural parameter set by the user (no Configuration Mode), an array set from one
    value, an array input fed in part or as one column, and an FMU whose array
    dimension names a variable that is not a structural parameter."""
    import zipfile
    fmu = build_reference_fmus(3)["StateSpace"]

    def refusal(*args, path=fmu):
        result = subprocess.run([harness, "run", "--fmu", str(path), "--out",
                                 str(tmp_path / "out"), "--step", "1", *args],
                                capture_output=True, text=True)
        assert result.returncode == 1, result.stdout + result.stderr
        return result.stderr

    assert ("'m' is an FMI 3.0 structural parameter (an array size): changing it needs "
            "Configuration Mode") in refusal("--set", "m=2")
    assert "'A' is an array of 9 values" in refusal("--set", "A=2")
    part = tmp_path / "part.csv"
    part.write_text("time,u[1],u[2]\n0,1,2\n1,1,2\n")
    assert "u[3] not fed" in refusal("--input", str(part))
    typo = tmp_path / "typo.csv"
    typo.write_text("time,u[1],u[2],u[4]\n0,1,2,3\n1,1,2,3\n")
    assert (f"column 'u[4]' of {typo} names no element of the array input u, whose 3 elements "
            "are u[1] … u[3] (1-based, row-major)") in refusal("--input", str(typo))
    whole = tmp_path / "whole.csv"
    whole.write_text("time,u\n0,1\n1,1\n")
    assert ("is an array input of 3 elements: feed each element from a column of its own, "
            "named u[1] … u[3]") in refusal("--input", str(whole))
    edited = tmp_path / "StateSpace.fmu"
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(edited, "w") as out:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                # u's dimension names B (a parameter) instead of m
                data = data.replace(b'start="1 2 3">\n            <Dimension valueReference="1"/>',
                                    b'start="1 2 3">\n            <Dimension valueReference="5"/>')
                assert b'<Dimension valueReference="5"/>' in data
            out.writestr(item, data)
    assert ('Float64 "u": <Dimension> 1 has valueReference="5", "B", which is not a '
            'structural parameter (causality="structuralParameter")') in refusal(path=edited)


@pytest.mark.parametrize("interface", ["co-simulation", "model-exchange"])
def test_a_failed_call_names_the_status_as_the_fmus_version_does(reference_fmus, harness,
                                                                tmp_path, interface):
    """Resource without its resources/y.txt (removed here) fails at the end of its
    initialization, as in fmpy: the error names the function and the status as the FMU's
    FMI version names them (fmi3Error for the 3.0 build: it said fmi2Error) and what the
    FMU logged, the file it could not open."""
    import zipfile
    from fmpy.fmi1 import FMICallException
    fmu = tmp_path / "Resource.fmu"
    with zipfile.ZipFile(reference_fmus["Resource"]) as source, zipfile.ZipFile(fmu, "w") as out:
        for item in source.infolist():
            if item.filename != "resources/y.txt":
                out.writestr(item, source.read(item.filename))
    result = subprocess.run([harness, "run", "--fmu", str(fmu), "--out", str(tmp_path / "out"),
                             "--interface", interface, "--step", "0.25"],
                            capture_output=True, text=True)
    v = reference_fmus.version
    assert result.returncode == 1
    assert (f"fmi{v}ExitInitializationMode returned fmi{v}Error: Failed to open resource file "
            in result.stderr), result.stderr
    assert "/resources/y.txt" in result.stderr and f"fmi{5 - v}" not in result.stderr
    fmi_type = "CoSimulation" if interface == "co-simulation" else "ModelExchange"
    with pytest.raises(FMICallException, match="ExitInitializationMode failed with status 3"):
        simulate_fmu(str(fmu), fmi_type=fmi_type, output_interval=0.25)
