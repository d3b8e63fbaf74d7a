"""What every command shares: the Typer app, the common options and arguments, the one place
where cablebot's errors become a line on stderr and an exit code, and the progress bar.

Exit codes: 0 done; 1 the solver failed; 2 bad input (a file, an option); 3 a pull cannot be
reached; 130 interrupted.
"""

from __future__ import annotations

import functools
import re
import sys
from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.markup import escape
from typer.core import TyperGroup, TyperOption

from ..errors import CablebotError, InputError

try:  # Typer 0.2x ships its own copy of Click
    from typer import _click as click
except ImportError:  # pragma: no cover - older Typer uses Click itself
    import click  # type: ignore[no-redef, import-not-found, unused-ignore]

err = Console(stderr=True, highlight=False, soft_wrap=True)


def print_error(message: str) -> None:
    """One ``error: ...`` line on stderr, shown even with --quiet."""
    quiet, err.quiet = err.quiet, False
    err.print(f"[bold red]error:[/] {escape(message)}", markup=True, soft_wrap=True)
    err.quiet = quiet


def _reflow(text: str | None) -> str | None:
    """Help text from a docstring: each paragraph one line, so that it wraps to the terminal."""
    if not text:
        return text
    paragraphs = re.split(r"\n\s*\n", text.strip())
    return "\n\n".join(p if p.startswith("\b") else " ".join(line.strip() for line in p.splitlines())
                       for p in paragraphs)


def _set_quiet(ctx, param, value: bool) -> None:
    if value:
        err.quiet = True


class _Group(TyperGroup):
    """The app: every command gets -q/--quiet and help that wraps; a usage error (a missing or
    unknown option, a bad choice, a wrong type) is one ``error:`` line with exit code 2, as
    every other error, not Click's usage block."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.help = _reflow(self.help)
        for command in self.commands.values():
            command.help = _reflow(command.help)
            command.params.append(TyperOption(
                param_decls=["-q", "--quiet"], is_flag=True, expose_value=False, is_eager=True,
                callback=_set_quiet, help="No summary on stderr; errors are still shown."))

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        err.quiet = False
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode, **extra)
        try:
            code = super().main(args, prog_name, complete_var, False, **extra)
        except click.exceptions.NoArgsIsHelpError as e:  # the help is shown: nothing is wrong to say
            if e.message.strip():
                click.echo(e.message, err=True)
            code = e.exit_code
        except click.exceptions.Abort:
            code = 1
        except click.exceptions.ClickException as e:
            print_error(_usage_line(e))
            code = e.exit_code
        sys.exit(code if isinstance(code, int) else 0)


def _usage_line(e: click.exceptions.ClickException) -> str:
    """Click's message for a usage error, as cablebot says it: ``option -d/--pull: missing``."""
    param = getattr(e, "param", None)
    if isinstance(e, click.exceptions.BadParameter) and param is not None:
        kind = "option" if param.param_type_name == "option" else "argument"
        names = "/".join(param.opts + param.secondary_opts) if kind == "option" else param.human_readable_name
        text = f"{kind} {names}: " + ("missing" if isinstance(e, click.exceptions.MissingParameter) else e.message)
    else:
        text = e.format_message()
        text = text[:1].lower() + text[1:]
    ctx = getattr(e, "ctx", None)
    return text.rstrip(".") + (f" (see {ctx.command_path} --help)" if ctx is not None else "")


app = typer.Typer(
    help="Shape of a cable-driven continuum robot for any disk-and-hole cable routing.\n\n"
         "Example: cablebot solve routings/paper_mixed.yaml -d 15",
    cls=_Group, no_args_is_help=True, pretty_exceptions_enable=False,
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


ModelOpt = Annotated[Model, typer.Option("--model", help="kinematic: the paper's model (docs/model.md); mechanics: "
                                                        "the elastic rod (docs/mechanics.md).")]
ElementsOpt = Annotated[int, typer.Option("--elements", metavar="M", min=1,
                                          help="Mechanics model: elements per segment.")]


def clean_errors(command):
    """Turn cablebot's own errors (and Ctrl-C) into one line on stderr and an exit code."""
    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except CablebotError as e:
            print_error(str(e))
            raise typer.Exit(e.exit_code) from None
        except KeyboardInterrupt:
            print_error("interrupted: no file was left half-written")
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
        if not err.is_terminal or err.quiet:
            return None
        from rich.progress import Progress
        self.bar = Progress(console=err, transient=True, redirect_stdout=False, redirect_stderr=False)
        self.bar.start()
        task = self.bar.add_task(self.what, total=self.total)
        return lambda done, total: self.bar.update(task, completed=done)

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.stop()

