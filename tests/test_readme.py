"""Every shell command in the README and in every docs/*.md page runs as written, from a copy of
the repository.

A command is a line of a fenced ``sh``/``bash`` block (``\\`` continues it), a line that starts
with ``$ `` in any fenced block, or a table cell that is only inline code starting with
``cablebot `` (the README's table of commands). Each page's commands run in order, in a
temporary copy of the repository of its own without the ``cablebot/`` source, so that
``cablebot`` (on PATH) and ``.venv/bin/...`` are the installed package of the interpreter
running the tests: an editable install in a clone, or a built wheel (``pip install
dist/*.whl pytest hypothesis``, then this file).

A command that needs a tool that may be absent (plotly for ``-o view.html``, ffmpeg for an
``.mp4``) is skipped, saying so, when the tool is not there.

The slow ones (a fresh virtual environment, a benchmark, a full design search, a figure: see
``SLOW``) are marked ``slow`` and run with ``pytest -m slow tests/test_readme.py``; each runs
in a fresh copy of its own, with the source.
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
README = ROOT / "README.md"
#: The pages whose commands run: the README first, then every page of docs/.
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]

#: Commands that take more than a few seconds, by what they contain, and why.
SLOW = {
    "python3 -m venv": "makes a fresh virtual environment and installs cablebot (a minute or more)",
    "bench/": "a benchmark (seconds to minutes)",
    "cablebot design": "a full routing search (about 20 s)",
    "--animate": "draws an animation (10 s or more)",
    "-o docs/$r.$f": "draws the six paper figures at 300 dpi (about 20 s)",
    # a figure is about 4 s of CPU (matplotlib's import and the 3D panel's layout), a solve 0.5 s
    "cablebot plot": "draws a figure (about 4 s)",
    "--plot": "draws a figure (about 4 s)",
    "cablebot compare": "fits and draws compare.png (about 5 s)",
    "cablebot track": "tracks a path with the rod and draws track.png (about 8 s)",
    "cablebot contrast": "solves the rod and draws contrast.png (about 4 s)",
    "cablebot calibrate": "fits the rod and draws calibration.png (about 5 s)",
    "cablebot tolerance": "solves hundreds of samples and draws tolerance.png (about 5 s)",
    "cablebot workspace": "solves tens of points and draws workspace.png (about 5 s)",
}
#: Commands that need a tool that may be absent: what in the command needs it, and how to tell.
NEEDS = {
    ".html": ("plotly (the optional extra cablebot[html])", lambda: importlib.util.find_spec("plotly") is not None),
    ".mp4": ("ffmpeg on the PATH", lambda: shutil.which("ffmpeg") is not None),
}
#: Left out of the copies: not part of a fresh clone, or (for the fast commands) the source.
_NOT_IN_A_CLONE = (
    ".git",
    ".venv",
    "outputs",
    "__pycache__",
    ".pytest_cache",
    ".hypothesis",
    ".mypy_cache",
    ".ruff_cache",
    "build",
    "dist",
    "*.egg-info",
)


def readme_commands(text: str) -> list[str]:
    """The shell commands of a Markdown text, in order (see the module docstring)."""
    commands = []
    fence = None  # the info string's language while inside a fenced block
    pending = ""
    for line in text.splitlines():
        if line.startswith("```"):
            fence = None if fence is not None else (re.match(r"```(\w*)", line).group(1) or "")
            pending = ""
            continue
        if fence is None:
            if line.lstrip().startswith("|"):
                commands += re.findall(r"\|\s*`(cablebot [^`]+)`\s*(?=\|)", line)
            continue
        if fence not in ("sh", "bash"):
            if line.startswith("$ "):
                commands.append(line[2:].strip())
            continue
        line = pending + (line.lstrip() if pending else line)
        if line.endswith("\\"):
            pending = line[:-1].rstrip() + " "
            continue
        pending = ""
        line = line[2:] if line.startswith("$ ") else line
        if line.strip() and not line.lstrip().startswith("#"):
            commands.append(line.strip())
    return commands


def test_commands_are_found_as_a_reader_sees_them():
    text = (
        "```sh\n# a comment\ncablebot a \\\n  --b 1\n\n$ cablebot c\n```\n```text\n$ cablebot d\nnot this\n```\n"
        "```yaml\nphi: 0\n```\n```bash\ncablebot e   # trailing\n```\n"
    )
    assert readme_commands(text) == ["cablebot a --b 1", "cablebot c", "cablebot d", "cablebot e   # trailing"]
    table = "| a | b |\n|---|---|\n| `solve` | `cablebot solve r.yaml -d 1` |\n| `x` | `tests/x.py` |\n"
    assert readme_commands(table + "```text\n| `cablebot no` |\n```\n") == ["cablebot solve r.yaml -d 1"]


#: page -> its commands, in order
COMMANDS = {page: readme_commands(page.read_text(encoding="utf-8")) for page in PAGES}


def _params():
    for page, commands in COMMANDS.items():
        name = page.relative_to(ROOT).as_posix()
        for i, command in enumerate(commands):
            marks = [pytest.mark.slow] if _slow(command) else []
            yield pytest.param(name, i, command, _slow(command), id=f"{name}:{i:02d}:{command[:60]}", marks=marks)


def _copy(target: Path, with_source: bool) -> Path:
    ignore = _NOT_IN_A_CLONE if with_source else (*_NOT_IN_A_CLONE, "cablebot")
    root_ignore = shutil.ignore_patterns(*ignore)

    def skip(directory, names):
        # "cablebot" is the source only at the top: docs/ or routings/ may hold a file of that name
        ignored = set(shutil.ignore_patterns(*_NOT_IN_A_CLONE)(directory, names))
        if Path(directory) == ROOT:
            ignored |= set(root_ignore(directory, names))
        return ignored

    shutil.copytree(ROOT, target, ignore=skip, symlinks=True)
    return target


@pytest.fixture(scope="module")
def clones(tmp_path_factory):
    """A copy per page for its fast commands, which may build on each other's files in the
    page's order, and the indices of the commands run in it. pytest-xdist may give a page's
    commands to different processes, so a command first runs the page's earlier fast ones that
    this copy has not run; a command already run so (for a later one) gets a copy of its own."""
    made: dict[str, tuple[Path, set[int]]] = {}

    def fresh() -> tuple[Path, set[int]]:
        copy = _copy(tmp_path_factory.mktemp("readme") / "cablebot", with_source=False)
        (copy / ".venv").symlink_to(sys.prefix, target_is_directory=True)
        return copy, set()

    def clone(page: str, index: int) -> Path:
        if page not in made or index in made[page][1]:
            made[page] = fresh()
        copy, done = made[page]
        for earlier in range(index):
            command = COMMANDS[ROOT / page][earlier]
            if earlier not in done and not _slow(command) and _runnable(command) is None:
                subprocess.run(["bash", "-c", command], cwd=copy, env=_environment(), capture_output=True, timeout=120)
            done.add(earlier)
        done.add(index)
        return copy

    return clone


def _slow(command: str) -> bool:
    return any(key in command for key in SLOW)


def _runnable(command: str) -> str | None:
    """Why ``command`` cannot run here (a program or extra it needs is missing), or None."""
    for key, (tool, present) in NEEDS.items():
        if re.search(re.escape(key) + r"\b", command) and not present():
            return f"needs {tool}, which is not installed"
    if os.environ.get("CI") and "-m pytest" in command:
        return ".ci/run runs the README's test command itself, on a fresh clone"
    return None


def _environment() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["_TYPER_FORCE_DISABLE_TERMINAL"] = "1"
    return env


def test_the_pages_have_commands_and_none_is_a_placeholder():
    assert len(COMMANDS[README]) >= 10
    for page in ("cli.md", "outputs.md", "inverse.md", "mechanics.md", "model.md", "routing-file.md", "speed.md"):
        assert COMMANDS[ROOT / "docs" / page], f"docs/{page} has no command to run"
    for command in (c for commands in COMMANDS.values() for c in commands):
        # a synopsis (ROUTING.yaml, [--opt]) belongs in a text block
        assert not re.search(r"\[-|\b[A-Z]{3,}\.(yaml|csv)\b", command), command


def test_the_readme_is_short_and_has_no_link_that_breaks_on_pypi():
    """A newcomer reads it in minutes (issue 25: at most 250 lines); it is also the package's
    description on PyPI, where a link relative to the repository (an image or a page) breaks, so
    it names other files as text paths."""
    text = README.read_text(encoding="utf-8")
    assert len(text.splitlines()) <= 250
    relative = re.findall(r"\]\((?!https?://|#)([^)]*)\)", text)
    assert not relative, f"relative links break on PyPI: {relative}"


def test_the_readme_table_has_an_example_of_every_command():
    from cablebot.cli import app

    rows = [line for line in README.read_text(encoding="utf-8").splitlines() if line.startswith("|")]
    shown = {command.split()[1] for row in rows for command in readme_commands(row)}
    assert shown == set(app.list_commands(None))


def test_a_failed_command_shows_the_failures_pytest_names_on_stdout():
    """The README's test command runs the suite, which names its failing tests on stdout; its
    stderr's tail is pip's warnings."""
    out = "..F.\n=== FAILURES ===\n" + "x" * 5000 + "\n=== short test summary info ===\n"
    out += "FAILED tests/test_x.py::test_y - assert 1 == 2\n=== 1 failed, 3 passed in 1.00s ===\n"
    result = subprocess.CompletedProcess([], 1, out, "WARNING: ignored\n" * 500)
    message = _failure("python -m pytest", result)
    assert "FAILED tests/test_x.py::test_y - assert 1 == 2\n=== 1 failed, 3 passed" in message
    assert "xxx" not in message and message.endswith("WARNING: ignored\n")
    other = _failure("cablebot info r.yaml", subprocess.CompletedProcess([], 2, "name: r\n", "error: r.yaml\n"))
    assert other == "cablebot info r.yaml\nexit 2\nname: r\n\nerror: r.yaml\n"


@pytest.mark.parametrize("page,index,command,slow", list(_params()))
def test_readme_command_runs_as_written(page, index, command, slow, clones, tmp_path):
    why = _runnable(command)
    if why is not None:
        pytest.skip(why)
    where = None if slow else clones(page, index)
    if where is None:
        where = _copy(tmp_path / "cablebot", with_source=True)
        if not command.startswith("python3 -m venv"):
            (where / ".venv").symlink_to(sys.prefix, target_is_directory=True)
    result = subprocess.run(
        ["bash", "-c", f"set -eo pipefail\n{command}"],
        cwd=where,
        env=_environment(),
        capture_output=True,
        text=True,
        timeout=1800 if slow else 120,
    )
    assert result.returncode == 0, _failure(command, result)


def _failure(command: str, result: subprocess.CompletedProcess) -> str:
    """What a failed command said: stderr's tail and, from stdout, pytest's summary of the failing
    tests (a nested test run reports its failures there, not on stderr), else stdout's tail."""
    out = result.stdout
    summary = out.rfind("short test summary info")
    shown = out[out.rfind("\n", 0, summary) + 1 :] if summary >= 0 else out
    return f"{command}\nexit {result.returncode}\n{shown[-3000:]}\n{result.stderr[-3000:]}"
