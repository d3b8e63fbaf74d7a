"""What every command shares: the Typer app, the common options and arguments, the one place
where cablebot's errors become a line on stderr and an exit code, and the progress bar.

Exit codes: 0 done; 1 the solver failed; 2 bad input (a file, an option); 3 a pull cannot be
reached; 130 interrupted.
"""

from __future__ import annotations

import functools
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from ..errors import CablebotError, InputError

err = Console(stderr=True, highlight=False, soft_wrap=True)
app = typer.Typer(
    help="Shape of a cable-driven continuum robot for any disk-and-hole cable routing.\n\n"
         "Example: cablebot solve routings/paper_mixed.yaml -d 15",
    no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

RoutingArg = Annotated[Path, typer.Argument(metavar="ROUTING.yaml", help="Routing file (robot and routing).",
                                            show_default=False)]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON document on stdout instead of a summary.")]


class Model(StrEnum):
    kinematic = "kinematic"
    mechanics = "mechanics"


class PlotModel(StrEnum):
    kinematic = "kinematic"
    mechanics = "mechanics"
    both = "both"


ModelOpt = Annotated[Model, typer.Option("--model", help="kinematic: the paper's model (MODEL.md); mechanics: "
                                                        "the elastic rod (MECHANICS.md).")]
ElementsOpt = Annotated[int, typer.Option("--elements", metavar="M", min=1,
                                          help="Mechanics model: elements per segment.")]


def clean_errors(command):
    """Turn cablebot's own errors (and Ctrl-C) into one line on stderr and an exit code."""
    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except CablebotError as e:
            err.print(f"[bold red]error:[/] {e}", markup=True, soft_wrap=True)
            raise typer.Exit(e.exit_code) from None
        except KeyboardInterrupt:
            err.print("interrupted: no file was left half-written")
            raise typer.Exit(130) from None
    return wrapper


def parse_pull(text: str) -> float:
    """A pull given on the command line, in mm."""
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{text!r} is not a number of mm", field="option -d/--pull") from None


def parse_pulls(values: list[str], cables) -> dict:
    """The -d options: ``MM`` for a file with one cable, else ``NAME=MM`` per pulled cable."""
    names = [c.name for c in cables]
    pulls: dict[str, float] = {}
    for text in values:
        if "=" in text:
            name, _, number = text.partition("=")
            name = name.strip()
            if name not in names:
                raise InputError(f"no cable named {name!r} (cables: {', '.join(names)})", field="option -d/--pull")
        elif len(names) == 1:
            name, number = names[0], text
        else:
            raise InputError(f"{text!r}: this file has cables {', '.join(names)}; give -d NAME=MM for each pulled "
                             "cable", field="option -d/--pull")
        if name in pulls:
            raise InputError(f"cable {name!r} is given twice", field="option -d/--pull")
        pulls[name] = parse_pull(number)
    return pulls


def solve_rod(spec, pulls: dict, elements: int, many: list | None = None):
    """The mechanics model at one pull, or at ascending ``many`` pulls (a list back)."""
    from ..mechanics import solve_rod, solve_rod_pulls

    if len(spec.cables) > 1:
        raise InputError("the mechanics model takes one cable (this file has several)", field="option --model")
    if many is not None:
        return solve_rod_pulls(spec.robot, spec.routing, many, elements)
    return solve_rod(spec.robot, spec.routing, next(iter(pulls.values())), elements)


def load(path: Path):
    from ..routing_file import load_routing_file
    return load_routing_file(path)


PullOpt = Annotated[list[str], typer.Option(
    "-d", "--pull", metavar="MM|NAME=MM", show_default=False,
    help="Cable pull in mm (>= 0). With several cables, NAME=MM for each pulled cable (repeat -d); "
         "cables not given are free.")]



TipOpt = Annotated[tuple[float, float, float] | None, typer.Option(
    "--tip", metavar="X Y Z", help="Target tip point, mm.", show_default=False)]



class progress:
    """A Rich progress bar on stderr, only when stderr is a terminal; yields ``advance(done, total)``."""

    def __init__(self, what: str, total: int) -> None:
        self.what, self.total, self.bar = what, total, None

    def __enter__(self):
        if not err.is_terminal:
            return None
        from rich.progress import Progress
        self.bar = Progress(console=err, transient=True, redirect_stdout=False, redirect_stderr=False)
        self.bar.start()
        task = self.bar.add_task(self.what, total=self.total)
        return lambda done, total: self.bar.update(task, completed=done)

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.stop()

