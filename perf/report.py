"""Turns the JSON lines of one perf/run.sh run into the summary table, with every
figure's ratio to its target or competitor, as plain text and as Markdown for the
book's performance page (docs/performance.md).

    python3 perf/report.py RESULTS.jsonl [--markdown FILE]
"""
import argparse
import datetime
import json
import os
import platform
import sys


def load(path):
    figures = {}
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line:
                figure = json.loads(line)
                figures[figure["key"]] = figure
    return figures


def machine():
    model = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count()} cores, {model}"


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("results")
    parser.add_argument("--markdown", help="also write the Markdown table here")
    args = parser.parse_args()
    f = load(args.results)
    value = lambda key: f[key]["value"] if key in f else None

    rows = []  # (what, measured, target or competitor, ratio, verdict)

    def fmt(v, unit):
        if v is None:
            return "–"
        if unit in ("ns", "instr", "µs", "ms", "B", "1/s", "s") and abs(v) >= 100:
            return f"{v:,.0f} {unit}"
        return f"{v:.3g} {unit}".strip()

    def at_most(what, key, target, unit, competitor=None):
        v = value(key)
        if v is None:
            return
        if target == 0:
            rows.append((what, fmt(v, unit), "0", "–", "met" if v == 0 else "MISSED"))
            return
        verdict = "met" if v <= target else "MISSED"
        label = competitor or f"≤ {fmt(target, unit)}"
        rows.append((what, fmt(v, unit), label, f"{v / target:.2f}×", verdict if not competitor else ""))

    def info(what, key):
        if value(key) is not None:
            rows.append((what, fmt(value(key), f[key]["unit"]), "–", "–", ""))

    def speedup(what, ours_key, ours_scale, theirs_key, theirs_scale, target, their_label):
        ours, theirs = value(ours_key), value(theirs_key)
        if ours is None or theirs is None:
            return
        ours_s, theirs_s = ours * ours_scale, theirs * theirs_scale
        ratio = theirs_s / ours_s
        verdict = ("met" if ratio >= target else "MISSED") if target else ""
        shown = fmt(ours_s * 1e3, "ms") if ours_s >= 1e-3 else fmt(ours_s * 1e6, "µs")
        rows.append((what, shown, f"{their_label} {fmt(theirs_s * 1e3, 'ms')}",
                     f"{ratio:,.0f}× faster", f"{verdict} (target ≥ {target}×)" if target else ""))

    at_most("fmi2DoStep, linear force-driven (α = 1), in-process", "do_step.linear.ns", 30, "ns")
    at_most("  vs the Reference FMUs (≈ 25 ns per step)", "do_step.linear.ns", 25, "ns", "Reference FMUs 25 ns")
    info("  C Dahlquist fixture (cc -O2), explicit Euler, same loop", "do_step.dahlquist_euler.ns")
    info("  C Dahlquist fixture (cc -O2), exact exp(−kh), same loop", "do_step.dahlquist_exact.ns")
    at_most("  packaged Achilles.so, dlopened, linear", "do_step.fmu_linear.ns", 30, "ns")
    at_most("fmi2DoStep, non-linear length-driven (α = 3, adaptive)", "do_step.length.ns", 1000, "ns")
    at_most("fmi2DoStep, non-linear length-driven (α = 3, 1 Hz sine)", "do_step.length_sine.ns", 1000, "ns")
    at_most("fmi2DoStep, inverse dynamics (trial inputs + derivatives)", "do_step.id.ns", 60, "ns")
    info("  fmi2SetReal(12) + fmi2SetRealInputDerivatives(12) before it", "do_step.id.sets_ns")
    for key, what in [("do_step.linear.allocs", "heap allocations per step, linear"),
                      ("do_step.length.allocs", "heap allocations per step, non-linear"),
                      ("do_step.id.allocs", "heap allocations per step, inverse dynamics (sets + step)")]:
        at_most(what, key, 0, "")
    if value("instance.size_of") is not None:
        rows.append(("bytes per instance: size_of + heap it owns",
                     f"{value('instance.size_of'):.0f} B + {value('instance.heap_bytes') - value('instance.size_of'):.0f} B "
                     f"({value('instance.heap_blocks'):.0f} blocks incl. the box)", "–", "–", ""))
    at_most("callgrind instructions per linear fmi2DoStep", "callgrind.linear", 200, "instr")
    info("  of which the bench loop and the indirect call (in every count)", "callgrind.loop")
    at_most("  vs the Reference FMUs (210–235 instr)", "callgrind.linear", 222.5, "instr", "Reference FMUs ≈ 222")
    if value("callgrind.linear") and value("callgrind.dahlquist_euler"):
        rows.append(("  C Dahlquist fixture (cc -O2), Euler / exact",
                     f"{value('callgrind.dahlquist_euler'):.0f} / {value('callgrind.dahlquist_exact'):.0f} instr",
                     "Achilles linear", f"{value('callgrind.linear') / value('callgrind.dahlquist_euler'):.1f}× / "
                     f"{value('callgrind.linear') / value('callgrind.dahlquist_exact'):.1f}× more", ""))
    at_most("  the same, packaged Achilles.so", "callgrind.fmu_linear", 200, "instr")
    at_most("Model Exchange cycle (fmi2SetTime + fmi2SetContinuousStates + fmi2GetDerivatives), in-process",
            "me.cycle.ns", 30, "ns")
    at_most("  the same, packaged Achilles.so", "me.fmu_cycle.ns", 30, "ns")
    info("  callgrind instructions, in-process", "callgrind.me_cycle")
    info("  callgrind instructions, packaged Achilles.so", "callgrind.fmu_me_cycle")
    info("  inverse dynamics: the cycle after fmi2SetReal(12), ns", "me.id.ns")
    at_most("  heap allocations per cycle", "me.cycle.allocs", 0, "")
    at_most("fmi2SetReal, instructions per value (12 trial inputs)", "callgrind.set_real_per_value", 40, "instr")
    at_most("  the same, packaged", "callgrind.fmu_set_real_per_value", 40, "instr")
    info("  ns per value", "set_real.id12.per_value_ns")
    info("callgrind instructions, non-linear fmi2DoStep (held input)", "callgrind.length")
    info("callgrind instructions, inverse-dynamics fmi2DoStep", "callgrind.id")
    info("  fmi2SetReal(12) + fmi2SetRealInputDerivatives(12)", "callgrind.id_sets")
    at_most("harness trial, 600 Hz, simulate() (excl. process, files)", "trial600.simulate.us", 300, "µs")
    at_most("  the same calls through importer::Instance, buffers reused", "trial600.importer.us", 300, "µs")
    at_most("  the same calls through raw C pointers (the FMU alone)", "trial600.raw.us", 300, "µs")
    info("  simulate(), ns per step", "trial600.simulate.ns_per_step")
    info("  importer overhead per step (importer − raw; 4 calls)", "trial600.importer_overhead.ns_per_step")
    info("  simulate()'s own per-step work (simulate − importer)", "trial600.simulate_overhead.ns_per_step")
    info("  simulate(), harness heap allocations per step", "trial600.simulate.allocs_per_step")
    info("  callgrind instructions per step, simulate()", "callgrind.trial600.simulate")
    info("  callgrind instructions per step, importer::Instance", "callgrind.trial600.importer")
    info("  callgrind instructions per step, raw C calls (the FMU)", "callgrind.trial600.raw")
    info("harness trial, 60 Hz, simulate() (excl. process, files)", "trial60.simulate.us")
    info("`harness run` process, 60 Hz (start, files, results, plots)", "spawn60.ms")
    info("`harness run --step 1/600` process (start, files, results, plots)", "spawn600.ms")
    at_most("harness batch, 1,000 trials of walk.c3d's size, all cores", "batch1000.s", 60, "s")
    info("  trials per second", "batch.trials_per_s")
    info("harness cosim, foot pulled by the calf, macro steps/s (Jacobi, h = 1e-4)", "cosim_harness_steps_per_s")
    info("  fmpy simulate_ssp, same system and scheme, steps/s", "cosim_fmpy_steps_per_s")
    info("  ratio harness stepping / fmpy simulate_ssp", "cosim_ratio_stepping")
    info("  ratio harness cosim whole process / fmpy simulate_ssp", "cosim_ratio_process")
    speedup("harness vs fmpy.simulate_fmu, 600 Hz trial", "trial600.simulate.us", 1e-6,
            "fmpy600.simulate_fmu.ms", 1e-3, 200, "fmpy")
    speedup("harness vs fmpy.simulate_fmu, 60 Hz trial", "trial60.simulate.us", 1e-6,
            "fmpy60.simulate_fmu.ms", 1e-3, 200, "fmpy")
    speedup("harness vs fmpy FMU2Slave loop with derivatives, 600 Hz", "trial600.simulate.us", 1e-6,
            "fmpy600.fmu2slave.ms", 1e-3, None, "fmpy")
    speedup("harness vs OpenSim InverseDynamicsTool.run(), simulate()", "trial60.simulate.us", 1e-6,
            "opensim.run_ms", 1e-3, 1000, "OpenSim")
    speedup("harness vs OpenSim, whole `harness run` process", "spawn60.ms", 1e-3,
            "opensim.run_ms", 1e-3, 1000, "OpenSim")
    if value("sweep.trials_per_s") is not None:
        rows.append((f"parameter sweep, {value('sweep.seconds') * value('sweep.trials_per_s'):,.0f} trials (60 Hz), all cores",
                     f"{value('sweep.trials_per_s'):,.0f} trials/s", "1 thread",
                     f"{value('sweep.speedup'):.2f}× ({value('sweep.trials_per_s_1thread'):,.0f}/s)",
                     f"{value('sweep.cpus'):.1f} CPUs busy" if value("sweep.cpus") else ""))

    width = max(len(r[0]) for r in rows)
    print()
    print("Summary (ratio = measured / target for costs; competitor time / ours for speed-ups)")
    for r in rows:
        print(f"{r[0]:<{width}}  {r[1]:>22}  {r[2]:<26} {r[3]:<18} {r[4]}")

    date = datetime.date.today().isoformat()
    lines = [f"Measured {date} with `perf/run.sh` on {machine()} (shared machine: best-of-N wall "
             f"times; instruction counts from callgrind are exact).", "",
             "| figure | measured | target / competitor | ratio | |", "|---|---|---|---|---|"]
    for r in rows:
        lines.append("| " + " | ".join(x.replace("|", "\\|") for x in r) + " |")
    markdown = "\n".join(lines) + "\n"
    if args.markdown:
        with open(args.markdown, "w") as out:
            out.write(markdown)
    print()
    print(markdown)
    return 0


if __name__ == "__main__":
    sys.exit(main())
