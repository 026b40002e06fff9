"""Every shell command block of the README runs as written, from the repository root.

Each ```sh block is run by `bash -euo pipefail` in the repository root, in README order
(a block may use what an earlier one wrote). `harness` is put on PATH by the README's own
`cargo install --locked --path harness`, run as written but with CARGO_INSTALL_ROOT pointing to a
temporary folder (put first on PATH), so that a developer's ~/.cargo/bin is left alone.
Outputs go where the commands say (`out/` is git-ignored).

One command is not run: `bash tests/all.sh`, the test suite this test is part of
(`.ci/run` runs exactly it)."""
import os
import re
import subprocess

import pytest

from conftest import ROOT

README = (ROOT / "README.md").read_text()
NOT_RUN = "bash tests/all.sh"


def blocks():
    """The ```sh blocks, each as (line number, text)."""
    found = []
    for match in re.finditer(r"^```sh\n(.*?)^```", README, flags=re.S | re.M):
        line = README.count("\n", 0, match.start()) + 1
        found.append((line, match.group(1)))
    return found


def commands(text):
    """The block's commands: continuation lines joined, comments and blank lines dropped."""
    joined = re.sub(r"\\\n\s*", " ", text)
    out = []
    for line in joined.splitlines():
        command = line.strip()
        if not command or command.startswith("#"):
            continue
        out.append(command)
    return out


def script(text):
    """The block as a bash script, without the one command that is not run."""
    kept = []
    for command in commands(text):
        parts = [p.strip() for p in command.split("&&")]
        parts = [p for p in parts if not p.startswith(NOT_RUN)]
        if parts:
            kept.append(" && ".join(parts))
    return "\n".join(kept)


def run_script(body, environment):
    """Runs `body` with bash in the repository root; the finished process."""
    return subprocess.run(
        ["bash", "-euo", "pipefail", "-c", body],
        cwd=ROOT,
        env=environment,
        capture_output=True,
        text=True,
        timeout=1800,
    )


@pytest.fixture(scope="module")
def environment(tmp_path_factory):
    root = tmp_path_factory.mktemp("cargo-install")
    env = dict(os.environ)
    env["CARGO_INSTALL_ROOT"] = str(root)
    env["PATH"] = f"{root / 'bin'}{os.pathsep}{env['PATH']}"
    return env


def test_the_readme_has_command_blocks_and_installs_harness():
    texts = [text for _, text in blocks()]
    assert len(texts) >= 2, "the README's ```sh blocks were not found"
    assert any("cargo install --locked --path harness" in t for t in texts), (
        "the README must say how `harness` gets on PATH (cargo install --locked --path harness)"
    )
    assert NOT_RUN in texts[0], "the README starts with the test command"


@pytest.mark.parametrize("line,text", blocks(), ids=lambda v: f"line{v}" if isinstance(v, int) else "")
def test_a_command_block_runs_as_written(line, text, environment):
    body = script(text)
    if not body:
        pytest.fail(f"README.md:{line}: a ```sh block with nothing to run")
    done = run_script(body, environment)
    assert done.returncode == 0, (
        f"README.md:{line}: exit code {done.returncode}\n--- script\n{body}\n"
        f"--- stdout\n{done.stdout[-3000:]}\n--- stderr\n{done.stderr[-3000:]}"
    )


def test_the_first_command_rebuilds_nothing_the_second_time(environment):
    """A newcomer runs the README's first command again and again: after the first time,
    neither the packager's build nor the harness's may compile anything (they used to
    invalidate each other's build of the FMU crate, about a minute each time)."""
    line, text = blocks()[0]
    body = script(text)
    for attempt in ("first", "second"):
        done = run_script(body, environment)
        assert done.returncode == 0, f"README.md:{line} ({attempt} run):\n{done.stderr[-3000:]}"
    compiled = [l.strip() for l in done.stderr.splitlines() if l.strip().startswith("Compiling ")]
    assert not compiled, f"README.md:{line}: the second run compiled again: {compiled}"
