"""The app's command group: the habits every command shares without writing them.

Every command gets -q/--quiet (no summary on stderr; errors and warnings are still shown),
--force when it writes files, and help that wraps to the terminal; a usage error (a missing or
unknown option, a bad choice, a wrong type) is one ``error:`` line with exit code 2, like every
other error, not Click's usage block. The command line is Click's: its options are built when a
module is imported, with nothing to set up per run.
"""

from __future__ import annotations

import sys
from contextlib import contextmanager
from typing import Any

import click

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


def _set_quiet(ctx: click.Context, param: click.Parameter, value: bool) -> None:
    """-q's callback, run on every parse (with False when it is not given), first (eager)."""
    if value:
        err.quiet = True


def _set_force(ctx: click.Context, param: click.Parameter, value: bool) -> None:
    """--force's callback, run on every parse (with False when it is not given)."""
    from ..output.files import replace_protected

    replace_protected.set(bool(value))


def quiet_option() -> click.Option:
    """-q/--quiet, before the command (``cablebot -q solve``) or after it (not passed to it).

    Returns
    -------
    click.Option
    """
    return click.Option(
        ["-q", "--quiet"],
        is_flag=True,
        is_eager=True,
        expose_value=False,
        callback=_set_quiet,
        help="No summary on stderr; errors and warnings are still shown.",
    )


def _shared_options() -> tuple[click.Option, click.Option]:
    """The -q/--quiet and --force options every command gets (not passed to the command)."""
    quiet = quiet_option()
    force = click.Option(
        ["--force"],
        is_flag=True,
        expose_value=False,
        callback=_set_force,
        help="Replace outputs even when they are write-protected (refused otherwise, as the shell's > would "
        "refuse them).",
    )
    return quiet, force


class CablebotGroup(click.Group):
    """The app: every command gets -q/--quiet (and --force when it writes files); a usage error
    (a missing or unknown option, a bad choice, a wrong type) is one ``error:`` line with exit
    code 2, as every other error, not Click's usage block."""

    def add_command(self, cmd: click.Command, name: str | None = None) -> None:
        """Click's add_command, with the shared options appended to the command's own.

        Parameters
        ----------
        cmd : click.Command
        name : str, optional
            As Click's.
        """
        quiet, force = _shared_options()
        cmd.params.append(quiet)
        if any(p.name == "output" for p in cmd.params):
            cmd.params.append(force)
        super().add_command(cmd, name)

    def list_commands(self, ctx: click.Context) -> list[str]:
        """The commands' names in the order they were registered (that of --help), not sorted.

        Parameters
        ----------
        ctx : click.Context

        Returns
        -------
        list of str
        """
        return list(self.commands)

    def resolve_command(self, ctx: click.Context, args: list[str]) -> Any:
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
        except click.UsageError as e:
            close = _close(args[0], self.list_commands(ctx)) if args else ""
            if close and e.message.startswith("No such command"):
                raise click.UsageError(f"{e.message.rstrip('.')}; did you mean {close}?", e.ctx) from None
            raise

    def make_context(self, *args: Any, **kwargs: Any) -> click.Context:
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

    def invoke(self, ctx: click.Context) -> Any:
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
        except click.Abort:
            code = 1
        except CablebotError as e:  # outside a command's own handler: the help to a stdout that fails
            print_error(str(e))
            code = e.exit_code
        except click.exceptions.NoArgsIsHelpError as e:  # the help, on stdout as --help's: nothing is wrong to say
            if e.message.strip():
                click.echo(e.message)
            code = e.exit_code
        except click.ClickException as e:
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


def _argument_name(param: Any) -> str:
    """An argument's name as its help shows it: its metavar, else its name in capitals."""
    return param.metavar or (param.name or "").upper()


def _usage_line(e: click.ClickException) -> str:
    """Click's message for a usage error, as cablebot says it: ``option -d/--pull: missing``."""
    param = getattr(e, "param", None)
    if isinstance(e, click.NoSuchOption):
        ctx = e.ctx
        known = [o for p in (ctx.command.params if ctx is not None else ()) for o in (*p.opts, *p.secondary_opts)]
        close = _close(e.option_name, [n for n in known if n.startswith("--")])
        text = f"no such option: {e.option_name}" + (f"; did you mean {close}?" if close else "")
    elif isinstance(e, click.BadParameter) and param is not None:
        kind = "option" if param.param_type_name == "option" else "argument"
        names = "/".join(param.opts + param.secondary_opts) if kind == "option" else _argument_name(param)
        text = f"{kind} {names}: " + ("missing" if isinstance(e, click.MissingParameter) else e.message)
    else:
        text = e.format_message()
        text = text[:1].lower() + text[1:]
    ctx = getattr(e, "ctx", None)
    return text.rstrip(".") + (f" (see {ctx.command_path} --help)" if ctx is not None else "")
