"""docs/cli.md is every command's --help as docs/make_cli.py writes it, so a changed command or
option fails here until the page is written again."""

from __future__ import annotations

import difflib
import importlib.util
import re
from pathlib import Path

from cablebot.cli import app

ROOT = Path(__file__).parents[1]
PAGE = ROOT / "docs" / "cli.md"
REGENERATE = "run .venv/bin/python docs/make_cli.py and commit docs/cli.md"


def _generator():
    spec = importlib.util.spec_from_file_location("make_cli", ROOT / "docs" / "make_cli.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_docs_cli_md_is_current():
    expected = _generator().render()
    page = PAGE.read_text(encoding="utf-8")
    diff = "".join(
        difflib.unified_diff(page.splitlines(True), expected.splitlines(True), "docs/cli.md", "make_cli.py", n=1)
    )
    assert page == expected, f"docs/cli.md is out of date: {REGENERATE}\n{diff[:3000]}"


def test_every_command_and_option_is_in_the_reference():
    """Read against Click's own commands, not the generator: each command has its section, in
    which each of its options and arguments is listed with its help."""
    page = PAGE.read_text(encoding="utf-8")
    group = app
    sections = dict(re.findall(r"^## cablebot (\w+)\n(.*?)(?=^## |\Z)", page, re.M | re.S))
    names = group.list_commands(None)
    assert set(sections) == set(names) and len(names) >= 10
    for name, command in ((name, group.get_command(None, name)) for name in names):
        listed = dict(re.findall(r"^- `([^`]+)`:? ?(.*)$", sections[name].replace("\\", ""), re.M))
        for param in command.params:
            if param.param_type_name == "argument":
                (line,) = [text for item, text in listed.items() if item == (param.metavar or param.name.upper())]
            else:
                (line,) = [text for item, text in listed.items() if param.opts[-1] in item.replace(",", " ").split()]
            first_words = " ".join((param.help or "").replace("\\[", "[").split()[:4])
            assert line.startswith(first_words), (name, param.opts, first_words)


def test_a_changed_option_makes_the_page_stale(monkeypatch):
    """The check can fail: the same app with one option's help changed renders another page."""
    option = next(p for p in app.get_command(None, "solve").params if "--pull" in p.opts)
    monkeypatch.setattr(option, "help", "A new help text.")
    text = _generator().render()
    assert text != PAGE.read_text(encoding="utf-8")
    assert "- `-d, --pull MM|NAME=MM`: A new help text." in text


def test_the_page_does_not_depend_on_the_terminal(monkeypatch):
    generator = _generator()
    pages = set()
    for columns, terminal in (("40", "1"), ("250", "")):
        monkeypatch.setenv("COLUMNS", columns)
        monkeypatch.setenv("_TYPER_FORCE_DISABLE_TERMINAL", terminal)
        monkeypatch.setenv("FORCE_COLOR", "1")
        pages.add(generator.render())
    assert len(pages) == 1
