#!/usr/bin/env bash
# `harness batch` on N trials of the size of walk.c3d (data/kineticstoolkit-c3d: 221 frames
# of 96 points, 2000 Hz analogs, both feet): N symbolic links to one unzipped copy (the
# file is read N times, from the page cache), without charts, on all cores. Prints the
# seconds and trials per second; with PERF_RESULTS=FILE appends them as JSON lines. The
# issue's aim: 1,000 trials in under a minute on 2 cores.
#
#   bash perf/batch.sh [N]      # default 1000; needs target/release/harness and the FMU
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
for i in $(seq -w 1 "$N"); do ln -s "$WORK/one/walk.c3d" "$WORK/lab/trial$i.c3d"; done
START=$(date +%s.%N)
"$HARNESS" batch "$WORK/lab/*.c3d" --fmu "$FMU" --output "$WORK/out" | tail -1
END=$(date +%s.%N)
python3 - "$N" "$START" "$END" <<'PY'
import json, os, sys
n, start, end = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
seconds = end - start
for key, label, value, unit, target in [
        ("batch1000.s", f"harness batch, {n} trials of walk.c3d's size, all cores (s)", seconds * 1000 / n, "s", 60.0),
        ("batch.trials_per_s", "  trials per second", n / seconds, "trials/s", None)]:
    print(f"{label:<66} {value:>12.1f} {unit}")
    path = os.environ.get("PERF_RESULTS")
    if path:
        with open(path, "a") as f:
            f.write(json.dumps({"key": key, "label": label, "value": value, "unit": unit,
                                "target": target}) + "\n")
PY
