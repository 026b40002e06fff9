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


def test_model_exchange_follows_a_ramped_torque(segment_path):
    """A torque input falling linearly (fmpy interpolates the recording and sets it in
    its root function; the FMU continues it between those instants) against the
    closed form with the particular solution (tau0 + r t)/k - c r/k^2."""
    rate, stop = -2.0, 5.0
    signal = np.array([(0.0, TAU), (stop, TAU + rate * stop)], dtype=[("time", float), ("ankle.torque", float)])
    result = simulate_fmu(
        segment_path,
        fmi_type="ModelExchange",
        solver="CVode",
        relative_tolerance=1e-10,
        stop_time=stop,
        output_interval=1e-2,
        start_values={k: v for k, v in START.items() if k != "ankle.torque"},
        input=signal,
        output=["ankle.angle", "ankle.torque"],
    )
    t = result["time"]
    alpha = C / (2 * J)
    wd = np.sqrt(K / J - alpha**2)
    p1 = rate / K
    p0 = (TAU - C * p1) / K
    a = THETA0 - p0
    b = (OMEGA0 - p1 + alpha * a) / wd
    theta = p0 + p1 * t + np.exp(-alpha * t) * (a * np.cos(wd * t) + b * np.sin(wd * t))
    assert np.allclose(result["ankle.torque"], TAU + rate * t, rtol=0, atol=1e-12)
    error = max_relative_error(result["ankle.angle"], theta)
    print(f"ME CVode, ramped torque: {error:.2e} of range")
    # Measured: 3.4e-5 of range, an error that starts at t = 0 and then decays with
    # the damping: it comes from the torque over the first solver steps (fmpy sets
    # inputs in its root function only, and the layer continues an input from two
    # values set in Continuous-Time Mode), not from the FMU's equations, which
    # follow the same ramp to 1e-13 in Co-Simulation (segment/tests/closed_forms.rs).
    assert error < 1e-4
