#!/usr/bin/env bash
# Every test of Achilles, from a fresh clone: installs what the tests need
# (xmllint, valgrind, MinGW-w64, wine64 and chromium from Debian, the Rust target
# x86_64-pc-windows-gnu, a Python venv with fmpy and pytest), builds and
# packages the FMU, then runs the Rust and the Python test suites.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*"; }

# Each phase's wall time, printed at the end: `phase NAME` closes the phase before it.
phases=""; phase_name=""; phase_start=$SECONDS; all_start=$SECONDS
phase() {
    [ -z "$phase_name" ] || phases="$phases$(printf '%-14s %5d s' "$phase_name" $((SECONDS - phase_start)))\n"
    phase_name="$1"; phase_start=$SECONDS
}
report() {
    phase ""
    printf '\n==> durations (wall)\n%b%-14s %5d s\n' "$phases" total $((SECONDS - all_start))
}
trap report EXIT

phase install

step "system tools (xmllint, valgrind, cmake, MinGW-w64, wine64, chromium)"
missing=""
command -v xmllint >/dev/null 2>&1 || missing="$missing libxml2-utils"
command -v valgrind >/dev/null 2>&1 || missing="$missing valgrind"
# builds the Reference FMUs of tests/python/test_reference_fmus.py
command -v cmake >/dev/null 2>&1 || missing="$missing cmake"
# sundials-sys (the importer's CVODE) builds SUNDIALS with cmake and binds it with bindgen
ls /usr/lib/llvm-*/lib/libclang.so >/dev/null 2>&1 || missing="$missing libclang-dev"
# the win64 DLLs' linker, and wine64 to run them in fmu/tests/windows.rs
# (every packaged FMU)
command -v x86_64-w64-mingw32-gcc >/dev/null 2>&1 || missing="$missing gcc-mingw-w64-x86-64"
[ -x /usr/lib/wine/wine64 ] || command -v wine64 >/dev/null 2>&1 ||
    command -v wine >/dev/null 2>&1 || missing="$missing wine64"
# headless screenshots of the HTML reports (tests/python/test_report_html.py)
command -v chromium >/dev/null 2>&1 || missing="$missing chromium"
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
FMI3_XSD="$(.venv/bin/python -c 'import fmpy, pathlib; print(pathlib.Path(fmpy.__file__).parent / "schema/fmi3/fmi3ModelDescription.xsd")')"
export FMI3_XSD

step "cargo-zigbuild and zig (target/tools) for the glibc 2.17 library"
# The packager builds the FMU's library with cargo-zigbuild against glibc 2.17
# (and installs these itself when they are missing); the versions are pinned in
# fmu/src/main.rs too, whose unit test checks that the two agree.
tools="${CARGO_TARGET_DIR:-target}/tools"
# Both are prebuilt wheels from PyPI in one venv: seconds, nothing compiled.
[ -x "$tools/ziglang/bin/python" ] || python3 -m venv "$tools/ziglang"
[ "$("$tools/ziglang/bin/cargo-zigbuild" --version 2>/dev/null)" = "cargo-zigbuild 0.24.1" ] &&
    [ "$("$tools/ziglang/bin/python" -m ziglang version 2>/dev/null)" = 0.17.1 ] ||
    "$tools/ziglang/bin/python" -m pip install -q --disable-pip-version-check cargo-zigbuild==0.24.1 ziglang==0.17.1

step "Rust target x86_64-pc-windows-gnu for the win64 DLLs"
# The packager adds binaries/win64/<model identifier>.dll (linked by MinGW-w64)
# to each FMU when this target is installed. It comes from the Rust dist server
# (static.rust-lang.org), which a machine that reaches only package registries
# cannot reach: then the FMUs are Linux only and the wine tests
# (fmu/tests/windows.rs, for every packaged FMU)
# skip. Once the target is there, the DLLs are required: the packager must
# build them and the wine tests run them.
if rustup target list --installed 2>/dev/null | grep -qx x86_64-pc-windows-gnu ||
    rustup target add x86_64-pc-windows-gnu; then
    ACHILLES_WINDOWS=required
    export ACHILLES_WINDOWS
else
    echo "note: could not install the Rust target x86_64-pc-windows-gnu (no network to the" \
        "Rust dist server?): packaging the FMUs for Linux only, the wine tests skip"
fi

# Jobs in the background, to use the core a single-threaded step leaves idle: each in its own
# process group (set -m), so that an early exit ends all of it; reading nothing (a background
# group that read the terminal would stop); its output in a log printed when it is waited
# for; its failure this script's failure.
background_pids=()
background_logs=()
end_background() {
    local pid
    for pid in "${background_pids[@]}"; do
        if kill -0 "$pid" 2>/dev/null; then kill -- "-$pid" 2>/dev/null || true; fi
    done
    [ ${#background_logs[@]} = 0 ] || rm -f "${background_logs[@]}"
}
trap 'end_background; report' EXIT
# start_background NICENESS FUNCTION: runs FUNCTION in the background; sets background_pid and
# background_log (its output; its wall time in seconds in "$background_log.time")
start_background() {
    background_log="$(mktemp)"
    background_logs+=("$background_log" "$background_log.time")
    set -m
    (
        renice -n "$1" -p "$BASHPID" >/dev/null || true
        start=$SECONDS
        "$2"
        echo $((SECONDS - start)) >"$background_log.time"
    ) </dev/null >"$background_log" 2>&1 &
    background_pid=$!
    set +m
    background_pids+=("$background_pid")
}
# finish_background PID LOG WHAT: waits for the job, prints its output; fails as it failed
finish_background() {
    local status=0
    wait "$1" || status=$?
    cat "$2"
    if [ "$status" != 0 ]; then
        echo "tests/all.sh: $3 failed (exit $status; its output above)" >&2
    fi
    return "$status"
}

# The lints, the docs and the build of the test binaries (profile ci, target/ci) run in the
# background while the FMUs are packaged (profiles fmu-lib and release: their own folders of
# target/, so neither waits on the other's build-directory lock): the packaging's fat-LTO
# links are single-threaded and leave a core idle. The background job runs nice'd, so that
# the packaging, the longer of the two, keeps its pace.
lints_and_test_build() {
    # The tests' profile `ci` (Cargo.toml): release without fat LTO, so that the test
    # binaries link fast; the lints and the tests share its build scripts and proc macros.
    cargo clippy --workspace --all-targets --profile ci -- -D warnings
    # the docs build without a warning (broken or private links, stray HTML)
    RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --profile ci
    cargo test --workspace --profile ci --no-run
}
step "format (then, in the background, the lints, the docs and the test binaries' build)"
phase "package+lints"
cargo fmt --all -- --check
start_background 10 lints_and_test_build
lints_pid=$background_pid lints_log=$background_log

step "package target/fmu/Achilles.fmu, AnkleSegment.fmu, BalanceController.fmu and the same three as FMI 3.0 in target/fmu/3.0/ (the portable glibc 2.17 libraries, the win64 DLLs)"
# (with the DLL required, --windows: fail here, not in the tests, without it)
# The packaged libraries (profile fmu-lib) and the harness the Python tests run
# (target/release/harness: release) are what users get, with fat LTO.
if [ "${ACHILLES_WINDOWS:-}" = required ]; then
    cargo run --release -q -p fmu -- --windows
else
    cargo run --release -q -p fmu
fi
# Every test that loads the FMU's library loads this packaged one (tests/support).
ACHILLES_FMU="$(cd "${CARGO_TARGET_DIR:-target}" && pwd)/fmu/Achilles.fmu"
ACHILLES_FMU3="$(cd "${CARGO_TARGET_DIR:-target}" && pwd)/fmu/3.0/Achilles.fmu"
ANKLE_SEGMENT_FMU="$(cd "${CARGO_TARGET_DIR:-target}" && pwd)/fmu/AnkleSegment.fmu"
BALANCE_CONTROLLER_FMU="$(cd "${CARGO_TARGET_DIR:-target}" && pwd)/fmu/BalanceController.fmu"
export ACHILLES_FMU ACHILLES_FMU3 ANKLE_SEGMENT_FMU BALANCE_CONTROLLER_FMU
cargo build --release -q -p harness

step "clippy, cargo doc and the test binaries' build (in the background): their output"
finish_background "$lints_pid" "$lints_log" "clippy, cargo doc or the test binaries' build" || exit
lints_time="$(cat "$lints_log.time")"

# The Python tests (one process, their commands one at a time) run beside the Rust tests
# (cargo runs one test binary at a time, some of them one long test): neither writes what
# the other reads (the packaged FMUs are replaced whole, by a rename, when a README command
# repackages them).
python_tests() {
    .venv/bin/python -m pytest tests/python -q --durations=15
}
step "Rust tests (and the Python tests in the background: fmpy against the packaged FMU)"
phase "tests"
phases="$phases$(printf '%-14s %5d s' "(lints+build)" "$lints_time")\n"
start_background 0 python_tests
python_pid=$background_pid python_log=$background_log
rust_start=$SECONDS
rust=0
# (built above: cargo runs the test binaries)
cargo test --workspace --profile ci || rust=$?
rust_time=$((SECONDS - rust_start))

step "Python tests (in the background): their output"
python=0
finish_background "$python_pid" "$python_log" "the Python tests" || python=$?
phase ""
phases="$phases$(printf '%-14s %5d s' "(Rust tests)" "$rust_time")\n"
phases="$phases$(printf '%-14s %5d s' "(Python)" "$(cat "$python_log.time" 2>/dev/null || echo 0)")\n"
if [ "$rust" != 0 ] || [ "$python" != 0 ]; then
    [ "$rust" = 0 ] || echo "tests/all.sh: the Rust tests failed (exit $rust; cargo's output above)" >&2
    exit 1
fi
