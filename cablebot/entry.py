"""The ``cablebot`` command's entry point (and ``python -m cablebot``'s): signals handled from
its first line.

Importing numpy, Click and the commands takes a few tenths of a second (docs/speed.md); a
Ctrl-C (SIGINT) or a SIGTERM in that time, or at any later moment outside a command, ends the
run as one inside a command does: one ``error:`` line on stderr and exit 130 (SIGINT) or 143
(SIGTERM), never a traceback
(``stops``: during the imports a signal is noted and acted on once they are done). What runs
before this module is the interpreter's own start-up (and the launcher's ``import re``, a few
ms): a SIGTERM there ends the process at once with nothing printed; a Ctrl-C there is Python's
own traceback, which no package can prevent.
"""


def main() -> None:
    """Run the command line with SIGINT and SIGTERM handled from the start.

    Raises
    ------
    SystemExit
        Always: the command's exit code, 130 after Ctrl-C, 143 after SIGTERM.
    """
    import os

    # one BLAS thread (unless the user chose): the rod's dense eigenvalues (600 x 600) take 1.4 s
    # against 6-16 s with OpenBLAS's two threads on a loaded two-core machine, and a run
    # interrupted during them exits at once instead of when they end; nothing else is big enough
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        from . import stops  # (a Ctrl-C already raises KeyboardInterrupt, caught below)

        with stops.starting():
            from .output.streams import guard

            guard()  # stdout that cannot be written: one error line; stderr that cannot: silence
            from .cli import main as run
        run()
    except KeyboardInterrupt as e:  # stops.Terminated (SIGTERM) is one too
        from . import stops

        raise SystemExit(stops.stop(e, _say)) from None
    except SystemExit as e:
        from . import stops

        stops.finished()
        _finish(e)
        raise


def _say(message: str) -> None:
    import sys

    try:
        sys.stderr.write(f"error: {message}\n")
        sys.stderr.flush()
    except (OSError, ValueError):  # stderr closed: the exit code still says it
        pass


def _finish(exit: SystemExit) -> None:
    """What is still buffered for stdout written out; when it cannot be, one line and exit 2."""
    from .output.streams import finish

    message = finish()
    if message is not None:
        _say(message)
        if not exit.code:
            exit.code = 2
