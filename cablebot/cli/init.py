"""The init command: a commented routing file to start from."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path

import click

from ..errors import InputError
from .common import app, clean_errors, err, stdout_option


class StarterRobot(StrEnum):
    paper = "paper"
    two_section = "two_section"


@app.command()
@click.argument("name", metavar="NAME", help="The routing's name; the file is NAME.yaml.")
@click.option(
    "--robot",
    type=click.Choice(StarterRobot),
    default=StarterRobot.paper,
    help="paper: the paper's prototype with its mixed routing; two_section: a two-section robot (six "
    "cables, three ending at disk 5, a tip load) for the rod model.",
)
@click.option(
    "-o",
    "--output",
    metavar="PATH",
    callback=stdout_option,
    help="File to write; '-' writes it to stdout. Default NAME.yaml.",
)
@clean_errors
def init(
    name: str,
    robot: StarterRobot,
    output: str | None,
) -> None:
    """Write a commented routing file to start from; an existing file is never overwritten.

    Example: cablebot init mine && cablebot solve mine.yaml -d 10
    """
    from ..examples import STARTERS, starter_name, starter_text
    from ..output import file_target, write_text

    try:
        name = starter_name(name)
    except InputError as e:  # the argument NAME, and where a path goes instead
        raise InputError(f"{e.message} (write elsewhere with -o)", field="NAME") from None
    target = output or f"{name}.yaml"
    if file_target(target) is not None and Path(target).exists():  # (file_target: not a folder, a name that can be)
        raise InputError("exists: not overwritten (remove it, or give another NAME or -o PATH)", source=target)
    write_text(target, starter_text(name, robot.value, None if target == "-" else Path(target).name))
    if target != "-":
        err.print(f"wrote {target}: solve it with  cablebot solve {target} {STARTERS[robot.value][1]}")
