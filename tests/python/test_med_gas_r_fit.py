"""mtu.geometry = gait2354 against OpenSim itself: the med_gas_r polynomial
(data/opensim-gait2354/gait2354/med_gas_r_polynomial.csv, made by
tools/fit_med_gas_r.py) and the FMU's mtu.length and tendon.leverArm, on a 31 x 31 grid
of ankle and knee angles over the fit's range, against OpenSim 4.6's Muscle.getLength and
-Muscle.computeMomentArm on subject01_simbody.osim. Bounds: 0.5 mm in length, 1 mm in
moment arm (measured: 0.34 mm and 0.13 mm here; 0.35 and 0.14 mm on an 81 x 81 grid).

OpenSim runs in its own venv ($OSIM_VENV, default /tmp/osim-venv, as perf/run.sh), made
here when missing: `pip install opensim==4.6 numpy` takes about 40 s (a 100 MB wheel)."""
import json
import os
import pathlib
import subprocess
import sys

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import ROOT

OSIM_VENV = pathlib.Path(os.environ.get("OSIM_VENV", "/tmp/osim-venv"))
CSV = ROOT / "data" / "opensim-gait2354" / "gait2354" / "med_gas_r_polynomial.csv"
LENGTH_BOUND = 0.5e-3  # m
ARM_BOUND = 1e-3  # m


def opensim_python():
    python = OSIM_VENV / "bin" / "python"
    probe = [str(python), "-c", "import opensim, numpy; assert opensim.__version__ == '4.6'"]
    if not python.is_file() or subprocess.run(probe, capture_output=True).returncode != 0:
        subprocess.run([sys.executable, "-m", "venv", str(OSIM_VENV)], check=True)
        subprocess.run([str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check",
                        "opensim==4.6", "numpy"], check=True)
    return python


def opensim_grid(n=31):
    out = subprocess.run([str(opensim_python()), str(ROOT / "tools" / "fit_med_gas_r.py"),
                          "--sample", str(n)], check=True, capture_output=True, text=True)
    return {k: np.array(v) for k, v in json.loads(out.stdout).items()}


def polynomial(ankle, knee):
    rows = np.loadtxt(CSV, delimiter=",", skiprows=1)
    length = sum(c * ankle ** i * knee ** j for i, j, c in rows)
    arm = sum(c * i * ankle ** (i - 1) * knee ** j for i, j, c in rows if i > 0)
    return length, arm


def fmu_values(fmu_path, ankle, knee):
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu_path),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="gait2354")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setInteger([vr["drive"], vr["mtu.geometry"]], [4, 2])
    fmu.exitInitializationMode()
    out = []
    for a, k in zip(ankle, knee):
        fmu.setReal([vr["ankle.angle"], vr["knee.angle"]], [a, k])
        out.append(fmu.getReal([vr["mtu.length"], vr["tendon.leverArm"], vr["mtu.displacement"]]))
    fmu.terminate()
    fmu.freeInstance()
    return np.array(out).T


def test_the_gait2354_geometry_is_opensims_med_gas_r(fmu_path):
    g = opensim_grid()
    length, arm = polynomial(g["ankle"], g["knee"])
    fmu_length, fmu_arm, x1 = fmu_values(fmu_path, g["ankle"], g["knee"])
    errors = {
        "fit length": np.max(np.abs(length - g["length"])),
        "fit moment arm": np.max(np.abs(arm - g["moment_arm"])),
        "FMU mtu.length": np.max(np.abs(fmu_length - g["length"])),
        "FMU tendon.leverArm": np.max(np.abs(fmu_arm - g["moment_arm"])),
    }
    print("max error against OpenSim, mm:", {k: round(v * 1e3, 3) for k, v in errors.items()})
    assert errors["fit length"] <= LENGTH_BOUND and errors["FMU mtu.length"] <= LENGTH_BOUND
    assert errors["fit moment arm"] <= ARM_BOUND and errors["FMU tendon.leverArm"] <= ARM_BOUND
    # the FMU evaluates the same polynomial; x1 = l - l(0, 0)
    assert np.max(np.abs(fmu_length - length)) <= 1e-12
    assert np.max(np.abs(x1 - (length - polynomial(0.0, 0.0)[0]))) <= 1e-12
