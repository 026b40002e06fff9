"""`drive = auto` (the default) through fmpy with its DEFAULT settings: the
inverse-dynamics inputs of OpenSim's subject01 walk, fed without setting the
drive, give the tendon force of drive = inverseDynamics (issue 20: it was
0 N, exit 0), in Co-Simulation and Model Exchange; the inputs of two drives,
or an input the drive set does not use, make simulate_fmu raise (fmi2Error)."""
import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

from conftest import ROOT

CSV = ROOT / "data/opensim-gait2354/gait10dof18musc/right_foot_fmu_inputs.csv"
INVERSE_DYNAMICS = 3


def inputs():
    return read_csv(str(CSV))


def tendon_force(result):
    return np.asarray(result["tendon.force"], dtype=float)


@pytest.mark.parametrize("fmi_type", ["CoSimulation", "ModelExchange"])
def test_the_default_drive_runs_the_inverse_dynamics_it_is_fed(fmu_path, fmi_type):
    stop = float(inputs()["time"][-1])
    auto = simulate_fmu(fmu_path, fmi_type=fmi_type, input=inputs(), stop_time=stop)
    explicit = simulate_fmu(fmu_path, fmi_type=fmi_type, input=inputs(), stop_time=stop,
                            start_values={"drive": INVERSE_DYNAMICS})
    force, reference = tendon_force(auto), tendon_force(explicit)
    span = reference.max() - reference.min()
    print(f"{fmi_type}: peak tendon force {force.max():.1f} N (drive = auto), "
          f"{reference.max():.1f} N (drive = inverseDynamics), max difference "
          f"{np.abs(force - reference).max():.3g} N over a range of {span:.1f} N")
    assert force.max() > 2000.0
    assert np.array_equal(auto["time"], explicit["time"])
    assert np.abs(force - reference).max() <= 1e-12 * span
    strain = np.asarray(auto["tendon.strain"], dtype=float)
    assert strain.max() > 0.0


def test_the_inputs_of_two_drives_make_simulate_fmu_raise(fmu_path):
    signals = inputs()
    mixed = np.zeros(len(signals), dtype=signals.dtype.descr + [("tendon.forceIn", "<f8")])
    for name in signals.dtype.names:
        mixed[name] = signals[name]
    mixed["tendon.forceIn"] = 500.0
    with pytest.raises(Exception):
        simulate_fmu(fmu_path, input=mixed, stop_time=0.1)


def test_an_input_the_set_drive_does_not_use_makes_simulate_fmu_raise(fmu_path):
    # drive = force (1) does not read the ground reaction
    with pytest.raises(Exception):
        simulate_fmu(fmu_path, input=inputs(), stop_time=0.1, start_values={"drive": 1})
