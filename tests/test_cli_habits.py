"""Habits every command shares: one-line usage errors, --quiet, help that wraps, shell completion."""

from __future__ import annotations

import inspect
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from cablebot.cli import app

ROOT = Path(__file__).parents[1]
MIXED = str(ROOT / "routings" / "paper_mixed.yaml")
runner = CliRunner(env={"COLUMNS": "300"})
GROUP = app
COMMANDS = {name: GROUP.get_command(None, name) for name in GROUP.list_commands(None)}  # name -> click command


@pytest.mark.parametrize(
    "args,line",
    [
        (["solve", MIXED], "error: option -d/--pull: missing (see cablebot solve --help)"),
        (
            ["solve", MIXED, "-d", "3", "--model", "x"],
            "error: option --model: 'x' is not one of 'kinematic', 'mechanics' (see cablebot solve --help)",
        ),
        (
            ["solve", MIXED, "-d", "3", "--elements", "0"],
            "error: option --elements: 0 is not in the range x>=1 (see cablebot solve --help)",
        ),
        (
            ["sweep", MIXED, "--start", "0", "--stop", "x"],
            "error: option --stop: 'x' is not a number (digits, one '.', an exponent such as 1e-3) "
            "(see cablebot sweep --help)",
        ),
        (["solve", MIXED, "-d", "3", "--bogus"], "error: no such option: --bogus (see cablebot solve --help)"),
        (["solve"], "error: argument ROUTING.yaml: missing (see cablebot solve --help)"),
        (["bogus"], "error: no such command 'bogus' (see cablebot --help)"),
        (["reach", MIXED, "--tip", "1", "2"], "error: option '--tip' requires 3 arguments"),
        (
            ["workspace", MIXED, "--cables", "cable", "--seed", "-3"],
            "error: option --seed: -3 is not in the range x>=0 (see cablebot workspace --help)",
        ),
        (
            ["init", "x", "--robot", "nope"],
            "error: option --robot: 'nope' is not one of 'paper', 'two_section' (see cablebot init --help)",
        ),
    ],
)
def test_usage_errors_are_one_line_with_exit_code_2(args, line, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, args, prog_name="cablebot")
    assert r.exit_code == 2
    assert r.stderr.splitlines() == [line] and r.stdout == ""
    assert not list(tmp_path.iterdir())


def test_every_command_is_quiet_on_request(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name, command in COMMANDS.items():
        assert any("--quiet" in p.opts for p in command.params), name
    for args in (
        ["solve", MIXED, "-d", "10"],
        ["sweep", MIXED, "--start", "0", "--stop", "2", "--step", "1"],
        ["init", "mine"],
        ["reach", MIXED, "--tip", "30", "70", "150"],
    ):
        loud = runner.invoke(app, args, prog_name="cablebot")
        assert loud.exit_code == 0 and loud.stderr, args  # the summary is there without -q
        for file in tmp_path.iterdir():
            if file.is_file():
                file.unlink()
        quiet = runner.invoke(app, [*args, "-q"], prog_name="cablebot")
        assert quiet.exit_code == 0 and quiet.stderr == "" and quiet.stdout == loud.stdout, args
    # -q before the command is the same
    before = runner.invoke(app, ["-q", "solve", MIXED, "-d", "10", "-o", "q.csv"], prog_name="cablebot")
    assert before.exit_code == 0 and before.stderr == "" and (tmp_path / "q.csv").exists()
    # data on stdout is not a summary: -q keeps it
    r = runner.invoke(app, ["solve", MIXED, "-d", "10", "--json", "--quiet"], prog_name="cablebot")
    assert r.exit_code == 0 and '"tip_mm"' in r.stdout and r.stderr == ""


def test_errors_still_show_when_quiet(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["solve", MIXED, "-d", "300", "-q"], prog_name="cablebot")
    assert r.exit_code == 3 and r.stderr.startswith("error: a pull of 300 mm cannot be reached")
    r = runner.invoke(app, ["solve", "missing.yaml", "-d", "1", "-q"], prog_name="cablebot")
    assert r.exit_code == 2 and r.stderr.startswith("error: missing.yaml")
    r = runner.invoke(app, ["solve", MIXED, "-q"], prog_name="cablebot")
    assert r.exit_code == 2 and r.stderr.startswith("error: option -d/--pull: missing")
    # and the next command is not quiet: the flag lasts one invocation
    r = runner.invoke(app, ["solve", MIXED, "-d", "1"], prog_name="cablebot")
    assert "tip" in r.stderr


def test_commands_are_listed_in_the_order_they_are_registered():
    """--help lists the commands as the modules register them (solve first), not sorted."""
    r = runner.invoke(app, ["--help"], prog_name="cablebot")
    listed = [line.split()[0] for line in r.stdout.split("Commands:")[1].splitlines() if line.strip()]
    assert listed == list(COMMANDS) == GROUP.list_commands(None) and listed[:2] == ["solve", "info"]
    assert len(listed) >= 10 and GROUP.get_command(None, "bogus") is None


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_help_wraps_each_paragraph_as_a_whole(name):
    """No line break of the docstring survives in --help: on a wide terminal each paragraph is
    one line, and it ends with an example."""
    r = runner.invoke(app, [name, "--help"], prog_name="cablebot", terminal_width=300)
    assert r.exit_code == 0
    lines = [line.strip() for line in r.stdout.splitlines()]
    doc = inspect.getdoc(COMMANDS[name].callback) or ""
    paragraphs = [" ".join(p.split()) for p in re.split(r"\n\s*\n", doc)]
    assert len(paragraphs) >= 2 and paragraphs[-1].startswith("Example: cablebot ")
    for paragraph in paragraphs:
        assert paragraph in lines, paragraph


def test_shell_completion_is_on():
    """Click's completion, as docs/cli.md says to turn it on: commands, options and choices."""

    def complete(words: str, index: int) -> list[str]:
        env = {"_CABLEBOT_COMPLETE": "bash_complete", "COMP_WORDS": words, "COMP_CWORD": str(index)}
        r = runner.invoke(app, [], prog_name="cablebot", env=env)
        assert r.exit_code == 0
        return [line.split(",", 1)[1] for line in r.stdout.splitlines()]

    assert complete("cablebot so", 1) == ["solve"]
    assert complete("cablebot solve --model ", 3) == ["kinematic", "mechanics"]
    assert "--jacobian" in complete("cablebot solve --ja", 2)
    r = runner.invoke(app, [], prog_name="cablebot", env={"_CABLEBOT_COMPLETE": "bash_source"})
    assert r.exit_code == 0 and "_CABLEBOT_COMPLETE=bash_complete" in r.stdout


@pytest.mark.parametrize("name", sorted(COMMANDS))
def test_square_brackets_in_help_are_shown(name):
    """Rich reads [word] as markup and drops it ("the extra cablebot[html]" would read "the
    extra cablebot"): every bracketed text of the docstring and of each option's help is in
    --help as written (escaped \\[ in the source)."""
    command = COMMANDS[name]
    r = runner.invoke(app, [name, "--help"], prog_name="cablebot")
    assert r.exit_code == 0
    shown = " ".join(r.stdout.split())
    texts = [command.help or ""] + [getattr(p, "help", None) or "" for p in command.params]
    for text in texts:
        for bracket in re.findall(r"\S*\[[^\]]*\]\S*", text.replace("\\[", "[")):
            assert bracket in shown, bracket


def test_no_arguments_show_the_help_on_stdout():
    """``cablebot`` alone shows the help on stdout (as --help does, and as it did under Typer) with
    exit code 2, and nothing on stderr: ``cablebot | less`` shows it."""
    r = runner.invoke(app, [], prog_name="cablebot")
    assert r.exit_code == 2
    assert r.stdout.startswith("Usage: cablebot") and "solve" in r.stdout and r.stderr == ""
