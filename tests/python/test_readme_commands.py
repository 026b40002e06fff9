"""Every shell command block of the README and of the book's pages (docs/*.md) runs as
written, from the repository root.

One test per page: its ```sh blocks are run by `bash -euo pipefail` in the repository root,
in the page's order (a block may use what an earlier one of its page wrote), the README
first, then the pages in docs/SUMMARY.md's order (the README's first block packages the FMUs
the pages use). `harness` is put on PATH by the book's own `cargo install --locked --path
harness` (docs/getting-started.md), run as written but with CARGO_INSTALL_ROOT pointing to a
temporary folder (put first on PATH), so that a developer's ~/.cargo/bin is left alone; the
fixture runs that command once itself, so that a page's test also runs alone.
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
INSTALL = "cargo install --locked --path harness"


def pages():
    """The README and every page of docs/SUMMARY.md, in that order, as paths from the root;
    a page of docs/ that SUMMARY.md does not list is there too (after them), so none is left out."""
    summary = (ROOT / "docs" / "SUMMARY.md").read_text()
    listed = [f"docs/{name}" for name in re.findall(r"\]\(([\w-]+\.md)\)", summary)]
    rest = sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md") if f"docs/{p.name}" not in listed)
    return ["README.md"] + listed + [p for p in rest if p != "docs/SUMMARY.md"]


def text_of(page):
    return (ROOT / page).read_text()


def blocks(text=README):
    """The ```sh blocks of a page's text, each as (line number, text)."""
    found = []
    for match in re.finditer(r"^```sh\n(.*?)^```", text, flags=re.S | re.M):
        line = text.count("\n", 0, match.start()) + 1
        found.append((line, match.group(1)))
    return found


def all_blocks():
    """(page, line, text) of every ```sh block of every page."""
    return [(page, line, text) for page in pages() for line, text in blocks(text_of(page))]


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
    done = run_script(INSTALL, env)
    assert done.returncode == 0, f"{INSTALL}:\n{done.stderr[-3000:]}"
    return env


def test_the_readme_has_command_blocks_and_the_book_installs_harness():
    texts = [text for _, text in blocks()]
    assert len(texts) >= 1, "the README's ```sh blocks were not found"
    assert NOT_RUN in texts[0], "the README starts with the test command"
    assert any(INSTALL in text for _, _, text in all_blocks()), (
        f"the README or a page of docs/ must say how `harness` gets on PATH ({INSTALL})"
    )
    assert INSTALL in README, "the README must name how `harness` gets on PATH"
    assert len(all_blocks()) >= 10, "the book's ```sh blocks were not found"


def test_the_pages_are_the_readme_and_every_page_of_the_summary():
    found = pages()
    assert found[0] == "README.md" and "docs/getting-started.md" in found and "docs/SUMMARY.md" not in found
    assert set(found[1:]) == {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")} - {"docs/SUMMARY.md"}


@pytest.mark.parametrize("page", pages())
def test_the_command_blocks_of_a_page_run_as_written(page, environment):
    """Each block of the page in order; the first that fails fails the page, naming its line."""
    for line, text in blocks(text_of(page)):
        body = script(text)
        if not body:
            pytest.fail(f"{page}:{line}: a ```sh block with nothing to run")
        done = run_script(body, environment)
        assert done.returncode == 0, (
            f"{page}:{line}: exit code {done.returncode}\n--- script\n{body}\n"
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


@pytest.mark.parametrize("page", pages() + ["docs/SUMMARY.md"])
def test_every_relative_link_of_a_page_resolves(page):
    """A Markdown link to a file of the repository (`[model.md](model.md)`, `(../README.md)`)
    names one that exists, from the page's own folder."""
    text = re.sub(r"^```.*?^```", "", text_of(page), flags=re.S | re.M)
    missing = []
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        path = target.split("#")[0]
        if path and "://" not in path and not (ROOT / page).parent.joinpath(path).exists():
            missing.append(target)
    assert not missing, f"{page}: links to nothing: {missing}"
