"""The FMI 3.0 Achilles.fmu (target/fmu/3.0/, `ACHILLES_FMU3`) through fmpy, an
importer we did not write: `fmpy validate` accepts the archive, and for every
simulation of the closed-form tests (test_closed_forms.py) and the
inverse-dynamics walk (test_inverse_dynamics.py) fmpy.simulate_fmu gives the
FMI 2.0 FMU's numbers to 1e-12 of each output's range, in Co-Simulation and in
Model Exchange (fmpy's CVode, the same settings for both versions); AnkleSegment's
and BalanceController's 3.0 archives likewise, driven by moving inputs."""
import pathlib
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import test_closed_forms
from test_inverse_dynamics import MAPPING, TSV, read_table

TOLERANCE = 1e-12
SIMULATIONS = test_closed_forms.simulations()
FMI_TYPES = ["CoSimulation", "ModelExchange"]


def assert_same_numbers(two, three, outputs):
    """Every output of the 3.0 run equals the 2.0 run's to TOLERANCE of its range."""
    np.testing.assert_array_equal(three["time"], two["time"])
    for name in outputs:
        scale = np.ptp(two[name]) or np.max(np.abs(two[name])) or 1.0
        error = np.max(np.abs(three[name] - two[name])) / scale
        assert error <= TOLERANCE, f"{name}: 3.0 differs from 2.0 by {error:.3g} of its range"


def test_fmpy_validates_the_archive(fmu3_path):
    assert validate_fmu(fmu3_path) == []
    md = read_model_description(fmu3_path)
    assert md.fmiVersion == "3.0"
    assert md.coSimulation.modelIdentifier == md.modelExchange.modelIdentifier == "Achilles"
    assert md.instantiationToken.startswith("{") and md.instantiationToken.endswith("}")


def test_the_archive_has_the_3_0_platform_folders_and_the_documentation(fmu_path, fmu3_path):
    """binaries/x86_64-linux (and x86_64-windows where the 2.0 archive has win64),
    FMI 3.0's platform tuples; documentation/index.html as the 2.0 archive has."""
    with zipfile.ZipFile(fmu_path) as two, zipfile.ZipFile(fmu3_path) as three:
        names2, names3 = set(two.namelist()), set(three.namelist())
        page = three.read("documentation/index.html").decode()
    renamed = {n.replace("linux64", "x86_64-linux").replace("win64", "x86_64-windows") for n in names2}
    assert names3 == renamed
    assert "binaries/x86_64-linux/Achilles.so" in names3
    token = read_model_description(fmu3_path).instantiationToken
    assert f"instantiationToken <code>{token}</code>" in page and "fmi2" not in page


@pytest.mark.parametrize("fmi_type", FMI_TYPES)
@pytest.mark.parametrize("name", SIMULATIONS)
def test_closed_form_runs_give_the_2_0_numbers(fmu_path, fmu3_path, name, fmi_type):
    start, outputs, stop = SIMULATIONS[name]
    h = test_closed_forms.STEPS[-1]
    runs = [
        test_closed_forms.simulate(path, h, start, outputs, stop, fmi_type=fmi_type)
        for path in (fmu_path, fmu3_path)
    ]
    assert_same_numbers(*runs, outputs)


def test_closed_form_runs_at_the_fine_step_give_the_2_0_numbers(fmu_path, fmu3_path):
    """Co-Simulation at 1e-4 s, where the step is 500 times shorter."""
    start, outputs, stop = SIMULATIONS["isometric-custom"]
    h = test_closed_forms.STEPS[0]
    runs = [test_closed_forms.simulate(path, h, start, outputs, stop) for path in (fmu_path, fmu3_path)]
    assert_same_numbers(*runs, outputs)


def walk_inputs():
    """The subject01 walk's inputs as fmpy's input array (linearly interpolated by fmpy)."""
    data = read_table(TSV, "\t")
    names = ["time"] + list(MAPPING)
    columns = [data["time_s"]] + [data[MAPPING[n]] for n in MAPPING]
    return np.array(list(zip(*columns)), dtype=[(n, np.float64) for n in names]), data


@pytest.mark.parametrize("fmi_type", FMI_TYPES)
def test_the_inverse_dynamics_walk_gives_the_2_0_numbers(fmu_path, fmu3_path, fmi_type):
    signals, data = walk_inputs()
    t = data["time_s"]
    outputs = [v.name for v in read_model_description(fmu_path).modelVariables if v.causality == "output"]
    runs = [
        simulate_fmu(path, start_time=t[0], stop_time=t[-1], output_interval=(t[-1] - t[0]) / (len(t) - 1),
                     start_values={"drive": 3}, input=signals, output=outputs, fmi_type=fmi_type)
        for path in (fmu_path, fmu3_path)
    ]
    assert runs[0]["time"][0] == t[0] and runs[0]["time"][-1] == t[-1]
    assert_same_numbers(*runs, outputs)
    if fmi_type == "ModelExchange":
        # the outputs follow the inputs at each instant: the ankle moment within 0.05 N.m
        # of OpenSim's, the FMI 2.0 figure (test_inverse_dynamics.py). (fmpy's Co-Simulation
        # holds each input over a step, in 2.0 as in 3.0, so its moment lags by a sample.)
        moment = np.interp(t, runs[1]["time"], runs[1]["ankle.moment"])
        assert np.max(np.abs(moment - data["ankle_angle_r_moment_opensimID_Nm"])) <= 0.05


COMPANIONS = {
    # model: (its 2.0 fixture, its inputs: a torque or an angle that swings, rad or N.m)
    "AnkleSegment": ("segment_path", {"ankle.torque": lambda t: 20.0 * np.sin(2.0 * t)}),
    "BalanceController": (
        "controller_path",
        {"angle": lambda t: 0.02 * np.sin(3.0 * t), "omega": lambda t: 0.06 * np.cos(3.0 * t)},
    ),
}


@pytest.mark.parametrize("fmi_type", FMI_TYPES)
@pytest.mark.parametrize("model", COMPANIONS)
def test_the_companion_fmus_give_the_2_0_numbers(request, model, fmi_type):
    """AnkleSegment's and BalanceController's FMI 3.0 archives (target/fmu/3.0/ beside
    the 2.0 ones) validate, and with inputs that move over 2 s give the 2.0 numbers."""
    fixture, inputs = COMPANIONS[model]
    two = pathlib.Path(request.getfixturevalue(fixture))
    three = two.parent / "3.0" / two.name
    assert validate_fmu(str(three)) == []
    assert read_model_description(str(three)).fmiVersion == "3.0"
    t = np.linspace(0.0, 2.0, 401)
    signal = np.array(
        list(zip(t, *(f(t) for f in inputs.values()))),
        dtype=[("time", np.float64)] + [(n, np.float64) for n in inputs],
    )
    outputs = [v.name for v in read_model_description(str(two)).modelVariables if v.causality == "output"]
    runs = [
        simulate_fmu(str(path), fmi_type=fmi_type, stop_time=2.0, output_interval=0.01,
                     input=signal, output=outputs)
        for path in (two, three)
    ]
    assert len(runs[0]) == 201
    assert all(np.ptp(runs[0][name]) > 0 for name in outputs)
    assert_same_numbers(*runs, outputs)
