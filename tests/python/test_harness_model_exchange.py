"""`harness run --interface model-exchange`: the harness integrates a Model Exchange FMU
with CVODE and runs the FMI event loop (2.0's, and 3.0's on the same calls: every test of
the Reference FMUs runs on their 2.0 and 3.0 builds). References: fmpy's simulate_fmu(fmi_type=
'ModelExchange') on the same grid (also CVode, same settings) for the Reference FMUs,
BouncingBall's bounce times in closed form, and the harness's own Co-Simulation run of
Achilles (whose ankle moment is algebraic in the inputs).

fmpy's result holds every grid point and, around each event, the outputs just before and
just after it; the harness writes the grid points to results.csv and the other rows to
events.csv, so merging the two gives fmpy's rows.
"""
import csv
import math
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import max_relative_error, without_co_simulation
from test_reference_fmus import CASES, reference_fmus  # noqa: F401 (the fixture)


def read(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in row] for row in rows[1:]])


def run(harness, fmu, out, *args, check=True):
    result = subprocess.run(
        [harness, "run", "--fmu", str(fmu), "--out", str(out), *args],
        capture_output=True, text=True,
    )
    if check:
        assert result.returncode == 0, result.stdout + result.stderr
    return result


def merged_rows(out):
    """results.csv and events.csv as fmpy orders its rows: by time, an event's rows
    before the grid point at the same time, each file's own order kept."""
    names, grid = read(out / "results.csv")
    rows = [(row[0], 1, i, row) for i, row in enumerate(grid)]
    events = out / "events.csv"
    if events.exists():
        event_names, table = read(events)
        assert event_names == names + ["after_event"]
        rows += [(row[0], 0, i, row[:-1]) for i, row in enumerate(table)]
    rows.sort(key=lambda r: r[:3])
    return names, np.array([r[3] for r in rows])


def assert_same_as_fmpy(out, theirs, label):
    names, ours = merged_rows(out)
    assert len(ours) == len(theirs), f"{label}: {len(ours)} rows, fmpy {len(theirs)}"
    assert set(names) == set(theirs.dtype.names), (names, theirs.dtype.names)
    for i, name in enumerate(names):
        error = max_relative_error(ours[:, i], theirs[name].astype(float))
        # Measured: 0 (the same CVODE calls on the same values give the same bits).
        assert error <= 1e-9, f"{label} {name}: {error:.2e} of its range"


@pytest.mark.parametrize("model,stop,step", CASES)
def test_reference_fmu_in_model_exchange_matches_fmpy(reference_fmus, harness, tmp_path,
                                                     model, stop, step):
    fmu = reference_fmus[model]
    result = run(harness, fmu, tmp_path, "--interface", "model-exchange",
                 "--stop-time", str(stop), "--step", str(step))
    assert "stepped  Model Exchange (--interface): CVODE" in result.stdout
    assert "relative tolerance 1e-5" in result.stdout
    theirs = simulate_fmu(fmu, fmi_type="ModelExchange", stop_time=stop, output_interval=step)
    assert_same_as_fmpy(tmp_path, theirs, f"{model} to {stop} s every {step} s")


def bounce_times(h0=1.0, g=9.81, e=0.7, until=3.0):
    """BouncingBall in closed form: the fall from h0 takes sqrt(2 h0 / g); each bounce
    leaves at e times the speed it came with, and returns after 2 v / g."""
    t, v, times = math.sqrt(2 * h0 / g), math.sqrt(2 * g * h0), []
    while t < until and len(times) < 20:
        times.append(t)
        v *= e
        t += 2 * v / g
    return np.array(times)


@pytest.mark.parametrize("tolerance,within", [("1e-5", 1e-3), ("1e-9", 1e-7)])
def test_bouncing_ball_bounces_where_the_closed_form_says(reference_fmus, harness, tmp_path,
                                                          tolerance, within):
    """The state events are located to the solver's tolerance: a tighter
    --relative-tolerance brings the bounce times closer to the closed form."""
    run(harness, reference_fmus["BouncingBall"], tmp_path, "--interface", "model-exchange",
        "--relative-tolerance", tolerance)
    names, events = read(tmp_path / "events.csv")
    before = events[events[:, -1] == 0.0]
    expected = bounce_times()
    # The ball stops bouncing when its speed falls under v_min: compare the first ones.
    n = min(len(expected), len(before), 8)
    assert n >= 6, before[:, 0]
    error = np.max(np.abs(before[:n, 0] - expected[:n]))
    assert error < within, f"bounce times off by {error:.2e} s"
    v = names.index("v")
    after = events[events[:, -1] == 1.0]
    # After each bounce v = -e * v before it (e = 0.7), where it still bounces.
    np.testing.assert_allclose(after[:5, v], -0.7 * before[:5, v], rtol=1e-12)


def test_model_exchange_is_the_default_without_co_simulation(harness, fmu_path, tmp_path):
    """Achilles with its <CoSimulation> element removed (which fmpy validate accepts)
    runs its Model Exchange interface, and says so; its ankle moment is the one of the
    Co-Simulation run of the same trial (algebraic in the inputs: to 1e-12 of its range);
    the muscle's states agree to the Co-Simulation integrator's error."""
    me_only = without_co_simulation(fmu_path, tmp_path / "AchillesME.fmu")
    me = run(harness, me_only, tmp_path / "me")
    assert "stepped  Model Exchange (the FMU has no <CoSimulation>)" in me.stdout
    cs = run(harness, fmu_path, tmp_path / "cs")
    assert "stepped  Co-Simulation (the default when the FMU has it)" in cs.stdout
    names, ours = read(tmp_path / "me" / "results.csv")
    _, theirs = read(tmp_path / "cs" / "results.csv")
    assert ours.shape == theirs.shape
    column = {name: i for i, name in enumerate(names)}
    i = column["ankle.moment"]
    assert max_relative_error(ours[:, i], theirs[:, i]) < 1e-12
    for name in names[1:]:
        error = max_relative_error(ours[:, column[name]], theirs[:, column[name]])
        # Measured: at most 3.4e-4 (muscle.elongation), the same at 1e-7 and 1e-9.
        assert error < 1e-3, f"{name}: {error:.2e} of its range"


@pytest.mark.parametrize("args,message", [
    (["--interface", "model-exchange", "--relative-tolerance", "0"],
     "--relative-tolerance: relative tolerance 0: must be a number above 0 and below 1"),
    (["--interface", "model-exchange", "--absolute-tolerance=-1"],
     "--absolute-tolerance: absolute tolerance -1: must be a positive number"),
    (["--interface", "model-exchange", "--max-step", "inf"],
     "--max-step: maximum step inf s: must be a positive number of seconds"),
    (["--relative-tolerance", "1e-6"],
     "--relative-tolerance is for Model Exchange (--interface model-exchange)"),
    (["--interface", "modelexchange"],
     "--interface modelexchange: must be co-simulation or model-exchange"),
])
def test_solver_options_are_refused_by_name(reference_fmus, harness, tmp_path, args, message):
    result = run(harness, reference_fmus["Dahlquist"], tmp_path, *args, check=False)
    assert result.returncode != 0
    assert message in result.stderr, result.stderr


def test_stair_terminates_in_model_exchange(reference_fmus, harness, tmp_path):
    """Stair sets terminateSimulation in its event at 9 s: the run ends there, says so,
    and exits 0 (as fmpy, whose last row is the one before that event)."""
    result = run(harness, reference_fmus["Stair"], tmp_path, "--interface", "model-exchange")
    assert "the FMU ended the simulation at t = 9 s" in result.stderr
    # named by the FMU's version's function (a 3.0 FMU's said fmi2NewDiscreteStates)
    function = {2: "fmi2NewDiscreteStates", 3: "fmi3UpdateDiscreteStates"}[reference_fmus.version]
    assert f"({function} set terminateSimulation)" in result.stderr, result.stderr
    _, events = read(tmp_path / "events.csv")
    assert events[-1, 0] == 9.0 and events[-1, -1] == 0.0


def test_a_model_exchange_only_fmu_runs_to_a_stop_time_off_the_grid(reference_fmus, harness,
                                                                  tmp_path):
    """Dahlquist without <CoSimulation> (so without canHandleVariableCommunicationStep
    Size): fmpy's Model Exchange loop goes on to the stop time, 1.05 s; so does the
    harness (its grid ended at 1.0 s, a row short)."""
    fmu = without_co_simulation(reference_fmus["Dahlquist"], tmp_path / "Dahlquist.fmu")
    run(harness, fmu, tmp_path / "out", "--stop-time", "1.05", "--step", "0.1")
    theirs = simulate_fmu(str(fmu), fmi_type="ModelExchange", stop_time=1.05,
                          output_interval=0.1)
    assert theirs["time"][-1] == 1.05
    assert_same_as_fmpy(tmp_path / "out", theirs, "Dahlquist ME-only to 1.05 s")


def test_a_discrete_input_that_changes_is_an_event_as_in_fmpy(reference_fmus, harness,
                                                             tmp_path):
    """Feedthrough in Model Exchange with an input CSV whose Int32 and Boolean inputs
    change at grid times: each change is an input event there (the outputs before it and
    after it recorded), as fmpy's simulate_fmu with the same input gives them."""
    fmu = reference_fmus["Feedthrough"]
    signals = tmp_path / "inputs.csv"
    signals.write_text("time,Int32_input,Boolean_input,Float64_continuous_input\n"
                       "0,0,0,0\n0.5,1,0,0.5\n1,1,1,1\n1.5,3,1,1.5\n2,3,1,2\n")
    run(harness, fmu, tmp_path / "out", "--interface", "model-exchange", "--input",
        str(signals), "--step", "0.25")
    names, ours = merged_rows(tmp_path / "out")
    table = np.genfromtxt(signals, delimiter=",", names=True)
    types = [("time", float), ("Int32_input", np.int32), ("Boolean_input", bool),
             ("Float64_continuous_input", float)]
    inputs = np.array([tuple(row) for row in table], dtype=types)
    outputs = ["Int32_output", "Boolean_output", "Float64_continuous_output"]
    theirs = simulate_fmu(fmu, fmi_type="ModelExchange", stop_time=2.0, output_interval=0.25,
                          input=inputs, output=outputs)
    # 9 grid points and, at 0.5, 1.0 and 1.5 s, the row before each event.
    assert len(ours) == len(theirs) == 12, (len(ours), len(theirs))
    np.testing.assert_array_equal(ours[:, names.index("time")], theirs["time"])
    for name in outputs:
        np.testing.assert_array_equal(ours[:, names.index(name)],
                                      theirs[name].astype(float), err_msg=name)
    int32 = ours[:, names.index("Int32_output")]
    assert list(int32) == [0, 0, 0, 1, 1, 1, 1, 1, 1, 3, 3, 3]


# The 9 functions only FMI 2.0 Co-Simulation has.
CO_SIMULATION_ONLY = ["fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
                      "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus",
                      "fmi2GetIntegerStatus", "fmi2GetBooleanStatus", "fmi2GetStringStatus"]


def model_exchange_only_binary(model, tmp_path):
    """The Reference FMU `model` (FMI 2.0) compiled with a linker version script that
    keeps the 9 Co-Simulation functions out of its exports, as an ME-only binary of
    another tool has none of them."""
    from test_reference_fmus import SOURCE
    script = tmp_path / "me-only.map"
    script.write_text("{ local: " + "; ".join(CO_SIMULATION_ONLY) + "; };\n")
    library = tmp_path / f"{model}.so"
    subprocess.run(
        ["cc", "-shared", "-fPIC", "-O2", "-DFMI_VERSION=2", "-DDISABLE_PREFIX",
         f"-I{SOURCE / 'include'}", f"-I{SOURCE.parent / 'fmi2'}", f"-I{SOURCE / model}",
         f"-Wl,--version-script={script}", "-o", str(library),
         str(SOURCE / model / "model.c"), str(SOURCE / "src" / "fmi2Functions.c"),
         str(SOURCE / "src" / "cosimulation.c"), "-lm"],
        check=True, capture_output=True,
    )
    exported = subprocess.run(["nm", "-D", "--defined-only", str(library)],
                              capture_output=True, text=True, check=True).stdout
    assert "fmi2NewDiscreteStates" in exported and "fmi2DoStep" not in exported
    return library


@pytest.mark.parametrize("model,stop,step", [("BouncingBall", 3.0, 0.01), ("VanDerPol", 20.0, 0.01)])
def test_a_model_exchange_only_binary_without_do_step_runs(harness, tmp_path, model, stop, step):
    """An ME-only FMU whose binary lacks fmi2DoStep and the other Co-Simulation functions
    loads (the importer resolves only the interfaces the description declares) and gives
    fmpy's Model Exchange results."""
    import zipfile
    from test_reference_fmus import build_reference_fmus
    library = model_exchange_only_binary(model, tmp_path)
    me_only = without_co_simulation(build_reference_fmus(2)[model], tmp_path / "me.fmu")
    fmu = tmp_path / f"{model}.fmu"
    with zipfile.ZipFile(me_only) as source, zipfile.ZipFile(fmu, "w") as out:
        for item in source.infolist():
            binary = item.filename == f"binaries/linux64/{model}.so"
            out.writestr(item, library.read_bytes() if binary else source.read(item.filename))
    run(harness, fmu, tmp_path / "out", "--stop-time", str(stop), "--step", str(step))
    theirs = simulate_fmu(str(fmu), fmi_type="ModelExchange", stop_time=stop, output_interval=step)
    assert_same_as_fmpy(tmp_path / "out", theirs, f"{model} ME-only binary")


@pytest.mark.parametrize("removed,message", [
    ('<ContinuousStateDerivative valueReference="4" dependencies="5" '
     'dependenciesKind="constant"/>',
     "fmi3GetNumberOfContinuousStates returned 2 but modelDescription.xml declares 1 "
     "(<ContinuousStateDerivative> elements)"),
    ('<EventIndicator valueReference="1"/>',
     "fmi3GetNumberOfEventIndicators returned 1 but modelDescription.xml declares 0 "
     "(<EventIndicator> elements)"),
], ids=["one-state-fewer", "no-event-indicator"])
# fmpy's CVodeSolver.__del__ raises when its set-up failed (no cvode_mem): its noise only.
@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")
def test_fmi3_numbers_of_states_and_indicators_must_be_the_descriptions(harness, tmp_path,
                                                                       removed, message):
    """FMI 3.0's BouncingBall with one element of its ModelStructure removed (edited here):
    the harness asks the instance (fmi3GetNumberOfContinuousStates, fmi3GetNumberOf
    EventIndicators) and refuses it, naming both numbers, before integrating. fmpy does
    not check: without the state its fmi3GetContinuousStates fails; without the event
    indicator it runs, and its ball falls through the floor (as the harness's did)."""
    import zipfile
    from fmpy.fmi1 import FMICallException
    from test_reference_fmus import build_reference_fmus
    fmu = tmp_path / "BouncingBall.fmu"
    with zipfile.ZipFile(build_reference_fmus(3)["BouncingBall"]) as source, \
            zipfile.ZipFile(fmu, "w") as out:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                assert removed.encode() in data
                data = data.replace(removed.encode(), b"")
            out.writestr(item, data)
    result = run(harness, fmu, tmp_path / "out", "--interface", "model-exchange", check=False)
    assert result.returncode == 1
    assert ("Model Exchange at t = 0 s: the FMU contradicts its model description: "
            + message) in result.stderr, result.stderr
    if "State" in message:
        with pytest.raises(FMICallException, match="fmi3GetContinuousStates failed"):
            simulate_fmu(str(fmu), fmi_type="ModelExchange")
    else:
        theirs = simulate_fmu(str(fmu), fmi_type="ModelExchange")
        assert theirs["h"][-1] < -40.0
