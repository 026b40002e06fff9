"""`harness run` of the Reference FMUs' FMI 2.0 Feedthrough (the `reference-fmus` build
test_reference_fmus.py makes, no build of its own), whose inputs and outputs are one of
each 2.0 type (Real continuous and discrete, Integer, Boolean, Enumeration, String):

- driven by a CSV of every numeric and Boolean input, each output equals fmpy's
  simulate_fmu on the same grid exactly (Co-Simulation and Model Exchange);
- the String variables are left at their start values and not recorded (as fmpy leaves
  them), and the summary names them; `--compare String_output` is refused by name;
- an Integer or Enumeration value that is no whole number of an Int32's range is refused
  naming the file, the column, the time, the variable and its 2.0 type (Integer,
  Enumeration: not the 3.0 name Int32 it is checked as).
"""
import numpy as np
import pytest

from test_feedthrough3 import equal_to_fmpy, fmpy_inputs, harness_run, write_inputs
from test_reference_fmus import build_reference_fmus

TIME = [0.25 * k for k in range(9)]  # 0 … 2 s, exact in binary
COLUMNS = [
    ("Float64_continuous_input", np.float64, [float(np.cos(2 * t)) for t in TIME]),
    ("Float64_discrete_input", np.float64, [0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.7, 0.7, 0.7]),
    ("Int32_input", np.int32, [-2147483648, -2147483648, 2147483647, 2147483647, 0, 0, 7, 7, 7]),
    ("Boolean_input", np.bool_, [0, 0, 1, 1, 1, 0, 0, 1, 1]),
    ("Enumeration_input", np.int32, [1, 1, 1, 2, 2, 2, 1, 1, 2]),
]
LEFT_ALONE = "not set, not recorded: String_input (String input), String_output (String output)"


@pytest.fixture(scope="module")
def feedthrough2():
    return build_reference_fmus(2)["Feedthrough"]


@pytest.mark.parametrize("interface,args", [
    ("ModelExchange", []),  # the default: the run interpolates a continuous input
    ("CoSimulation", ["--interface", "co-simulation"]),
])
def test_every_2_0_type_gives_fmpys_outputs_exactly(harness, feedthrough2, tmp_path, interface,
                                                    args):
    signals = write_inputs(tmp_path / "in.csv", COLUMNS, TIME)
    result = harness_run(harness, feedthrough2, tmp_path / "out", "--input", str(signals), *args)
    assert LEFT_ALONE in result.stdout, result.stdout
    stepped = {"ModelExchange": "Model Exchange (the default for continuous inputs: its "
                                 "canInterpolateInputs is not true",
               "CoSimulation": "Co-Simulation (--interface)"}[interface]
    assert f"stepped  {stepped}" in result.stdout, result.stdout
    names, ours = equal_to_fmpy(feedthrough2, tmp_path / "out", interface, COLUMNS,
                                fmpy_inputs(COLUMNS, TIME))
    # not vacuous: the Int32 extremes and both options come back
    assert ours[:, names.index("Int32_output")].min() == -2147483648.0
    assert ours[:, names.index("Int32_output")].max() == 2147483647.0
    assert set(ours[:, names.index("Enumeration_output")]) == {1.0, 2.0}


@pytest.mark.parametrize("column,value,type_name", [
    ("Int32_input", 2.5, "Integer"),
    ("Int32_input", 2147483648, "Integer"),
    ("Enumeration_input", 1.5, "Enumeration"),
])
def test_an_integer_value_the_2_0_type_cannot_hold_is_refused_by_name(harness, feedthrough2,
                                                                      tmp_path, column, value,
                                                                      type_name):
    columns = [(name, t, values[:2] + [value] + values[3:]) if name == column
               else (name, t, values) for name, t, values in COLUMNS]
    signals = write_inputs(tmp_path / "in.csv", columns, TIME)
    result = harness_run(harness, feedthrough2, tmp_path / "out", "--input", str(signals),
                         check=False)
    assert result.returncode != 0
    # the time names the row (the harness's recordings keep no line numbers)
    assert (f"{signals} column {column}: {value} at t = 0.5 s is not a whole number within "
            f"{type_name}'s range -2147483648..=2147483647 (for FMU input '{column}')"
            ) in result.stderr, result.stderr


def test_compare_naming_a_string_output_is_refused_by_name(harness, feedthrough2, tmp_path):
    signals = write_inputs(tmp_path / "in.csv", COLUMNS, TIME)
    result = harness_run(harness, feedthrough2, tmp_path / "out", "--input", str(signals),
                         "--reference", "Float64_discrete_input", "--compare", "String_output",
                         check=False)
    assert result.returncode != 0
    assert ("--compare String_output: FMU output 'String_output' is a String output, which the "
            "harness does not record (it records numbers and Booleans only)") in result.stderr, \
        result.stderr
    assert not (tmp_path / "out" / "results.csv").exists(), "refused before stepping"
