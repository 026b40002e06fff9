"""perf/first_run.sh's last line, the one a README line of the first run's time is to be copied
from (`--line` formats it from the parts' seconds): its total is the sum of its parts, in the
form LINE parses."""
import re
import subprocess

from conftest import ROOT

SCRIPT = ROOT / "perf" / "first_run.sh"
LINE = re.compile(
    r"^first run ≈ (?P<minutes>[\d.]+) min on (?P<cores>\d+) cores: toolchain (?P<toolchain>\d+) s, "
    r"FMUs (?P<fmus>\d+) s, harness (?P<harness>\d+) s \(estimated by perf/first_run\.sh, "
    r"(?P<date>\d{4}-\d\d-\d\d)\)$"
)


def formatted(*args):
    return subprocess.run(["bash", str(SCRIPT), "--line", *map(str, args)], check=True,
                          capture_output=True, text=True).stdout.rstrip("\n")


def test_the_script_prints_the_line_from_the_parts_seconds():
    line = formatted(109, 150, 121, 2, "2026-12-24")
    assert line == ("first run ≈ 6.3 min on 2 cores: toolchain 109 s, FMUs 150 s, harness 121 s "
                    "(estimated by perf/first_run.sh, 2026-12-24)")
    assert LINE.match(line)



def test_the_readme_says_how_long_the_first_command_takes_as_the_performance_page_does():
    """The README's line is the one of the run that generated docs/performance.md (perf/run.sh
    runs perf/first_run.sh), not a figure copied by hand from elsewhere."""
    readme = [line for line in (ROOT / "README.md").read_text().splitlines() if LINE.match(line.strip())]
    assert len(readme) == 1, readme
    page = (ROOT / "docs" / "performance.md").read_text()
    assert f"\n    {readme[0].strip()}\n" in page, "the README's first-run line is not the page's"
