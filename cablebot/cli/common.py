"""What every command shares: the app (a Click group), the common options and arguments, the one place
where cablebot's errors become a line on stderr and an exit code, and the progress bar.

Exit codes: 0 done; 1 the solver failed; 2 bad input (a file, an option); 3 a pull cannot be
reached; 130 interrupted (Ctrl-C, SIGINT); 143 terminated (SIGTERM). An interrupted or
terminated run leaves no file behind, and a folder keeps its complete old set.

No Python warning reaches the user: while a command runs, numpy's floating-point errors
(overflow, division by zero, invalid operations) and RuntimeWarnings raise, and the error
handler turns them into one line naming what overflowed; the inputs are checked first so
that this is a last line of defence, not the usual message.
"""

from __future__ import annotations

import contextvars
import functools
import re
import sys
import warnings
from collections.abc import Sequence
from enum import StrEnum
from pathlib import Path

import click

from .. import __version__, stops
from ..errors import CablebotError, InputError, SolverError
from ..rod import DEFAULT_ELEMENTS
from .group import CablebotGroup, err, print_error, quiet_option


def _show_version(ctx: click.Context, param: click.Parameter, value: bool) -> None:
    if value:
        click.echo(f"cablebot {__version__}")
        ctx.exit()


#: The app; the cli modules register their commands on it (``@app.command()``). Every option
#: shows its default; help wraps to the terminal's width, however wide.
app = CablebotGroup(
    name="cablebot",
    help="Shape of a cable-driven continuum robot for any disk-and-hole cable routing.\n\n"
    "Example: cablebot solve routings/paper_mixed.yaml -d 15",
    no_args_is_help=True,
    context_settings={"help_option_names": ["-h", "--help"], "show_default": True, "max_content_width": 10_000},
    params=[
        click.Option(
            ["--version"],
            is_flag=True,
            is_eager=True,
            expose_value=False,
            callback=_show_version,
            help="Show the version and exit.",
        ),
        quiet_option(),
    ],
)

#: A number as a person types it: ASCII digits, one optional point and exponent. Python's
#: float() would also take '1_0', full-width digits, 'nan' and 'infinity'.
_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", re.ASCII)


def number(text: str, field: str, what: str = "a number") -> float:
    """A finite number from an option's text.

    Parameters
    ----------
    text : str
    field : str
        The option, for the error.
    what : str, optional
        What the number is, for the error.

    Returns
    -------
    float

    Raises
    ------
    InputError
        Not a plain decimal number, or not finite.
    """
    text = text.strip() if isinstance(text, str) else text
    if not isinstance(text, str):
        value = float(text)
    elif _NUMBER.fullmatch(text):
        value = float(text)
    else:
        shown = text if len(text) <= 40 else text[:40] + "..."
        raise InputError(f"{shown!r} is not {what} (digits, one '.', an exponent such as 1e-3)", field=field)
    if not (value == value and abs(value) != float("inf")):
        raise InputError(f"{text} is not a finite number", field=field)
    return value


class Number(click.ParamType):
    """A numeric option's type: a strict ASCII number (no '1_0', no full-width digits, no nan),
    a whole one for a count (which may be written 1e6), at least ``minimum`` if given."""

    def __init__(self, kind: type = float, minimum: float | None = None, maximum: float | None = None) -> None:
        self.kind, self.minimum, self.maximum = kind, minimum, maximum
        self.name = "integer" if kind is int else "float"

    def convert(self, value, param, ctx):
        """The number ``value`` gives (a default passes as it is).

        Parameters
        ----------
        value : str or number
        param, ctx
            As Click's.

        Returns
        -------
        int or float
        """
        if isinstance(value, int | float) and not isinstance(value, bool):
            return value
        try:
            number_ = number(value, "")
        except InputError as e:
            self.fail(e.message, param, ctx)
        if self.kind is int:
            if not number_.is_integer():
                self.fail(f"{value} is not a whole number", param, ctx)
            number_ = int(number_)
        low = self.minimum is None or number_ >= self.minimum
        high = self.maximum is None or number_ <= self.maximum
        if not (low and high):
            if self.maximum is None:
                bounds = f"x>={self.minimum:g}"
            else:
                bounds = ("x" if self.minimum is None else f"{self.minimum:g}<=x") + f"<={self.maximum:g}"
            self.fail(f"{value} is not in the range {bounds}", param, ctx)
        return number_


#: Types of numeric options.
strict_float = Number(float)
strict_int = Number(int)
positive_int = Number(int, 1)


routing_argument = click.argument(
    "routing_file", metavar="ROUTING.yaml", type=click.Path(path_type=Path), help="Routing file (robot and routing)."
)
json_option = click.option(
    "--json", "json_", is_flag=True, help="Print one JSON document on stdout instead of a summary."
)


class Model(StrEnum):
    kinematic = "kinematic"
    mechanics = "mechanics"


class PlotModel(StrEnum):
    kinematic = "kinematic"
    mechanics = "mechanics"
    both = "both"


model_option = click.option(
    "--model",
    type=click.Choice(Model),
    default=Model.kinematic,
    help="kinematic: the paper's model (docs/model.md); mechanics: the elastic rod (docs/mechanics.md).",
)

elements_option = click.option(
    "--elements",
    metavar="M",
    type=positive_int,
    default=DEFAULT_ELEMENTS,
    help="Mechanics model: elements per segment.",
)


#: The running command's name and options, for run.json (set by ``clean_errors``).
current_run: contextvars.ContextVar[dict | None] = contextvars.ContextVar("current_run", default=None)


def stdout_option(ctx: click.Context, param: click.Parameter, value: str | None) -> str | None:
    """-o's callback: /dev/stdout, /dev/fd/1 and /proc/self/fd/1 are ``-`` (``output.stdout_option``).

    Parameters
    ----------
    ctx, param
        Click's.
    value : str or None

    Returns
    -------
    str or None
    """
    from ..output import stdout_option as as_dash

    return as_dash(value)


#: What makes a command's run smaller, for its out-of-memory message (default: fewer pulls or elements).
_SMALLER = {
    "plot": "give a lower --dpi or a smaller --size",
    "sweep": "try fewer pulls, elements or --frames, or a lower --dpi",
    "compare": "try fewer measured points or elements, or a lower --dpi",
    "contrast": "try fewer measured points or elements, or a lower --dpi",
    "design": "try fewer --candidates",
    "tolerance": "try fewer --samples (every sample's shape is kept for the bands)",
    "workspace": "try fewer --samples",
}


def _fail(message: str, code: int):
    print_error(message)
    raise SystemExit(code) from None


#: The options that give the library's parameters: a library error names its parameter
#: (``field="friction"``), the command line the option that gave it.
OPTIONS = {
    "friction": "--friction",
    "tension": "-t/--tension",
    "elements": "--elements",
    "start": "--start",
    "stop": "--stop",
    "step": "--step",
    "num": "--num",
    "phis_deg": "--phi",
    "max_phi_deg": "--max-phi",
    "names": "--cables",
    "tip_mm": "--tip",
    "normal": "--normal",
    "weight_mm": "--weight",
    "path": "-o",
    "animation": "--animate",
    "frames": "--frames",
    "size": "--size",
    "dpi": "--dpi",
    "view": "--view",
    "panels": "--panels",
    "height": "--height",
    "fit": "--fit",
    "max_iterations": "--max-iterations",
    "held_pulls": "-d/--pull",
    "held_tensions": "-t/--tension",
    "holdout": "--holdout",
    "register": "--register",
    "model": "--model",
    "scheduler": "--scheduler",
    "calibration": "--from-calibration",
    "max_pull": "--max-pull",
}


def _as_options(message: str, mentions: tuple[str, ...]) -> str:
    for name in mentions:
        if name in OPTIONS:
            message = re.sub(rf"\b{re.escape(name)}\b", OPTIONS[name], message)
    return message


def for_command_line(error: CablebotError) -> CablebotError:
    """``error`` as the command line says it: a parameter given by an option named as that option.

    The parameters a message mentions are always named as options; the field of an error from
    a file (it has a source) is the file's and is kept.

    Parameters
    ----------
    error : CablebotError
        An error of the library.

    Returns
    -------
    CablebotError
        ``error`` itself, or a copy naming the options (OPTIONS) of the parameters it names.
    """
    if isinstance(error, SolverError) and error.mentions:
        return SolverError(_as_options(error.message, error.mentions), mentions=error.mentions)
    if not isinstance(error, InputError):
        return error
    message = _as_options(error.message, error.mentions)
    field = error.field
    if error.source is None and field in OPTIONS:
        field = f"option {OPTIONS[field]}"
    if (field, message) == (error.field, error.message):
        return error
    return type(error)(message, source=error.source, line=error.line, field=field, mentions=error.mentions)


def _recorded(command, options: dict) -> dict:
    """The options as run.json records them: in the command's order of parameters (Click passes
    them in the order they were typed), and a repeatable option not given as None (Click gives ())."""
    import inspect

    order = [name for name in inspect.signature(command).parameters if name in options]
    order += [name for name in options if name not in order]
    return {name: None if options[name] == () else options[name] for name in order}


def clean_errors(command):
    """Wrap a command: SIGTERM handled like Ctrl-C, numeric warnings raised, errors made one line.

    cablebot's own errors, floating-point failures, memory errors and interrupts become one line
    on stderr and an exit code.

    Parameters
    ----------
    command : callable

    Returns
    -------
    callable
        The wrapped command (same name and signature).
    """

    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        import numpy as np

        current_run.set({"command": command.__name__.rstrip("_"), "options": _recorded(command, kwargs)})
        try:
            with (
                stops.handled(),
                np.errstate(over="raise", divide="raise", invalid="raise", under="ignore"),
                warnings.catch_warnings(),
            ):
                warnings.simplefilter("error", RuntimeWarning)
                return command(*args, **kwargs)
        except CablebotError as e:
            _fail(str(for_command_line(e)), e.exit_code)
        except (FloatingPointError, RuntimeWarning) as e:
            _fail(
                f"a computation left the range of floating-point numbers ({e}); the inputs are too large or "
                "too small for this command",
                1,
            )
        except MemoryError:
            _fail(
                "out of memory: this input needs more memory than the machine has; "
                + _SMALLER.get(command.__name__.rstrip("_"), "try fewer pulls or elements"),
                1,
            )
        except KeyboardInterrupt as e:  # Ctrl-C, or SIGTERM (stops.Terminated)
            _fail(*stops.interruption(e))

    return wrapper


def parse_pull(text: str) -> float:
    """A pull given on the command line.

    Parameters
    ----------
    text : str

    Returns
    -------
    float
        mm.

    Raises
    ------
    InputError
        Not a finite number (field ``option -d/--pull``).
    """
    return number(text, "option -d/--pull", "a number of mm")


def parse_named(values, cables, option: str, unit: str) -> dict[str, str]:
    """Options that give a value per cable (-d, -t): ``VALUE`` for one cable, else ``NAME=VALUE`` each.

    Parameters
    ----------
    values : list of str or None
    cables : sequence of cables.Cable
    option : str
        The option, ``-d/--pull`` or ``-t/--tension``.
    unit : str
        Shown in the error (``MM``, ``N``).

    Returns
    -------
    dict of str to str
        The value's text for each cable given.

    Raises
    ------
    InputError
        An unknown cable, a cable given twice, or a bare value for several cables.
    """
    names = [c.name for c in cables]
    flag, field = option.split("/")[0], f"option {option}"
    given: dict[str, str] = {}
    for text in values or []:
        if "=" in text:
            name, _, value = text.partition("=")
            name = name.strip()
            if name not in names:
                raise InputError(f"no cable named {name!r} (cables: {', '.join(names)})", field=field)
        elif len(names) == 1:
            name, value = names[0], text
        else:
            raise InputError(
                f"{text!r}: this file has cables {', '.join(names)}; give {flag} NAME={unit} for each pulled cable",
                field=field,
            )
        if name in given:
            raise InputError(f"cable {name!r} is given twice", field=field)
        given[name] = value
    return given


def parse_pulls(values: Sequence[str], cables) -> dict:
    """The -d options: ``MM`` for a file with one cable, else ``NAME=MM`` per pulled cable.

    Parameters
    ----------
    values : sequence of str
    cables : sequence of cables.Cable

    Returns
    -------
    dict of str to float
        mm.

    Raises
    ------
    InputError
        As ``parse_named``, or a value that is not a number.
    """
    return {name: parse_pull(text) for name, text in parse_named(values, cables, "-d/--pull", "MM").items()}


def load(path: Path):
    """Read a routing file.

    Parameters
    ----------
    path : pathlib.Path

    Returns
    -------
    api.Spec

    Raises
    ------
    InputError
        See ``routing_file.load_routing_file``.
    """
    from ..files.routing_file import load_routing_file

    return load_routing_file(path)


pull_option = click.option(
    "-d",
    "--pull",
    metavar="MM|NAME=MM",
    multiple=True,
    help="Cable pull in mm (>= 0). With several cables, NAME=MM for each pulled cable (repeat -d); "
    "cables not given are free.",
)
tip_option = click.option("--tip", metavar="X Y Z", nargs=3, type=strict_float, help="Target tip point, mm.")


class progress:
    """A Rich progress bar on stderr, only when stderr is a terminal; yields ``advance(done, total)``."""

    def __init__(self, what: str, total: int) -> None:
        self.what, self.total, self.bar = what, total, None

    def __enter__(self):
        if not err.is_terminal or err.quiet:
            return None
        from rich.progress import Progress

        self.bar = Progress(console=err.console, transient=True, redirect_stdout=False, redirect_stderr=False)
        self.bar.start()
        self.task = self.bar.add_task(self.what, total=self.total)
        return lambda done, total: self.bar.update(self.task, completed=done, total=total)

    def note(self, text: str) -> None:
        """Say ``text`` after the bar's name (nothing without a bar).

        Parameters
        ----------
        text : str
        """
        if self.bar is not None:
            self.bar.update(self.task, description=f"{self.what}: {text}")

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.stop()


def run_json(inputs: dict) -> str:
    """run.json of an output folder: what made it, so that a result can be traced and redone.

    Parameters
    ----------
    inputs : dict of str to path or None
        The input files by role.

    Returns
    -------
    str
        JSON: version, command line, every input file with its SHA-256, the model and the options.
    """
    import hashlib

    from ..output import document, json_text

    run = current_run.get() or {}
    files = {}
    for role, path in inputs.items():
        if path is not None:
            files[role] = {"path": str(path), "sha256": hashlib.sha256(Path(path).read_bytes()).hexdigest()}
    options = {k: (str(v) if isinstance(v, Path | StrEnum) else v) for k, v in run.get("options", {}).items()}
    return json_text(
        document(
            {
                "command": run.get("command"),
                "argv": ["cablebot", *sys.argv[1:]],
                "inputs": files,
                "model": str(options.get("model", "kinematic")),
                "options": options,
            }
        )
    )


def pick_cable(spec, name: str | None):
    """The cable a one-cable command (compare) works on: the only one, or the one ``--cable`` names.

    Parameters
    ----------
    spec : api.Spec
    name : str or None

    Returns
    -------
    cables.Cable

    Raises
    ------
    InputError
        Several cables and no name (never a silent first cable), or an unknown name.
    """
    names = [c.name for c in spec.cables]
    if name is None:
        if len(names) > 1:
            raise InputError(
                f"this file has cables {', '.join(names)}: name the one the measurement pulled with --cable",
                field="option --cable",
            )
        return spec.cables[0]
    for c in spec.cables:
        if c.name == name:
            return c
    raise InputError(f"no cable named {name!r} (cables: {', '.join(names)})", field="option --cable")


workers_option = click.option(
    "--workers",
    metavar="N",
    type=positive_int,
    default=1,
    help="Local processes to solve on (the numbers are the same for any N).",
)
scheduler_option = click.option(
    "--scheduler",
    metavar="ADDRESS",
    help="Solve on a Dask cluster (tcp://host:8786; needs the extra cablebot[cluster]); the same numbers.",
)
#: numpy's SeedSequence takes no negative seed.
seed_option = click.option("--seed", metavar="S", type=Number(int, 0), default=0, help="Seed of the random samples.")


def samples_option(help: str, default: int):
    """The ``--samples N`` option of a command of many solves (N > 0), with that command's help.

    Parameters
    ----------
    help : str
        What N counts.
    default : int

    Returns
    -------
    callable
        The option's decorator.
    """
    return click.option("--samples", metavar="N", type=positive_int, default=default, help=help)


def folder_option(files: tuple[str, ...], command: str):
    """The ``-o/--output DIR`` option of a command that writes ``files`` into a folder, by default
    ``outputs/<stem>_<command>/``.

    Parameters
    ----------
    files : tuple of str
        The files the help names, in order.
    command : str

    Returns
    -------
    callable
        The option's decorator (the command gets a Path, or None).
    """
    listed = ", ".join(files[:-1]) + " and " + files[-1] if len(files) > 1 else files[0]
    return click.option(
        "-o",
        "--output",
        metavar="DIR",
        type=click.Path(path_type=Path),
        help=f"Folder for {listed}. Default outputs/<stem>_{command}/.",
    )


def check_scheduler(scheduler: str | None, workers: int) -> None:
    """--scheduler needs the extra cablebot[cluster] and takes no --workers (the cluster has its own).

    Parameters
    ----------
    scheduler : str or None
    workers : int

    Raises
    ------
    InputError
        Said before any work.
    """
    if scheduler is None:
        return
    from ..parallel import CLUSTER_EXTRA, cluster_missing

    if cluster_missing():
        raise InputError(
            f"--scheduler needs Dask's distributed scheduler, which is not installed: pip install '{CLUSTER_EXTRA}'",
            field="option --scheduler",
        )
    if workers != 1:
        raise InputError(
            "--workers is for a local pool; a cluster given by --scheduler has its own workers: give one of them",
            field="option --workers",
        )
