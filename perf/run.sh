#!/usr/bin/env bash
# Every performance figure of Achilles in one run, on this machine, each printed with its
# ratio to the target or to the competitor measured in the same run:
#
#   bash perf/run.sh            # on 2 cores: ~40 s of measuring and ~7 min of step 7, plus the
#                               # release build (incremental: 0–2 min; a fresh machine: ~10 min
#                               # with the venvs)
#   QUICK=1 bash perf/run.sh    # a smoke run: shorter measurements, 1,000-trial sweep
#
#  1. ns per fmi2DoStep through the C ABI, heap allocations per step, bytes per instance
#     (cargo bench -p achilles --bench do_step), with the C Dahlquist fixture
#  2. callgrind instructions per fmi2DoStep and per harness step (perf/callgrind.sh)
#  3. the harness stepping the 2.5 s OpenSim trial (cargo bench -p harness --bench trial),
#     and `harness run` as a process (hyperfine)
#  4. fmpy on the same FMU and trial (perf/fmpy_trial.py); harness cosim against fmpy's
#     simulate_ssp on the foot system (perf/cosim_ssp.py); harness batch on 1,000 trials of
#     walk.c3d's size (perf/batch.sh)
#  5. OpenSim's InverseDynamicsTool on the same trial (perf/opensim_id.py)
#  6. a 10,000-simulation parameter sweep on all cores (cargo bench -p harness --bench sweep)
#  7. the README's first command on a fresh clone, timed by part (perf/first_run.sh; not
#     with QUICK)
#  8. the summary with ratios, also as Markdown (perf/report.py), written into the
#     generated part of docs/performance.md: every figure with its command, the date, the
#     machine and its load average before and after
#
# It installs what it needs: valgrind and hyperfine from Debian (apt-get, as root or
# with sudo), the .venv with tests/python/requirements.txt (fmpy) as tests/all.sh does,
# and opensim==4.6 into its own venv ($OSIM_VENV, default /tmp/osim-venv: the wheel is
# large). Builds go to $CARGO_TARGET_DIR (default /tmp/perf-target), so a run does not
# disturb target/. Results: $PERF_OUT (default /tmp/achilles-perf): results.jsonl, the
# log of every step, summary.md.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/tmp/perf-target}"
OSIM_VENV="${OSIM_VENV:-/tmp/osim-venv}"
PERF_OUT="${PERF_OUT:-/tmp/achilles-perf}"
mkdir -p "$PERF_OUT"
export PERF_RESULTS="$PERF_OUT/results.jsonl"
: > "$PERF_RESULTS"
FMU="$CARGO_TARGET_DIR/fmu/Achilles.fmu"
export ACHILLES_FMU="$FMU"
QUICK="${QUICK:-}"
START=$SECONDS

step() { printf '\n==> %s  [%ds]\n' "$*" "$((SECONDS - START))"; }
# the run's commit, date and load average (1, 5, 15 min) at its start and end, for the page
mark() {
    printf '{"key": "run.%s", "load": "%s", "commit": "%s", "date": "%s", "seconds": %d, "quick": "%s", "machine": "%s"}\n' \
        "$1" "$(cut -d' ' -f1-3 /proc/loadavg)" "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" \
        "$(date -u +%Y-%m-%dT%H:%MZ)" "$((SECONDS - START))" "$QUICK" \
        "$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//; s/"//g')" \
        >> "$PERF_RESULTS"
}
mark start

step "system tools (valgrind, hyperfine, cc, python3-venv)"
missing=()
command -v valgrind >/dev/null || missing+=(valgrind)
command -v hyperfine >/dev/null || missing+=(hyperfine)
command -v cc >/dev/null || missing+=(gcc)
python3 -c 'import ensurepip' 2>/dev/null || missing+=(python3-venv)
if [ ${#missing[@]} -gt 0 ]; then
    sudo=""; [ "$(id -u)" = 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

step "Python venvs: .venv (fmpy, as tests/all.sh) and $OSIM_VENV (opensim 4.6)"
[ -x .venv/bin/python ] || python3 -m venv .venv
.venv/bin/pip install -q --disable-pip-version-check -r tests/python/requirements.txt
OPENSIM=yes
if ! "$OSIM_VENV/bin/python" -c 'import opensim' 2>/dev/null; then
    { [ -x "$OSIM_VENV/bin/python" ] || python3 -m venv "$OSIM_VENV"; } &&
        "$OSIM_VENV/bin/pip" install -q --disable-pip-version-check opensim==4.6 ||
        { OPENSIM=no; echo "opensim==4.6 did not install: the OpenSim comparison is skipped"; }
fi

step "build and package (release) into $CARGO_TARGET_DIR"
cargo run --release -q -p fmu
cargo build --release -q -p harness
cargo bench -q -p achilles --bench do_step --no-run
cargo bench -q -p achilles --bench do_step3 --no-run
cargo bench -q -p harness --bench trial --no-run
cargo bench -q -p harness --bench sweep --no-run

step "1. fmi2DoStep through the C ABI (achilles/benches/do_step.rs)"
cargo bench -q -p achilles --bench do_step -- ${QUICK:+--quick} 2>&1 | tee "$PERF_OUT/do_step.log"

step "2. callgrind instructions (perf/callgrind.sh)"
bash perf/callgrind.sh ${QUICK:+5000} 2>&1 | tee "$PERF_OUT/callgrind.log"

step "3. the harness on the 2.5 s OpenSim trial (harness/benches/trial.rs)"
cargo bench -q -p harness --bench trial 2>&1 | tee "$PERF_OUT/trial.log"

step "3b. \`harness run\` as a process, including start, file reading and writing (hyperfine)"
RUN_OUT="$(mktemp -d)"
HARNESS="$CARGO_TARGET_DIR/release/harness"
runs=30; [ -n "$QUICK" ] && runs=5
# Where the process's time goes: 60none the run without charts (`--plots none`), and the
# floor under any process here: `/bin/true` (fork, exec, exit) and `harness --version` (the
# harness's own start: its loading, relocations and argument parsing). 60png: the same run
# with its charts as PNG too (`--plots png`; the default is SVG alone).
for rate in 60 600 60png 60none true version; do
    command="$HARNESS run --fmu $FMU --out $RUN_OUT"
    case "$rate" in
        600) command="$command --step 0.0016666666666666668" ;;
        60png) command="$command --plots png" ;;
        60none) command="$command --plots none" ;;
        true) command=/bin/true ;;
        version) command="$HARNESS --version" ;;
    esac
    hyperfine -N --warmup 3 --runs "$runs" --export-json "$PERF_OUT/spawn$rate.json" \
        "$command" 2>&1 | tee -a "$PERF_OUT/spawn.log"
    python3 - "$PERF_OUT/spawn$rate.json" "$rate" <<'EOF'
import json, os, sys
result = json.load(open(sys.argv[1]))["results"][0]
rate = sys.argv[2]
what = {"true": "the process floor, /bin/true", "version": "harness --version",
        "60png": "harness run process, 60 Hz with --plots png",
        "60none": "harness run process, 60 Hz with --plots none"}.get(rate, f"harness run process, {rate} Hz")
ms = min(result["times"]) * 1e3
print(f"{what}: best {ms:.2f} ms, mean {result['mean'] * 1e3:.2f} ms")
with open(os.environ["PERF_RESULTS"], "a") as f:
    f.write(json.dumps({"key": f"spawn{rate}.ms", "label": what,
                        "value": ms, "unit": "ms", "target": None}) + "\n")
EOF
done
rm -rf "$RUN_OUT"

step "4. fmpy on the same FMU and trial (perf/fmpy_trial.py)"
.venv/bin/python perf/fmpy_trial.py --repeats "$([ -n "$QUICK" ] && echo 3 || echo 10)" 2>&1 \
    | tee "$PERF_OUT/fmpy.log"

step "4b. harness cosim against fmpy's simulate_ssp on the foot system (perf/cosim_ssp.py)"
.venv/bin/python perf/cosim_ssp.py --repeats "$([ -n "$QUICK" ] && echo 2 || echo 5)" 2>&1 \
    | tee "$PERF_OUT/cosim.log"

step "4c. harness batch: 1,000 trials of walk.c3d's size (perf/batch.sh)"
bash perf/batch.sh "$([ -n "$QUICK" ] && echo 100 || echo 1000)" 2>&1 | tee "$PERF_OUT/batch.log"

step "5. OpenSim InverseDynamicsTool on the same trial (perf/opensim_id.py)"
if [ "$OPENSIM" = yes ]; then
    "$OSIM_VENV/bin/python" perf/opensim_id.py --check --repeats "$([ -n "$QUICK" ] && echo 2 || echo 5)" 2>&1 \
        | tee "$PERF_OUT/opensim.log"
fi

step "6. parameter sweep on all cores (harness/benches/sweep.rs)"
SWEEP_TRIALS="$([ -n "$QUICK" ] && echo 1000 || echo 10000)" \
    cargo bench -q -p harness --bench sweep 2>&1 | tee "$PERF_OUT/sweep.log"

step "7. the README's first command on a fresh clone, by part (perf/first_run.sh)"
if [ -z "$QUICK" ]; then
    bash perf/first_run.sh 2>&1 | tee "$PERF_OUT/first_run.log"
fi

step "8. summary, and the generated part of docs/performance.md"
mark end
python3 perf/report.py "$PERF_RESULTS" --markdown "$PERF_OUT/summary.md" --page docs/performance.md
echo "perf/run.sh: $((SECONDS - START)) s; figures in $PERF_RESULTS, Markdown in $PERF_OUT/summary.md" \
    "and docs/performance.md"
cd "$ROOT"
