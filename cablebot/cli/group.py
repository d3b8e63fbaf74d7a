"""The app's command group: the habits every command shares without writing them.

The commands are registered on ``commands`` (``@commands.command()``), not on the app: the group
makes a command's Click command when it is asked for it (Click's lazy-loading group), so a run
pays Typer's set-up of the options (from Typer 0.27 on, a pydantic validator for each) for the
command it runs only; ``--help`` and shell completion ask for all of them.

Every command gets -q/--quiet (no summary on stderr; errors and warnings are still shown) and help whose
paragraphs wrap to the terminal (a docstring's line breaks are not kept); a usage error (a
missing or unknown option, a bad choice, a wrong type) is one ``error:`` line with exit code
2, like every other error, not Click's usage block.
"""

from __future__ import annotations

import re
import sys
from contextlib import contextmanager
from contextvars import ContextVar
from typing import Any

import typer
from typer.core import TyperGroup
from typer.main import get_command, get_command_name

from ..errors import CablebotError


class _Stderr:
    """The diagnostics console: Rich's on stderr, made on first need (a run with nothing to say
    on stderr does not import Rich).

    Text is printed literally: a file name, a routing's name, a cable's name or a quoted line
    of a file may hold ``[bold]`` or ``:x:``, which Rich would take for markup or an emoji code,
    so the console has both off unless a call asks for markup (for its own styling, with the
    user's parts escaped: ``print_error``, ``warn``)."""

    def __init__(self) -> None:
        self._console = None
        self._quiet = False

    @property
    def console(self):
        """Rich's Console on stderr, literal by default (no markup, no emoji codes)."""
        if self._console is None:
            from rich.console import Console

            self._console = Console(stderr=True, highlight=False, soft_wrap=True, markup=False, emoji=False)
            self._console.quiet = self._quiet
        return self._console

    @property
    def quiet(self) -> bool:
        return self._quiet

    @quiet.setter
    def quiet(self, value: bool) -> None:
        self._quiet = value
        if self._console is not None:
            self._console.quiet = value

    @property
    def is_terminal(self) -> bool:
        return self.console.is_terminal

    def print(self, *objects, markup: bool = False, **options) -> None:
        """Print on stderr, unless --quiet: strings literally, or as Rich markup with ``markup=True``.

        Parameters
        ----------
        *objects : str or Rich renderables
        markup : bool, optional
            The strings are Rich markup (their user parts escaped with ``escape``).
        **options
            As Rich's ``Console.print``.
        """
        if not self._quiet:
            self.console.print(*objects, markup=markup, emoji=False, **options)

    def always(self, styled: str) -> None:
        """Print one line of Rich markup on stderr even with --quiet (an error, a warning).

        Parameters
        ----------
        styled : str
            Markup whose user parts are escaped.
        """
        quiet, self.quiet = self.quiet, False
        try:
            self.print(styled, markup=True, soft_wrap=True)
        finally:
            self.quiet = quiet

    def warn(self, message: str, indent: str = "") -> None:
        """One ``warning: ...`` line on stderr, shown even with --quiet (which silences summaries).

        Parameters
        ----------
        message : str
            Printed literally.
        indent : str, optional
            Spaces before it, under the summary it belongs to.
        """
        self.always(f"{indent}[yellow]warning:[/] {escape(message)}")


#: Diagnostics go to stderr; data to stdout or files.
err = _Stderr()


def escape(text: str) -> str:
    """Rich's markup escape (imported when needed).

    Parameters
    ----------
    text : str

    Returns
    -------
    str
    """
    from rich.markup import escape as rich_escape

    return rich_escape(text)


def print_error(message: str) -> None:
    """One ``error: ...`` line on stderr, shown even with --quiet.

    Parameters
    ----------
    message : str
        Printed literally.
    """
    err.always(f"[bold red]error:[/] {escape(message)}")


def _reflow(text: str | None) -> str | None:
    """Help text from a docstring: each paragraph one line, so that it wraps to the terminal."""
    if not text:
        return text
    paragraphs = re.split(r"\n\s*\n", text.strip())
    return "\n\n".join(
        p if p.startswith("\b") else " ".join(line.strip() for line in p.splitlines()) for p in paragraphs
    )


#: The running command's Click context (set as its options are parsed), for refuse_unused to ask
#: which options came from the command line: Typer does not export Click's current context.
command_context: ContextVar[Any] = ContextVar("command_context", default=None)


def _set_quiet(ctx: typer.Context, value: bool) -> None:
    """-q's callback, run on every parse (with False when it is not given), first (eager)."""
    command_context.set(ctx)
    if value:
        err.quiet = True


def _set_force(value: bool) -> None:
    """--force's callback, run on every parse (with False when it is not given)."""
    from ..output.files import replace_protected

    replace_protected.set(bool(value))


#: Where the cli modules register their commands; the app's group makes them when asked.
commands = typer.Typer(add_completion=False)


def _registered() -> dict[str, Any]:
    """The registered commands by name, as Typer names them (the function's, with dashes)."""
    return {
        info.name or get_command_name(getattr(info.callback, "__name__", "")): info
        for info in commands.registered_commands
    }


class CablebotGroup(TyperGroup):
    """The app: every command gets -q/--quiet and help that wraps; a usage error (a missing or
    unknown option, a bad choice, a wrong type) is one ``error:`` line with exit code 2, as
    every other error, not Click's usage block."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self.suggest_commands = False  # Typer's own suggestions take loose matches: resolve_command's
        self.help = _reflow(self.help)
        self._shared: tuple[Any, Any] | None = None

    def list_commands(self, ctx: Any) -> list[str]:
        """The commands' names, in the order they were registered (that of ``--help``).

        Parameters
        ----------
        ctx : click.Context

        Returns
        -------
        list of str
        """
        return list(_registered())

    def get_command(self, ctx: Any, cmd_name: str) -> Any:
        """The Click command of one registered command, made on first need, or None.

        Parameters
        ----------
        ctx : click.Context
        cmd_name : str

        Returns
        -------
        click.Command or None
            None for a name that is not a command (Click then says so).
        """
        command = self.commands.get(cmd_name)
        info = _registered().get(cmd_name)
        if command is None and info is not None:
            single = typer.Typer(add_completion=False)
            single.registered_commands.append(info)
            command = get_command(single)  # a one-command app is that command
            command.help = _reflow(command.help)
            if self._shared is None:
                self._shared = _shared_options()
            quiet, force = self._shared
            command.params.append(quiet)
            if any(p.name == "output" for p in command.params):
                command.params.append(force)
            self.commands[cmd_name] = command
        return command

    def resolve_command(self, ctx: Any, args: list[str]) -> Any:
        """Click's resolve_command; an unknown command gets the names close to it, if any.

        Parameters
        ----------
        ctx : click.Context
        args : list of str

        Returns
        -------
        tuple
            As Click's.
        """
        try:
            return super().resolve_command(ctx, args)
        except Exception as e:
            message = getattr(e, "message", "")
            close = _close(args[0], self.list_commands(ctx)) if args and _is(e, "UsageError") else ""
            if close and message.startswith("No such command"):
                e.message = f"{message.rstrip('.')}; did you mean {close}?"  # type: ignore[attr-defined]
            raise

    def make_context(self, *args: Any, **kwargs: Any) -> Any:
        """Click's make_context (the group's parsing), a Ctrl-C in it carried past Click.

        Parameters
        ----------
        *args, **kwargs
            As Click's ``Group.make_context``.

        Returns
        -------
        click.Context
        """
        with _interrupt_passes():
            return super().make_context(*args, **kwargs)

    def invoke(self, ctx: Any) -> Any:
        """Click's invoke (a command's own parsing, then the command), a Ctrl-C carried past Click.

        Parameters
        ----------
        ctx : click.Context

        Returns
        -------
        object
            The command's result.
        """
        with _interrupt_passes():  # a command's parsing runs before its own error handler
            return super().invoke(ctx)

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        """Click's main, with a usage error as one ``error:`` line and its exit code.

        Parameters
        ----------
        args, prog_name, complete_var, standalone_mode, **extra
            As Click's ``Group.main``.

        Returns
        -------
        object
            Without ``standalone_mode``, Click's result; otherwise it exits.
        """
        err.quiet = False
        try:
            if not standalone_mode:
                return super().main(args, prog_name, complete_var, standalone_mode, **extra)
            code = super().main(args, prog_name, complete_var, False, **extra)
        except _Interrupted as e:  # to the entry point (or the caller), which says so in one line
            raise e.interrupt from None
        except typer.Abort:
            code = 1
        except CablebotError as e:  # outside a command's own handler: the help to a stdout that fails
            print_error(str(e))
            code = e.exit_code
        except Exception as e:
            if not _is(e, "ClickException"):
                raise
            if _is(e, "NoArgsIsHelpError"):  # the help is shown: nothing is wrong to say
                if e.message.strip():
                    typer.echo(e.message, err=True)
            else:
                print_error(_usage_line(e))
            code = e.exit_code
        sys.exit(code if isinstance(code, int) else 0)


class _Interrupted(BaseException):
    """A Ctrl-C (or SIGTERM) carried past Click, which would turn it into a silent exit 130."""

    def __init__(self, interrupt: KeyboardInterrupt) -> None:
        super().__init__()
        self.interrupt = interrupt


@contextmanager
def _interrupt_passes():
    try:
        yield
    except _Interrupted:
        raise
    except KeyboardInterrupt as e:
        raise _Interrupted(e) from None


#: How alike a mistyped name and a suggestion must be (difflib's ratio): a swapped or missing letter
#: (--outptu, --frame) passes; names that share only their dashes and a letter (--jacobain, --json) do not.
_CLOSE = 0.75


def _close(typed: str, names) -> str:
    """The names close to ``typed``, as ``'a' or 'b'`` text ("" when none is)."""
    import difflib

    close = difflib.get_close_matches(typed, names, n=3, cutoff=_CLOSE)
    return " or ".join(close)


def _is(error: BaseException, kind: str) -> bool:
    """Whether ``error`` is Click's exception ``kind`` (by class name: Typer raises those of its own
    copy of Click, which it does not export, or of Click itself, by version)."""
    return any(c.__name__ == kind for c in type(error).__mro__)


def _shared_options() -> tuple[Any, Any]:
    """The -q/--quiet and --force options every command gets, made by Typer itself (its public
    ``get_command``), so that they are options of whichever Click this Typer version uses."""
    shared = typer.Typer()

    @shared.command()
    def options(
        quiet: bool = typer.Option(
            False,
            "-q",
            "--quiet",
            is_eager=True,
            callback=_set_quiet,
            help="No summary on stderr; errors and warnings are still shown.",
        ),
        force: bool = typer.Option(
            False,
            "--force",
            callback=_set_force,
            help="Replace outputs even when they are write-protected (refused otherwise, as the shell's > "
            "would refuse them).",
        ),
    ) -> None:
        """Never run: a holder for the options."""

    params = {p.name: p for p in get_command(shared).params}
    for param in params.values():
        param.expose_value = False  # the commands do not take them as arguments
    return params["quiet"], params["force"]


def _argument_name(param: Any) -> str:
    """An argument's name as its help shows it: its metavar, else its name in capitals."""
    return param.metavar or (param.name or "").upper()


def _usage_line(e: Any) -> str:
    """Click's message for a usage error, as cablebot says it: ``option -d/--pull: missing``."""
    param = getattr(e, "param", None)
    if _is(e, "NoSuchOption"):
        ctx = getattr(e, "ctx", None)
        known = [o for p in (ctx.command.params if ctx is not None else ()) for o in (*p.opts, *p.secondary_opts)]
        close = _close(e.option_name, [n for n in known if n.startswith("--")])
        text = f"no such option: {e.option_name}" + (f"; did you mean {close}?" if close else "")
    elif isinstance(e, typer.BadParameter) and param is not None:
        kind = "option" if param.param_type_name == "option" else "argument"
        names = "/".join(param.opts + param.secondary_opts) if kind == "option" else _argument_name(param)
        message = e.message.removeprefix("Value error, ")  # (Typer 0.27 and later check values with pydantic)
        text = f"{kind} {names}: " + ("missing" if _is(e, "MissingParameter") else message)
    else:
        text = e.format_message()
        text = text[:1].lower() + text[1:]
    ctx = getattr(e, "ctx", None)
    return text.rstrip(".") + (f" (see {ctx.command_path} --help)" if ctx is not None else "")
