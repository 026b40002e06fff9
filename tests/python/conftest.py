"""Shared fixtures: the packaged FMUs, the harness binary and the thesis' closed forms (docs/model.md section 4)."""
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def fmu_path():
    path = pathlib.Path(os.environ.get("ACHILLES_FMU", ROOT / "target" / "fmu" / "Achilles.fmu"))
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p fmu` first (tests/all.sh does)")
    return str(path)


@pytest.fixture(scope="session")
def fmu3_path():
    """The packaged FMI 3.0 Achilles.fmu (`ACHILLES_FMU3`, as tests/all.sh sets it)."""
    default = ROOT / "target" / "fmu" / "3.0" / "Achilles.fmu"
    path = pathlib.Path(os.environ.get("ACHILLES_FMU3", default))
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p fmu` first (tests/all.sh does)")
    return str(path)


@pytest.fixture(scope="session")
def segment_path():
    """The packaged AnkleSegment.fmu (`ANKLE_SEGMENT_FMU`, as tests/all.sh sets it)."""
    default = ROOT / "target" / "fmu" / "AnkleSegment.fmu"
    path = pathlib.Path(os.environ.get("ANKLE_SEGMENT_FMU", default))
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p fmu` first (tests/all.sh does)")
    return str(path)


@pytest.fixture(scope="session")
def controller_path():
    """The packaged BalanceController.fmu (`BALANCE_CONTROLLER_FMU`, as tests/all.sh sets it)."""
    default = ROOT / "target" / "fmu" / "BalanceController.fmu"
    path = pathlib.Path(os.environ.get("BALANCE_CONTROLLER_FMU", default))
    if not path.is_file():
        pytest.fail(f"{path} does not exist: run `cargo run --release -p fmu` first (tests/all.sh does)")
    return str(path)


def target_dir():
    """Cargo's target folder (`CARGO_TARGET_DIR`, else target/ of the workspace)."""
    return pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


@pytest.fixture(scope="session")
def harness():
    """target/release/harness (`cargo test --release` builds it), built when missing."""
    path = target_dir() / "release" / "harness"
    if not path.is_file():
        subprocess.run(["cargo", "build", "--release", "-p", "harness"], cwd=ROOT, check=True)
    done = subprocess.run([str(path), "--help"], capture_output=True, text=True)
    assert done.returncode == 0, f"`{path} --help` fails: {done.stderr}"
    return str(path)


def thesis_presets():
    """The rows of data/thesis/fitted_parameters.csv in SI, as the FMU's Preset items 2, 3, ..."""
    import csv

    lengths = {}
    with open(ROOT / "data" / "thesis" / "tendon_lengths.csv") as f:
        for row in csv.DictReader(f):
            if row["method"] == "ultrasound":
                lengths[(row["volunteer"], row["foot"])] = float(row["rest_length_mm"]) * 1e-3
    presets = []
    with open(ROOT / "data" / "thesis" / "fitted_parameters.csv") as f:
        for i, row in enumerate(csv.DictReader(f)):
            presets.append(
                dict(
                    item=i + 2,
                    name=f"V{row['volunteer']}_{row['foot']}_{row['movement']}",
                    b=float(row["b_Ns_per_mm"]) * 1e3,
                    k2=float(row["k2_N_per_mm"]) * 1e3,
                    k1=float(row["k1_N_per_mm"]) * 1e3,
                    rest=lengths[(row["volunteer"], row["foot"])],
                )
            )
    return presets


def max_relative_error(actual, expected):
    """max |actual - expected| relative to the range of the expected signal."""
    actual, expected = np.asarray(actual), np.asarray(expected)
    scale = np.ptp(expected) or np.max(np.abs(expected)) or 1.0
    return float(np.max(np.abs(actual - expected)) / scale)


def without_co_simulation(fmu, target):
    """`fmu` copied to `target` with its <CoSimulation> element removed (which fmpy
    validate accepts): a Model Exchange-only FMU."""
    import zipfile
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(target, "w") as out:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                start = text.index("<CoSimulation")
                close = text.find("</CoSimulation>", start)
                end = close + len("</CoSimulation>") if close >= 0 else text.index("/>", start) + 2
                data = (text[:start] + text[end:]).encode()
            out.writestr(item, data)
    return target
