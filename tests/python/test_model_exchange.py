"""Model Exchange through plain fmpy (its own loop and solvers, nothing of ours):
the inverse dynamics of OpenSim's subject01 walk against OpenSim's moment, with
CVode and with Euler; the closed forms of docs/model.md section 4 with CVode at
rtol 1e-10; and the non-linear length drive (alpha = 3, the tendon going slack
and taut) against the same FMU in Co-Simulation."""
import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from conftest import max_relative_error, thesis_presets
from test_inverse_dynamics import MAPPING, TSV, read_table

REFERENCE = "ankle_angle_r_moment_opensimID_Nm"


def recording():
    """The right-foot trial as fmpy takes an input: a structured array, time first."""
    data = read_table(TSV, "\t")
    names = ["time"] + list(MAPPING)
    columns = [data["time_s"]] + [data[MAPPING[n]] for n in MAPPING]
    signals = np.zeros(len(columns[0]), dtype=[(n, np.float64) for n in names])
    for name, column in zip(names, columns):
        signals[name] = column
    return signals, data


def simulate_walk(fmu_path, solver, start_values):
    signals, data = recording()
    t = signals["time"]
    # fmpy's Euler steps 1 ms by default for this length of trial, which 1/60 s is
    # no multiple of ("output_interval must be a multiple of step_size"): give one
    euler = {"step_size": 1 / 240} if solver == "Euler" else {}
    result = simulate_fmu(
        fmu_path,
        fmi_type="ModelExchange",
        solver=solver,
        **euler,
        start_time=t[0],
        stop_time=t[-1],
        input=signals,
        output_interval=1 / 60,
        start_values=start_values,
        output=["ankle.moment", "tendon.force", "tendon.leverArm"],
    )
    result = on_grid(result, t[0], 1 / 60)
    # the reference at fmpy's output times (the recording's are rounded to 1 us)
    reference = np.interp(result["time"], t, data[REFERENCE])
    return result, reference


def on_grid(result, start, interval):
    """The rows at the output interval: fmpy also records the instant of every state
    event (here the tendon going slack or taut), before and after it."""
    k = (result["time"] - start) / interval
    regular = np.isclose(k, np.round(k), rtol=0, atol=1e-3)
    # of a duplicated instant, the row after it (what fmpy records last)
    last = np.append(np.diff(result["time"]) != 0, True)
    return result[regular & last]


@pytest.mark.parametrize("solver", ["CVode", "Euler"])
def test_explicit_foot_within_0_005_nm_of_opensim_at_every_sample(fmu_path, solver):
    result, reference = simulate_walk(fmu_path, solver, {"drive": 3})
    assert len(result) == 151
    error = result["ankle.moment"] - reference
    assert np.max(np.abs(error)) <= 0.005, np.max(np.abs(error))
    # the tendon carries the plantarflexion moment: F_AT = max(0, -M/r)
    expected = np.maximum(0.0, -result["ankle.moment"] / result["tendon.leverArm"])
    np.testing.assert_allclose(result["tendon.force"], expected, rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("solver", ["CVode", "Euler"])
def test_winter_foot_rms_within_0_5_nm(fmu_path, solver):
    result, reference = simulate_walk(fmu_path, solver, {"drive": 3, "anthropometry": 2})
    rms = float(np.sqrt(np.mean((result["ankle.moment"] - reference) ** 2)))
    assert rms <= 0.5, rms


def me(fmu_path, start_values, outputs, stop=1.0, **kwargs):
    return simulate_fmu(
        fmu_path,
        fmi_type="ModelExchange",
        relative_tolerance=1e-10,
        stop_time=stop,
        output_interval=1e-3,
        start_values=start_values,
        output=outputs,
        **kwargs,
    )


# (item, b, k1, k2) of the FMU's defaults (custom) and of V4_left_plantarflexion,
# whose time constant b/(k1 + k2) = 5.3 ms is the fastest of the thesis fits
V4 = next(p for p in thesis_presets() if p["name"] == "V4_left_plantarflexion")
CASES = [(1, 13500.0, 188000.0, 90000.0), (V4["item"], V4["b"], V4["k1"], V4["k2"])]
TOLERANCE = 1e-6


@pytest.mark.parametrize("case", CASES, ids=["custom", "V4_left_plantarflexion"])
def test_isometric_step_eqn_4_22(fmu_path, case):
    item, b, k1, k2 = case
    f0 = 250.0
    r = me(fmu_path, {"drive": 2, "preset": item, "muscle.activeForce": f0}, ["tendon.force"])
    expected = f0 * k1 / (k1 + k2) * (1 - np.exp(-(k1 + k2) * r["time"] / b))
    assert max_relative_error(r["tendon.force"], expected) <= TOLERANCE


@pytest.mark.parametrize("case", CASES, ids=["custom", "V4_left_plantarflexion"])
def test_passive_creep_eqn_4_29(fmu_path, case):
    item, b, k1, k2 = case
    r = me(fmu_path, {"drive": 1, "preset": item, "tendon.forceIn": 1.0}, ["mtu.displacement"])
    expected = (k1 + k2 - k1 * np.exp(-k2 * r["time"] / b)) / (k1 * k2)
    assert max_relative_error(r["mtu.displacement"], expected) <= TOLERANCE


@pytest.mark.parametrize("alpha", [1, 2, 3])
def test_force_driven_any_alpha_eqns_5_2_to_5_5(fmu_path, alpha):
    item, b, k1, k2 = CASES[0]
    f_at, f_ce = 800.0, 300.0
    r = me(
        fmu_path,
        {"drive": 1, "preset": item, "tendon.alpha": alpha, "tendon.forceIn": f_at, "muscle.activeForce": f_ce},
        ["muscle.elongation", "mtu.displacement"],
    )
    x2 = (f_at - f_ce) * (1 - np.exp(-k2 * r["time"] / b)) / k2
    delta = 1e-3 * (f_at / (k1 * 1e-3)) ** (1.0 / alpha)
    assert max_relative_error(r["muscle.elongation"], x2) <= TOLERANCE
    assert max_relative_error(r["mtu.displacement"], x2 + delta) <= TOLERANCE


def sine_input(stop=2.0, rate=10_000.0):
    """mtu.lengthChange = 3 mm sin(2 pi t) - 1 mm, sampled at `rate`: the tendon goes
    slack and taut twice a cycle."""
    t = np.linspace(0.0, stop, int(stop * rate) + 1)
    signals = np.zeros(len(t), dtype=[("time", np.float64), ("mtu.lengthChange", np.float64)])
    signals["time"] = t
    signals["mtu.lengthChange"] = 3e-3 * np.sin(2 * np.pi * t) - 1e-3
    return signals


def cs_with_forward_slopes(fmu_path, signals, start_values, outputs):
    """The CS loop that gives each sample its own outputs: at every sample the input's
    value and its slope to the next sample, then one step."""
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu_path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="cs")
    t, u = signals["time"], signals["mtu.lengthChange"]
    fmu.instantiate()
    fmu.setupExperiment(startTime=t[0])
    fmu.enterInitializationMode()
    for name, value in start_values.items():
        fmu.setInteger([vr[name]], [value])
    fmu.setReal([vr["mtu.lengthChange"]], [u[0]])
    fmu.exitInitializationMode()
    out_vrs = [vr[n] for n in outputs]
    rows = [fmu.getReal(out_vrs)]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        fmu.setReal([vr["mtu.lengthChange"]], [u[k]])
        fmu.setRealInputDerivatives([vr["mtu.lengthChange"]], [1], [(u[k + 1] - u[k]) / h])
        fmu.doStep(t[k], h)
        rows.append(fmu.getReal(out_vrs))
    fmu.terminate()
    fmu.freeInstance()
    return dict(zip(outputs, np.array(rows).T))


def test_length_drive_alpha_3_agrees_with_co_simulation(fmu_path):
    """fmpy's CVode sets the inputs only in its root function; the FMU continues them
    between (docs/fmu.md, "From fmpy"). Sampled at 10 kHz, the linear
    interpolation of the sine is smooth enough for 1e-6; at 1 kHz its corners limit
    fmpy's CVode to about 2e-6."""
    signals = sine_input()
    outputs = ["tendon.force", "muscle.elongation"]
    start = {"drive": 2, "tendon.alpha": 3}
    r = simulate_fmu(fmu_path, fmi_type="ModelExchange", relative_tolerance=1e-11, stop_time=2.0,
                     output_interval=1e-3, input=signals, start_values=start, output=outputs)
    r = on_grid(r, 0.0, 1e-3)
    cs = cs_with_forward_slopes(fmu_path, signals, start, outputs)
    samples = slice(None, None, 10)  # the 1 kHz output times among the 10 kHz samples
    assert len(r) == 2001
    # the tendon went slack and taut: the event indicator was crossed
    assert np.min(r["tendon.force"]) == 0.0 and np.max(r["tendon.force"]) > 100.0
    for name in outputs:
        assert max_relative_error(r[name], cs[name][samples]) <= 1e-6, name


@pytest.mark.parametrize("case", CASES, ids=["custom", "V4_left_plantarflexion"])
def test_isometric_force_response_to_an_excitation_step(fmu_path, case):
    """The activation as the second state under CVode: x1 = 0, u = 1 from t = 0,
    F_CE = F_max a, a = 1 - exp(-t/tau_act) (derivation in achilles/tests/closed_forms.rs)."""
    item, b, k1, k2 = case
    f_max = 3115.5147540983598 + 1575.0590163934401
    start = {"drive": 2, "preset": item, "muscle.activeForceSource": 2, "muscle.excitation": 1.0}
    r = me(fmu_path, start, ["tendon.force", "muscle.activation"], stop=0.5)
    t = r["time"]
    assert max_relative_error(r["muscle.activation"], 1 - np.exp(-t / 0.010)) <= TOLERANCE
    lam, mu = (k1 + k2) / b, 1 / 0.010
    expected = f_max * k1 / (k1 + k2) * (1 - (lam * np.exp(-mu * t) - mu * np.exp(-lam * t)) / (lam - mu))
    assert max_relative_error(r["tendon.force"], expected) <= TOLERANCE


def staircase(name, steps, width, others):
    """fmpy's input with a step to each of `steps` every `width` s (two rows with the
    same time make a step), from 0, held one more width; `others` held at 0."""
    rows = [(0.0, 0.0)]
    for k, value in enumerate(steps):
        t = width * (k + 1)
        rows += [(t, rows[-1][1]), (t, value)]
    rows.append((width * (len(steps) + 1), steps[-1]))
    signals = np.zeros(len(rows), dtype=[("time", np.float64), (name, np.float64)] + [(o, np.float64) for o in others])
    signals["time"] = [r[0] for r in rows]
    signals[name] = [r[1] for r in rows]
    return signals


def me_default_cvode_warnings(fmu_path, signals, start_values, outputs):
    """fmpy's Model Exchange with its default CVode, and the warnings the FMU logged."""
    warnings = []

    def logger(component, instance, status, category, message):
        if status == 1:  # fmi2Warning
            warnings.append(message.decode())

    r = simulate_fmu(fmu_path, fmi_type="ModelExchange", stop_time=signals["time"][-1], input=signals,
                     output_interval=1e-3, start_values=start_values, output=outputs,
                     logger=logger, debug_logging=True)
    return r, warnings


def test_an_excitation_step_as_fmpy_gives_it_is_a_jump_not_a_slope(fmu_path):
    """After the input event fmpy sets 0 at 0.2 s and 0.8 at 0.2 s + 8.6e-11 s; the
    line through them was evaluated as u = 8 ("muscle.excitation = 8.0000007 is
    outside [0, 1]") and the force missed its closed form by 0.51 N. Now no warning,
    and the force is the closed form shifted to 0.2 s, scaled by 0.8, within 1e-4 of
    its plateau (measured 0.12 N of 2538 N: CVode's default rtol 1e-5; 1.5e-6 N at
    rtol 1e-10)."""
    item, b, k1, k2 = CASES[0]
    f_max = 3115.5147540983598 + 1575.0590163934401
    signals = staircase("muscle.excitation", [0.8], 0.2, ["mtu.lengthChange"])
    signals = signals[signals["time"] <= 0.5]
    signals["time"][-1] = 0.5
    start = {"drive": 2, "preset": item, "muscle.activeForceSource": 2}
    r, warnings = me_default_cvode_warnings(fmu_path, signals, start, ["tendon.force"])
    assert warnings == []
    s = np.maximum(r["time"] - 0.2, 0.0)
    lam, mu = (k1 + k2) / b, 1 / 0.010
    plateau = 0.8 * f_max * k1 / (k1 + k2)
    expected = plateau * (1 - (lam * np.exp(-mu * s) - mu * np.exp(-lam * s)) / (lam - mu))
    assert r["time"][-1] == pytest.approx(0.5) and np.max(r["tendon.force"]) > 0.99 * plateau
    assert np.max(np.abs(r["tendon.force"] - expected)) <= 1e-4 * plateau


def test_a_staircase_of_ankle_angles_warns_only_of_the_angle_set_outside(fmu_path):
    """Steps of 0.1 rad up to 0.4 rad, inside gait2354's fitted [-0.6, 0.45] rad, then
    one to 0.6 rad: the warning (once per instance) names 0.6, the value set, not the
    1.0000000522 rad the line through a step's two values reached at 0.2 s."""
    signals = staircase("ankle.angle", [0.1, 0.2, 0.3, 0.4, 0.6], 0.1, ["knee.angle", "muscle.activeForce"])
    start = {"drive": 4, "mtu.geometry": 2, "muscle.activeForceSource": 1}
    r, warnings = me_default_cvode_warnings(fmu_path, signals, start, ["mtu.displacement"])
    assert len(warnings) == 1, warnings
    assert warnings[0].startswith("fmi2SetReal: ankle.angle = 0.6 rad is outside [-0.6, 0.45] rad"), warnings
    assert r["time"][-1] == pytest.approx(0.6)
