"""`harness cosim` against fmpy's SSP master on the same system in one run.

    python perf/cosim_ssp.py [--ssp target/ssp/FootPulledByCalf.ssp] [--repeats N]

The foot pulled by the calf (AnkleSegment.fmu + Achilles.fmu), 2 s at h = 1e-4 s (20,000
macro steps of two FMUs), Jacobi with inputs held — the scheme both masters have:
- `harness cosim --scheme jacobi --input-derivatives off`: its own figure of the stepping
  (summary.txt's steps/s, initialization excluded, recording and streaming results.csv's
  rows included) and the whole process (start, SSP and
  FMU unzipping, writing results.csv, the plots and the summary);
- the same process with `--plots none`, so that the charts' share of the process shows;
- fmpy 0.3.32's `simulate_ssp` (the parameters passed as `parameter_set`, since it applies
  no ParameterBinding): the whole call, which also unzips and instantiates.
Best of N wall times (the charts' share: the median of the N paired differences). With
PERF_RESULTS=FILE the figures are appended as JSON lines.
"""
import argparse
import json
import os
import re
import subprocess
import tempfile
import time
from pathlib import Path

from fmpy import read_model_description
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import find_components, read_ssd, read_ssv

ROOT = Path(__file__).resolve().parent.parent
STEP, STOP = 1e-4, 2.0


def record(key, label, value, unit):
    print(f"{label:<66} {value:>12.1f} {unit}")
    path = os.environ.get("PERF_RESULTS")
    if path:
        with open(path, "a") as f:
            f.write(json.dumps({"key": key, "label": label, "value": value, "unit": unit,
                                "target": None}) + "\n")


def target_dir():
    return Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


def parameters(ssp):
    """The .ssv with its Enumeration items as codes (fmpy sets them with int(value))."""
    ssd = read_ssd(ssp)
    binding = ssd.system.parameterBindings[0]
    values = read_ssv(ssp, resource=binding.source)
    with tempfile.TemporaryDirectory() as tmp:
        import zipfile
        zipfile.ZipFile(ssp).extractall(tmp)
        codes = {}
        for c in find_components(ssd.system):
            md = read_model_description(os.path.join(tmp, c.source))
            items = {t.name: {i.name: int(i.value) for i in t.items} for t in md.typeDefinitions}
            for v in md.modelVariables:
                if v.type == "Enumeration":
                    codes[f"{c.name}.{v.name}"] = items[v.declaredType.name]
    for p in values.parameters:
        if p.type == "Enumeration":
            p.value = codes[p.name][p.value]
    return values


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--ssp", default=str(target_dir() / "ssp/FootPulledByCalf.ssp"))
    parser.add_argument("--harness", default=str(target_dir() / "release/harness"))
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    steps = round(STOP / STEP)

    stepping, process, unplotted = [], [], []
    command = [args.harness, "cosim", args.ssp, "--step", str(STEP), "--stop-time", str(STOP),
               "--scheme", "jacobi", "--input-derivatives", "off"]
    with tempfile.TemporaryDirectory() as out:
        for _ in range(args.repeats):
            start = time.perf_counter()
            subprocess.run(command + ["--output", out], check=True, capture_output=True)
            process.append(time.perf_counter() - start)
            summary = Path(out, "summary.txt").read_text()
            stepping.append(float(re.search(r"in ([0-9.]+) ms \(", summary).group(1)) * 1e-3)
            # the same without its 8 charts: what drawing them adds to the process
            start = time.perf_counter()
            subprocess.run(command + ["--output", out, "--plots", "none"], check=True,
                           capture_output=True)
            unplotted.append(time.perf_counter() - start)

    values = parameters(args.ssp)
    fmpy = []
    for _ in range(max(1, args.repeats // 2)):
        start = time.perf_counter()
        simulate_ssp(args.ssp, stop_time=STOP, step_size=STEP, parameter_set=values)
        fmpy.append(time.perf_counter() - start)

    print(f"{Path(args.ssp).name}: {steps} macro steps of 2 FMUs, Jacobi, inputs held")
    harness_rate = steps / min(stepping)
    process_rate = steps / min(process)
    fmpy_rate = steps / min(fmpy)
    record("cosim_harness_steps_per_s", "harness cosim, stepping (summary.txt)", harness_rate, "1/s")
    record("cosim_harness_process_steps_per_s", "harness cosim, whole process", process_rate, "1/s")
    record("cosim_fmpy_steps_per_s", "fmpy simulate_ssp, whole call", fmpy_rate, "1/s")
    record("cosim_ratio_stepping", "ratio harness stepping / fmpy", harness_rate / fmpy_rate, "x")
    record("cosim_ratio_process", "ratio harness process / fmpy", process_rate / fmpy_rate, "x")
    # where the whole process's time goes, in ms: the stepping, the charts, the rest (start,
    # unzipping, loading and instantiating both FMUs, results.csv's last rows, the summary)
    record("cosim_process_ms", "harness cosim, whole process", min(process) * 1e3, "ms")
    record("cosim_stepping_ms", "  of which the stepping (summary.txt)", min(stepping) * 1e3, "ms")
    # the median of the paired differences: the best of each can come from different moments
    # of a shared machine's load, and their difference then from the load
    paired = sorted(p - u for p, u in zip(process, unplotted))
    record("cosim_charts_ms", "  of which the 8 SVG charts (process - process with --plots none)",
           paired[len(paired) // 2] * 1e3, "ms")
    record("cosim_unplotted_ms", "harness cosim, whole process with --plots none",
           min(unplotted) * 1e3, "ms")


if __name__ == "__main__":
    main()
