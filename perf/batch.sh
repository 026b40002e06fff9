#!/usr/bin/env bash
# `harness batch` on N trials of the size of walk.c3d (data/kineticstoolkit-c3d: 221 frames
# of 96 points, 2000 Hz analogs, both feet): N copies of one unzipped file (copies, not
# links: the batch runs a file once however many links name it, so N links were one trial),
# read from the page cache, without charts, on all cores. Prints the batch's summary with
# its time per phase (read, filter, kinematics, FMU, write), the seconds and trials per
# second; with PERF_RESULTS=FILE appends them as JSON lines. The issue's aims: 1,000 trials
# in under a minute, then 300 trials/s, on 2 cores.
#
#   bash perf/batch.sh [N]      # default 1000; needs target/release/harness and the FMU
#   KEEP=DIR bash perf/batch.sh # also copies the batch's output folder to DIR (to diff runs)
set -euo pipefail
cd "$(dirname "$0")/.."
N="${1:-1000}"
TARGET="${CARGO_TARGET_DIR:-target}"
HARNESS="$TARGET/release/harness"
FMU="${ACHILLES_FMU:-$TARGET/fmu/Achilles.fmu}"
[ -x "$HARNESS" ] || cargo build --release -q -p harness
WORK="$(mktemp -d)"
trap 'rm -rf "$WORK"' EXIT
python3 -m zipfile -e data/kineticstoolkit-c3d/walk.c3d.zip "$WORK/one"
mkdir "$WORK/lab"
for i in $(seq -w 1 "$N"); do cp "$WORK/one/walk.c3d" "$WORK/lab/trial$i.c3d"; done
cat "$WORK"/lab/*.c3d > /dev/null # into the page cache before the clock starts
LOAD_BEFORE="$(cut -d' ' -f1-3 /proc/loadavg)"
START=$(date +%s.%N)
"$HARNESS" batch "$WORK/lab/*.c3d" --fmu "$FMU" --output "$WORK/out" > "$WORK/summary.txt"
END=$(date +%s.%N)
cat "$WORK/summary.txt"
if [ -n "${KEEP:-}" ]; then rm -rf "$KEEP" && cp -r "$WORK/out" "$KEEP"; fi
python3 perf/batch_figures.py "$N" "$START" "$END" "$WORK/summary.txt" "$LOAD_BEFORE"
