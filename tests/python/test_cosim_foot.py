"""The foot pulled by the calf (examples/foot-pulled-by-calf, packaged as
target/ssp/FootPulledByCalf.ssp): AnkleSegment.fmu and Achilles.fmu co-simulated by masters
nobody here wrote, and by `harness cosim`, against a monolithic reference of the same
equations integrated tightly with scipy.

- fmpy's SSP master (`fmpy.ssp.simulation.simulate_ssp`): Jacobi, inputs held over the step.
  Its quirks, read in its source: it applies no ParameterBinding (the .ssv is passed as
  `parameter_set`, its Enumeration item names turned into codes, since it sets int(value));
  every input connector starts at 0.0 and is set before every step (so the SSD declares only
  connected inputs); its row at `time` holds the values after the step to time + h (no row of
  the initial values); time accumulates by += h.
- fmu-manipulation-toolbox's container FMU, stepped by fmpy's simulate_fmu: `parallel` is
  Jacobi from the outputs after initialization, `sequential` is Gauss-Seidel in the order of
  its FMU list (the foot first); no input derivatives either way. It reads no
  ParameterBinding, so the .ssv's values are its start values.
- `harness cosim`: the same schemes must give the same numbers (to 1e-7 of range: the
  communication times differ in their last bits, see below), and its default (Gauss-Seidel
  with input derivatives) must converge to the reference as h^2.

The angles are compared as max |theta - theta_ref| over the range of theta_ref."""
import json
import math
import os
import pathlib
import shutil
import subprocess
import zipfile

import fmpy
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import find_components, read_ssd, read_ssv
from scipy.integrate import solve_ivp

from conftest import ROOT, max_relative_error

EXAMPLE = ROOT / "examples" / "foot-pulled-by-calf"
SCHEMA = pathlib.Path(fmpy.__file__).parent / "ssp" / "schema"
FOOT_JSON = ROOT / "data" / "opensim-gait2354" / "gait10dof18musc" / "derived_right_foot_parameters.json"
THETA_STAR = -0.2  # rad, the static equilibrium muscle.activeForce is chosen for
STOP = 2.0  # s, the SSD's DefaultExperiment
STEPS = [4e-4, 2e-4, 1e-4]  # s, communication steps of the convergence runs
H = STEPS[-1]
CONNECTED_INPUTS = [("foot", "ankle.torque"), ("calf", "ankle.angle")]
OUTPUTS = [("foot", "ankle.angle"), ("foot", "ankle.omega"), ("calf", "tendon.ankleMoment"),
           ("calf", "tendon.force"), ("calf", "tendon.strain"), ("calf", "muscle.elongation"),
           ("calf", "mtu.displacement")]
OUTPUT_NAMES = [f"{c}.{v}" for c, v in OUTPUTS]
ANGLE = "foot.ankle.angle"


def target_dir():
    return pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


@pytest.fixture(scope="session")
def ssp_path():
    path = target_dir() / "ssp" / "FootPulledByCalf.ssp"
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p fmu` first (tests/all.sh does)")
    return str(path)


@pytest.fixture(scope="session")
def system(ssp_path, tmp_path_factory):
    """The archive as fmpy reads it: its FMUs unpacked, the components' sources, and the
    .ssv of the system's ParameterBinding (as fmpy's read_ssd reads and validates it)."""
    ssd = read_ssd(ssp_path)
    folder = tmp_path_factory.mktemp("ssp")
    with zipfile.ZipFile(ssp_path) as z:
        z.extractall(folder)
    sources = {c.name: folder / c.source for c in find_components(ssd.system)}
    [binding] = ssd.system.parameterBindings
    [parameter_set] = binding.parameterValues
    return dict(ssd=ssd, folder=folder, sources=sources, binding=binding,
                parameter_set=parameter_set)


def numeric_parameters(system):
    """{component.variable: value}: the .ssv's values as numbers, each Enumeration item
    name as its code in the FMU's own modelDescription."""
    values = {}
    for p in system["parameter_set"].parameters:
        component, variable = p.name.split(".", 1)
        if p.type == "Enumeration":
            md = read_model_description(str(system["sources"][component]))
            [v] = [v for v in md.modelVariables if v.name == variable]
            values[p.name] = {item.name: int(item.value) for item in v.declaredType.items}[p.value]
        elif p.type == "Integer":
            values[p.name] = int(p.value)
        else:
            values[p.name] = float(p.value)
    return values


@pytest.fixture(scope="session")
def parameters(system):
    return numeric_parameters(system)


def equilibrium_force(p, theta=THETA_STAR):
    """F_CE that holds the foot at rest at `theta`: dx2/dt = 0 gives
    F_AT = k1/(k1+k2) F_CE + k_s r theta (k_s = k1 k2/(k1+k2)), the foot's torque balance
    m g d sin(theta) - k theta - r F_AT = 0."""
    m, d, g = p["foot.segment.mass"], p["foot.segment.comDistance"], p["foot.gravity"]
    k, r = p["foot.joint.stiffness"], p["calf.tendon.momentArm"]
    k1, k2 = p["calf.tendon.k1"], p["calf.muscle.k2"]
    ks = k1 * k2 / (k1 + k2)
    return (k1 + k2) / k1 * ((m * g * d * math.sin(theta) - k * theta) / r - ks * r * theta)


def monolithic(p, method="DOP853"):
    """The system as one ODE, states theta, omega (segment) and x2 (muscle):
    J theta'' = m g d sin(theta) - k theta - c theta' + tau, tau = -r F,
    b dx2/dt = F - F_CE - k2 x2, F = k1 max(x1 - x2, 0), x1 = r theta;
    dense output over [0, STOP]."""
    m, d, g = p["foot.segment.mass"], p["foot.segment.comDistance"], p["foot.gravity"]
    J, k, c = p["foot.segment.inertia"], p["foot.joint.stiffness"], p["foot.joint.damping"]
    b, k1, k2 = p["calf.muscle.b"], p["calf.tendon.k1"], p["calf.muscle.k2"]
    r, f_ce = p["calf.tendon.momentArm"], p["calf.muscle.activeForce"]

    def rhs(_, y):
        theta, omega, x2 = y
        force = k1 * max(r * theta - x2, 0.0)
        return [omega, (m * g * d * math.sin(theta) - k * theta - c * omega - r * force) / J,
                (force - f_ce - k2 * x2) / b]

    y0 = [p["foot.ankle.angleStart"], p["foot.ankle.omegaStart"], 0.0]
    solution = solve_ivp(rhs, (0.0, STOP), y0, method=method, rtol=1e-12, atol=1e-14,
                         dense_output=True)
    assert solution.success, solution.message
    return solution.sol


@pytest.fixture(scope="session")
def reference(parameters):
    return monolithic(parameters)


def grid(h, stop=STOP):
    n = int(round(stop / h))
    return np.arange(n + 1) * h


def splitting_error(result, reference, h):
    """max |theta - theta_ref| over the range of theta_ref on t_k = k h."""
    return max_relative_error(result[ANGLE], reference(grid(h))[0])


# ---- the sources and the archive ---------------------------------------------------------

@pytest.mark.parametrize("document,schema", [("SystemStructure.ssd", "SystemStructureDescription.xsd"),
                                             ("resources/parameters.ssv", "SystemStructureParameterValues.xsd")])
def test_the_system_validates_against_the_ssp_1_0_schemas(document, schema, system):
    if shutil.which("xmllint") is None:
        pytest.fail("xmllint is not installed (tests/all.sh installs libxml2-utils)")
    for path in (EXAMPLE / document, system["folder"] / document):  # the source, the packaged copy
        done = subprocess.run(["xmllint", "--noout", "--schema", str(SCHEMA / schema), str(path)],
                              capture_output=True, text=True)
        assert done.returncode == 0, done.stderr


def test_the_archive_holds_the_sources_and_the_packaged_fmus(ssp_path, system, fmu_path, segment_path):
    with zipfile.ZipFile(ssp_path) as z:
        assert z.namelist() == ["SystemStructure.ssd", "resources/parameters.ssv",
                                "resources/AnkleSegment.fmu", "resources/Achilles.fmu"]
        assert z.read("SystemStructure.ssd") == (EXAMPLE / "SystemStructure.ssd").read_bytes()
        assert z.read("resources/parameters.ssv") == (EXAMPLE / "resources/parameters.ssv").read_bytes()
        # the FMUs the packager wrote in the same run, not older copies
        assert z.read("resources/Achilles.fmu") == pathlib.Path(fmu_path).read_bytes()
        assert z.read("resources/AnkleSegment.fmu") == pathlib.Path(segment_path).read_bytes()
    assert system["binding"].source == "resources/parameters.ssv"
    assert list(system["sources"]) == ["foot", "calf"]


def test_the_connectors_are_the_connected_inputs_and_outputs_to_plot(system):
    """fmpy sets every input connector at every step (an unconnected one to 0), so only
    connected inputs may be declared; each connector is a variable of its FMU."""
    components = find_components(system["ssd"].system)
    declared = [(c.name, k.name, k.kind) for c in components for k in c.connectors]
    assert [(c, v) for c, v, kind in declared if kind == "input"] == CONNECTED_INPUTS
    assert [(c, v) for c, v, kind in declared if kind == "output"] == OUTPUTS
    for component in components:
        md = read_model_description(str(system["sources"][component.name]))
        causality = {v.name: v.causality for v in md.modelVariables}
        for connector in component.connectors:
            assert causality[connector.name] == connector.kind, (component.name, connector.name)
    connections = {(c.startElement, c.startConnector, c.endElement, c.endConnector)
                   for c in system["ssd"].system.connections}
    assert connections == {("foot", "ankle.angle", "calf", "ankle.angle"),
                           ("calf", "tendon.ankleMoment", "foot", "ankle.torque")}
    # factor 1: both angles are dorsiflexion and tendon.ankleMoment acts in that sense
    # (no LinearTransformation, which fmpy would ignore anyway)
    assert all(getattr(c, "linearTransformation", None) is None for c in system["ssd"].system.connections)


def test_the_parameters_are_subject01s_foot_and_the_equilibrium_force(parameters, system):
    foot = json.loads(FOOT_JSON.read_text())
    com = np.subtract(foot["foot_com_in_calcn_r_frame_m"], foot["ankle_centre_in_calcn_r_frame_m"])
    d = math.hypot(com[0], com[1])  # the sagittal plane: x anterior, y up
    p = parameters
    assert p["foot.segment.mass"] == foot["foot_mass_kg"]
    assert abs(p["foot.segment.comDistance"] + d) <= 5e-7  # hung below, to the digits given
    assert p["foot.segment.inertia"] == pytest.approx(
        foot["foot_Izz_about_com_kgm2"] + p["foot.segment.mass"] * p["foot.segment.comDistance"] ** 2,
        rel=1e-15)
    assert (p["foot.gravity"], p["foot.joint.stiffness"], p["foot.joint.damping"]) == (9.81, 0.0, 0.5)
    # the joint drive with x1 = r theta, the FMU's default muscle and tendon
    assert (p["calf.drive"], p["calf.mtu.geometry"], p["calf.tendon.alpha"]) == (4, 1, 1)
    md = read_model_description(str(system["sources"]["calf"]))
    start = {v.name: v.start for v in md.modelVariables}
    for name in ["muscle.b", "muscle.k2", "tendon.k1", "tendon.momentArm"]:
        assert p["calf." + name] == float(start[name]), name
    assert p["calf.muscle.activeForce"] == pytest.approx(equilibrium_force(p), rel=1e-15)


def test_the_monolithic_reference_settles_at_the_static_equilibrium(parameters, reference):
    t = grid(H)
    theta = reference(t)[0]
    # two methods, an explicit and an implicit one, agree: the reference's own error is
    # far below every bound below
    radau = monolithic(parameters, method="Radau")(t)[0]
    assert max_relative_error(radau, theta) <= 1e-9
    final = theta[-1] - THETA_STAR
    print(f"monolithic: theta(2 s) - theta* = {final:.3g} rad, theta in "
          f"[{theta.min():.4f}, {theta.max():.4f}] rad")
    assert abs(final) <= 1e-6
    assert np.ptp(theta) == pytest.approx(0.2, abs=1e-6)  # it does not overshoot theta*


# ---- fmpy's SSP master -------------------------------------------------------------------

def fmpy_ssp(ssp_path, system, h):
    """simulate_ssp at step h, put on t_k = k h, k = 0..N: its row at `time` holds the values
    after the step to time + h, so row k is t_(k+1); t_0 gets the outputs after
    initialization, all 0 here (checked on the container)."""
    parameter_set = read_ssv(ssp_path, resource=system["binding"].source)
    values = numeric_parameters(system)
    for p in parameter_set.parameters:
        p.value = values[p.name]  # fmpy sets Enumerations with int(value)
    raw = simulate_ssp(ssp_path, stop_time=STOP, step_size=h, parameter_set=parameter_set)
    n = len(grid(h)) - 1
    # time accumulates by += h: N or N + 1 rows, at k h to round-off
    assert len(raw) in (n, n + 1)
    assert np.max(np.abs(raw["time"][:n] - grid(h)[:n])) <= 1e-9
    shifted = {"time": grid(h)}
    for name in raw.dtype.names[1:]:
        shifted[name] = np.concatenate([[0.0], raw[name][:n]])
    return raw, shifted


@pytest.fixture(scope="session")
def fmpy_runs(ssp_path, system):
    return {h: fmpy_ssp(ssp_path, system, h) for h in STEPS}


def test_fmpy_records_the_values_after_each_step_at_its_start_time(fmpy_runs):
    raw, _ = fmpy_runs[H]
    # in its row 0 (time 0) the tendon already pulls: the calf stepped from theta = 0 with
    # F_CE on; the foot has not moved yet, its torque input having been 0 over the first step
    assert raw["time"][0] == 0.0
    assert raw["calf.tendon.force"][0] > 1.0 and raw[ANGLE][0] == 0.0
    assert raw["foot.ankle.torque"][0] == raw["calf.tendon.ankleMoment"][0]


def test_fmpy_jacobi_is_within_1_percent_and_first_order(fmpy_runs, reference):
    errors = [splitting_error(fmpy_runs[h][1], reference, h) for h in STEPS]
    ratios = [errors[i] / errors[i + 1] for i in range(len(errors) - 1)]
    print(f"fmpy simulate_ssp (Jacobi, held inputs): max |theta - theta_ref| / range "
          f"= {errors} at h = {STEPS} s, ratios {ratios}")
    assert errors[-1] <= 0.01  # the bound at h = 1e-4 s (measured 0.53 %)
    for ratio in ratios:
        assert 1.8 <= ratio <= 2.2  # first order: measured 2.10, 2.05


# ---- the container FMU of fmu-manipulation-toolbox ---------------------------------------

CONTAINER_JSON = EXAMPLE / "container.json"


def test_the_container_description_is_the_ssd_and_the_ssv(system):
    """examples/foot-pulled-by-calf/container.json (fmucontainer's input, docs/cosim.md) holds the
    SSD's components in its order, its connections, every output connector and the .ssv's
    values, enumerations as their codes: the container does not read ParameterBindings."""
    description = json.loads(CONTAINER_JSON.read_text())
    files = {name: path.name for name, path in system["sources"].items()}
    component = {file: name for name, file in files.items()}
    assert description["fmu"] == list(files.values())  # the foot first: sequential's order
    assert description["link"] == [[files[c.startElement], c.startConnector, files[c.endElement],
                                     c.endConnector] for c in system["ssd"].system.connections]
    assert description["output"] == [[files[c], v, f"{c}.{v}"] for c, v in OUTPUTS]
    start = {f"{component[f]}.{v}": float(value) for f, v, value in description["start"]}
    assert start == numeric_parameters(system)
    assert "step_size" not in description and "sequential" not in description  # the command line's


def build_container(system, folder, h, sequential):
    """container.json as fmucontainer builds it with `-container FootPulledByCalf.json:h`
    (and `-sequential`). Returns the .fmu path."""
    from fmu_manipulation_toolbox.assembly import Assembly

    for path in system["sources"].values():
        shutil.copy(path, folder / path.name)
    name = f"foot_{'sequential' if sequential else 'parallel'}_{round(h * 1e6)}us"
    shutil.copy(CONTAINER_JSON, folder / f"{name}.json")
    Assembly(f"{name}.json", fmu_directory=folder, default_step_size=h,
             default_sequential=sequential).make_fmu()
    return str(folder / f"{name}.fmu")


@pytest.fixture(scope="session")
def container(system, tmp_path_factory):
    """container(h, sequential): the container's results on t_k = k h (cached)."""
    folder = tmp_path_factory.mktemp("container")
    runs = {}

    def run(h, sequential):
        if (h, sequential) not in runs:
            fmu = build_container(system, folder, h, sequential)
            result = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=STOP, step_size=h,
                                  output_interval=h, output=OUTPUT_NAMES)
            assert np.array_equal(result["time"], grid(h))
            runs[h, sequential] = result
        return runs[h, sequential]

    return run


def test_the_parallel_container_is_fmpys_jacobi_to_round_off(container, fmpy_runs):
    result = container(H, sequential=False)
    # the outputs after initialization (the container's row 0) are all 0, what fmpy gives
    # every input connector before its first step: the two start from the same values
    assert all(result[name][0] == 0.0 for name in OUTPUT_NAMES)
    _, fmpy_shifted = fmpy_runs[H]
    errors = {name: max_relative_error(result[name], fmpy_shifted[name]) for name in OUTPUT_NAMES}
    print(f"parallel container vs fmpy simulate_ssp (shifted one row), of each range: {errors}")
    for name, error in errors.items():
        assert error <= 1e-9, (name, error)  # measured 0 (bit-identical)
    # and without the shift they differ by a step's change
    assert max_relative_error(result[ANGLE][:-1], fmpy_runs[H][0][ANGLE][:len(result) - 1]) > 1e-4


def test_the_sequential_container_is_first_order_gauss_seidel(container, reference):
    errors = [splitting_error(container(h, sequential=True), reference, h) for h in STEPS]
    ratios = [errors[i] / errors[i + 1] for i in range(len(errors) - 1)]
    jacobi = splitting_error(container(H, sequential=False), reference, H)
    print(f"sequential container (Gauss-Seidel, foot first, held inputs): {errors} at h = {STEPS} s, "
          f"ratios {ratios}; parallel at {H}: {jacobi}")
    assert errors[-1] <= 0.01
    assert errors[-1] < jacobi  # the calf steps on the foot's new angle
    for ratio in ratios:
        assert 1.8 <= ratio <= 2.2
    final = container(H, sequential=True)[ANGLE][-1]
    assert abs(final - THETA_STAR) <= 1e-6


# ---- harness cosim -----------------------------------------------------------------------

@pytest.fixture(scope="session")
def harness():
    """target/release/harness (cargo test builds it), built when missing."""
    path = target_dir() / "release" / "harness"
    if not path.is_file():
        subprocess.run(["cargo", "build", "--release", "-p", "harness"], cwd=ROOT, check=True)
    done = subprocess.run([str(path), "cosim", "--help"], capture_output=True, text=True)
    assert done.returncode == 0, f"`harness cosim --help` fails: {done.stderr}"
    return str(path)


def read_results(path):
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="", dtype=np.float64)
    return {name: data[name] for name in data.dtype.names}


def run_harness(harness, ssp, out, h, *options):
    """`harness cosim ssp` at step h into `out`: its results.csv, checked for a column per
    connector of every component in SSD order (as fmpy's read_ssd reads the SSD) and the
    grid t_k = k h."""
    done = subprocess.run([harness, "cosim", str(ssp), "--step", str(h), "--stop-time",
                           str(STOP), *options, "--output", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    result = read_results(out / "results.csv")
    components = find_components(read_ssd(str(ssp)).system)
    names = ["time"] + [f"{c.name}.{k.name}" for c in components for k in c.connectors]
    assert list(result) == names
    assert np.max(np.abs(result["time"] - grid(h))) <= 1e-12
    assert (out / "summary.txt").is_file()
    return result


@pytest.fixture(scope="session")
def cosim(harness, ssp_path, tmp_path_factory):
    """cosim(h, *options): harness cosim's results.csv (cached)."""
    runs = {}

    def run(h, *options):
        if (h, options) not in runs:
            runs[h, options] = run_harness(harness, ssp_path, tmp_path_factory.mktemp("cosim"),
                                           h, *options)
        return runs[h, options]

    return run


def test_harness_jacobi_is_the_parallel_container_and_fmpy(cosim, container, fmpy_runs):
    ours = cosim(H, "--scheme", "jacobi", "--input-derivatives", "off")
    theirs = container(H, sequential=False)
    _, fmpy_shifted = fmpy_runs[H]
    # The same scheme, but not the same communication times to the last bit: fmpy adds h to
    # its time at every step, the container and the harness compute t0 + k*h. The FMUs'
    # integrators see those round-off differences, and the tendon's two slack phases
    # (20-98 ms) amplify them: measured 4.9e-9 of range (calf.tendon.force), first
    # differences of 1e-12 at 62 ms.
    for name in OUTPUT_NAMES:
        assert max_relative_error(ours[name], theirs[name]) <= 1e-7, name
        assert max_relative_error(ours[name], fmpy_shifted[name]) <= 1e-7, name


def test_harness_converts_the_moment_arm_in_mm_that_fmpy_would_take_as_written(
        harness, ssp_path, fmpy_runs, tmp_path):
    """SSP 1.0 units: the .ssv's calf.tendon.momentArm written as 50 mm (an ssc:Unit mm,
    BaseUnit m = 1, factor 0.001, in the .ssv's ssv:Units). fmpy's SSP master ignores units:
    read_ssv keeps the unit beside the value, and simulate_ssp's set_parameters sets the value
    as written (50, i.e. 50 m on the FMU's variable in m). So the harness on the mm file is
    compared with fmpy on the m file, as the Jacobi comparison above does, and must agree."""
    archive = tmp_path / "mm.ssp"
    with zipfile.ZipFile(ssp_path) as source, zipfile.ZipFile(archive, "w") as target:
        for entry in source.namelist():
            data = source.read(entry)
            if entry == "resources/parameters.ssv":
                text = data.decode()
                metres = '<ssv:Real value="0.05" unit="m"/>'
                assert text.count(metres) == 1 and text.count("</ssv:Units>") == 1
                text = text.replace(metres, '<ssv:Real value="50" unit="mm"/>').replace(
                    "</ssv:Units>",
                    '<ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit></ssv:Units>')
                data = text.encode()
            target.writestr(entry, data)
    [arm] = [p for p in read_ssv(str(archive), resource="resources/parameters.ssv").parameters
             if p.name == "calf.tendon.momentArm"]
    assert (arm.value, arm.unit) == ("50", "mm")  # what fmpy would set: 50
    out = tmp_path / "out"
    ours = run_harness(harness, archive, out, H, "--scheme", "jacobi", "--input-derivatives", "off")
    summary = (out / "summary.txt").read_text()
    assert "unit conversion: parameter calf.tendon.momentArm: 50.0 mm → 0.05 m" in summary
    _, fmpy_shifted = fmpy_runs[H]
    for name in OUTPUT_NAMES:
        assert max_relative_error(ours[name], fmpy_shifted[name]) <= 1e-7, name


def test_harness_gauss_seidel_is_the_sequential_container(cosim, container):
    ours = cosim(H, "--scheme", "gauss-seidel", "--input-derivatives", "off")
    theirs = container(H, sequential=True)
    for name in OUTPUT_NAMES:
        assert max_relative_error(ours[name], theirs[name]) <= 1e-7, name


def test_harness_default_converges_to_the_monolithic_reference(cosim, reference, container):
    errors = [splitting_error(cosim(h), reference, h) for h in STEPS]
    ratios = [errors[i] / errors[i + 1] for i in range(len(errors) - 1)]
    held = splitting_error(container(H, sequential=True), reference, H)
    print(f"harness cosim default (Gauss-Seidel, input derivatives): {errors} at h = {STEPS} s, "
          f"ratios {ratios} (Gauss-Seidel with held inputs: {held} at {H})")
    assert errors[-1] <= 0.01
    # Second order: the calf ramps from theta(t) along the foot's slope to theta(t + h), and
    # the foot's torque, one step late, is continued along the line through its last two
    # values; every input is then right to O(h^2). (A stand-in of the contract in Python
    # measured ratios 4.00, 4.01, 5.9e-6 of range at 1e-4 s; setting theta(t + h) with the
    # slope instead overshoots by a step and measured 1.93, 1.96, 3.3e-3.)
    for ratio in ratios:
        assert ratio >= 3.5
    final = cosim(H)[ANGLE][-1]
    assert abs(final - THETA_STAR) <= 1e-6


def test_the_docs_snippet_runs_the_system_in_fmpy(ssp_path, fmpy_runs):
    """The simulate_ssp snippet of docs/cosim.md, run as written on the archive under test."""
    page = (ROOT / "docs" / "cosim.md").read_text()
    start = page.index("# co-simulation: fmpy\n")
    snippet = page[start:page.index("```", start)]
    namespace = {}
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(snippet.replace("'target/ssp/FootPulledByCalf.ssp'", repr(ssp_path)), namespace)
    finally:
        os.chdir(cwd)
    raw, _ = fmpy_runs[H]
    result = namespace["result"]
    assert np.array_equal(result[ANGLE], raw[ANGLE][:len(result)])


# ---- an SSP written by another tool: pyssp_standard --------------------------------------
#
# The same system written from scratch by pyssp_standard (PyPI, MIT; an SSP authoring
# library: lxml for the XML, shutil.make_archive for the zip, so the archive has directory
# entries and its own element order and prefixes). It writes the bindings differently from
# ours: the foot's values inline in a ParameterBinding of the component, named without the
# component (`segment.mass`), the calf's in a .ssv of the system, named `calf.variable`;
# outputs come before inputs. It cannot write a LinearTransformation (its Connection has no
# serialisation of one), which this system has none of. (OMSimulator, whose `oms_export`
# writes SSPs, does not install here: its PyPI sdist fetches its binaries from
# build.openmodelica.org at build time.)

def write_with_pyssp(system, folder):
    """The archive pyssp_standard writes for the foot pulled by the calf, from the example's
    components, connections and parameter values (as fmpy read them)."""
    from pyssp_standard.common_content_ssc import TypeReal
    from pyssp_standard.parameter_types import ParameterType
    from pyssp_standard.ssd import (Component, Connection, Connector, DefaultExperiment,
                                    ParameterBinding, System)
    from pyssp_standard.ssp import SSP
    from pyssp_standard.ssv import SSV, SSVElem

    def parameter(name, p):
        value = ParameterType(p.type, {"value": p.value, "unit": p.unit})
        # its element() writes every key, None too (a unit-less Real, an Enumeration's
        # `name`), which lxml refuses: drop them
        value.parameter = {k: v for k, v in value.parameter.items() if v is not None}
        return dict(name=name, type_name=p.type, type_value=value)

    values = system["parameter_set"].parameters
    path = folder / "FootPulledByCalf_pyssp.ssp"
    with SSP(path, mode="w") as ssp:
        for source in system["sources"].values():
            ssp.add_resource(source)
        with SSV(ssp.unpacked_path / "resources" / "calf.ssv", mode="w") as ssv:
            ssv.name = "calf"
            for p in values:
                if p.name.startswith("calf."):
                    ssv.parameters.append(parameter(p.name, p))
        with ssp.system_structure as ssd:
            ssd.name, ssd.version = "FootPulledByCalf_pyssp", "1.0"
            ssd.system = System(name="FootPulledByCalf_pyssp")
            for c in find_components(system["ssd"].system):
                component = Component()
                component.name, component.source = c.name, c.source
                component.implementation = "CoSimulation"
                # the units as the FMU declares them (fmpy's connectors carry none)
                md = read_model_description(str(system["sources"][c.name]))
                unit = {v.name: v.unit or (v.declaredType and v.declaredType.unit)
                        for v in md.modelVariables}
                kinds = sorted(c.connectors, key=lambda k: k.kind != "output")
                component.connectors = [Connector(name=k.name, kind=k.kind,
                                                  type_=TypeReal(unit[k.name]))
                                        for k in kinds]
                if c.name == "foot":
                    inline = SSVElem(name="foot", parameters=[
                        parameter(p.name.removeprefix("foot."), p)
                        for p in values if p.name.startswith("foot.")])
                    component.parameter_bindings = [ParameterBinding(ssv=inline)]
                ssd.system.elements.append(component)
            ssd.system.parameter_bindings = [ParameterBinding(source="resources/calf.ssv")]
            for c in system["ssd"].system.connections:
                ssd.add_connection(Connection(start_element=c.startElement,
                                              start_connector=c.startConnector,
                                              end_element=c.endElement, end_connector=c.endConnector))
            ssd.default_experiment = DefaultExperiment()
            ssd.default_experiment.start_time, ssd.default_experiment.stop_time = 0.0, STOP
            assert ssd.check_connections(unconnected_inputs=True, connector_not_in_system=True) == []
    return path


@pytest.fixture(scope="session")
def pyssp_archive(system, tmp_path_factory):
    return write_with_pyssp(system, tmp_path_factory.mktemp("pyssp"))


def test_pyssp_writes_a_valid_ssp_of_its_own(pyssp_archive, system, tmp_path):
    """The archive is SSP 1.0 by the XSDs (fmpy's read_ssd validates it too), and it is not
    ours byte for byte: another writer's layout, bindings and connector order."""
    with zipfile.ZipFile(pyssp_archive) as z:
        names = z.namelist()
        z.extractall(tmp_path)
    assert sorted(n for n in names if not n.endswith("/")) == [
        "SystemStructure.ssd", "resources/Achilles.fmu", "resources/AnkleSegment.fmu",
        "resources/calf.ssv"]
    assert "resources/" in names  # directory entries, which our packager does not write
    for document, schema in [("SystemStructure.ssd", "SystemStructureDescription.xsd"),
                             ("resources/calf.ssv", "SystemStructureParameterValues.xsd")]:
        done = subprocess.run(["xmllint", "--noout", "--schema", str(SCHEMA / schema),
                               str(tmp_path / document)], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr
    ssd = read_ssd(str(pyssp_archive))
    theirs = (tmp_path / "SystemStructure.ssd").read_bytes()
    assert theirs != (EXAMPLE / "SystemStructure.ssd").read_bytes()
    foot = next(c for c in find_components(ssd.system) if c.name == "foot")
    assert [k.kind for k in foot.connectors] == ["output", "output", "input"]
    [inline] = foot.parameterBindings
    assert inline.source is None and {p.name for p in inline.parameterValues[0].parameters} == {
        p.name.removeprefix("foot.") for p in system["parameter_set"].parameters
        if p.name.startswith("foot.")}


def test_harness_runs_the_pyssp_archive_as_its_own(harness, pyssp_archive, cosim, reference,
                                                   tmp_path):
    """harness cosim on pyssp's archive gives our archive's numbers exactly (the same FMUs,
    the same values, bound another way), for both schemes; so its splitting error against
    the monolithic reference and its final angle are those measured above."""
    for options in [(), ("--scheme", "jacobi", "--input-derivatives", "off")]:
        theirs = run_harness(harness, pyssp_archive, tmp_path / "-".join(options or ["default"]),
                             H, *options)
        ours = cosim(H, *options)
        assert set(theirs) == set(ours)
        for name in ours:
            assert np.array_equal(theirs[name], ours[name]), (options, name)
    error = splitting_error(theirs, reference, H)
    print(f"harness cosim on pyssp_standard's archive (Jacobi, held): {error:.3g} of range")
    assert error <= 0.01
    default = run_harness(harness, pyssp_archive, tmp_path / "again", H)
    assert abs(default[ANGLE][-1] - THETA_STAR) <= 1e-6
