"""`harness run` and `harness cosim` on our FMI 3.0 FMUs (target/fmu/3.0/): the importer's
3.0 path against the 2.0 one and against fmpy.

- Model Exchange: the 3.0 Achilles gives the 2.0 FMU's numbers (the same model, the same
  CVODE calls) to 1e-12 of each output's range on the built-in OpenSim trial; and so does
  its default run, which is Model Exchange for a 3.0 FMU with continuous inputs, against
  the 2.0 FMU's default (Co-Simulation with input derivatives).
- Co-Simulation (`--interface co-simulation`): FMI 3.0 has no input derivatives, so a 3.0
  run holds each input over the step (as fmpy's 3.0 loop does) where the 2.0 run
  interpolates: the reference is fmpy's simulate_fmu of the same 3.0 FMU with the
  settings the summary prints.
- An SSP whose FMUs are the 3.0 archives co-simulates to the numbers of the 2.0 system
  with its inputs held (`--input-derivatives off`: 3.0 has none).
"""
import csv
import shlex
import subprocess
import zipfile

import numpy as np
from fmpy import read_csv, simulate_fmu

from conftest import max_relative_error


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in row] for row in rows[1:]])


def run(harness, *args):
    result = subprocess.run([harness, *args], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    return result


def assert_same(ours, theirs, tolerance, label):
    names, a = ours
    names_b, b = theirs
    assert names == names_b and a.shape == b.shape, (label, names, names_b)
    for i, name in enumerate(names):
        error = max_relative_error(a[:, i], b[:, i])
        assert error <= tolerance, f"{label} {name}: {error:.2e} of its range"


def test_achilles_3_in_model_exchange_gives_the_2_0_numbers(harness, fmu_path, fmu3_path,
                                                             tmp_path):
    for name, fmu in (("two", fmu_path), ("three", fmu3_path)):
        run(harness, "run", "--fmu", fmu, "--out", str(tmp_path / name),
            "--interface", "model-exchange")
    # Measured: 0 (bit for bit).
    assert_same(read(tmp_path / "three" / "results.csv"), read(tmp_path / "two" / "results.csv"),
                1e-12, "Achilles 3.0 vs 2.0, Model Exchange")


def test_achilles_3_by_default_gives_the_2_0_default_run(harness, fmu_path, fmu3_path,
                                                       tmp_path):
    """`harness run --fmu` alone: the 2.0 FMU steps its Co-Simulation with input
    derivatives, the 3.0 one (no input derivatives) its Model Exchange, and each summary
    says which and why."""
    two = run(harness, "run", "--fmu", fmu_path, "--out", str(tmp_path / "two"))
    three = run(harness, "run", "--fmu", fmu3_path, "--out", str(tmp_path / "three"))
    assert "stepped  Co-Simulation (the default when the FMU has it)" in two.stdout
    assert ("stepped  Model Exchange (the default for continuous inputs: FMI 3.0 has no input "
            "derivatives, so the FMU's Co-Simulation would hold each over the step; "
            "--interface co-simulation to hold them)") in three.stdout, three.stdout
    summary = (tmp_path / "three" / "summary.txt").read_text()
    assert "Model Exchange (the default for continuous inputs" in summary
    names, ours = read(tmp_path / "three" / "results.csv")
    names2, theirs = read(tmp_path / "two" / "results.csv")
    assert names == names2 and ours.shape == theirs.shape
    for i, name in enumerate(names):
        error = max_relative_error(ours[:, i], theirs[:, i])
        if name.startswith(("muscle.", "mtu.")) and name != "muscle.activation":
            # the muscle's states, integrated: CVODE at rtol 1e-5 against the 2.0 FMU's own
            # solver (measured at most 4.9e-4, muscle.elongation; 0 against the 2.0 FMU's
            # Model Exchange, the test above)
            assert error <= 1e-3, f"{name}: {error:.2e} of its range"
        else:
            # the inverse dynamics, algebraic in the inputs (measured at most 2.0e-15,
            # tendon.length; held over each step they were 0.22 of range off)
            assert error <= 1e-9, f"{name}: {error:.2e} of its range"


def fmpy_settings(summary):
    """The `fmpy simulate …` line of summary.txt as simulate_fmu's arguments."""
    line = next(l for l in summary.read_text().splitlines() if "fmpy simulate" in l)
    words = shlex.split(line.split("fmpy simulate", 1)[1])
    start_values, i, options = {}, 1, {}
    while i < len(words):
        if words[i] == "--start-values":
            i += 1
            while i < len(words) and not words[i].startswith("--"):
                start_values[words[i]] = float(words[i + 1])
                i += 2
        else:
            options[words[i]] = words[i + 1]
            i += 2
    return options, start_values


def test_achilles_3_in_co_simulation_holds_inputs_as_fmpy_does(harness, fmu_path, fmu3_path,
                                                               tmp_path):
    out = tmp_path / "three"
    result = run(harness, "run", "--fmu", fmu3_path, "--out", str(out), "--interface",
                 "co-simulation")
    assert ("stepped  Co-Simulation (--interface): the FMU's own solver; each continuous input "
            "held over the step (FMI 3.0 has no input derivatives;") in result.stdout
    options, start_values = fmpy_settings(out / "summary.txt")
    names, ours = read(out / "results.csv")
    theirs = simulate_fmu(fmu3_path, fmi_type="CoSimulation",
                          input=read_csv(options["--input-file"]),
                          start_time=float(options["--start-time"]),
                          stop_time=float(options["--stop-time"]),
                          output_interval=float(options["--output-interval"]),
                          start_values=start_values, output=names[1:])
    assert len(theirs) == len(ours)
    for i, name in enumerate(names):
        error = max_relative_error(ours[:, i], theirs[name].astype(float))
        # Measured: at most 9.4e-6 (tendon.force; the time 3.8e-7): fmpy's grid, from the
        # interval the summary prints to 17 digits, is up to 1e-6 s off the harness's, and
        # the held inputs move with it.
        assert error <= 2e-5, f"{name}: {error:.2e} of its range"
    # …and not the 2.0 run, which interpolates its inputs with their derivatives.
    run(harness, "run", "--fmu", fmu_path, "--out", str(tmp_path / "two"))
    names2, two = read(tmp_path / "two" / "results.csv")
    i = names.index("ankle.moment")
    assert max_relative_error(ours[:, i], two[:, names2.index("ankle.moment")]) > 1e-3


def with_fmi3_components(ssp, fmus3, out):
    """`ssp` with each resources/<Name>.fmu replaced by the 3.0 archive of that name."""
    with zipfile.ZipFile(ssp) as source, zipfile.ZipFile(out, "w") as target:
        for entry in source.infolist():
            name = entry.filename
            if name.startswith("resources/") and name.endswith(".fmu"):
                target.write(fmus3 / name.split("/")[-1], name)
            else:
                target.writestr(entry, source.read(name))
    return out


def test_an_ssp_of_fmi3_components_gives_the_2_0_system_numbers(harness, fmu_path, tmp_path):
    import pathlib
    target = pathlib.Path(fmu_path).parent.parent
    ssp = target / "ssp" / "FootPulledByCalf.ssp"
    three = with_fmi3_components(ssp, pathlib.Path(fmu_path).parent / "3.0",
                                 tmp_path / "FootPulledByCalf3.ssp")
    # 3.0 has no input derivatives: the 2.0 system holds its inputs too
    run(harness, "cosim", str(ssp), "--input-derivatives", "off", "--output", str(tmp_path / "two"))
    run(harness, "cosim", str(three), "--output", str(tmp_path / "three"))
    ours, theirs = read(tmp_path / "three" / "results.csv"), read(tmp_path / "two" / "results.csv")
    assert len(ours[1]) > 10
    assert_same(ours, theirs, 1e-12, "FootPulledByCalf with 3.0 FMUs")
