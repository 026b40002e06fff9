"""AnkleSegment.fmu through plain fmpy (its validation, its own masters and solvers,
nothing of ours): fmpy's validate_fmu, and simulate_fmu in Co-Simulation and in
Model Exchange (CVode) against the closed form of the damped oscillator that the
segment is with its centre of mass on the ankle (d = 0):
J theta'' + c theta' + k theta = tau, tau constant."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import max_relative_error

J, C, K, TAU, THETA0, OMEGA0 = 1.2, 0.8, 30.0, 3.0, 0.3, -1.0
START = {
    "segment.mass": 3.0,
    "segment.comDistance": 0.0,
    "segment.inertia": J,
    "joint.stiffness": K,
    "joint.damping": C,
    "ankle.angleStart": THETA0,
    "ankle.omegaStart": OMEGA0,
    "ankle.torque": TAU,
}


def oscillator(t):
    """theta(t), omega(t) of the underdamped oscillator under the constant torque."""
    alpha = C / (2 * J)
    wd = np.sqrt(K / J - alpha**2)
    p0 = TAU / K
    a = THETA0 - p0
    b = (OMEGA0 + alpha * a) / wd
    e = np.exp(-alpha * t)
    theta = p0 + e * (a * np.cos(wd * t) + b * np.sin(wd * t))
    omega = e * ((b * wd - alpha * a) * np.cos(wd * t) - (alpha * b + a * wd) * np.sin(wd * t))
    return theta, omega


def test_fmpy_validates_the_fmu(segment_path):
    assert validate_fmu(segment_path) == []
    md = read_model_description(segment_path)
    assert md.modelName == "AnkleSegment"
    assert md.coSimulation.canInterpolateInputs
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == ["ankle.angle", "ankle.omega"]


@pytest.mark.parametrize("step", [1e-3, 0.05])
def test_co_simulation_follows_the_closed_form(segment_path, step):
    result = simulate_fmu(
        segment_path,
        fmi_type="CoSimulation",
        stop_time=5.0,
        step_size=step,
        output_interval=step,
        start_values=START,
        output=["ankle.angle", "ankle.omega"],
    )
    theta, omega = oscillator(result["time"])
    error = max(
        max_relative_error(result["ankle.angle"], theta),
        max_relative_error(result["ankle.omega"], omega),
    )
    print(f"CS h = {step} s: {error:.2e} of range")
    assert error < 1e-9


def test_model_exchange_follows_the_closed_form(segment_path):
    result = simulate_fmu(
        segment_path,
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=1e-10,
        stop_time=5.0,
        output_interval=1e-2,
        start_values=START,
        output=["ankle.angle", "ankle.omega"],
    )
    theta, omega = oscillator(result["time"])
    error = max(
        max_relative_error(result["ankle.angle"], theta),
        max_relative_error(result["ankle.omega"], omega),
    )
    print(f"ME CVode rtol 1e-10: {error:.2e} of range")
    # (CVode's own global error at rtol 1e-10: 5e-9 here)
    assert error < 1e-8
