#!/usr/bin/env bash
# Instructions per fmi2DoStep, counted by valgrind's callgrind: the bench binary
# achilles/benches/do_step.rs runs `--loop CASE N` (set up CASE, then N iterations); this script
# runs it with N and 2N iterations and takes (I(2N) - I(N)) / N, so that process start,
# setup and teardown cancel. Deterministic, unlike wall time on a shared machine.
#
#   perf/callgrind.sh [N]          (default N = 20000)
#
# The same for the FMI 3.0 build (fmi3DoStep linear and inverse dynamics, fmi3SetFloat64 per
# value, the Model Exchange cycle), in-process and packaged (target/fmu/3.0/Achilles.fmu).
#
# Then the same for the harness's trial loops (harness/benches/trial.rs `--loop`): one
# and two 600 Hz trials, difference / steps: instructions per step of simulate(), of the
# importer's calls and of the raw C calls (the FMU alone).
#
# Needs valgrind (apt-get install valgrind), cc and the packaged FMU. Uses
# $CARGO_TARGET_DIR (default /tmp/perf-target). With PERF_RESULTS=FILE each figure is
# appended to FILE as JSON.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-/tmp/perf-target}"
N="${1:-20000}"

command -v valgrind >/dev/null || { echo "callgrind.sh: valgrind is not installed" >&2; exit 1; }

# bench_binary PACKAGE BENCH: builds the bench and prints its executable's path
bench_binary() {
    cargo bench -q -p "$1" --bench "$2" --no-run --message-format=json 2>/dev/null \
        | python3 -c 'import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m["target"]["name"] == sys.argv[1] and m.get("executable"):
        print(m["executable"])' "$2"
}
BIN="$(bench_binary achilles do_step)"
[ -x "$BIN" ] || { echo "callgrind.sh: no do_step bench binary" >&2; exit 1; }
BIN3="$(bench_binary achilles do_step3)"
[ -x "$BIN3" ] || { echo "callgrind.sh: no do_step3 bench binary" >&2; exit 1; }
TRIAL_BIN="$(bench_binary harness trial)"
[ -x "$TRIAL_BIN" ] || { echo "callgrind.sh: no trial bench binary" >&2; exit 1; }

OUT="$(mktemp -d)"
trap 'rm -rf "$OUT"' EXIT

# counted COMMAND...: total instructions of one run of COMMAND under callgrind
counted() {
    valgrind --tool=callgrind --callgrind-out-file="$OUT/cg" "$@" >/dev/null 2>"$OUT/log" \
        || { cat "$OUT/log" >&2; exit 1; }
    awk '/^summary:/ {print $2}' "$OUT/cg"
}

# instructions CASE STEPS: total instructions of one `--loop CASE STEPS` run (the FMI 3.0
# cases, fmi3-… and fmu3-…, in do_step3)
instructions() {
    case "$1" in fmi3-* | fmu3-*) counted "$BIN3" --loop "$1" "$2" ;; *) counted "$BIN" --loop "$1" "$2" ;; esac
}

# per_step CASE: (I(2N) - I(N)) / N
per_step() {
    local one two
    one="$(instructions "$1" "$N")"
    two="$(instructions "$1" "$((2 * N))")"
    python3 -c "print(($two - $one) / $N)"
}

record() { # key label value target
    printf '%-66s %8.1f instr %s\n' "$2" "$3" "$5"
    if [ -n "${PERF_RESULTS:-}" ]; then
        printf '{"key":"%s","label":"%s","value":%s,"unit":"instr","target":%s}\n' "$1" "$2" "$3" "$4" >> "$PERF_RESULTS"
    fi
}

ratio() { python3 -c "v=$1; t=$2; print(f'{v/t:5.2f}× {\"$3\"} {t:g} ({\"met\" if v <= t else \"MISSED\"})')"; }

echo "callgrind instructions per iteration, (I(2N) - I(N)) / N with N = $N"
null="$(per_step null)"
record callgrind.loop "the loop and an indirect call alone (included in every figure)" "$null" null ""
linear="$(per_step linear)"
record callgrind.linear "Achilles linear force-driven fmi2DoStep (one exact step)" "$linear" 200 "$(ratio "$linear" 200 'target ≤')"
record callgrind.linear_vs_reference "  vs Reference FMUs' Dahlquist (210–235 instr)" "$linear" 222.5 "$(ratio "$linear" 222.5 'Reference FMUs ≈')"
fmu="$(per_step fmu-linear 2>/dev/null || echo nan)"
[ "$fmu" = nan ] || record callgrind.fmu_linear "  the same, packaged Achilles.so (dlopened)" "$fmu" 200 "$(ratio "$fmu" 200 'target ≤')"
euler="$(per_step dahlquist-euler)"
exact="$(per_step dahlquist-exact)"
record callgrind.dahlquist_euler "C Dahlquist fixture (cc -O2), explicit Euler fmi2DoStep" "$euler" null "(Achilles linear: $(python3 -c "print(f'{$linear/$euler:.1f}')")× this)"
record callgrind.dahlquist_exact "C Dahlquist fixture (cc -O2), exact exp(-k h) fmi2DoStep" "$exact" null "(Achilles linear: $(python3 -c "print(f'{$linear/$exact:.1f}')")× this)"
length="$(per_step length)"
record callgrind.length "Achilles non-linear length-driven fmi2DoStep (α = 3, held input)" "$length" null ""
sine="$(per_step length-sine)"; sine_sets="$(per_step length-sine-sets)"
record callgrind.length_sine "Achilles non-linear length-driven fmi2DoStep (α = 3, sine)" "$(python3 -c "print($sine - $sine_sets)")" null ""
id="$(per_step id)"; id_sets="$(per_step id-sets)"
record callgrind.id_loop "Achilles inverse dynamics: set 12 + 12 derivatives + step" "$id" null ""
record callgrind.id_sets "  of which fmi2SetReal(12) + fmi2SetRealInputDerivatives(12)" "$id_sets" null ""
record callgrind.id "  fmi2DoStep alone (difference)" "$(python3 -c "print($id - $id_sets)")" null ""
values="$(per_step id-values)"
per_value="$(python3 -c "print(($values - $null) / 12)")"
record callgrind.set_real_per_value "fmi2SetReal of 12 inputs, per value (the call and loop shared)" "$per_value" 40 "$(ratio "$per_value" 40 'target ≤')"
fmu_values="$(per_step fmu-id-values 2>/dev/null || echo nan)"
[ "$fmu_values" = nan ] || { fmu_per_value="$(python3 -c "print(($fmu_values - $null) / 12)")"
    record callgrind.fmu_set_real_per_value "  the same, packaged Achilles.so (dlopened)" "$fmu_per_value" 40 "$(ratio "$fmu_per_value" 40 'target ≤')"; }
me="$(per_step me-cycle)"
record callgrind.me_cycle "Model Exchange cycle: fmi2SetTime + fmi2SetContinuousStates + fmi2GetDerivatives" "$me" null ""
fmu_me="$(per_step fmu-me-cycle 2>/dev/null || echo nan)"
[ "$fmu_me" = nan ] || record callgrind.fmu_me_cycle "  the same, packaged Achilles.so (dlopened)" "$fmu_me" null ""

# The FMI 3.0 build in the same loops (do_step3, do_step/fmi3.rs): in-process `fmi3-…`, and `fmu3-…`
# through the packaged target/fmu/3.0/Achilles.fmu; each beside its FMI 2.0 figure above.
# (FMI 3.0 has no input derivatives: its inverse-dynamics loop sets the 12 values alone.)
fmi3_rows() { # PREFIX KEY LABEL
    local l id values me
    l="$(per_step "$1-linear" 2>/dev/null || echo nan)"
    [ "$l" = nan ] && return 0
    record "callgrind.$2.linear" "$3 linear force-driven fmi3DoStep (FMI 2.0: ${4:-$linear})" "$l" null ""
    id="$(per_step "$1-id")"; values="$(per_step "$1-id-values")"
    record "callgrind.$2.id" "  inverse-dynamics fmi3DoStep alone (12 inputs set, held)" "$(python3 -c "print($id - $values)")" null ""
    per_value="$(python3 -c "print(($values - $null) / 12)")"
    record "callgrind.$2.set_float64_per_value" "  fmi3SetFloat64 of 12 inputs, per value" "$per_value" 40 "$(ratio "$per_value" 40 'target ≤')"
    me="$(per_step "$1-me-cycle")"
    record "callgrind.$2.me_cycle" "  ME cycle: fmi3SetTime + fmi3SetContinuousStates + fmi3GetContinuousStateDerivatives" "$me" null ""
}
fmi3_rows fmi3 fmi3 "FMI 3.0, in-process:"
fmi3_rows fmu3 fmu3 "FMI 3.0, packaged 3.0/Achilles.so:" "$fmu"

# The harness's trial loops: 1 and 2 trials at 600 Hz, difference / steps.
steps="$("$TRIAL_BIN" --steps 600)"
for loop in simulate importer raw; do
    one="$(counted "$TRIAL_BIN" --loop "$loop" 600 1)"
    two="$(counted "$TRIAL_BIN" --loop "$loop" 600 2)"
    eval "trial_$loop=$(python3 -c "print(($two - $one) / $steps)")"
done
record callgrind.trial600.simulate "harness trial 600 Hz, per step: simulate()" "$trial_simulate" null ""
record callgrind.trial600.importer "  the same calls through importer::Instance" "$trial_importer" null ""
record callgrind.trial600.raw "  the same calls through raw C pointers (the FMU alone)" "$trial_raw" null ""
