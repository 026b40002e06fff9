"""`harness run` of the Reference FMUs' FMI 3.0 Feedthrough, whose inputs and outputs are one
of each 3.0 type (Float32, Float64, Int8…UInt64, Boolean, Enumeration, String, Binary):

- driven by a CSV of every numeric and Boolean input, each output equals fmpy's
  simulate_fmu on the same grid exactly (Co-Simulation and Model Exchange), which tests the
  importer's Float32 and integer calls (`importer/src/instance/typed3.rs`);
- the String and Binary variables are left at their start values and not recorded (as
  fmpy leaves them), and the summary names them; a column naming one is refused by name;
- a value the input's type cannot hold (0.1 for a Float32, 300 for an Int8) is refused
  naming the file, the time and the variable.
"""
import subprocess

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import max_relative_error
from test_harness_model_exchange import merged_rows
from test_reference_fmus import build_reference_fmus

TIME = [0.25 * k for k in range(9)]  # 0 … 2 s, exact in binary
EXACT = 2**53 - 1  # the largest integer magnitude the harness's doubles hold with all below it
# (input, fmpy's dtype, one value per row): each integer within its type's range and the
# ±(2^53 − 1) the harness reads exactly, each Float32 one a Float32
COLUMNS = [
    ("Float32_continuous_input", np.float32,
     [float(np.float32(np.sin(3 * t))) for t in TIME]),
    ("Float32_discrete_input", np.float32, [0.0, 0.0, 1.5, 1.5, -2.25, -2.25, 3.0, 3.0, 0.125]),
    ("Float64_continuous_input", np.float64, [float(np.cos(2 * t)) for t in TIME]),
    ("Float64_discrete_input", np.float64, [0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.7, 0.7, 0.7]),
    ("Int8_input", np.int8, [-128, -128, 127, 127, 5, 5, -1, -1, 0]),
    ("UInt8_input", np.uint8, [0, 0, 255, 255, 17, 17, 17, 200, 200]),
    ("Int16_input", np.int16, [-32768, -32768, 32767, 32767, 9, 9, 9, -300, -300]),
    ("UInt16_input", np.uint16, [0, 65535, 65535, 1, 1, 1, 40000, 40000, 40000]),
    ("Int32_input", np.int32, [-2147483648, -2147483648, 2147483647, 2147483647, 0, 0, 7, 7, 7]),
    ("UInt32_input", np.uint32, [0, 0, 4294967295, 4294967295, 3, 3, 3, 3, 12]),
    ("Int64_input", np.int64, [-EXACT, -5, -5, EXACT, EXACT, -2147483649, 1, 1, 1]),
    ("UInt64_input", np.uint64, [0, 0, 0, EXACT, EXACT, 8, 8, 4294967296, 9]),
    ("Boolean_input", np.bool_, [0, 0, 1, 1, 1, 0, 0, 1, 1]),
    ("Enumeration_input", np.int64, [1, 1, 1, 2, 2, 2, 1, 1, 2]),
]
LEFT_ALONE = ("not set, not recorded: String_input (String input), String_output (String "
              "output), Binary_input (Binary input), Binary_output (Binary output)")


@pytest.fixture(scope="module")
def feedthrough3():
    return build_reference_fmus(3)["Feedthrough"]


def write_inputs(path, columns=COLUMNS, time=TIME):
    with open(path, "w") as f:
        f.write(",".join(["time"] + [name for name, _, _ in columns]) + "\n")
        for k, t in enumerate(time):
            f.write(",".join([repr(t)] + [repr(values[k]) for _, _, values in columns]) + "\n")
    return path


def fmpy_inputs(columns=COLUMNS, time=TIME):
    dtype = [("time", np.float64)] + [(name, t) for name, t, _ in columns]
    rows = [tuple([t] + [values[k] for _, _, values in columns]) for k, t in enumerate(time)]
    return np.array(rows, dtype=dtype)


def harness_run(harness, fmu, out, *args, check=True):
    result = subprocess.run([harness, "run", "--fmu", fmu, "--out", str(out), *args],
                            capture_output=True, text=True)
    if check:
        assert result.returncode == 0, result.stdout + result.stderr
    return result


def equal_to_fmpy(fmu, out, interface, columns, inputs):
    """The harness's rows in `out` against fmpy's simulate_fmu of `fmu` on `inputs`: the same
    output columns (no String, no Binary), the same times and every output exactly equal; the
    harness's (names, rows)."""
    names, ours = merged_rows(out)
    outputs = [name.replace("_input", "_output") for name, _, _ in columns]
    assert sorted(names) == sorted(["time"] + outputs), names
    theirs = simulate_fmu(fmu, fmi_type=interface, stop_time=2.0, output_interval=0.25,
                          input=inputs, output=outputs)
    assert len(ours) == len(theirs), (len(ours), len(theirs))
    np.testing.assert_array_equal(ours[:, 0], theirs["time"])
    for name in outputs:
        a, b = ours[:, names.index(name)], theirs[name].astype(float)
        if interface == "ModelExchange" and name == "Float64_continuous_output":
            # Just before an input event at t_k+1 the harness's line u_k + s (t - t_k) may be
            # 1 ulp off the row fmpy takes (measured 1.4e-17 once, as test_input_jumps.py);
            # the Float32 line is rounded to the nearest Float32, which is the row's.
            assert max_relative_error(a, b) <= 4.4e-16, name
        else:
            np.testing.assert_array_equal(a, b, err_msg=f"{interface} {name}")
    return names, ours


@pytest.mark.parametrize("interface,args", [
    ("ModelExchange", []),  # the default: the run interpolates continuous inputs
    ("CoSimulation", ["--interface", "co-simulation"]),
])
def test_every_typed_input_gives_fmpys_outputs_exactly(harness, feedthrough3, tmp_path,
                                                       interface, args):
    signals = write_inputs(tmp_path / "in.csv")
    result = harness_run(harness, feedthrough3, tmp_path / "out", "--input", str(signals), *args)
    assert LEFT_ALONE in result.stdout, result.stdout
    names, ours = equal_to_fmpy(feedthrough3, tmp_path / "out", interface, COLUMNS, fmpy_inputs())
    # not vacuous: the extremes of each type come back through its own getter, the 64-bit
    # ones beyond 32 bits up to 2^53 - 1 (fmpy's int64 and uint64 are exact)
    assert ours[:, names.index("Int32_output")].min() == -2147483648.0
    assert ours[:, names.index("UInt16_output")].max() == 65535.0
    assert ours[:, names.index("UInt32_output")].max() == 4294967295.0
    assert ours[:, names.index("Int64_output")].min() == -EXACT
    assert ours[:, names.index("UInt64_output")].max() == EXACT


def test_the_default_interface_says_why(harness, feedthrough3, tmp_path):
    signals = write_inputs(tmp_path / "in.csv")
    me = harness_run(harness, feedthrough3, tmp_path / "me", "--input", str(signals))
    assert ("stepped  Model Exchange (the default for continuous inputs: FMI 3.0 has no input "
            "derivatives, so the FMU's Co-Simulation would hold each over the step; "
            "--interface co-simulation to hold them)") in me.stdout, me.stdout
    cs = harness_run(harness, feedthrough3, tmp_path / "cs", "--input", str(signals),
                     "--interface", "co-simulation")
    assert "stepped  Co-Simulation (--interface): the FMU's own solver; each continuous input " \
           "held over the step (FMI 3.0 has no input derivatives;" in cs.stdout, cs.stdout
    # Without inputs nothing is interpolated: Co-Simulation, the default when the FMU has it.
    none = harness_run(harness, feedthrough3, tmp_path / "none", "--stop-time", "1", "--step",
                       "0.5")
    assert "stepped  Co-Simulation (the default when the FMU has it)" in none.stdout
    assert LEFT_ALONE in none.stdout


@pytest.mark.parametrize("column,value,message", [
    ("Float32_continuous_input", 0.1,
     "0.1 at t = 0.5 s is not a Float32 value (the nearest is 0.1, 0.10000000149011612); "
     "the harness does not round what it is given (for FMU input 'Float32_continuous_input')"),
    ("Int8_input", 300,
     "300 at t = 0.5 s is not a whole number within Int8's range -128..=127 (for FMU input "
     "'Int8_input')"),
    # 2^53 + 1 reads as the double 2^53: refused, not passed rounded; 2^64 - 1 as 2^64
    ("Int64_input", 2**53 + 1,
     "9007199254740992 at t = 0.5 s is beyond ±9007199254740991 (2^53 − 1), the integers the "
     "harness reads exactly: it reads recordings as doubles, so the file's digits may be "
     "rounded already (the Int64 holds -9223372036854775808..=9223372036854775807) (for FMU "
     "input 'Int64_input')"),
    ("UInt64_input", 2**64 - 1,
     "18446744073709552000 at t = 0.5 s is beyond ±9007199254740991 (2^53 − 1), the integers "
     "the harness reads exactly: it reads recordings as doubles, so the file's digits may be "
     "rounded already (the UInt64 holds 0..=18446744073709551615) (for FMU input "
     "'UInt64_input')"),
])
def test_a_value_the_type_cannot_hold_is_refused_by_name(harness, feedthrough3, tmp_path,
                                                         column, value, message):
    columns = [(name, t, values[:2] + [value] + values[3:]) if name == column
               else (name, t, values) for name, t, values in COLUMNS]
    signals = write_inputs(tmp_path / "in.csv", columns)
    result = harness_run(harness, feedthrough3, tmp_path / "out", "--input", str(signals),
                         check=False)
    assert result.returncode != 0
    assert f"{signals} column {column}: {message}" in result.stderr, result.stderr


def test_a_column_naming_a_binary_input_is_refused(harness, feedthrough3, tmp_path):
    columns = COLUMNS[:1] + [("Binary_input", np.float64, [1.0] * len(TIME))]
    signals = write_inputs(tmp_path / "in.csv", columns)
    result = harness_run(harness, feedthrough3, tmp_path / "out", "--input", str(signals),
                         check=False)
    assert result.returncode != 0
    assert (f"{signals}: FMU variable 'Binary_input': is a Binary input, which the harness "
            "cannot feed from a recording") in result.stderr, result.stderr


def test_compare_naming_a_binary_output_is_refused_by_name(harness, feedthrough3, tmp_path):
    signals = write_inputs(tmp_path / "in.csv")
    result = harness_run(harness, feedthrough3, tmp_path / "out", "--input", str(signals),
                         "--reference", "Float64_discrete_input", "--compare", "Binary_output",
                         check=False)
    assert result.returncode != 0
    assert ("--compare Binary_output: FMU output 'Binary_output' is a Binary output, which the "
            "harness does not record (it records numbers and Booleans only)") in result.stderr, \
        result.stderr
    assert not (tmp_path / "out" / "results.csv").exists(), "refused before stepping"


def test_fmpy_passes_the_64_bit_values_the_harness_refuses():
    """What an importer that keeps 64-bit integers gives (fmpy: numpy int64/uint64 inputs
    through fmi3SetInt64/UInt64), against which the harness's refusal above is measured:
    2^53 + 1 and 2^64 - 1 come back exactly, where a double holds neither."""
    fmu = build_reference_fmus(3)["Feedthrough"]
    columns = [("Int64_input", np.int64, [2**53 + 1] * 2), ("UInt64_input", np.uint64,
                                                             [2**64 - 1] * 2)]
    theirs = simulate_fmu(fmu, fmi_type="CoSimulation", stop_time=1.0, output_interval=0.5,
                          input=fmpy_inputs(columns, [0.0, 1.0]),
                          output=["Int64_output", "UInt64_output"])
    assert int(theirs["Int64_output"][-1]) == 2**53 + 1
    assert int(theirs["UInt64_output"][-1]) == 2**64 - 1
    assert float(2**53 + 1) == float(2**53)  # why the harness refuses it
