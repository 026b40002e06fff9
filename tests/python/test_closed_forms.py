"""The FMU through fmpy against the closed-form responses of docs/model.md section 4.

Every test runs with communication steps of 1e-4 s and 0.05 s and asserts a
maximum error of 1e-9 relative to the signal's range."""
import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from conftest import max_relative_error, thesis_presets

TOLERANCE = 1e-9
STEPS = [1e-4, 0.05]
DELTA_REF = 1e-3  # m: the tendon law's reference elongation

PRESETS = thesis_presets()
# custom (the FMU's defaults) and three thesis fits with very different time constants
CASES = [dict(item=1, name="custom", b=13500.0, k2=90000.0, k1=188000.0, rest=0.1717)] + [
    PRESETS[i] for i in (0, 7, 17)
]


# Each closed-form test's simulation: its start values, outputs and stop time
# (test_fmi3_fmus.py runs the same ones through the FMI 3.0 FMU).
F0 = 250.0  # N: the isometric step's active force
F_AT, F_CE = 800.0, 300.0  # N: the force-driven test's constant inputs
X1_HELD, F_CE_HELD = 0.004, 50.0  # m, N: the non-linear length drive's held stretch


def isometric_step(case):
    return {"drive": 2, "preset": case["item"], "muscle.activeForce": F0}, ["tendon.force"], 1.0


def passive_creep(case):
    start = {"drive": 1, "preset": case["item"], "tendon.forceIn": 1.0}
    return start, ["mtu.displacement", "tendon.strain"], 1.0


def force_driven(case, alpha):
    start = {"drive": 1, "preset": case["item"], "tendon.alpha": alpha, "tendon.forceIn": F_AT,
             "muscle.activeForce": F_CE}
    return start, ["muscle.elongation", "mtu.displacement", "tendon.elongation"], 1.0


def length_driven(alpha):
    start = {"drive": 2, "tendon.alpha": alpha, "mtu.lengthChange": X1_HELD, "muscle.activeForce": F_CE_HELD}
    return start, ["tendon.force", "muscle.elongation"], 2.0


def activation_step():
    # (F_CE from the activation: with activeForce the FMU refuses the excitation it would not use)
    return {"muscle.activeForceSource": 2, "muscle.excitation": 1.0}, ["muscle.activation"], 0.2


def excitation_step(case):
    start = {"drive": 2, "preset": case["item"], "muscle.activeForceSource": 2, "muscle.excitation": 1.0}
    return start, ["tendon.force"], 1.0


def simulations():
    """Every simulation of the closed-form tests, by test id (without the step)."""
    runs = {}
    for case in CASES:
        runs[f"isometric-{case['name']}"] = isometric_step(case)
        runs[f"creep-{case['name']}"] = passive_creep(case)
        runs[f"excitation-{case['name']}"] = excitation_step(case)
    for case in CASES[:3]:
        for alpha in (1, 2, 3):
            runs[f"force-{case['name']}-alpha{alpha}"] = force_driven(case, alpha)
    for alpha in (2, 3):
        runs[f"length-alpha{alpha}"] = length_driven(alpha)
    runs["activation"] = activation_step()
    return runs


def simulate(fmu_path, h, start_values, outputs, stop=1.0, **kwargs):
    return simulate_fmu(
        fmu_path,
        stop_time=stop,
        output_interval=h,
        start_values=start_values,
        output=outputs,
        **kwargs,
    )


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize("case", CASES, ids=lambda c: c["name"])
def test_isometric_step_eqn_4_22(fmu_path, case, h):
    """x1 = 0, F_CE = F0 from t = 0: F_AT = F0 k1/(k1+k2) (1 - exp(-(k1+k2) t/b))."""
    f0 = F0
    r = simulate(fmu_path, h, *isometric_step(case))
    b, k1, k2 = case["b"], case["k1"], case["k2"]
    t = r["time"]
    expected = f0 * k1 / (k1 + k2) * (1 - np.exp(-(k1 + k2) * t / b))
    assert max_relative_error(r["tendon.force"], expected) <= TOLERANCE


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize("case", CASES, ids=lambda c: c["name"])
def test_passive_creep_eqn_4_29(fmu_path, case, h):
    """F_CE = 0, unit step F_AT = 1 N: x1 = (k1 + k2 - k1 exp(-k2 t/b))/(k1 k2)."""
    r = simulate(fmu_path, h, *passive_creep(case))
    b, k1, k2 = case["b"], case["k1"], case["k2"]
    t = r["time"]
    expected = (k1 + k2 - k1 * np.exp(-k2 * t / b)) / (k1 * k2)
    assert max_relative_error(r["mtu.displacement"], expected) <= TOLERANCE
    # the tendon takes 1/k1 at once and keeps it: strain = (1/k1)/l_AT0
    np.testing.assert_allclose(r["tendon.strain"], 1.0 / k1 / case["rest"], rtol=1e-12)


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize("alpha", [1, 2, 3])
@pytest.mark.parametrize("case", CASES[:3], ids=lambda c: c["name"])
def test_force_driven_any_alpha_eqns_5_2_to_5_5(fmu_path, case, alpha, h):
    """Constant F_AT and F_CE: x2 = (F_AT - F_CE)(1 - exp(-k2 t/b))/k2, x1 = x2 + dref (F_AT/(k1 dref))^(1/alpha)."""
    f_at, f_ce = F_AT, F_CE
    r = simulate(fmu_path, h, *force_driven(case, alpha))
    b, k1, k2 = case["b"], case["k1"], case["k2"]
    t = r["time"]
    x2 = (f_at - f_ce) * (1 - np.exp(-k2 * t / b)) / k2
    delta = DELTA_REF * (f_at / (k1 * DELTA_REF)) ** (1.0 / alpha)
    assert max_relative_error(r["muscle.elongation"], x2) <= TOLERANCE
    assert max_relative_error(r["mtu.displacement"], x2 + delta) <= TOLERANCE
    np.testing.assert_allclose(r["tendon.elongation"], delta, rtol=1e-12)


@pytest.mark.parametrize("alpha", [2, 3])
def test_length_driven_nonlinear_does_not_depend_on_the_step(fmu_path, alpha):
    """Non-linear length drive (adaptive integrator): a held stretch reaches the
    same values at common communication points with h = 1e-4 s and 0.05 s, and
    settles at the static balance k1 dref ((x1 - x2)/dref)^alpha = k2 x2 + F_CE."""
    x1, f_ce = X1_HELD, F_CE_HELD
    fine = simulate(fmu_path, 1e-4, *length_driven(alpha))
    coarse = simulate(fmu_path, 0.05, *length_driven(alpha))
    common = np.isin(np.round(fine["time"], 9), np.round(coarse["time"], 9))
    assert common.sum() == len(coarse)
    assert max_relative_error(fine["tendon.force"][common], coarse["tendon.force"]) <= TOLERANCE
    assert max_relative_error(fine["muscle.elongation"][common], coarse["muscle.elongation"]) <= TOLERANCE
    # static balance at the end (time constant b/(k2 + dF/ddelta) is well under 0.2 s)
    k1, k2 = 188000.0, 90000.0
    x2 = coarse["muscle.elongation"][-1]
    tendon = k1 * DELTA_REF * ((x1 - x2) / DELTA_REF) ** alpha
    assert abs(tendon - (k2 * x2 + f_ce)) <= 1e-6 * tendon


def step_with_ramp(fmu_path, h, stop, rate):
    """Drive the FMU with fmpy's FMU2Slave, handing tendon.forceIn = rate*t and its
    derivative at every communication point, as a master with first-order
    input interpolation does. (fmpy 0.3.32's simulate_fmu(set_input_derivatives=True)
    sizes its derivative buffer for exactly 9 inputs, so it cannot drive this FMU.)"""
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzipped = extract(fmu_path)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="ramp")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["drive"]], [1])
    fmu.exitInitializationMode()
    times, x2 = [0.0], [fmu.getReal([vr["muscle.elongation"]])[0]]
    n = int(round(stop / h))
    for i in range(n):
        t = i * h
        fmu.setReal([vr["tendon.forceIn"]], [rate * t])
        fmu.setRealInputDerivatives([vr["tendon.forceIn"]], [1], [rate])
        fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        times.append((i + 1) * h)
        x2.append(fmu.getReal([vr["muscle.elongation"]])[0])
    force_at_end = fmu.getReal([vr["tendon.force"]])[0]
    fmu.terminate()
    fmu.freeInstance()
    return np.array(times), np.array(x2), force_at_end


@pytest.mark.parametrize("h", STEPS)
def test_ramped_input_with_input_derivatives_is_exact(fmu_path, h):
    """F_AT(t) = c t with first-order input derivatives: the exact solution of
    b x2' = c t - k2 x2 is x2 = (c/k2)(t - (b/k2)(1 - exp(-k2 t/b))), and the
    outputs after the last step belong to its end time."""
    c, b, k2, stop = 2000.0, 13500.0, 90000.0, 1.0
    t, x2, force = step_with_ramp(fmu_path, h, stop, c)
    expected = (c / k2) * (t - (b / k2) * (1 - np.exp(-k2 * t / b)))
    assert max_relative_error(x2, expected) <= TOLERANCE
    assert abs(force - c * stop) <= 1e-9 * c * stop


# ---- activation (docs/model.md section 3: F_CE = a F_max, da/dt = (u - a)/tau) ----------

# muscle.maxForce's default: gasmed_r + gaslat_r max_isometric_force of the Rajagopal model
F_MAX = 3115.5147540983598 + 1575.0590163934401
TAU_ACT, TAU_DEACT = 0.010, 0.040


@pytest.mark.parametrize("h", STEPS)
def test_activation_step_up(fmu_path, h):
    """u = 1 from t = 0, a(0) = 0: a = 1 - exp(-t/tau_act)."""
    r = simulate(fmu_path, h, *activation_step())
    assert max_relative_error(r["muscle.activation"], 1 - np.exp(-r["time"] / TAU_ACT)) <= TOLERANCE


@pytest.mark.parametrize("h", STEPS)
@pytest.mark.parametrize("case", CASES, ids=lambda c: c["name"])
def test_isometric_force_response_to_an_excitation_step(fmu_path, case, h):
    """x1 = 0, u = 1 from t = 0, F_CE = F_max a (derivation in achilles/tests/closed_forms.rs):
    F_AT = F_max k1/(k1+k2) (1 - (lam exp(-mu t) - mu exp(-lam t))/(lam - mu)),
    lam = (k1+k2)/b, mu = 1/tau_act."""
    r = simulate(fmu_path, h, *excitation_step(case))
    b, k1, k2 = case["b"], case["k1"], case["k2"]
    lam, mu, t = (k1 + k2) / b, 1 / TAU_ACT, r["time"]
    expected = F_MAX * k1 / (k1 + k2) * (1 - (lam * np.exp(-mu * t) - mu * np.exp(-lam * t)) / (lam - mu))
    assert max_relative_error(r["tendon.force"], expected) <= TOLERANCE
