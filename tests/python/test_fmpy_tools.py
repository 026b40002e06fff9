"""The packaged FMU as FMI tools see it: the official XSD, fmpy's validator and
fmpy's command line."""
import csv
import pathlib
import subprocess
import sys
import zipfile

import fmpy
from fmpy.validation import validate_fmu

XSD = pathlib.Path(fmpy.__file__).parent / "schema" / "fmi2" / "fmi2ModelDescription.xsd"


def test_fmpy_validate_reports_no_problem(fmu_path):
    assert validate_fmu(fmu_path) == []


def test_model_description_validates_against_the_official_xsd(fmu_path, tmp_path):
    with zipfile.ZipFile(fmu_path) as z:
        z.extract("modelDescription.xml", tmp_path)
    result = subprocess.run(
        ["xmllint", "--noout", "--schema", str(XSD), str(tmp_path / "modelDescription.xml")],
        capture_output=True, text=True,
    )
    assert result.returncode == 0, result.stderr


def test_archive_layout(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = set(z.namelist())
    assert {"modelDescription.xml", "binaries/linux64/Achilles.so", "documentation/index.html"} <= names


def test_fmpy_simulate_command_line_with_an_input_file(fmu_path, tmp_path):
    """`fmpy simulate --input-file`: a 1 kN tendon force from t = 0 gives x1 = x2 + F/k1."""
    inputs = tmp_path / "input.csv"
    inputs.write_text("time,tendon.forceIn\n0,1000\n1,1000\n")
    out = tmp_path / "out.csv"
    fmpy_cli = pathlib.Path(sys.executable).parent / "fmpy"
    subprocess.run(
        [str(fmpy_cli), "simulate", fmu_path, "--input-file", str(inputs), "--output-file", str(out),
         "--stop-time", "1", "--output-interval", "0.01",
         "--output-variables", "tendon.force", "mtu.displacement", "muscle.elongation"],
        check=True, capture_output=True, text=True,
    )
    with open(out) as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 101
    for row in rows:
        assert abs(float(row["tendon.force"]) - 1000.0) <= 1e-9
        tendon = float(row["mtu.displacement"]) - float(row["muscle.elongation"])
        assert abs(tendon - 1000.0 / 188000.0) <= 1e-12
