"""A jump in a continuous input: two rows at one time in the input CSV, the value just
before the time and the value from it on, as fmpy's Input takes them (an input event:
Model Exchange and a Co-Simulation FMU that can vary its step step to it; one that cannot
takes the value at each step's start). References: fmpy's simulate_fmu with the same
file on the Reference FMUs' Feedthrough, and the closed form of AnkleSegment made a
double integrator (no gravity arm, no spring, no damper: J omega' = tau), whose state
holds the torque's area across the jump. Also the stop time of a Model Exchange run of an
FMU whose Co-Simulation cannot vary its step (fmpy's ME loop ends at the stop time).
"""
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_csv as fmpy_read_csv
from fmpy import simulate_fmu

from conftest import max_relative_error
from test_harness_model_exchange import assert_same_as_fmpy, merged_rows
from test_reference_fmus import assert_same, build_reference_fmus, read_csv


@pytest.fixture(scope="session")
def reference_fmus():
    """The Reference FMUs' FMI 2.0 build: the continuous input these tests feed is the same
    Float64 in both versions (test_feedthrough3.py runs the 3.0 Feedthrough's types)."""
    return build_reference_fmus(2)


def run(harness, fmu, out, *args):
    result = subprocess.run([harness, "run", "--fmu", str(fmu), "--out", str(out), *args],
                            capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    return result


def write(path, header, rows):
    path.write_text(header + "\n" + "".join(",".join(repr(float(v)) for v in row) + "\n"
                                            for row in rows))
    return path


def feedthrough_csv(path, jump):
    """Float64_continuous_input: sin(3t), and sin(3t) + 2 from `jump` on (two rows there);
    its times every 0.1 s from 0 to 2 s, with `jump` among them or not."""
    times = sorted(set(np.round(np.linspace(0.0, 2.0, 21), 12)) | {jump})
    rows = []
    for t in times:
        if t == jump:
            rows.append((t, np.sin(3 * t)))
        rows.append((t, np.sin(3 * t) + 2.0 * (t >= jump)))
    return write(path, "time,Float64_continuous_input", rows)


@pytest.mark.parametrize("jump,step", [(0.5, None), (0.25, "0.1")])
def test_feedthrough_co_simulation_takes_a_jump_as_fmpy(reference_fmus, harness, tmp_path,
                                                        jump, step):
    """On a communication point (0.5 s) the step from it takes the value after the jump;
    off the grid (0.25 s with --step 0.1) Feedthrough, which can vary its step, steps to it
    (a row there), as fmpy does."""
    fmu = reference_fmus["Feedthrough"]
    path = feedthrough_csv(tmp_path / "in.csv", jump)
    args = ["--input", str(path), "--interface", "co-simulation"] + (["--step", step] if step
                                                                    else [])
    result = run(harness, fmu, tmp_path / "out", *args)
    assert f"jump     {path} lines" in result.stdout, result.stdout
    ours = read_csv(tmp_path / "out" / "results.csv")
    theirs = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=2.0, output_interval=0.1,
                          input=fmpy_read_csv(str(path)))
    assert_same(ours, theirs, f"Feedthrough CS, a jump at {jump} s")
    # The output at t_k+1 is the input at t_k: after the jump, the value from it on.
    k = int(np.flatnonzero(np.isclose(ours["time"], jump))[0])
    output = ours["Float64_continuous_output"]
    assert output[k + 1] == pytest.approx(np.sin(3 * jump) + 2.0, rel=1e-15)
    assert output[k] != pytest.approx(np.sin(3 * jump) + 2.0, abs=0.5)
    assert len(ours["time"]) == 21 + (step is not None)


@pytest.mark.parametrize("jump,step", [(0.5, None), (0.25, "0.1")])
def test_feedthrough_model_exchange_takes_a_jump_as_fmpy(reference_fmus, harness, tmp_path,
                                                         jump, step):
    """Model Exchange: the jump is an input event (the outputs before it and after it
    recorded), as in fmpy's result."""
    fmu = reference_fmus["Feedthrough"]
    path = feedthrough_csv(tmp_path / "in.csv", jump)
    args = ["--input", str(path), "--interface", "model-exchange"]
    run(harness, fmu, tmp_path / "out", *args + (["--step", step] if step else []))
    theirs = simulate_fmu(fmu, fmi_type="ModelExchange", stop_time=2.0, output_interval=0.1,
                          input=fmpy_read_csv(str(path)))
    assert_same_as_fmpy(tmp_path / "out", theirs, f"Feedthrough ME, a jump at {jump} s")
    names, ours = merged_rows(tmp_path / "out")
    at = ours[np.isclose(ours[:, 0], jump)][:, names.index("Float64_continuous_output")]
    np.testing.assert_allclose(at, [np.sin(3 * jump), np.sin(3 * jump) + 2.0], rtol=1e-12)


def test_a_fixed_step_fmu_takes_the_values_at_each_steps_start(reference_fmus, harness,
                                                              tmp_path):
    """Feedthrough that cannot vary its step, a jump at 0.25 s between the points of
    --step 0.1: no row there; the step from 0.2 s takes 0.8 of the way to the value just
    before the jump (0.8), the one from 0.3 s the line from the value after it, as fmpy."""
    fmu = without_variable_steps(reference_fmus["Feedthrough"], tmp_path / "Feedthrough.fmu")
    path = write(tmp_path / "in.csv", "time,Float64_continuous_input",
                 [(0.0, 0.0), (0.25, 1.0), (0.25, 5.0), (1.0, 2.0)])
    result = run(harness, fmu, tmp_path / "out", "--input", str(path), "--step", "0.1",
                 "--interface", "co-simulation")
    assert "between communication points" in result.stdout, result.stdout
    ours = read_csv(tmp_path / "out" / "results.csv")
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=1.0,
                          output_interval=0.1, input=fmpy_read_csv(str(path)))
    assert_same(ours, theirs, "fixed-step Feedthrough, a jump at 0.25 s")
    output = ours["Float64_continuous_output"]
    assert output[3] == pytest.approx(0.8, rel=1e-12)
    assert output[4] == pytest.approx(5.0 - 3.0 * 0.05 / 0.75, rel=1e-12)


J = 1.2
SEGMENT = ["--set", "segment.mass=3", "--set", "segment.comDistance=0", "--set",
           f"segment.inertia={J}", "--set", "joint.stiffness=0", "--set", "joint.damping=0"]


def torque_csv(path):
    """tau = 10 t up to 0.5 s (5 N.m just before), -20 N.m from 0.5 s on, rising 20 N.m/s."""
    rows = [(t, 10 * t) for t in np.round(np.arange(0.0, 0.51, 0.1), 12)]
    rows += [(t, -20 + 20 * (t - 0.5)) for t in np.round(np.arange(0.5, 1.01, 0.1), 12)]
    return write(path, "time,ankle.torque", rows)


def integrated(t):
    """omega and theta of J omega' = tau from rest, tau as torque_csv gives it."""
    s = np.clip(t - 0.5, 0.0, None)
    before = np.minimum(t, 0.5)
    omega = (5 * before**2 + (-20 * s + 10 * s**2)) / J
    theta = (5 / 3 * before**3 + 1.25 * s + (-10 * s**2 + 10 / 3 * s**3)) / J
    return omega, theta


def test_an_integrator_holds_the_area_across_the_jump(segment_path, harness, tmp_path):
    """AnkleSegment as a double integrator: omega(1 s) = (1.25 - 7.5) / J, the torque's area
    with the jump at 0.5 s, in Co-Simulation (to 1e-9 of range) and Model Exchange (to
    CVODE's tolerance). (fmpy is no reference here: simulate_fmu's set_input_derivatives
    fails on an FMU with fewer than 9 continuous inputs, and its Model Exchange loop sets
    the inputs of an FMU without event indicators only at the output points.)"""
    path = torque_csv(tmp_path / "tau.csv")
    run(harness, segment_path, tmp_path / "cs", "--input", str(path), *SEGMENT)
    ours = read_csv(tmp_path / "cs" / "results.csv")
    omega, theta = integrated(ours["time"])
    assert omega[-1] == pytest.approx(-6.25 / J, rel=1e-15)
    assert max_relative_error(ours["ankle.omega"], omega) < 1e-9
    assert max_relative_error(ours["ankle.angle"], theta) < 1e-9

    run(harness, segment_path, tmp_path / "me", "--input", str(path), "--interface",
        "model-exchange", "--relative-tolerance", "1e-9", *SEGMENT)
    me = read_csv(tmp_path / "me" / "results.csv")
    np.testing.assert_array_equal(me["time"], ours["time"])
    assert max_relative_error(me["ankle.omega"], omega) < 1e-7
    assert max_relative_error(me["ankle.angle"], theta) < 1e-7


def test_more_than_two_rows_at_one_time_are_refused(reference_fmus, harness, tmp_path):
    path = tmp_path / "in.csv"
    path.write_text("time,Float64_continuous_input\n0,0\n0.5,1\n0.5,2\n0.5,3\n1,4\n")
    result = subprocess.run([harness, "run", "--fmu", reference_fmus["Feedthrough"], "--out",
                             str(tmp_path / "out"), "--input", str(path)],
                            capture_output=True, text=True)
    assert result.returncode == 1
    assert f"{path}:5: column 'time': time 0.5 is on three rows (lines 3, 4 and 5)" in \
        result.stderr, result.stderr


def without_variable_steps(fmu, target):
    """`fmu` copied to `target` with canHandleVariableCommunicationStepSize="true" taken out
    of its <CoSimulation> element (so false, the default)."""
    flag = 'canHandleVariableCommunicationStepSize="true"'
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(target, "w") as out:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                assert flag in data.decode()
                data = data.decode().replace(flag, "").encode()
            out.writestr(item, data)
    return target


def test_model_exchange_runs_to_a_stop_time_off_the_grid_whatever_co_simulation_can(
        reference_fmus, harness, tmp_path):
    """Dahlquist whose CoSimulation cannot vary its step: its Co-Simulation run ends at
    1.0 s, before the stop time 1.05 s (as fmpy's CS loop), but its Model Exchange run goes
    on to 1.05 s, as fmpy's ME loop (it stopped at 1.0 s, the CS restriction)."""
    fmu = without_variable_steps(reference_fmus["Dahlquist"], tmp_path / "Dahlquist.fmu")
    args = ["--stop-time", "1.05", "--step", "0.1"]
    run(harness, fmu, tmp_path / "cs", *args)
    assert read_csv(tmp_path / "cs" / "results.csv")["time"][-1] == pytest.approx(1.0)
    run(harness, fmu, tmp_path / "me", "--interface", "model-exchange", *args)
    theirs = simulate_fmu(str(fmu), fmi_type="ModelExchange", stop_time=1.05,
                          output_interval=0.1)
    assert theirs["time"][-1] == 1.05
    assert_same_as_fmpy(tmp_path / "me", theirs, "Dahlquist ME to 1.05 s")


def test_a_held_input_takes_the_second_row_and_its_first_must_be_the_value_before(
        reference_fmus, harness, tmp_path):
    """Int32_input is held: of two rows at 0.5 s the second counts from 0.5 s on, as in
    fmpy; the first is the value before (fmpy does not use it), and another value there
    is refused with its line rather than dropped."""
    fmu = reference_fmus["Feedthrough"]
    path = tmp_path / "in.csv"
    path.write_text("time,Int32_input\n0,0\n0.5,0\n0.5,3\n1,3\n")
    run(harness, fmu, tmp_path / "out", "--input", str(path), "--step", "0.25")
    ours = read_csv(tmp_path / "out" / "results.csv")
    theirs = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=1.0, output_interval=0.25,
                          input=fmpy_read_csv(str(path)))
    assert_same(ours, theirs, "Feedthrough, Int32_input held across two rows at 0.5 s")
    assert list(ours["Int32_output"]) == [0, 0, 0, 3, 3]
    path.write_text("time,Int32_input\n0,0\n0.5,7\n0.5,3\n1,3\n")
    result = subprocess.run([harness, "run", "--fmu", fmu, "--out", str(tmp_path / "bad"),
                             "--input", str(path), "--step", "0.25"],
                            capture_output=True, text=True)
    assert result.returncode == 1
    assert (f"{path}:3: column 'Int32_input': 7 on the first of the two rows at t = 0.5 s "
            "(lines 3 and 4) is not the value before, 0") in result.stderr, result.stderr
