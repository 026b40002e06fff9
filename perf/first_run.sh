#!/usr/bin/env bash
# The README's first command on a fresh clone (its own fresh target/), timed by part:
#
#   bash perf/first_run.sh            # this checkout's HEAD
#   bash perf/first_run.sh b9fb380    # any commit, to compare before and after
#
#  toolchain  the zig venv the packager installs when it is missing (cargo-zigbuild and
#             ziglang, PyPI wheels at the versions pinned in fmu/src/main.rs; pip's cache
#             is not used, so the wheels are downloaded as on a fresh machine)
#  FMUs       cargo run --release -p fmu (the packager's build, the FMU libraries for Linux
#             and, when the Rust target and MinGW-w64 are installed, Windows, the archives)
#  harness    cargo run --release -p harness (its build and the default run)
#
# Each part runs nice'd; its wall time and CPU time (user + sys, /usr/bin/time) are printed
# with the load average before and after. What is taken as installed, not timed: the Rust
# toolchain and its Windows target, MinGW-w64, and the crates in ~/.cargo/registry (a
# machine that must download them waits longer). The clone and its target are deleted at
# the end (FIRST_RUN_DIR: where to make them, default /tmp).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
COMMIT="$(git -C "$ROOT" rev-parse "${1:-HEAD}")"
WORK="$(mktemp -d "${FIRST_RUN_DIR:-/tmp}/first-run.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
git clone -q --no-checkout "$ROOT" "$WORK/repo"
git -C "$WORK/repo" checkout -q "$COMMIT"
cd "$WORK/repo"
# the clone's own target/, as on a fresh machine (the harness finds target/fmu/Achilles.fmu
# of its workspace, not of $CARGO_TARGET_DIR)
unset CARGO_TARGET_DIR
pinned() { sed -n "s/^const $1: &str = \"\(.*\)\";/\1/p" fmu/src/main.rs; }
zigbuild="$(pinned ZIGBUILD_VERSION)"
ziglang="$(pinned ZIGLANG_VERSION)"
echo "first run of $(git log -1 --format='%h %s' | cut -c1-72)"
echo "in $WORK, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"

total_wall=0
total_cpu=0
summary=""
# part NAME COMMAND...: runs it nice'd, prints its wall and CPU seconds, or its log if it fails
part() {
    local name="$1" wall user sys cpu
    shift
    if ! /usr/bin/time -f '%e %U %S' -o "$WORK/$name.time" nice "$@" >"$WORK/$name.log" 2>&1; then
        cat "$WORK/$name.log"
        echo "first_run: the $name part failed: $*" >&2
        exit 1
    fi
    read -r wall user sys <"$WORK/$name.time"
    cpu="$(echo "$user + $sys" | bc)"
    printf '%-10s %7.1f s wall %7.1f s CPU (user %.1f, sys %.1f)  load %s\n' \
        "$name" "$wall" "$cpu" "$user" "$sys" "$(cut -d' ' -f1-3 /proc/loadavg)"
    total_wall="$(echo "$total_wall + $wall" | bc)"
    total_cpu="$(echo "$total_cpu + $cpu" | bc)"
    summary="$summary${summary:+, }$name $(printf '%.0f' "$wall") s"
}

tools="$WORK/repo/target/tools/ziglang"
part toolchain sh -c "python3 -m venv '$tools' && '$tools/bin/python' -m pip install -q \
    --no-cache-dir --disable-pip-version-check cargo-zigbuild==$zigbuild ziglang==$ziglang"
part FMUs cargo run --release -q -p fmu
grep -E '^fmu: (wrote .*\.fmu|built the|.*DLL built in)' "$WORK/FMUs.log" | sed 's/^/  /' | cut -c1-150
part harness cargo run --release -q -p harness
printf '%-10s %7.1f s wall %7.1f s CPU\n' total "$total_wall" "$total_cpu"
echo "first run ≈ $(echo "scale=1; $total_wall / 60" | bc) min on $(nproc) cores: $summary"
