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


def test_state_space_is_refused_by_name(harness, tmp_path):
    """FMI 3.0's StateSpace (fmpy runs it: y is an array of 3) has structural parameters
    and arrays, which the harness does not run: it refuses the first variable it cannot
    run, naming it and why; with its structural parameters made plain ones (edited here),
    it names the first array."""
    import zipfile
    fmu = build_reference_fmus(3)["StateSpace"]
    theirs = simulate_fmu(fmu, output_interval=1.0)
    assert theirs["y"].shape == (11, 3)

    def refusal(path):
        result = subprocess.run([harness, "run", "--fmu", str(path), "--out",
                                 str(tmp_path / "out")], capture_output=True, text=True)
        assert result.returncode == 1, result.stdout + result.stderr
        return result.stderr

    assert ('UInt64 "m" has causality="structuralParameter": FMI 3.0 structural parameters '
            '(array sizes) are not supported') in refusal(fmu)
    edited = tmp_path / "StateSpace.fmu"
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(edited, "w") as out:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = data.replace(b'causality="structuralParameter"', b'causality="parameter"')
            out.writestr(item, data)
    assert ('Float64 "A" is an array (<Dimension>): FMI 3.0 arrays are not supported'
            in refusal(edited))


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
