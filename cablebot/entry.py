"""The ``cablebot`` command's entry point (and ``python -m cablebot``'s): signals handled from
its first line.

Importing numpy, Typer and the commands takes about 0.15 s; a Ctrl-C (SIGINT) or a SIGTERM in
that time, or at any later moment outside a command, ends the run as one inside a command does:
one ``error:`` line on stderr and exit 130 (SIGINT) or 143 (SIGTERM), never a traceback. This
module imports nothing, and ``cablebot/__init__.py`` nothing of size: everything else is
imported inside ``main``'s ``try``, after the SIGTERM handler (about a millisecond in). What
runs before is the interpreter's own start-up (and the launcher's ``import re``, a few ms): a
SIGTERM there ends the process at once with nothing printed; a Ctrl-C there is Python's own
traceback, which no package can prevent.
"""


def main() -> None:
    """Run the command line with SIGINT and SIGTERM handled from the start.

    Raises
    ------
    SystemExit
        Always: the command's exit code, 130 after Ctrl-C, 143 after SIGTERM.
    """
    import gc
    import os

    gc.disable()  # until the modules are imported (see _imported)
    # one BLAS thread (unless the user chose): the rod's dense eigenvalues (600 x 600) take 1.4 s
    # so against 6-16 s with OpenBLAS's two threads on a loaded two-core machine, and a run
    # interrupted during them exits at once instead of when they end; nothing else is big enough
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    try:
        # signal's C part: the module itself imports enum first (a few ms)
        import _signal  # type: ignore[import-not-found, unused-ignore]

        from .errors import raise_terminated

        _signal.signal(_signal.SIGTERM, raise_terminated)  # (SIGINT already raises KeyboardInterrupt)
        from .output.streams import guard

        guard()  # stdout that cannot be written: one error line; stderr that cannot: silence
        from .cli import main as run

        _imported()
        run()
    except KeyboardInterrupt as e:  # errors.Terminated (SIGTERM) is one too
        _stop(e)
    except SystemExit as e:  # the run is over, its files written and its code chosen: while the interpreter
        import _signal  # shuts down, a Ctrl-C changes nothing and a SIGTERM ends it as any process, silently

        _signal.signal(_signal.SIGINT, _signal.SIG_IGN)
        _signal.signal(_signal.SIGTERM, _signal.SIG_DFL)
        _finish(e)
        _freeze_at_exit()
        raise


def _imported() -> None:
    """Start-up is over: collect garbage as usual from here on.

    Importing numpy, Typer and the commands makes about 25,000 objects that live until the
    process ends; the collector's passes over them while they are made (every 700 new objects)
    find almost nothing and cost about 5 ms, so it is off until then. They are then frozen
    (``gc.freeze``: left out of every later pass, as they would survive each one) and the
    collector is on again for the command. The few reference cycles the imports leave behind
    (a few hundred objects) are never collected: they are freed with the process.
    """
    import gc

    gc.freeze()
    gc.enable()


def _freeze_at_exit() -> None:
    """Leave every object alive now out of the garbage collector's passes at shutdown.

    The interpreter's shutdown runs several full collections over everything still alive: with
    numpy, Typer and cablebot's modules loaded (about 28,000 objects) they take about 20 ms, as
    long as a solve's own work. Freezing them (``gc.freeze``) skips those passes; the shutdown
    is otherwise the same: atexit handlers run, threads are joined, streams flushed, and every
    object is still freed by its reference count. What is no longer collected is only a
    reference cycle still alive at exit, whose finalizers Python never promises to run.
    """
    import gc

    gc.freeze()


def _finish(exit: SystemExit) -> None:
    """What is still buffered for stdout written out; when it cannot be, one line and exit 2."""
    import sys

    from .output.streams import finish

    message = finish()
    if message is not None:
        try:
            sys.stderr.write(f"error: {message}\n")
            sys.stderr.flush()
        except (OSError, ValueError):
            pass
        if not exit.code:
            exit.code = 2


def _stop(interrupt: KeyboardInterrupt) -> None:
    """The one line of an interrupted run; a second signal cannot cut it short."""
    import signal
    import sys

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, signal.SIG_IGN)
    from .errors import interruption

    message, code = interruption(interrupt)
    try:
        sys.stderr.write(f"error: {message}\n")
        sys.stderr.flush()
    except (OSError, ValueError):  # stderr closed: the exit code still says it
        pass
    raise SystemExit(code)
