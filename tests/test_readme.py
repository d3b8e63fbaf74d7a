"""Every shell command in the README runs as written, from a copy of the repository.

A command is a line of a fenced ``sh``/``bash`` block (``\\`` continues it), or a line that
starts with ``$ `` in any fenced block. The commands run in order, in one temporary copy of the
repository without the ``cablebot/`` source, so that ``cablebot`` (on PATH) and ``.venv/bin/...``
are the installed package of the interpreter running the tests: an editable install in a
clone, or a built wheel (``pip install dist/*.whl pytest hypothesis``, then this file).

A command that needs a tool that may be absent (plotly for ``-o view.html``, ffmpeg for an
``.mp4``) is skipped, saying so, when the tool is not there.

The slow ones (a fresh virtual environment, a benchmark, a full design search) are marked
``slow`` and run with ``pytest -m slow tests/test_readme.py``; each runs in a fresh copy of
its own, with the source.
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

#: Commands that take more than a few seconds, by what they contain, and why.
SLOW = {
    "python3 -m venv": "makes a fresh virtual environment and installs cablebot (a minute or more)",
    "bench/": "a benchmark (seconds to minutes)",
    "cablebot design": "a full routing search (about 20 s)",
    "--animate": "draws an animation (10 s or more)",
    "-o docs/$r.$f": "draws the six paper figures at 300 dpi (about 20 s)",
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
    for block in re.finditer(r"^```(\w*)[^\n]*\n(.*?)^```", text, re.S | re.M):
        shell = block.group(1) in ("sh", "bash")
        pending = ""
        for line in block.group(2).splitlines():
            if not shell:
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


COMMANDS = readme_commands(README.read_text(encoding="utf-8"))


def _params():
    for i, command in enumerate(COMMANDS):
        reasons = [why for key, why in SLOW.items() if key in command]
        marks = [pytest.mark.slow] if reasons else []
        yield pytest.param(command, bool(reasons), id=f"{i:02d}:{command[:60]}", marks=marks)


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
def clone(tmp_path_factory):
    """One copy for the fast commands, which may build on each other's files, in README order."""
    copy = _copy(tmp_path_factory.mktemp("readme") / "cablebot", with_source=False)
    (copy / ".venv").symlink_to(sys.prefix, target_is_directory=True)
    return copy


def _environment() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    env["_TYPER_FORCE_DISABLE_TERMINAL"] = "1"
    return env


def test_the_readme_has_commands_and_none_is_a_placeholder():
    assert len(COMMANDS) >= 10
    for command in COMMANDS:  # a synopsis (ROUTING.yaml, [--opt]) belongs in a text block
        assert not re.search(r"\[-|\b[A-Z]{3,}\.(yaml|csv)\b", command), command


@pytest.mark.parametrize("command,slow", list(_params()))
def test_readme_command_runs_as_written(command, slow, clone, tmp_path):
    for key, (tool, present) in NEEDS.items():
        if re.search(re.escape(key) + r"\b", command) and not present():
            pytest.skip(f"needs {tool}, which is not installed")
    where = clone
    if slow:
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
    assert result.returncode == 0, f"{command}\nexit {result.returncode}\n{result.stderr[-3000:]}"
