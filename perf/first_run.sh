#!/usr/bin/env bash
# The README's first command on a fresh clone (its own fresh target/), timed by part:
#
#   bash perf/first_run.sh            # this checkout's HEAD
#   bash perf/first_run.sh 7174869    # any commit, to compare before and after
#   bash perf/first_run.sh --line 109 150 120 2 2026-12-24   # the summary line alone
#
#  toolchain  the zig venv the packager installs when it is missing (cargo-zigbuild and
#             ziglang, PyPI wheels at the versions pinned in fmu/src/main.rs; pip's cache
#             is not used, so the wheels are downloaded as on a fresh machine)
#  FMUs       cargo run --release -p fmu (the packager's build, the FMU libraries for Linux
#             and, when the Rust target and MinGW-w64 are installed, Windows, the archives)
#  harness    cargo run --release -p harness (its build and the default run)
#
# Each part runs nice'd; its wall time and CPU time (user + sys, /usr/bin/time) are printed
# with the load average after it, and every rustc run is timed too (RUSTC_WRAPPER), so that
# the longest compiles of each part are listed. On a shared, loaded machine the wall time
# says little, so the last line estimates each part's wall time on this machine's cores
# unloaded: the toolchain's wall time as measured (it waits on the download), a build's as
# (CPU − L) / cores + L, L its longest single rustc run: the fat-LTO build of the packager's
# or the harness's binary, which nothing runs beside (max(CPU / cores, L), used before, put
# the harness part at 154 s where it took 199 s wall at load 1.3). A lower bound still: the
# rest is taken as packed onto every core. That line is the README's (its test,
# tests/python/test_first_run_line.py, checks the README's line against the page's).
#
# What is taken as installed, not timed: the Rust toolchain and its Windows target, MinGW-w64,
# and the crates in ~/.cargo/registry (a machine that must download them waits longer). The
# clone and its target are deleted at the end (FIRST_RUN_DIR: where to make them, default
# /tmp); FIRST_RUN_KEEP=DIR keeps the parts' logs, rustc times and cargo's --timings pages of
# the packager's and the harness's builds there.
set -euo pipefail

# line TOOLCHAIN FMUS HARNESS CORES DATE: the summary line (seconds, whole)
line() {
    printf 'first run ≈ %.1f min on %d cores: toolchain %d s, FMUs %d s, harness %d s (estimated by perf/first_run.sh, %s)\n' \
        "$(echo "scale=2; ($1 + $2 + $3) / 60" | bc)" "$4" "$1" "$2" "$3" "$5"
}
if [ "${1:-}" = --line ]; then
    shift
    line "$@"
    exit 0
fi

ROOT="$(cd "$(dirname "$0")/.." && pwd)"
COMMIT="$(git -C "$ROOT" rev-parse "${1:-HEAD}")"
WORK="$(mktemp -d "${FIRST_RUN_DIR:-/tmp}/first-run.XXXXXX")"
keep() {
    [ -n "${FIRST_RUN_KEEP:-}" ] || return 0
    mkdir -p "$FIRST_RUN_KEEP"
    cp "$WORK"/*.log "$WORK"/*.rustc "$WORK"/repo/target/cargo-timings/cargo-timing-*.html \
        "$FIRST_RUN_KEEP"/ 2>/dev/null || true
}
trap 'keep; rm -rf "$WORK"' EXIT
git clone -q --no-checkout "$ROOT" "$WORK/repo"
git -C "$WORK/repo" checkout -q "$COMMIT"
cd "$WORK/repo"
# the clone's own target/, as on a fresh machine (the harness finds target/fmu/Achilles.fmu
# of its workspace, not of $CARGO_TARGET_DIR)
unset CARGO_TARGET_DIR
pinned() { sed -n "s/^const $1: &str = \"\(.*\)\";/\1/p" fmu/src/main.rs; }
zigbuild="$(pinned ZIGBUILD_VERSION)"
ziglang="$(pinned ZIGLANG_VERSION)"
cores="$(nproc)"
echo "first run of $(git log -1 --format='%h %s' | cut -c1-72)"
echo "in $WORK, $cores cores, load $(cut -d' ' -f1-3 /proc/loadavg)"

# Every rustc run, timed: "<user> <sys> <crate> <target>" lines in $FIRST_RUN_RUSTC_LOG.
cat >"$WORK/rustc-time" <<'WRAPPER'
#!/bin/sh
rustc="$1"; shift
crate=-; target=host; previous=
for arg in "$@"; do
    case "$previous" in --crate-name) crate="$arg" ;; --target) target="$arg" ;; esac
    previous="$arg"
done
exec /usr/bin/time -a -o "$FIRST_RUN_RUSTC_LOG" -f "%U %S $crate $target" "$rustc" "$@"
WRAPPER
chmod +x "$WORK/rustc-time"
export RUSTC_WRAPPER="$WORK/rustc-time"

estimates=()
# part NAME COMMAND...: runs it nice'd, prints its wall and CPU seconds and its longest
# compiles, or its log if it fails; appends its estimated unloaded wall time to estimates
part() {
    local name="$1" wall user sys cpu longest estimate
    shift
    export FIRST_RUN_RUSTC_LOG="$WORK/$name.rustc"
    : >"$FIRST_RUN_RUSTC_LOG"
    if ! /usr/bin/time -f '%e %U %S' -o "$WORK/$name.time" nice "$@" >"$WORK/$name.log" 2>&1; then
        cat "$WORK/$name.log"
        echo "first_run: the $name part failed: $*" >&2
        exit 1
    fi
    read -r wall user sys <"$WORK/$name.time"
    cpu="$(echo "$user + $sys" | bc)"
    printf '%-10s %7.1f s wall %7.1f s CPU (user %.1f, sys %.1f)  load %s\n' \
        "$name" "$wall" "$cpu" "$user" "$sys" "$(cut -d' ' -f1-3 /proc/loadavg)"
    longest="$(awk '{print $1 + $2}' "$FIRST_RUN_RUSTC_LOG" | sort -g | tail -1)"
    if [ -s "$FIRST_RUN_RUSTC_LOG" ]; then
        printf '  %d rustc runs, %.1f s CPU; the longest:\n' "$(wc -l <"$FIRST_RUN_RUSTC_LOG")" \
            "$(awk '{s += $1 + $2} END {print s}' "$FIRST_RUN_RUSTC_LOG")"
        # (sed, not head: head leaves sort a closed pipe, whose SIGPIPE pipefail makes fatal)
        awk '{printf "    %7.1f s  %s (%s)\n", $1 + $2, $3, $4}' "$FIRST_RUN_RUSTC_LOG" | sort -gr | sed -n 1,5p
        # the longest run (the packager's or the harness's fat-LTO build) has nothing beside it
        estimate="$(echo "($cpu - $longest) / $cores + $longest" | bc -l)"
    else
        estimate="$wall"
    fi
    estimates+=("$(printf '%.0f' "$estimate")")
}

tools="$WORK/repo/target/tools/ziglang"
part toolchain sh -c "python3 -m venv '$tools' && '$tools/bin/python' -m pip install -q \
    --no-cache-dir --disable-pip-version-check cargo-zigbuild==$zigbuild ziglang==$ziglang"
part FMUs cargo run --release -q --timings -p fmu
grep -E '^fmu: (wrote .*\.fmu|built the|.*DLL built in|Windows skipped)' "$WORK/FMUs.log" | sed 's/^/  /' | cut -c1-150
part harness cargo run --release -q --timings -p harness
summary="$(line "${estimates[@]}" "$cores" "$(date -u +%Y-%m-%d)")"
echo "$summary"
# With PERF_RESULTS=FILE (perf/run.sh): the estimates and the line as JSON lines for
# perf/report.py, which writes them into docs/performance.md.
if [ -n "${PERF_RESULTS:-}" ]; then
    python3 - "$PERF_RESULTS" "$summary" "$(cut -d' ' -f1-3 /proc/loadavg)" "${estimates[@]}" <<'EOF'
import json, sys
results, summary, load, *parts = sys.argv[1:]
seconds = dict(zip(["toolchain", "FMUs", "harness"], map(int, parts)))
common = {"command": "bash perf/first_run.sh", "load": load, "line": summary}
with open(results, "a") as f:
    f.write(json.dumps({"key": "first_run.total.min", "value": sum(seconds.values()) / 60,
                        "unit": "min", **common}) + "\n")
    for part, s in seconds.items():
        f.write(json.dumps({"key": f"first_run.{part}.s", "value": s, "unit": "s", **common}) + "\n")
EOF
fi
