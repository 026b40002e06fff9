"""tests/all.sh runs clippy, `cargo doc` and the test binaries' build beside the packaging, and
the Python tests beside the Rust tests, and still fails, with the failing tool's message, when
any of them fails. The script runs in a scratch copy of the repository whose `cargo`, Python and
system tools are stand-ins: each records what it was asked, and the stand-ins of two jobs meant to
run side by side wait for each other (a rendezvous through marker files), so that a script
running them one after the other fails instead (the first one gives up waiting)."""
import os
import shutil
import subprocess
import time

import pytest

from conftest import ROOT

# Each stand-in: `<name> <arguments>` appended to $FAKE_LOG; `rendezvous ME OTHER`: marks ME
# started, then waits (at most $FAKE_WAIT s) for OTHER to start, else fails.
COMMON = r"""
echo "$(basename "$0") $*" >>"$FAKE_LOG"
rendezvous() {
    : >"$FAKE_DIR/$1.started"
    i=0
    while [ ! -e "$FAKE_DIR/$2.started" ]; do
        i=$((i + 1))
        if [ "$i" -gt $((FAKE_WAIT * 10)) ]; then
            echo "stand-in: $1 ran while $2 did not" >&2
            exit 3
        fi
        sleep 0.1
    done
}
fail_if() { [ "$FAKE_FAIL" != "$1" ] || { echo "stand-in $1: the failure asked for" >&2; exit 101; }; }
"""

CARGO = COMMON + r"""
case "$*" in
    "clippy "*) rendezvous clippy package; fail_if clippy
        [ -z "$FAKE_SLOW_CLIPPY" ] || { sleep "$FAKE_SLOW_CLIPPY"; : >"$FAKE_DIR/clippy.ended"; } ;;
    "run --release "*) rendezvous package clippy; fail_if package ;;
    "test --workspace --profile ci") rendezvous rust python ;;
    "build --release -q -p harness") [ -e "$FAKE_DIR/package.started" ] ;;
esac
"""

PYTHON = COMMON + r"""
case "$*" in
    *"-m ziglang version"*) echo 0.17.1 ;;
    *" -c "*|"-c "*) echo /nowhere/schema.xsd ;;
    *"-m pytest"*) rendezvous python rust; fail_if python ;;
esac
"""

RUSTUP = COMMON + r"""
[ "$*" = "target list --installed" ] && echo x86_64-pc-windows-gnu
"""

ZIGBUILD = COMMON + r"""
[ "$*" = --version ] && echo "cargo-zigbuild 0.24.1"
"""

SYSTEM_TOOLS = ["xmllint", "valgrind", "cmake", "x86_64-w64-mingw32-gcc", "wine64", "chromium",
                "apt-get", "sudo"]


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("#!/bin/sh\n" + text)
    path.chmod(0o755)


def run_all_sh(tmp_path, fail="", wait=20, slow_clippy=""):
    """tests/all.sh of this checkout, in a scratch repository with stand-ins; returns the
    finished process and the log of the stand-ins' calls."""
    repo, bin_dir = tmp_path / "repo", tmp_path / "bin"
    (repo / "tests").mkdir(parents=True)
    shutil.copy(ROOT / "tests" / "all.sh", repo / "tests" / "all.sh")
    write(bin_dir / "cargo", CARGO)
    write(bin_dir / "rustup", RUSTUP)
    for tool in SYSTEM_TOOLS:
        write(bin_dir / tool, COMMON)
    write(repo / ".venv" / "bin" / "python", PYTHON)
    write(repo / ".venv" / "bin" / "pip", COMMON)
    write(repo / "target" / "tools" / "ziglang" / "bin" / "python", PYTHON)
    write(repo / "target" / "tools" / "ziglang" / "bin" / "cargo-zigbuild", ZIGBUILD)
    log = tmp_path / "calls.log"
    env = {k: v for k, v in os.environ.items() if k not in ("CARGO_TARGET_DIR", "CI", "ACHILLES_WINDOWS")}
    env.update(PATH=f"{bin_dir}:{os.environ['PATH']}", FAKE_LOG=str(log), FAKE_DIR=str(tmp_path),
               FAKE_FAIL=fail, FAKE_WAIT=str(wait), FAKE_SLOW_CLIPPY=slow_clippy)
    done = subprocess.run(["bash", str(repo / "tests" / "all.sh")], cwd=repo, env=env,
                          capture_output=True, text=True, timeout=120)
    return done, log.read_text().splitlines()


def test_the_lints_run_beside_the_packaging_and_the_python_tests_beside_the_rust_tests(tmp_path):
    done, calls = run_all_sh(tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr
    cargo = [c for c in calls if c.startswith("cargo ")]
    # every step of before, each once, the test binaries built before the tests run
    for command in ["cargo fmt --all -- --check",
                    "cargo clippy --workspace --all-targets --profile ci -- -D warnings",
                    "cargo doc --workspace --no-deps --profile ci",
                    "cargo test --workspace --profile ci --no-run",
                    "cargo run --release -q -p fmu -- --windows",
                    "cargo build --release -q -p harness",
                    "cargo test --workspace --profile ci"]:
        assert cargo.count(command) == 1, (command, cargo)
    assert cargo.index("cargo test --workspace --profile ci --no-run") < cargo.index(
        "cargo test --workspace --profile ci")
    assert any(c.startswith("python -m pytest tests/python") for c in calls), calls
    # the phases, and each background job's own time, in the summary
    summary = done.stdout.split("==> durations (wall)")[1]
    for name in ["install", "package+lints", "(lints+build)", "tests", "(Rust tests)", "(Python)",
                 "total"]:
        assert f"\n{name} " in summary, summary


@pytest.mark.parametrize("fail, message", [
    ("clippy", "tests/all.sh: clippy, cargo doc or the test binaries' build failed (exit 101"),
    ("python", "tests/all.sh: the Python tests failed (exit 101"),
])
def test_a_background_jobs_failure_fails_the_script_with_its_message(tmp_path, fail, message):
    done, _ = run_all_sh(tmp_path, fail=fail)
    assert done.returncode != 0
    # the job's output (its log, printed when it ends), then the script's word on it
    assert f"stand-in {fail}: the failure asked for" in done.stdout
    assert message in done.stderr


def test_a_failed_packaging_ends_the_background_job(tmp_path):
    # clippy, in the background, takes 2 s more after the packaging has started (and failed)
    done, calls = run_all_sh(tmp_path, fail="package", slow_clippy="2")
    assert done.returncode == 101
    assert "stand-in package: the failure asked for" in done.stderr
    time.sleep(3)
    assert not (tmp_path / "clippy.ended").exists(), "the background clippy outlived the script"
    assert not any(c.startswith("cargo doc") for c in calls), calls
