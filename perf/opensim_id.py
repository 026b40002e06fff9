"""OpenSim's InverseDynamicsTool on subject01's walk: the time of `tool.run()`, best of N.

    python perf/opensim_id.py [--repeats N] [--check]

Needs the `opensim` wheel (4.6, PyPI; large, so perf/run.sh installs it into its own
venv). `walk_Setup_ID.xml` refers to `../subject01.osim`, `../ExperimentalData/…` and
`../IK/…` (data/opensim-gait2354/SOURCE.md), so the files are laid out that way in a
temporary directory (symbolic links) and the tool runs from its `ID/` folder. Each
repetition constructs a fresh tool from the setup file (not timed), then times `run()`:
loading the model, reading the GRF and IK files, filtering the coordinates (6 Hz),
solving the inverse dynamics at the 151 frames and writing the .sto. The construction
and the whole (construct + run) are printed too.

`--check` compares the tool's `ankle_angle_r_moment` with the stored reference
`subject01_walk_ID.sto` (max difference). With PERF_RESULTS=FILE the figures are
appended to FILE as JSON lines.
"""
import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TRIAL = ROOT / "data/opensim-gait2354/gait10dof18musc"


def record(key, label, value, unit):
    print(f"{label:<66} {value:>10.1f} {unit}")
    path = os.environ.get("PERF_RESULTS")
    if path:
        with open(path, "a") as f:
            f.write(json.dumps({"key": key, "label": label, "value": value, "unit": unit,
                                "target": None}) + "\n")


class quiet:
    """Sends the process's stdout and stderr (file descriptors 1 and 2, where OpenSim's
    C++ code prints its model summary and warnings) to /dev/null while it is active."""

    def __enter__(self):
        sys.stdout.flush()
        sys.stderr.flush()
        self.saved = [os.dup(1), os.dup(2)]
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.dup2(null, 2)
        os.close(null)

    def __exit__(self, *exc):
        os.dup2(self.saved[0], 1)
        os.dup2(self.saved[1], 2)
        for fd in self.saved:
            os.close(fd)


def layout(tmp: Path) -> Path:
    """The folders walk_Setup_ID.xml expects; returns the setup file's path."""
    for sub in ("ID", "ExperimentalData", "IK"):
        (tmp / sub).mkdir()
    links = {
        "subject01.osim": "subject01.osim",
        "ExperimentalData/subject01_walk_grf.xml": "subject01_walk_grf.xml",
        "ExperimentalData/subject01_walk_grf.mot": "subject01_walk_grf.mot",
        "IK/subject01_walk_IK.mot": "subject01_walk_IK.mot",
    }
    for where, name in links.items():
        os.symlink(TRIAL / name, tmp / where)
    shutil.copy(TRIAL / "walk_Setup_ID.xml", tmp / "ID" / "walk_Setup_ID.xml")
    return tmp / "ID" / "walk_Setup_ID.xml"


def read_sto(path: Path, column: str):
    lines = path.read_text().splitlines()
    start = next(i for i, l in enumerate(lines) if l.strip() == "endheader") + 1
    names = lines[start].split()
    k = names.index(column)
    return [float(l.split()[k]) for l in lines[start + 1:] if l.strip()]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    try:
        import opensim
    except ImportError:
        print("opensim_id.py: the opensim package is not installed (pip install opensim==4.6)",
              file=sys.stderr)
        return 1
    opensim.Logger.setLevelString("Warn")

    runs, constructs, wholes, loads = [], [], [], []
    with tempfile.TemporaryDirectory(prefix="opensim-id-") as tmp:
        setup = layout(Path(tmp))
        cwd = os.getcwd()
        os.chdir(setup.parent)
        try:
            for _ in range(args.repeats):
                with quiet():
                    t0 = time.perf_counter()
                    tool = opensim.InverseDynamicsTool(str(setup))
                    t1 = time.perf_counter()
                    ok = tool.run()
                    t2 = time.perf_counter()
                    # What run() spends on the model file alone: read it, build the system.
                    model = opensim.Model("../subject01.osim")
                    model.initSystem()
                    t3 = time.perf_counter()
                if not ok:
                    print("opensim_id.py: InverseDynamicsTool.run() failed", file=sys.stderr)
                    return 1
                constructs.append(t1 - t0)
                runs.append(t2 - t1)
                wholes.append(t2 - t0)
                loads.append(t3 - t2)
            result = setup.parent / "Results" / "subject01_walk_ID.sto"
            moment = read_sto(result, "ankle_angle_r_moment")
        finally:
            os.chdir(cwd)

    print(f"OpenSim {opensim.__version__} InverseDynamicsTool on subject01's walk "
          f"({len(moment)} frames), best of {args.repeats}")
    record("opensim.run_ms", "InverseDynamicsTool.run(), ms", min(runs) * 1e3, "ms")
    record("opensim.construct_ms", "  InverseDynamicsTool(setup file) construction, ms",
           min(constructs) * 1e3, "ms")
    record("opensim.whole_ms", "  construction + run(), ms", min(wholes) * 1e3, "ms")
    record("opensim.model_load_ms", "  of run(): opensim.Model(subject01.osim) + initSystem(), ms",
           min(loads) * 1e3, "ms")
    record("opensim.frames", "  frames", len(moment), "")
    if args.check:
        reference = read_sto(TRIAL / "subject01_walk_ID.sto", "ankle_angle_r_moment")
        error = max(abs(a - b) for a, b in zip(moment, reference))
        print(f"  max |ankle_angle_r_moment − stored subject01_walk_ID.sto| = {error:.2e} N·m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
