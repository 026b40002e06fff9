"""The figures of one perf/batch.sh run, printed and, with PERF_RESULTS=FILE, appended to
FILE as JSON lines: the batch's wall time (scaled to 1,000 trials), trials per second and
the time per phase that `harness batch` prints (summed over its threads, per trial in ms).

    python3 perf/batch_figures.py N START END SUMMARY.txt "LOADAVG BEFORE"
"""
import datetime
import json
import os
import re
import sys

PHASES = ["read", "filter", "kinematics", "FMU", "write", "other"]


def phases(summary):
    """{phase: seconds summed over the threads} from the batch's `time per phase` line."""
    line = next((l for l in summary.splitlines() if l.startswith("time per phase")), "")
    found = dict(re.findall(r"\b(\w+) ([0-9.]+) s\b", line))
    return {p: float(found[p]) for p in PHASES if p in found}


def main():
    n, start, end = int(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
    with open(sys.argv[4]) as f:
        summary = f.read()
    with open("/proc/loadavg") as f:
        load = f"{sys.argv[5]} before, {' '.join(f.read().split()[:3])} after"
    seconds = end - start
    command = f"bash perf/batch.sh {n}"
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
    figures = [("batch1000.s", f"harness batch, {n} trials of walk.c3d's size, all cores, s per 1,000",
                seconds * 1000 / n, "s", 60.0),
               ("batch.trials_per_s", "  trials per second", n / seconds, "trials/s", None)]
    for phase, spent in phases(summary).items():
        figures.append((f"batch.phase.{phase}.ms", f"  {phase}, ms per trial (summed over threads)",
                        spent * 1e3 / n, "ms", None))
    path = os.environ.get("PERF_RESULTS")
    for key, label, value, unit, target in figures:
        print(f"{label:<66} {value:>12.2f} {unit}")
        if path:
            with open(path, "a") as f:
                f.write(json.dumps({"key": key, "label": label, "value": value, "unit": unit,
                                    "target": target, "command": command, "load": load,
                                    "date": date}) + "\n")
    print(f"load average: {load}")


if __name__ == "__main__":
    main()
