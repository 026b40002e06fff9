"""Every command and Python snippet of the README and of the book's pages (docs/*.md), inline
code included, is run or checked: one test per page for its inline spans and one for its
fenced blocks, the pages in test_readme_commands.py's order.

The pages' code is found by rules, not by a list of today's lines, so that a section
added tomorrow is held to them too:

- a *command* is an inline span that starts with a program of COMMANDS (or
  `.venv/bin/PROGRAM`) followed by its arguments; a bare name (`harness`, `harness::cosim`,
  `harness/src/`) is not one;
- *Python code* is a span that parses as Python and calls something, imports, or is a
  keyword argument (`solver='Euler'`); a span that calls a function of fmpy or scipy but
  does not parse is refused;
- a fenced block is code when it is ```sh or ```python, or when its first line is a
  command: a block of code in another language (```bash, ```console, none) is refused.

Each command is, by the first rule that applies:
1. run by test_readme_commands.py: it is a command of a ```sh block;
2. checked against the real CLI: the program's subcommand exists, every flag is in that
   subcommand's `--help` (a value is in its `[possible values: …]`), every package, test
   and bench target cargo is given exists, and every input path given exists. Then, if it
   is a *template* (an uppercase metavariable such as FILE, X.fmu, T, NAME..., or `…`), a
   *reference* (only the program and its subcommand; or ending with a flag that takes a
   value) or in NOT_RUN (too slow, with the reason), it is not run;
3. else it is run as written with bash from the repository root, `harness` and the test's
   own Python (with fmpy) first on PATH, `cargo install` into a temporary folder.

Python code: a call is resolved in PYTHON_APIS and its keyword arguments and number of
positional arguments checked against the signature (a shorthand like `simulate_fmu()` may
leave out required ones); a name of the FMI 2.0 C API (tests/fixtures/fmi2) or a Rust
function of this workspace is checked to exist as such; a keyword argument's name must be a
parameter of a callable of PYTHON_APIS. ```python blocks run: a `# recipe: NAME` block is
run by test_fmpy_recipes.py (NAME must be named there), a block whose first-line comment a
test file searches for is run by that file, any other block is run here as written.

UNCHECKED lists the spans that are neither run nor checked, each with the reason. A span
that is code by the rules above and matches none of them fails."""
import ast
import functools
import importlib
import inspect
import json
import os
import pathlib
import re
import shlex
import subprocess
import sys

import pytest

from conftest import ROOT
from test_readme_commands import all_blocks, commands, pages, run_script, text_of

README = (ROOT / "README.md").read_text()
COMMANDS = ("harness", "fmpy", "cargo", "python", "python3", "pytest", "bash")
# Too slow for this test (minutes), the suite itself or a writer of the tree: checked, not run.
NOT_RUN = {
    "bash tests/all.sh": "the whole suite (45 min), of which this test is part",
    "bash perf/": "the performance measurements (minutes; perf/run.sh runs them)",
    ".venv/bin/python perf/": "the performance measurements against fmpy (perf/run.sh runs them; "
    "docs/performance.md names each figure's command)",
    "cargo test": "this repository's Rust tests, which the suite runs",
    "cargo bench": "the benchmarks (minutes; perf/run.sh runs them)",
    "cargo clippy": "the workspace's lints (minutes from a cold cache; tests/all.sh runs them)",
    "cargo run --release -p fmu -- --variables-page": "writes docs/variables.md into the tree; "
    "fmu/src/documentation.rs's test checks the page against it",
    "pytest": "this repository's Python tests, which the suite runs",
    ".venv/bin/python -m pytest": "this repository's Python tests, which the suite runs",
}
# Neither run nor checked.
UNCHECKED = {}
PYTHON_APIS = {
    "": ["builtins", "fmpy", "fmpy.util", "fmpy.simulation", "fmpy.fmi2", "fmpy.ssp.simulation",
         "fmpy.ssp.ssd", "scipy.signal", "numpy"],
    "np": ["numpy"],
}
LIBRARIES = [m for m in PYTHON_APIS[""] if m not in ("builtins", "numpy")]
# Flags whose value is written, not read: not checked to exist.
OUTPUT_FLAGS = {"--out", "--output", "--output-file", "--plot", "-o"}
PLACEHOLDER = re.compile(r"^[A-Z][A-Z0-9_]*$")


# ---- finding the code -------------------------------------------------------------------

FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.S | re.M)


def fences(readme=README):
    """Every fenced block as (line, language, text)."""
    return [(readme.count("\n", 0, m.start()) + 1, m.group(1), m.group(2)) for m in FENCE.finditer(readme)]


def inline_spans(readme=README):
    """Every inline code span outside fenced blocks as (line, text with whitespace joined)."""
    prose = FENCE.sub(lambda m: "\n" * m.group(0).count("\n"), readme)
    spans = []
    # CommonMark: a run of backticks closes only at a run of the same length, in its paragraph
    for m in re.finditer(r"(?<!`)(`+)(?!`)((?:(?!\n[ \t]*\n).)+?)(?<!`)\1(?!`)", prose, flags=re.S):
        text = " ".join(m.group(2).split())
        if text:
            spans.append((prose.count("\n", 0, m.start()) + 1, text))
    return spans


@functools.lru_cache(maxsize=None)
def block_commands():
    """The commands of every page's ```sh blocks, each `&&` part on its own, trailing comments
    dropped."""
    found = set()
    for _, _, text in all_blocks():
        for command in commands(text):
            command = command.split(" #")[0]
            found.update(" ".join(part.split()) for part in [command] + command.split("&&"))
    return found


def program_of(text):
    """The program a command span starts with, or None when the span is no command."""
    first, _, rest = text.partition(" ")
    if not rest.strip():
        return None
    if first in COMMANDS or re.fullmatch(r"\.venv/bin/[\w.-]+", first):
        return first
    return None


def python_calls(text):
    """The parsed span when it is Python code by the module's rule, else None."""
    try:
        tree = ast.parse(text)
    except SyntaxError:
        # math such as `max(0, −M/r)` is no Python; a call of fmpy's or scipy's is meant to be
        called = [n for n in re.findall(r"\b([A-Za-z_]\w*)\(", text) if resolve_name(n, LIBRARIES)]
        return "broken" if called else None
    for node in ast.walk(tree):
        if isinstance(node, (ast.Call, ast.Import, ast.ImportFrom)):
            return tree
    if re.fullmatch(r"[a-z_][a-z0-9_]*=\S+", text) and isinstance(tree.body[0].value, ast.Constant):
        return tree
    return None


def classify_inline(readme=README):
    """(line, text, kind) of every inline span that is code: 'command', 'python', 'unchecked'
    or 'broken' (a call of fmpy's or scipy's that does not parse)."""
    out = []
    for line, text in inline_spans(readme):
        if text in UNCHECKED:
            out.append((line, text, "unchecked"))
        elif program_of(text):
            out.append((line, text, "command"))
        elif python_calls(text) == "broken":
            out.append((line, text, "broken"))
        elif python_calls(text) is not None:
            out.append((line, text, "python"))
    return out


# ---- the real CLIs ------------------------------------------------------------------------


@functools.lru_cache(maxsize=None)
def help_text(*argv):
    done = subprocess.run(list(argv) + ["--help"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, f"`{' '.join(argv)} --help` failed: {done.stderr[-2000:]}"
    return done.stdout


def subcommands(help):
    """clap's `Commands:` section or argparse's `{a,b,c}` choices."""
    clap = re.search(r"^Commands:\n(.*?)(?:\n\S|\Z)", help, flags=re.S | re.M)
    if clap:
        return set(re.findall(r"^\s+([\w-]+)", clap.group(1), flags=re.M))
    choices = re.search(r"\{([\w,-]+)\}", help.split("positional arguments:")[-1])
    return set(choices.group(1).split(",")) if choices else set()


def has_flag(help, flag):
    return re.search(rf"(?<![\w-]){re.escape(flag)}(?![\w-])", help) is not None


def option_spec(help, flag):
    """The option column of the flag's entry (`-i, --input <FILE>`), up to its description."""
    for line in help.splitlines():
        spec = re.split(r"\s{2,}", line.strip())[0]
        if spec.startswith("-") and has_flag(spec, flag):
            return spec
    return ""


def takes_value(help, flag):
    """Whether the entry shows a value after the flag (`<FILE>`, `STOP_TIME`, `{a,b}`)."""
    return re.search(r"<|\s[A-Z][A-Z_]*\b|\{", option_spec(help, flag)) is not None


def possible_values(help, flag):
    """The values clap (`[possible values: a, b]`) or argparse (`{a,b}`) allows, else None."""
    choices = re.search(r"\{([^}]+)\}", option_spec(help, flag))
    if choices:
        return set(choices.group(1).split(","))
    entry = re.search(rf"^\s+(?:-\w, )?{re.escape(flag)}(?![\w-])(.*?)(?=\n\s+--?[A-Za-z]|\Z)", help,
                      flags=re.S | re.M)
    if not entry:
        return None
    short = re.search(r"\[possible values: ([^\]]+)\]", entry.group(1))
    if short:
        return {v.strip() for v in short.group(1).split(",")}
    long = re.search(r"Possible values:\n((?:\s+- [^\n]+\n?)+)", entry.group(1))
    return set(re.findall(r"^\s+- ([^:\s]+)", long.group(1), flags=re.M)) if long else None


def is_placeholder(token):
    """An uppercase metavariable (FILE, X.fmu, DIR/fit.json, NAME...) or an ellipsis."""
    if "…" in token or "..." in token:
        return True
    if (ROOT / token).exists():
        return False
    return any(PLACEHOLDER.match(p) for p in re.split(r"[/=,.]", token.replace("...", "").replace("…", "")) if p)


@functools.lru_cache(maxsize=None)
def cargo_targets():
    done = subprocess.run(["cargo", "metadata", "--no-deps", "--format-version", "1"], cwd=ROOT,
                          capture_output=True, text=True, check=True)
    packages = json.loads(done.stdout)["packages"]
    return {p["name"]: {(t["kind"][0], t["name"]) for t in p["targets"]} for p in packages}


@functools.lru_cache(maxsize=None)
def cargo_list():
    return subprocess.run(["cargo", "--list"], capture_output=True, text=True, check=True).stdout


def cargo_help(sub):
    """The options of `cargo SUB`: clippy's own help lists `-D` for after `--` and refers
    the rest to `cargo check --help`."""
    if sub == "clippy":
        return help_text("cargo", "clippy").split("Allowing / Denying lints")[0] + help_text("cargo", "check")
    return help_text("cargo", sub)


def check_flags(where, help, args):
    """Every flag of `args` is in `help`, every value a possible one, every input path exists.
    Returns whether the command is complete (not ending with a flag that wants a value)."""
    complete, value_of = True, None
    for i, token in enumerate(args):
        if value_of is not None or not token.startswith("-") or token == "-":
            if value_of not in OUTPUT_FLAGS:
                check_path(where, token)
            value_of = None
            continue
        flag, _, value = token.partition("=")
        assert has_flag(help, flag), f"{where}: flag {flag} is not in the `--help` of this subcommand"
        if not takes_value(help, flag):
            continue
        following = args[i + 1] if i + 1 < len(args) else None
        value = value or (following if following and not re.match(r"-[A-Za-z-]", following) else None)
        if value is None:
            complete = "[<" in option_spec(help, flag)
            continue
        allowed = possible_values(help, flag)
        if allowed and not is_placeholder(value):
            assert value in allowed, f"{where}: {flag} {value}: not one of {sorted(allowed)}"
        if "=" not in token:
            value_of = flag
        elif flag not in OUTPUT_FLAGS:
            check_path(where, value)
    return complete


def check_path(where, token):
    """A relative path of the repository given as input must exist (outputs: out/, target/)."""
    if "/" not in token or is_placeholder(token) or token.startswith(("out/", "target/", "/", "-")):
        return
    if re.search(r"[*?]", token):
        return
    assert (ROOT / token).exists(), f"{where}: {token} does not exist"


def check_command(where, text):
    """Checks a command against its CLI; returns why it is not run, or None to run it."""
    reason = None
    for prefix, why in NOT_RUN.items():
        if text == prefix or text.startswith(prefix.rstrip("/") + ("/" if prefix.endswith("/") else " ")):
            reason = f"not run: {why}"
    parts = [p.strip() for p in text.split("&&")]
    templates = any(is_placeholder(t) for t in shlex.split(text))
    complete = all(check_one(where, p) for p in parts)
    if reason:
        return reason
    if templates:
        return "a template"
    if not complete:
        return "a reference to a subcommand or flag"
    return None


def check_one(where, text):
    """Checks one command; whether it is complete enough to run."""
    args = shlex.split(text)
    program = args[0].removeprefix(".venv/bin/")
    rest = args[1:]
    if is_placeholder(rest[0]):
        return True  # `cargo …`: a template of the program alone
    if program == "harness":
        return check_subcommand(where, ["harness"], rest, harness_binary())
    if program == "fmpy":
        return check_subcommand(where, ["fmpy"], rest, sys.executable, "-m", "fmpy")
    if program == "cargo":
        return check_cargo(where, rest)
    if program in ("python", "python3"):
        return check_python(where, rest)
    if program == "pytest":
        return check_python(where, ["-m", "pytest"] + rest)
    if program == "bash":
        assert rest and (ROOT / rest[0]).is_file(), f"{where}: {rest[:1]} is no script of the repository"
        return True
    # any other program of the venv: its flags in its own --help
    binary = pathlib.Path(sys.executable).parent / program
    assert binary.is_file(), f"{where}: {program} is not installed in the test's venv"
    return check_flags(where, help_text(str(binary)), rest)


def check_subcommand(where, name, rest, *program):
    """`PROGRAM SUB ARGS`: SUB exists, ARGS' flags are in `PROGRAM SUB --help`."""
    sub = rest[0] if rest else None
    if sub is None or is_placeholder(sub):
        return bool(rest)
    if sub.startswith("-"):
        # the program's own flags (`harness --version`): in its top-level --help
        return check_flags(where, help_text(*program), rest)
    known = subcommands(help_text(*program))
    assert sub in known, f"{where}: `{' '.join(name)} {sub}`: no such subcommand (has {sorted(known)})"
    help = help_text(*program, sub)
    complete = check_flags(where, help, rest[1:])
    return complete and len(rest) > 1


def check_cargo(where, rest):
    sub = rest[0]
    known = set(re.findall(r"^\s+([\w-]+)", cargo_list(), flags=re.M))
    assert sub in known, f"{where}: cargo has no subcommand {sub}"
    own, passed = rest[1:], []
    if "--" in own:
        own, passed = own[: own.index("--")], own[own.index("--") + 1 :]
    complete = check_flags(where, cargo_help(sub), own)
    packages = [own[i + 1] for i, t in enumerate(own[:-1]) if t in ("-p", "--package")]
    targets = cargo_targets()
    for package in packages:
        assert package in targets, f"{where}: no package {package} in the workspace ({sorted(targets)})"
    for kind in ("test", "bench", "bin"):
        for name in [own[i + 1] for i, t in enumerate(own[:-1]) if t == f"--{kind}"]:
            assert any((kind, name) in targets[p] for p in packages or targets), (
                f"{where}: no {kind} target {name} in {packages or 'the workspace'}"
            )
    if "--path" in own:
        check_path(where, own[own.index("--path") + 1] + "/")
    if sub == "run" and packages == ["harness"] and passed:
        # cargo run -p harness -- ARGS: ARGS are the harness's
        complete = check_subcommand(where, ["harness"], passed, harness_binary()) and complete
    return complete


def check_python(where, rest):
    if rest[:1] == ["-c"]:
        ast.parse(rest[1])
        return True
    if rest[:1] == ["-m"]:
        module = rest[1]
        assert importlib.util.find_spec(module), f"{where}: no module {module} in the test's venv"
        return check_flags(where, help_text(sys.executable, "-m", module), rest[2:])
    assert rest and (ROOT / rest[0]).is_file(), f"{where}: {rest[:1]} is no script of the repository"
    return True


_HARNESS = []


def harness_binary():
    assert _HARNESS, "the harness fixture did not run"
    return _HARNESS[0]


# ---- Python ---------------------------------------------------------------------------------


def resolve_name(dotted, within=None):
    """The object `dotted` names in PYTHON_APIS (or the modules `within`), else None."""
    head, _, tail = dotted.partition(".")
    modules = PYTHON_APIS.get(head) if tail else PYTHON_APIS[""]
    names = tail.split(".") if tail else [head]
    if modules is None:
        modules, names = PYTHON_APIS[""], dotted.split(".")
    modules = [m for m in modules if within is None or m in within]
    for module in modules:
        obj = importlib.import_module(module)
        try:
            for name in names:
                obj = getattr(obj, name)
        except AttributeError:
            continue
        return obj
    return None


def dotted_name(node):
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        inner = dotted_name(node.value)
        return inner and f"{inner}.{node.attr}"
    return None


@functools.lru_cache(maxsize=None)
def fmi2_functions():
    headers = (ROOT / "tests" / "fixtures" / "fmi2").glob("*.h")
    return set(re.findall(r"\b(fmi2[A-Z]\w*)\b", "".join(h.read_text() for h in headers)))


@functools.lru_cache(maxsize=None)
def rust_functions():
    names = set()
    for path in ROOT.glob("*/src/**/*.rs"):
        names.update(re.findall(r"\bfn\s+(\w+)", path.read_text()))
    return names


@functools.lru_cache(maxsize=None)
def api_parameters():
    """Every parameter name of the public callables of PYTHON_APIS' fmpy and scipy modules."""
    names = set()
    for module in LIBRARIES:
        for name, obj in vars(importlib.import_module(module)).items():
            if callable(obj) and not name.startswith("_"):
                try:
                    names.update(inspect.signature(obj).parameters)
                except (TypeError, ValueError):
                    pass
    return names


def check_call(where, node):
    name = dotted_name(node.func)
    assert name, f"{where}: a call of an expression, not a name"
    obj = resolve_name(name)
    if obj is None:
        if name in fmi2_functions():
            return f"{name}: a function of the FMI 2.0 C API"
        if name in rust_functions():
            return f"{name}: a Rust function of this workspace"
        pytest.fail(f"{where}: {name} is in none of the Python APIs {PYTHON_APIS}, the FMI 2.0 C "
                    "API or this workspace's Rust functions: fix it or add it to UNCHECKED with why")
    try:
        signature = inspect.signature(obj)
    except (TypeError, ValueError):
        return f"{name}: {obj!r} (no signature to check)"
    kinds = [p.kind for p in signature.parameters.values()]
    for keyword in node.keywords:
        assert keyword.arg in signature.parameters or inspect.Parameter.VAR_KEYWORD in kinds, (
            f"{where}: {name}() has no parameter {keyword.arg}"
        )
    by_position = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    positional = [k for k in kinds if k in by_position]
    assert len(node.args) <= len(positional) or inspect.Parameter.VAR_POSITIONAL in kinds, (
        f"{where}: {name}() takes {len(positional)} positional arguments, not {len(node.args)}"
    )
    return f"{name}{signature}"


def check_python_span(where, text):
    tree = python_calls(text)
    checked = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            checked.append(check_call(where, node))
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            for module in [node.module] if isinstance(node, ast.ImportFrom) else [a.name for a in node.names]:
                assert importlib.util.find_spec(module), f"{where}: no module {module}"
            checked.append("imports")
    if not checked:
        keyword = text.split("=")[0]
        assert keyword in api_parameters(), f"{where}: `{keyword}=` is a parameter of no function of {PYTHON_APIS}"
        checked.append(f"{keyword}: a keyword of the Python APIs")
    return checked


# ---- the tests ------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def environment(harness, tmp_path_factory):
    _HARNESS[:] = [harness]
    env = dict(os.environ)
    env["CARGO_INSTALL_ROOT"] = str(tmp_path_factory.mktemp("cargo-install"))
    path = tmp_path_factory.mktemp("path")
    (path / "harness").symlink_to(harness)  # only the harness: target/release holds other binaries
    env["PATH"] = os.pathsep.join([str(path), os.path.dirname(sys.executable), env["PATH"]])
    (ROOT / "out").mkdir(exist_ok=True)  # the README's first command writes out/run
    return env


def run_as_written(where, body, env, python=False):
    """Runs a command with bash (or a block with the test's Python) in the repository root."""
    if python:
        done = subprocess.run([sys.executable, "-c", body], cwd=ROOT, env=env, capture_output=True, text=True,
                              timeout=300)
    else:
        done = run_script(body, env)
    assert done.returncode == 0, (
        f"{where}: exit code {done.returncode}\n--- ran\n{body}\n"
        f"--- stdout\n{done.stdout[-3000:]}\n--- stderr\n{done.stderr[-3000:]}"
    )


def test_the_pages_have_inline_commands_and_python():
    kinds = [kind for page in pages() for _, _, kind in classify_inline(text_of(page))]
    assert kinds.count("command") >= 10 and kinds.count("python") >= 3, kinds


def test_every_unchecked_span_is_still_in_a_page():
    texts = {text for page in pages() for _, text in inline_spans(text_of(page))}
    assert set(UNCHECKED) <= texts, set(UNCHECKED) - texts


@pytest.mark.parametrize("page", pages())
def test_the_inline_spans_of_a_page_run_or_match_the_real_api(page, environment):
    """Every span of the page; the failures are reported together, each with its line."""
    failures = []
    for line, text, kind in classify_inline(text_of(page)):
        try:
            check_inline_span(f"{page}:{line}: `{text}`", text, kind, environment)
        except (AssertionError, pytest.fail.Exception) as e:
            failures.append(str(e))
    assert not failures, "\n\n".join(failures)


def check_inline_span(where, text, kind, environment):
    if kind == "unchecked":
        return
    assert kind != "broken", f"{where}: calls a function of {LIBRARIES} but does not parse as Python"
    if kind == "python":
        check_python_span(where, text)
        return
    if " ".join(text.split()) in block_commands():
        return  # run by test_readme_commands.py
    if check_command(where, text) is None:
        run_as_written(where, text, environment)


def fenced_code(readme=README):
    """(line, language, text) of every fenced block that holds code or a command."""
    out = []
    for line, language, text in fences(readme):
        first = next((l.strip() for l in text.splitlines() if l.strip()), "")
        if language in ("sh", "python") or program_of(first) or language in ("bash", "shell", "console", "py"):
            out.append((line, language, text))
    return out


def runner_of(where, language, text):
    """The test file that runs a fenced block, or None when this test is to run it."""
    assert language in ("sh", "python"), (
        f"{where}: a ```{language} block of code: write it as ```sh or ```python so that a test runs it"
    )
    if language == "sh":
        return "test_readme_commands.py"
    first = text.splitlines()[0]
    tests = {p.name: p.read_text() for p in (ROOT / "tests" / "python").glob("test_*.py")}
    recipe = re.fullmatch(r"# recipe: (\w+)", first)
    if recipe:
        assert f'"{recipe.group(1)}"' in tests["test_fmpy_recipes.py"], (
            f"{where}: recipe {recipe.group(1)} is run by no test of test_fmpy_recipes.py"
        )
        return "test_fmpy_recipes.py"
    # the test file that searches for the block's first-line comment runs it
    named = [name for name, source in tests.items() if first.startswith("#") and first in source]
    return named[0] if named and named[0] != pathlib.Path(__file__).name else None


@pytest.mark.parametrize("page", pages())
def test_the_fenced_blocks_of_a_page_are_run(page, environment):
    """Every block of code of the page, in order; the first that fails fails the page."""
    for line, language, text in fenced_code(text_of(page)):
        where = f"{page}:{line}"
        if runner_of(where, language, text) is None:
            run_as_written(where, text, environment, python=True)


def test_a_block_of_code_in_another_language_or_none_is_refused():
    readme = "```bash\nharness run\n```\n\n```\nfmpy simulate X.fmu\n```\n\n```\nF = k1·x\n```\n"
    found = fenced_code(readme)
    assert [(line, language) for line, language, _ in found] == [(1, "bash"), (5, "")]
    for line, language, text in found:
        with pytest.raises(AssertionError, match="write it as ```sh or ```python"):
            runner_of(f"line {line}", language, text)
    with pytest.raises(AssertionError, match="recipe nosuch is run by no test"):
        runner_of("x", "python", "# recipe: nosuch\nx = 1\n")
    assert runner_of("x", "python", "print(1)\n") is None


@pytest.mark.parametrize(
    "span,expected",
    [
        ("harness run --fmu X.fmu --stop-time T --step S", "a template"),
        ("harness run --input", "a reference to a subcommand or flag"),
        ("harness cosim", "a reference to a subcommand or flag"),
        ("cargo test --release -p harness --test cosim -- --nocapture", "not run: "),
        ("bash tests/all.sh", "not run: "),
    ],
)
def test_the_rules_sort_commands_as_documented(span, expected, environment):
    assert check_command("example", span).startswith(expected)


@pytest.mark.parametrize(
    "span,fault",
    [
        ("fmpy simulate target/fmu/Achilles.fmu --fmi-type ModelExchange", "flag --fmi-type"),
        ("harness run --fmu X.fmu --stop-tme T", "flag --stop-tme"),
        ("harness runn --fmu X.fmu", "no such subcommand"),
        ("harness --verison", "flag --verison"),
        ("harness cosim SYSTEM --scheme jacoby", "not one of"),
        ("cargo clippy -D warnings", "flag -D"),
        ("cargo test --release -p harness --test cosmo", "no test target cosmo"),
        ("harness versus examples/rajagopal-walk/missing.toml", "does not exist"),
    ],
)
def test_the_check_refuses_what_the_cli_does_not_have(span, fault, environment):
    with pytest.raises(AssertionError, match=re.escape(fault)):
        check_command("example", span)


def test_a_flag_of_the_program_itself_is_checked_then_run(environment):
    """`harness --version`: the program's own flag, in its top-level --help, so it is run."""
    assert check_command("example", "harness --version") is None


@pytest.mark.parametrize(
    "span,fault",
    [
        ("simulate_fmu(fmi_typ='ModelExchange')", "no parameter fmi_typ"),
        ("butter(1, 2, 3, 4, 5, 6, 7, 8)", "positional arguments"),
        ("simulate_fmux(x=1)", "none of the Python APIs"),
        ("solvr='Euler'", "parameter of no function"),
    ],
)
def test_the_check_refuses_python_the_apis_do_not_have(span, fault):
    with pytest.raises((AssertionError, pytest.fail.Exception), match=re.escape(fault)):
        check_python_span("example", span)


def test_the_rules_find_code_and_leave_names_and_math():
    readme = (
        "`harness` and `harness::cosim` in `harness/src/`, `drive = 3`, `max(0, −M/r)`, `CI=true`\n\n"
        "`harness run --out x`, `.venv/bin/fmpy info X.fmu`, `butter(4, [20, 450)`, `solver='Euler'`\n"
        "```sh\nharness run\n```\n"
    )
    kinds = [(text, kind) for _, text, kind in classify_inline(readme)]
    assert kinds == [
        ("harness run --out x", "command"),
        (".venv/bin/fmpy info X.fmu", "command"),
        ("butter(4, [20, 450)", "broken"),
        ("solver='Euler'", "python"),
    ], kinds
