"""fmpy stepping the packaged Achilles FMU through the harness's default trial.

    python perf/fmpy_trial.py [--fmu target/fmu/Achilles.fmu] [--repeats N]

The same FMU, settings and inputs as `harness run` with no arguments (OpenSim subject01's
walk, right foot, drive = inverseDynamics with the OpenSim model's foot), at the ID's
60 Hz (151 samples) and resampled linearly to 600 Hz like `Inputs::load(.., Some(1/600))`.

Two loops, each best of N, in ms per trial:
- `fmpy.simulate_fmu`, the way fmpy users run an FMU: the FMU extracted and its model
  description read once beforehand (not timed), so the time is fmpy's instantiation,
  start values, its input interpolation, the step loop and its recorder, with every
  output at every sample. No input derivatives: fmpy 0.3.32's `set_input_derivatives`
  buffer is sized for exactly 9 inputs and this FMU has 12.
- `FMU2Slave` calls (a new FMU2Slave per trial, as simulate_fmu does: fmpy unloads the
  library in freeInstance), the harness's own sequence through fmpy's low-level API: set the
  12 inputs and their slopes to the next sample, `doStep`, get the 14 outputs (what
  tests/python/test_inverse_dynamics.py does).

With PERF_RESULTS=FILE the figures are appended to FILE as JSON lines.
"""
import argparse
import contextlib
import csv
import json
import os
import sys
import time
import tomllib
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parent.parent
TRIAL = ROOT / "data/opensim-gait2354/gait10dof18musc"


def record(key, label, value, unit):
    print(f"{label:<66} {value:>10.2f} {unit}")
    path = os.environ.get("PERF_RESULTS")
    if path:
        with open(path, "a") as f:
            f.write(json.dumps({"key": key, "label": label, "value": value, "unit": unit,
                                "target": None}) + "\n")


def default_fmu():
    if os.environ.get("ACHILLES_FMU"):
        return Path(os.environ["ACHILLES_FMU"])
    target = os.environ.get("CARGO_TARGET_DIR")
    if target and (Path(target) / "fmu/Achilles.fmu").exists():
        return Path(target) / "fmu/Achilles.fmu"
    return ROOT / "target/fmu/Achilles.fmu"


def trial(rate):
    """(time, {input name: values}, start values) of the default trial at `rate` Hz."""
    with open(TRIAL / "derived_right_foot_planar_inputs_and_reference.tsv") as f:
        rows = list(csv.DictReader(f, delimiter="\t"))
    data = {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}
    mapping = tomllib.loads((TRIAL / "achilles_mapping.toml").read_text())["columns"]
    t = data["time_s"]
    inputs = {name: data[column] for name, column in mapping.items()}
    if rate == 600:
        step = 1.0 / 600.0
        n = int(np.floor((t[-1] - t[0]) / step * (1 + 1e-12))) + 1
        grid = t[0] + step * np.arange(n)
        inputs = {name: np.interp(grid, t, v) for name, v in inputs.items()}
        t = grid
    foot = json.loads((TRIAL / "derived_right_foot_parameters.json").read_text())
    com = foot["foot_com_in_calcn_r_frame_m"]
    ankle = foot["ankle_centre_in_calcn_r_frame_m"]
    start = {
        "drive": 3,  # inverseDynamics
        "anthropometry": 1,  # explicit
        "foot.mass": foot["foot_mass_kg"],
        "foot.inertia": foot["foot_Izz_about_com_kgm2"],
        "foot.com.x": com[0] - ankle[0],
        "foot.com.y": com[1] - ankle[1],
        "body.mass": foot["body_mass_kg"],
    }
    return t, inputs, start


def best(repeats, run):
    run()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        run()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmu", type=Path, default=default_fmu())
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    if not args.fmu.exists():
        print(f"fmpy_trial.py: {args.fmu} not found (cargo run --release -p fmu)", file=sys.stderr)
        return 1
    unzipdir = extract(str(args.fmu))
    md = read_model_description(unzipdir)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    import fmpy

    print(f"fmpy {fmpy.__version__} on {args.fmu}, best of {args.repeats}, "
          f"FMU extracted and model description read beforehand")
    for rate in (60, 600):
        t, inputs, start = trial(rate)
        steps = len(t) - 1
        names = list(inputs)
        signals = np.array(list(zip(t, *(inputs[n] for n in names))),
                           dtype=[("time", np.float64)] + [(n, np.float64) for n in names])

        def with_simulate_fmu():
            return simulate_fmu(unzipdir, validate=False, model_description=md,
                                fmi_type="CoSimulation", start_time=t[0], stop_time=t[-1],
                                output_interval=(t[-1] - t[0]) / steps, start_values=start,
                                input=signals, output=outputs)

        # simulate_fmu prints a warning per unconnected input (tendon.forceIn, …) per run.
        with open(os.devnull, "w") as null, contextlib.redirect_stdout(null):
            result = with_simulate_fmu()
            seconds = best(args.repeats, with_simulate_fmu)
        assert len(result) == len(t), (len(result), len(t))
        record(f"fmpy{rate}.simulate_fmu.ms",
               f"{rate} Hz ({steps} steps): fmpy.simulate_fmu, ms per trial", seconds * 1e3, "ms")
        record(f"fmpy{rate}.simulate_fmu.us_per_step", "  µs per step", seconds * 1e6 / steps, "µs")

        in_vrs = [vr[n] for n in names]
        out_vrs = [vr[n] for n in outputs]
        values = np.array([inputs[n] for n in names]).T  # sample × input
        slopes = np.diff(values, axis=0) / np.diff(t)[:, None]
        orders = [1] * len(in_vrs)
        start_reals = [(vr[k], v) for k, v in start.items() if isinstance(v, float)]
        start_ints = [(vr[k], v) for k, v in start.items() if isinstance(v, int)]

        def with_fmu2slave():
            # A new FMU2Slave each time: fmpy's freeInstance() also unloads the library.
            slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                              modelIdentifier=md.coSimulation.modelIdentifier,
                              instanceName="perf")
            slave.instantiate()
            slave.setInteger([k for k, _ in start_ints], [v for _, v in start_ints])
            slave.setReal([k for k, _ in start_reals], [v for _, v in start_reals])
            slave.setupExperiment(startTime=t[0], stopTime=t[-1])
            slave.enterInitializationMode()
            slave.setReal(in_vrs, list(values[0]))
            slave.exitInitializationMode()
            rows = [slave.getReal(out_vrs)]
            for k in range(steps):
                slave.setReal(in_vrs, list(values[k]))
                slave.setRealInputDerivatives(in_vrs, orders, list(slopes[k]))
                slave.doStep(currentCommunicationPoint=t[k], communicationStepSize=t[k + 1] - t[k])
                rows.append(slave.getReal(out_vrs))
            slave.terminate()
            slave.freeInstance()
            return rows

        seconds = best(args.repeats, with_fmu2slave)
        record(f"fmpy{rate}.fmu2slave.ms",
               f"  FMU2Slave calls with derivatives (the harness's sequence), ms", seconds * 1e3, "ms")
        record(f"fmpy{rate}.fmu2slave.us_per_step", "  µs per step", seconds * 1e6 / steps, "µs")
    return 0


if __name__ == "__main__":
    sys.exit(main())
