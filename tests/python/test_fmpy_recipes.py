"""The "From fmpy" recipes of docs/fmu.md, run as written, and the figures they give.

Each ```python block of the page that starts with `# recipe: NAME` is executed in
order in one namespace (the `setup` block first), from the repository root, with the
FMU path replaced by the packaged FMU under test. Each recipe's max and RMS difference to
OpenSim's inverse dynamics must be FIGURES' (this test's record of them, to its digits), and
the page's table row of the recipe must print those figures."""
import csv
import os
import re
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.simulation import Input

from conftest import ROOT
from test_inverse_dynamics import MAPPING, TSV

PAGE_PATH = ROOT / "docs" / "fmu.md"
PAGE = PAGE_PATH.read_text()
# Ankle moment − OpenSim's, max / RMS in N·m, per recipe (and with fmpy's derivative buffer
# resized, "(measured)"), to the digits the page prints.
FIGURES = {
    "me_cvode": ("0.0027", "0.0007"),
    "me_euler": ("0.0027", "0.0007"),
    "cs_held": ("20.64", "6.13"),
    "cs_forward": ("0.0019", "0.0006"),
    "(measured)": ("2.60", "0.21"),
}


def recipes():
    blocks = re.findall(r"```python\n# recipe: (\w+)\n(.*?)```", PAGE, flags=re.S)
    return dict(blocks)


def table_row(name):
    """The page's table cell of (max, rms) for `recipe`, as printed."""
    match = re.search(rf"^\| `?{re.escape(name)}`? \|[^|]*\| (.*?) \|$", PAGE, flags=re.M)
    assert match, f"{PAGE_PATH} has no table row for {name}"
    return match.group(1)


def close_to_printed(value, printed):
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return abs(value - float(printed)) <= 0.5 * 10.0 ** -decimals + 1e-12


@pytest.fixture(scope="module")
def namespace(fmu_path):
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        ns = {}
        exec(recipes()["setup"].replace("'target/fmu/Achilles.fmu'", repr(fmu_path)), ns)
        yield ns
    finally:
        os.chdir(cwd)


def run(namespace, name):
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        exec(recipes()[name], namespace)
    finally:
        os.chdir(cwd)
    return namespace


def errors(namespace):
    moment = np.asarray(namespace["moment"])
    opensim = namespace["opensim"]
    assert moment.shape == opensim.shape == (151,)
    e = moment - opensim
    return float(np.max(np.abs(e))), float(np.sqrt(np.mean(e**2)))


@pytest.mark.parametrize("name", ["me_cvode", "me_euler", "cs_held", "cs_forward"])
def test_each_recipe_gives_its_figures(namespace, name):
    worst, rms = errors(run(namespace, name))
    expected_max, expected_rms = FIGURES[name]
    assert close_to_printed(worst, expected_max), (name, worst, expected_max)
    assert close_to_printed(rms, expected_rms), (name, rms, expected_rms)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_the_page_prints_each_recipes_figures(name):
    assert [x.strip() for x in table_row(name).split("/")] == list(FIGURES[name]), table_row(name)


def test_model_exchange_meets_the_acceptance_bound(namespace):
    worst, _ = errors(run(namespace, "me_cvode"))
    assert worst <= 0.005


def test_fmpy_input_derivatives_fail_as_the_page_says(namespace):
    with pytest.raises(ValueError, match="Can only assign sequence of same size"):
        run(namespace, "cs_derivatives")
    assert "Can only assign sequence of same size" in table_row("cs_derivatives")


def test_with_fmpys_buffer_resized_its_backward_slopes_give_the_figures_printed(namespace, monkeypatch):
    """fmpy's Input allocates its derivative buffer for 9 inputs: resize it, and what is
    left is fmpy's choice of slope at a sample (the segment before it)."""
    original = Input.__init__

    def sized(self, *args, **kwargs):
        original(self, *args, **kwargs)
        self.continuous = [
            c._replace(derivatives=(type(c.derivatives)._type_ * len(c.vrs))()) for c in self.continuous
        ]

    monkeypatch.setattr(Input, "__init__", sized)
    ns = dict(namespace)
    exec(recipes()["cs_derivatives"].split("#")[0] + "\nmoment = r['ankle.moment']", ns)
    worst, rms = errors(ns)
    expected_max, expected_rms = FIGURES["(measured)"]
    assert close_to_printed(worst, expected_max), (worst, rms, expected_max)
    assert close_to_printed(rms, expected_rms), (rms, expected_rms)


def test_the_strain_examples(namespace):
    ns = run(namespace, "creep")
    assert round(ns["strain"] * 100, 1) == 3.1 and "3.1 %" in recipes()["creep"]
    ns = run(namespace, "creep_preset")
    assert round(ns["strain"] * 100, 1) == 16.2 and "16.2 %" in recipes()["creep_preset"]
    # the FMU's warning prints the strain to two decimals; the page quotes it
    assert round(ns["strain"] * 100, 2) == 16.18 and "16.18 %" in PAGE


def test_the_enumeration_codes_are_the_fmus(fmu_path):
    md = read_model_description(fmu_path)
    types = {t.name: t for t in md.typeDefinitions}
    variables = {v.name: v for v in md.modelVariables}
    for name in ["drive", "anthropometry", "tendon.lever"]:
        items = types[variables[name].declaredType.name].items
        expected = ", ".join(f"{i.value} `{i.name}`" for i in items)
        assert f"| `{name}` | {expected} |" in PAGE, expected
    presets = types["Preset"].items
    first, last = presets[1], presets[-1]
    assert f"1 `custom`, {first.value} `{first.name}` … {last.value} `{last.name}`" in PAGE


def test_the_input_csv_is_the_trials_tsv():
    """`right_foot_fmu_inputs.csv` is the TSV's input columns under the FMU's names."""
    with open(TSV) as f:
        tsv = list(csv.DictReader(f, delimiter="\t"))
    with open(TSV.parent / "right_foot_fmu_inputs.csv") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(tsv) == 151
    for ours, theirs in zip(rows, tsv):
        assert ours["time"] == theirs["time_s"]
        for name, column in MAPPING.items():
            assert ours[name] == theirs[column], (name, ours["time"])


def test_fmpys_command_line_gives_the_me_cvode_recipes_moment(namespace, fmu_path, tmp_path):
    """The page's `fmpy simulate` block (run as written by test_readme_commands.py) is
    `me_cvode` from the command line: the same ankle moment, at the same 151 samples."""
    block = re.search(r"^```sh\n(\.venv/bin/fmpy simulate .*?)^```", PAGE, flags=re.S | re.M)
    assert block, f"{PAGE_PATH} has no ```sh block with `fmpy simulate`"
    command = re.sub(r"\\\n\s*", " ", block.group(1)).strip()
    assert "--interface-type ModelExchange" in command and "--start-values drive 3" in command
    output = tmp_path / "me.csv"
    command = re.sub(r"--output-file \S+", f"--output-file {output}", command)
    command = command.replace("target/fmu/Achilles.fmu", fmu_path, 1)
    done = subprocess.run(["bash", "-euo", "pipefail", "-c", command], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    cli = np.genfromtxt(output, delimiter=",", names=True)
    recipe = run(namespace, "me_cvode")["moment"]
    assert cli.shape == (151,)
    np.testing.assert_allclose(cli["time"], np.arange(151) / 60, rtol=0, atol=1e-12)
    difference = float(np.max(np.abs(cli["anklemoment"] - np.asarray(recipe))))
    print(f"fmpy simulate against me_cvode: max |Δ ankle.moment| = {difference:.3g} N·m")
    assert difference <= 1e-9, difference
