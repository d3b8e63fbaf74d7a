"""How a run stops before its end, in one place: Ctrl-C (SIGINT, exit 130), SIGTERM (143) and a
reader that closed the pipe (141, as ``yes | head`` ends), the shell's codes 128 + the signal.

SIGINT and SIGTERM unwind the program like an exception (``KeyboardInterrupt``, ``Terminated``),
so that every temporary file and folder is removed on the way out, and end with one ``error:``
line. While the modules import (``starting``) a signal is only noted, and raised once they are
imported: an exception raised inside a library's import code can be caught there (a bare
``except``), printed and dropped (a finalizer's "Exception ignored") or leave a module half
made, and the run would go on or end with a traceback. A few system calls that must not be cut
(an output folder's swap) hold both back (``held``).
"""

from __future__ import annotations

import signal
from contextlib import contextmanager

#: The exit code after a pipe's reader stopped reading (128 + SIGPIPE).
CLOSED_PIPE = 141


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised where the program is, so that it unwinds like Ctrl-C: every temporary
    file and folder is removed on the way out (not a CablebotError: it stops any code)."""


def raise_terminated(signum, frame) -> None:
    """The SIGTERM handler: raise ``Terminated``.

    Parameters
    ----------
    signum : int
    frame : frame or None

    Raises
    ------
    Terminated
        Always.
    """
    raise Terminated


def interruption(stop: KeyboardInterrupt) -> tuple[str, int]:
    """The error line and exit code of a run stopped by Ctrl-C (SIGINT) or SIGTERM.

    Parameters
    ----------
    stop : KeyboardInterrupt
        What stopped it (``Terminated`` for SIGTERM).

    Returns
    -------
    tuple of (str, int)
        The message and 143 for SIGTERM, 130 for Ctrl-C.
    """
    what, code = ("terminated", 143) if isinstance(stop, Terminated) else ("interrupted", 130)
    return f"{what}: no file was left half-written", code


def _raising() -> None:
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, raise_terminated)


@contextmanager
def starting():
    """Note SIGINT and SIGTERM while the block runs (the imports); on leaving it, make them
    raise from then on, and raise the first one noted, if any.

    Yields
    ------
    None

    Raises
    ------
    KeyboardInterrupt or Terminated
        A signal came while the block ran.
    """
    noted: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: noted.append(signum))
    try:
        yield
    finally:
        _raising()
    if noted:
        raise Terminated if noted[0] == signal.SIGTERM else KeyboardInterrupt


@contextmanager
def handled():
    """SIGTERM raises ``Terminated`` in the block, as Ctrl-C raises KeyboardInterrupt (for a
    command run from Python, not through the entry point); outside the main thread, as it is.

    Yields
    ------
    None
    """
    try:
        old = signal.signal(signal.SIGTERM, raise_terminated)
    except ValueError:  # not the main thread: signals are the main thread's
        yield
        return
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old)


@contextmanager
def held():
    """Hold SIGINT and SIGTERM back (delivered on leaving) while a few calls must not be cut;
    where signals cannot be masked (Windows, another thread) the block runs as it is.

    Yields
    ------
    None
    """
    both = {signal.SIGINT, signal.SIGTERM}
    try:
        old = signal.pthread_sigmask(signal.SIG_BLOCK, both)
    except (AttributeError, ValueError, OSError):
        yield
        return
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def finished() -> None:
    """The run is over (its files written, its code chosen): while the interpreter shuts down a
    Ctrl-C changes nothing and a SIGTERM ends it silently, as any process.

    Returns
    -------
    None
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)


def stop(interrupt: KeyboardInterrupt, write) -> int:
    """Say why the run stopped, in one line, and return its exit code; a second signal cannot
    cut the line short.

    Parameters
    ----------
    interrupt : KeyboardInterrupt
        ``Terminated`` for SIGTERM.
    write : callable
        Writes the ``error:`` line (the command line's stderr).

    Returns
    -------
    int
        130 or 143.
    """
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, signal.SIG_IGN)
    except ValueError:  # not the main thread
        pass
    message, code = interruption(interrupt)
    write(message)
    return code


def closed_pipe() -> SystemExit:
    """The exit of a run whose stdout reader stopped reading: nothing is wrong with the run.

    Returns
    -------
    SystemExit
        With code 141, to raise.
    """
    return SystemExit(CLOSED_PIPE)
