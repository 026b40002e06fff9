"""The joint drive (drive = joint, mtu.geometry = momentArm and gait2354) through
plain fmpy: Model Exchange with fmpy's CVode against the same FMU in Co-Simulation, the ankle
angle a sine that lets the tendon go slack and taut, the knee moving too (the
momentArm geometry ignores it); and the outputs the joint drive adds, as their
descriptions say."""
import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

from conftest import max_relative_error
from test_model_exchange import on_grid

ANGLES = ["ankle.angle", "knee.angle"]
OUTPUTS = ["tendon.force", "muscle.elongation", "tendon.ankleMoment", "mtu.length",
           "tendon.leverArm"]
R = 0.045  # m, not the default 0.05


def angles(stop=2.0, rate=10_000.0, knee=True):
    """ankle.angle = 0.3 sin(2 pi t) - 0.1 rad (x1 = r times it: the tendon goes slack
    and taut twice a cycle), knee.angle = -0.5 + 0.2 t rad (`knee`: the FMU refuses it
    with mtu.geometry = momentArm, which does not read it), sampled at `rate`."""
    t = np.linspace(0.0, stop, int(stop * rate) + 1)
    names = ANGLES if knee else ANGLES[:1]
    signals = np.zeros(len(t), dtype=[("time", np.float64)] + [(n, np.float64) for n in names])
    signals["time"] = t
    signals["ankle.angle"] = 0.3 * np.sin(2 * np.pi * t) - 0.1
    if knee:
        signals["knee.angle"] = -0.5 + 0.2 * t
    return signals


def cs_with_forward_slopes(fmu_path, signals, integers, reals):
    """At every sample the angles' values and their slopes to the next sample, then one step."""
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu_path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="cs")
    t = signals["time"]
    names = [n for n in signals.dtype.names if n != "time"]
    u = np.stack([signals[n] for n in names], axis=1)
    in_vrs = [vr[n] for n in names]
    fmu.instantiate()
    fmu.setupExperiment(startTime=t[0])
    fmu.enterInitializationMode()
    for name, value in integers.items():
        fmu.setInteger([vr[name]], [value])
    for name, value in reals.items():
        fmu.setReal([vr[name]], [value])
    fmu.setReal(in_vrs, list(u[0]))
    fmu.exitInitializationMode()
    out_vrs = [vr[n] for n in OUTPUTS]
    rows = [fmu.getReal(out_vrs)]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        fmu.setReal(in_vrs, list(u[k]))
        fmu.setRealInputDerivatives(in_vrs, [1] * len(names), list((u[k + 1] - u[k]) / h))
        fmu.doStep(t[k], h)
        rows.append(fmu.getReal(out_vrs))
    fmu.terminate()
    fmu.freeInstance()
    return dict(zip(OUTPUTS, np.array(rows).T))


@pytest.mark.parametrize("alpha", [1, 3])
def test_joint_drive_cvode_agrees_with_co_simulation(fmu_path, alpha):
    signals = angles(knee=False)
    integers = {"drive": 4, "tendon.alpha": alpha}
    r, cs = both_interfaces(fmu_path, signals, integers, {"tendon.momentArm": R})
    # the joint drive's outputs: r in use, -r F_AT, the rest lengths' sum plus r theta
    assert np.all(r["tendon.leverArm"] == R)
    assert np.array_equal(r["tendon.ankleMoment"], -R * r["tendon.force"])
    rest = 0.25 + 0.1717  # muscle.restLength + tendon.restLength, the defaults
    ankle = np.interp(r["time"], signals["time"], signals["ankle.angle"])
    assert np.max(np.abs(r["mtu.length"] - (rest + R * ankle))) <= 1e-12


def test_gait2354_cvode_agrees_with_co_simulation(fmu_path):
    """mtu.geometry = gait2354, the knee moving too: CS ramps x1 along its tangent, whose
    error at 10 kHz is far below the bound."""
    signals = angles()
    # knee.angle from -0.5 rad: the unit is slack at times and taut at others
    r, _ = both_interfaces(fmu_path, signals, {"drive": 4, "mtu.geometry": 2, "tendon.alpha": 3}, {})
    assert np.array_equal(r["tendon.ankleMoment"], -r["tendon.leverArm"] * r["tendon.force"])
    assert np.ptp(r["tendon.leverArm"]) > 5e-3  # r = dl/d(ankle) varies with the pose


def both_interfaces(fmu_path, signals, integers, reals):
    """CVode (ME) and CS with forward slopes on the same angles; asserts they agree
    within 1e-6 of each output's range and returns both."""
    r = simulate_fmu(fmu_path, fmi_type="ModelExchange", relative_tolerance=1e-11, stop_time=2.0,
                     output_interval=1e-3, input=signals, start_values={**integers, **reals},
                     output=OUTPUTS)
    r = on_grid(r, 0.0, 1e-3)
    cs = cs_with_forward_slopes(fmu_path, signals, integers, reals)
    samples = slice(None, None, 10)  # the 1 kHz output times among the 10 kHz samples
    assert len(r) == 2001
    # the tendon went slack and taut: the event indicator was crossed
    assert np.min(r["tendon.force"]) == 0.0 and np.max(r["tendon.force"]) > 100.0
    errors = {n: max_relative_error(r[n], cs[n][samples]) for n in OUTPUTS[:4]}
    print(f"{integers}: CVode vs CS, max error of the range: {errors}")
    for name, e in errors.items():
        assert e <= 1e-6, (name, e)
    return r, cs
