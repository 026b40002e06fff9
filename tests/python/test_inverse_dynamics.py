"""The inverse-dynamics drive through fmpy (an importer we did not write) on
OpenSim's subject01 walk: criterion 1 of the inverse-dynamics work (max error
<= 0.05 N.m against OpenSim's ankle moment), and the same outputs as the
Rust harness's `harness run` to 1e-9."""
import csv
import subprocess

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import ROOT

TSV = ROOT / "data/opensim-gait2354/gait10dof18musc/derived_right_foot_planar_inputs_and_reference.tsv"
MAPPING = {
    "grf.x": "grf_r_fx_N", "grf.y": "grf_r_fy_N", "cop.x": "cop_r_x_m", "cop.y": "cop_r_y_m",
    "grf.torque": "grf_r_torque_z_Nm", "ankle.x": "ankle_r_x_m", "ankle.y": "ankle_r_y_m",
    "foot.angle": "foot_r_angle_rad", "foot.omega": "foot_r_omega_radps", "foot.alpha": "foot_r_alpha_radps2",
    "foot.com.ax": "foot_r_com_ax_mps2", "foot.com.ay": "foot_r_com_ay_mps2",
}


def read_table(path, delimiter):
    with open(path) as f:
        rows = list(csv.DictReader(f, delimiter=delimiter))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def play_with_fmpy(fmu_path):
    """Sample-by-sample playback with first-order input derivatives through
    fmpy's FMU2Slave (fmpy 0.3.32's simulate_fmu(set_input_derivatives=True)
    cannot be used: it sizes its derivative buffer for exactly 9 inputs)."""
    data = read_table(TSV, "\t")
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu_path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fmpy")
    t = data["time_s"]
    inputs = list(MAPPING)
    in_vrs = [vr[n] for n in inputs]
    out_vrs = [vr[n] for n in outputs]
    at = lambda k: [float(data[MAPPING[n]][k]) for n in inputs]
    fmu.instantiate()
    fmu.setupExperiment(startTime=t[0])
    fmu.enterInitializationMode()
    fmu.setInteger([vr["drive"]], [3])
    fmu.setReal(in_vrs, at(0))
    fmu.exitInitializationMode()
    result = [fmu.getReal(out_vrs)]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        fmu.setReal(in_vrs, at(k))
        fmu.setRealInputDerivatives(in_vrs, [1] * len(in_vrs),
                                    [(data[MAPPING[n]][k + 1] - data[MAPPING[n]][k]) / h for n in inputs])
        fmu.doStep(currentCommunicationPoint=t[k], communicationStepSize=h)
        result.append(fmu.getReal(out_vrs))
    fmu.terminate()
    fmu.freeInstance()
    return t, dict(zip(outputs, np.array(result).T)), data


def test_fmpy_reproduces_opensim_within_0_05_nm(fmu_path):
    t, out, data = play_with_fmpy(fmu_path)
    error = out["ankle.moment"] - data["ankle_angle_r_moment_opensimID_Nm"]
    assert len(t) == 151
    assert np.max(np.abs(error)) <= 0.05


def test_fmpy_and_the_harness_agree_to_1e_9(fmu_path, tmp_path):
    harness = ROOT / "target" / "release" / "harness"
    if not harness.is_file():
        pytest.fail(f"{harness} is missing: build it with `cargo build --release -p harness`")
    subprocess.run([str(harness), "run", "--fmu", fmu_path, "--out", str(tmp_path)],
                   check=True, capture_output=True, text=True)
    ours = read_table(tmp_path / "results.csv", ",")
    t, out, _ = play_with_fmpy(fmu_path)
    np.testing.assert_allclose(ours["time"], t, rtol=0, atol=1e-12)
    for name, values in out.items():
        scale = max(np.ptp(values), np.max(np.abs(values)), 1e-300)
        assert np.max(np.abs(ours[name] - values)) <= 1e-9 * scale, name
