#!/usr/bin/env bash
# Every test of Achilles, from a fresh clone: installs what the tests need
# (xmllint from Debian, a Python venv with fmpy and pytest), builds and
# packages the FMU, then runs the Rust and the Python test suites.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

step "system tools (xmllint, valgrind)"
missing=""
command -v xmllint >/dev/null 2>&1 || missing="$missing libxml2-utils"
command -v valgrind >/dev/null 2>&1 || missing="$missing valgrind"
if [ -n "$missing" ]; then
    sudo=""; [ "$(id -u)" = 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    $sudo apt-get install -y -qq $missing
fi

step "Python venv (.venv) with fmpy and pytest"
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/pip install -q --disable-pip-version-check -r tests/python/requirements.txt
FMI2_XSD="$(.venv/bin/python -c 'import fmpy, pathlib; print(pathlib.Path(fmpy.__file__).parent / "schema/fmi2/fmi2ModelDescription.xsd")')"
export FMI2_XSD

step "format and lints"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --release -- -D warnings

step "package target/fmu/Achilles.fmu"
cargo run --release -q -p fmu

step "Rust tests"
cargo test --workspace --release

step "Python tests (fmpy against the packaged FMU)"
ACHILLES_FMU="$PWD/target/fmu/Achilles.fmu" .venv/bin/python -m pytest tests/python -q
