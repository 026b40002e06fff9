"""BalanceController.fmu through plain fmpy (its validation, its own master,
nothing of ours): fmpy's validate_fmu, the official XSD, and simulate_fmu in
Co-Simulation with an input file — a held step of the angle comes out exactly
one delay later, and a ramp given with its derivatives comes out delayed to
1e-12 with a delay that is no multiple of the step; and Model Exchange in fmpy's own
loop — against the law
force = clamp(force.bias + kp*(angle(t - delay) - angle.reference) + kd*omega(t - delay),
force.min, force.max), the inputs constant before t = 0."""
import os
import pathlib
import subprocess
import zipfile

import fmpy
import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave
from fmpy.util import read_csv
from fmpy.validation import validate_fmu

KP, KD, DELAY = 16000.0, 4000.0, 0.1
XSD = os.environ.get(
    "FMI2_XSD", str(pathlib.Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd")
)


def test_fmpy_validates_the_fmu(controller_path):
    assert validate_fmu(controller_path) == []
    md = read_model_description(controller_path)
    assert md.modelName == "BalanceController"
    assert md.coSimulation.canInterpolateInputs
    assert md.modelExchange is not None and md.numberOfContinuousStates == 0
    [force] = md.outputs
    assert force.variable.name == "force"
    assert sorted(v.name for v in force.dependencies) == ["angle", "omega"]
    with zipfile.ZipFile(controller_path) as z:
        names = set(z.namelist())
    assert {"binaries/linux64/BalanceController.so", "documentation/index.html"} <= names


def test_model_description_validates_against_the_xsd(controller_path, tmp_path):
    with zipfile.ZipFile(controller_path) as z:
        z.extract("modelDescription.xml", tmp_path)
    result = subprocess.run(
        ["xmllint", "--noout", "--schema", XSD, str(tmp_path / "modelDescription.xml")],
        capture_output=True, text=True,
    )
    assert result.returncode == 0, result.stderr


def test_a_step_of_the_angle_from_an_input_file_comes_out_one_delay_later(controller_path, tmp_path):
    """0.01 rad until 0.5 s, then 0.03 rad (a repeated time: fmpy's step):
    160 N until 0.6 s, 480 N from 0.6 s on, on fmpy's 1 ms grid."""
    inputs = tmp_path / "step.csv"
    inputs.write_text("time,angle,omega\n0,0.01,0\n0.5,0.01,0\n0.5,0.03,0\n1,0.03,0\n")
    result = simulate_fmu(
        controller_path,
        fmi_type="CoSimulation",
        stop_time=1.0,
        step_size=1e-3,
        output_interval=1e-3,
        input=read_csv(str(inputs)),
        output=["force", "angle"],
    )
    t, force = result["time"], result["force"]
    expected = np.where(t < 0.6 - 1e-9, KP * 0.01, KP * 0.03)
    first = t[np.argmax(force > 300.0)]
    print(f"force {force[0]} N -> {force[-1]} N at t = {first} s (step at 0.5 s, delay {DELAY} s)")
    assert np.isclose(first, 0.6, rtol=0, atol=1e-9)
    assert np.max(np.abs(force - expected)) <= 1e-9


def test_a_ramp_with_input_derivatives_comes_out_delayed(controller_path):
    """angle and omega as ramps handed with their derivatives at every communication
    point by fmpy's FMU2Slave (as a master with first-order input interpolation does;
    fmpy 0.3.32's simulate_fmu(set_input_derivatives=True) sizes its derivative buffer
    wrongly, see test_closed_forms.py), delay 0.1234 s, on a 1 ms grid and on variable
    steps: the delayed ramps to 1e-12 of the force's range."""
    delay, stop = 0.1234, 2.0
    md = read_model_description(controller_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(controller_path)
    fixed = np.arange(0, int(round(stop / 1e-3)) + 1) * 1e-3
    variable = np.concatenate([[0.0], np.cumsum(np.tile([1e-3, 7.1e-3, 0.3e-3, 2.9e-3], 200))])
    for name, grid in [("h = 1 ms", fixed), ("variable steps", variable[variable <= stop])]:
        fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                        modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ramp")
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.setReal([vr["delay"], vr["angle"], vr["omega"]], [delay, 0.02, 0.05])
        fmu.exitInitializationMode()
        forces = []
        for t, t_next in zip(grid[:-1], grid[1:]):
            fmu.setReal([vr["angle"], vr["omega"]], [0.02 + 0.05 * t, 0.05 - 0.02 * t])
            fmu.setRealInputDerivatives([vr["angle"], vr["omega"]], [1, 1], [0.05, -0.02])
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
            forces.append(fmu.getReal([vr["force"]])[0])
        fmu.terminate()
        fmu.freeInstance()
        s = np.maximum(grid[1:] - delay, 0.0)
        expected = KP * (0.02 + 0.05 * s) + KD * (0.05 - 0.02 * s)
        error = np.max(np.abs(np.array(forces) - expected)) / np.ptp(expected)
        print(f"CS ramps, delay {delay} s, {name}: {error:.2e} of range")
        assert error < 1e-12


def test_model_exchange_in_fmpy_steps_one_delay_later_and_delays_ramps(controller_path, tmp_path):
    """Model Exchange (nx = 0) through fmpy's own loop, with CVode and with its Euler: the
    held step of the angle reaches the force exactly at 0.6 s, where the FMU's time event
    makes fmpy record that instant twice (160 N before it, 480 N from it on), and ramps from an input
    file (which fmpy interpolates linearly) come out delayed by 0.1234 s to 1e-12 of range."""
    step = tmp_path / "step.csv"
    step.write_text("time,angle,omega\n0,0.01,0\n0.5,0.01,0\n0.5,0.03,0\n1,0.03,0\n")
    ramp = tmp_path / "ramp.csv"
    ramp.write_text("time,angle,omega\n0,0.02,0.05\n2,0.12,0.01\n")
    for solver in ["CVode", "Euler"]:
        options = dict(fmi_type="ModelExchange", output_interval=1e-3, solver=solver,
                       step_size=1e-3 if solver == "Euler" else None)
        result = simulate_fmu(controller_path, stop_time=1.0, input=read_csv(str(step)),
                              output=["force"], **options)
        t, force = result["time"], result["force"]
        # instants recorded twice: the input file's step at 0.5 s (fmpy's own event) and the
        # FMU's time event at 0.6 s
        repeated = np.flatnonzero(np.diff(t) == 0.0)
        assert list(t[repeated]) == [0.5, 0.6]
        expected = np.where(t < 0.6, KP * 0.01, KP * 0.03)
        assert np.max(np.abs(force - expected)) <= 1e-9
        result = simulate_fmu(controller_path, stop_time=2.0, input=read_csv(str(ramp)),
                              output=["force"], start_values={"delay": 0.1234}, **options)
        s = np.maximum(result["time"] - 0.1234, 0.0)
        expected = KP * (0.02 + 0.05 * s) + KD * (0.05 - 0.02 * s)
        error = np.max(np.abs(result["force"] - expected)) / np.ptp(expected)
        print(f"ME in fmpy ({solver}): step at exactly 0.6 s, ramps delayed to {error:.1e} of range")
        assert error < 1e-12
