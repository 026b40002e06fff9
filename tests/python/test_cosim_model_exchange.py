"""`harness cosim` with Model Exchange components (SSP 1.0 ssd:Component/@implementation):
the master integrates such an FMU with CVODE between its macro steps.

References: the foot pulled by the calf with every component in Co-Simulation (the calf's
own solver), and fmpy's simulate_fmu of a Model Exchange-only Reference FMU alone.
"""
import csv
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import max_relative_error, target_dir, without_co_simulation
from test_reference_fmus import reference_fmus  # noqa: F401 (the fixture)

FOOT = target_dir() / "ssp" / "FootPulledByCalf.ssp"


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    values = np.array([[float(v) for v in row] for row in rows[1:]])
    return {name: values[:, i] for i, name in enumerate(rows[0])}


def cosim(harness, system, out, *args, check=True):
    result = subprocess.run([harness, "cosim", str(system), "--output", str(out), *args],
                            capture_output=True, text=True)
    if check:
        assert result.returncode == 0, result.stdout + result.stderr
    return result


@pytest.fixture(scope="module")
def foot_with_me_calf(tmp_path_factory):
    """The foot example unpacked, the calf's implementation switched to ModelExchange."""
    if not FOOT.is_file():
        pytest.fail(f"{FOOT} does not exist: run `cargo run --release -p fmu` first")
    folder = tmp_path_factory.mktemp("foot-me")
    with zipfile.ZipFile(FOOT) as z:
        z.extractall(folder)
    ssd = folder / "SystemStructure.ssd"
    text = ssd.read_text()
    cs = 'name="calf" source="resources/Achilles.fmu" implementation="CoSimulation"'
    assert cs in text
    ssd.write_text(text.replace(cs, cs.replace("CoSimulation", "ModelExchange")))
    return folder


@pytest.mark.parametrize("args,within", [
    # Measured 6.5e-6 (foot.ankle.torque): the inputs ramp over each step as the CS
    # calf's input derivatives make them, and CVODE keeps its history across steps.
    ([], 2e-5),
    # Held inputs jump at every step: CVODE restarts there, twice as many steps, and its
    # local errors add up (2.7e-3 at 1e-5); at 1e-8 measured 1.5e-5, the CS calf's own.
    (["--input-derivatives", "off", "--relative-tolerance", "1e-8"], 5e-5),
])
def test_the_calf_in_model_exchange_matches_the_co_simulation_run(
        harness, foot_with_me_calf, tmp_path, args, within):
    common = ["--stop-time", "1", "--step", "1e-4", *args]
    me = cosim(harness, foot_with_me_calf, tmp_path / "me", *common)
    assert ("component 'calf': Model Exchange (implementation=\"ModelExchange\"): CVODE"
            in me.stdout), me.stdout
    assert "component 'foot': Co-Simulation (implementation=\"CoSimulation\")" in me.stdout
    relative = args[args.index("--relative-tolerance") + 1] if args else "1e-5"
    assert f"relative tolerance {relative}" in me.stdout
    cs_args = [a for a in common if a not in ("--relative-tolerance", "1e-8")]
    cosim(harness, FOOT, tmp_path / "cs", *cs_args)
    ours, theirs = read(tmp_path / "me" / "results.csv"), read(tmp_path / "cs" / "results.csv")
    assert set(ours) == set(theirs) and len(ours["time"]) == 10001
    for name in theirs:
        error = max_relative_error(ours[name], theirs[name])
        assert error < within, f"{name}: {error:.2e} of its range"


def one_component_system(folder, fmu, outputs, implementation=None):
    """An SSD of one component `m` of `fmu`, its `outputs` as connectors."""
    (folder / "resources").mkdir(parents=True)
    without_co_simulation(fmu, folder / "resources" / "model.fmu")
    attribute = f' implementation="{implementation}"' if implementation else ""
    connectors = "".join(f'<ssd:Connector name="{o}" kind="output"><ssc:Real/></ssd:Connector>'
                         for o in outputs)
    (folder / "SystemStructure.ssd").write_text(f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="One"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon">
  <ssd:System name="One">
    <ssd:Elements>
      <ssd:Component name="m" source="resources/model.fmu"{attribute}>
        <ssd:Connectors>{connectors}</ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
  </ssd:System>
</ssd:SystemStructureDescription>
""")
    return folder


@pytest.mark.parametrize("model,outputs,stop,step", [
    ("BouncingBall", ["h", "v"], 3.0, 0.01),
    ("VanDerPol", ["x0", "x1"], 20.0, 0.01),
])
def test_a_model_exchange_only_fmu_in_an_ssp_matches_fmpy(
        harness, reference_fmus, tmp_path, model, outputs, stop, step):
    """No implementation named and no <CoSimulation>: the master integrates it (and says
    so); its outputs at the communication points are fmpy's simulate_fmu of it alone
    (Model Exchange, CVode) at the grid points, both at relative tolerance 1e-9."""
    system = one_component_system(tmp_path / "ssp", reference_fmus[model], outputs)
    done = cosim(harness, system, tmp_path / "out", "--stop-time", str(stop),
                 "--step", str(step), "--relative-tolerance", "1e-9")
    assert ("component 'm': Model Exchange (implementation=\"any\": the FMU has no "
            "Co-Simulation)" in done.stdout), done.stdout
    ours = read(tmp_path / "out" / "results.csv")
    theirs = simulate_fmu(str(system / "resources" / "model.fmu"), fmi_type="ModelExchange",
                          stop_time=stop, output_interval=step, relative_tolerance=1e-9,
                          record_events=False)
    assert len(ours["time"]) == len(theirs), (len(ours["time"]), len(theirs))
    np.testing.assert_allclose(ours["time"], theirs["time"], rtol=0, atol=1e-12)
    for name in outputs:
        error = max_relative_error(ours[f"m.{name}"], theirs[name].astype(float))
        # Measured: BouncingBall 1.4e-8 (v), VanDerPol 1.8e-7 (x1).
        assert error < 1e-6, f"{model} {name}: {error:.2e} of its range"


@pytest.mark.parametrize("implementation,args,message", [
    ("CoSimulation", [],
     "component 'm' implementation=\"CoSimulation\": resources/model.fmu has no "
     "Co-Simulation interface"),
    ("ScheduledExecution", [],
     "implementation=\"ScheduledExecution\": SSP 1.0 knows any, ModelExchange and CoSimulation"),
    ("ModelExchange", ["--absolute-tolerance=-1"],
     "--absolute-tolerance: absolute tolerance -1: must be a positive number"),
])
def test_an_implementation_the_fmu_lacks_is_refused_by_name(
        harness, reference_fmus, tmp_path, implementation, args, message):
    system = one_component_system(tmp_path / "ssp", reference_fmus["Dahlquist"], ["x"],
                                  implementation)
    done = cosim(harness, system, tmp_path / "out", *args, check=False)
    assert done.returncode != 0
    assert message in done.stderr, done.stderr


def test_solver_options_without_a_model_exchange_component_are_refused(harness, tmp_path):
    done = cosim(harness, FOOT, tmp_path, "--relative-tolerance", "1e-6", check=False)
    assert done.returncode != 0
    assert ("--relative-tolerance is for Model Exchange components (implementation="
            "\"ModelExchange\" in the SSD)" in done.stderr), done.stderr
