"""The process's stdout and stderr, guarded (installed by the entry point, ``entry.main``).

stdout that cannot be written (a full disk under ``> file``, a closed stdout, an ASCII-only
stdout given a name it cannot encode) raises ``OutputError`` ("stdout: cannot write (...)"),
which the command's error handler makes one line and exit 2, never a traceback. stderr that
cannot be written (closed, full) loses the diagnostics silently: the exit code still says how
the run went, and a good run stays exit 0. A pipe whose reader stopped reading (``| head``)
ends the run quietly with exit code 141 (128 + SIGPIPE), as other command-line tools do.

Every write is whole: with PYTHONUNBUFFERED set (or ``python -u``), a stream's binary layer is
the raw file, whose write into a pipe returns a short count when the reader leaves in the middle
of it (more than the pipe holds, ``| head -c 20``); the text layer and most writers (matplotlib's
savefig) drop that count, so the rest was lost without a word and the run ended with exit 0.
"""

from __future__ import annotations

import io
import os
import sys

from ..errors import OutputError
from ..stops import closed_pipe


def _reason(e: BaseException) -> str:
    if isinstance(e, UnicodeEncodeError):
        return f"its encoding {e.encoding} cannot show {e.object[e.start : e.end]!r}; set PYTHONIOENCODING=utf-8"
    if isinstance(e, OSError):
        return e.strerror or str(e)
    return "it is closed"


#: The guarded streams that failed (said once; later writes are dropped).
_broken: set[str] = set()


class _Guarded:
    """A stream (text, or its binary ``buffer``) whose write errors are ``OutputError`` (stdout)
    or ignored (stderr); every other attribute is the stream's own."""

    def __init__(self, stream, name: str, raises: bool) -> None:
        self._stream, self._name, self._raises = stream, name, raises

    def _failed(self, e: BaseException) -> None:
        if self._raises and isinstance(e, BrokenPipeError):  # the reader stopped reading (`| head`):
            _broken.add(self._name)  # nothing is wrong with the run; end quietly, as `yes | head` does,
            drop_stdout()  # with the shell's code for a pipe closed under a writer (128 + SIGPIPE)
            raise closed_pipe()
        if self._raises and self._name not in _broken:  # said once; then what is left goes nowhere
            _broken.add(self._name)
            drop_stdout()
            raise OutputError(f"cannot write ({_reason(e)})", source=self._name) from None

    def write(self, data):
        if not data:  # a probe (Click writes b"" to tell binary from text): nothing to lose
            return self._stream.write(data) if self._stream is not None else 0
        if self._name in _broken:
            return len(data)
        try:
            if self._stream is None:
                raise ValueError("closed")
            return self._stream.write(data)
        except (OSError, ValueError, UnicodeEncodeError) as e:
            self._failed(e)
            return len(data)

    def writelines(self, lines) -> None:
        for line in lines:
            self.write(line)

    def flush(self) -> None:
        try:
            if self._stream is not None and self._name not in _broken:
                self._stream.flush()
        except (OSError, ValueError) as e:
            self._failed(e)

    @property
    def closed(self) -> bool:
        return False  # writes fail through _failed, so that callers write (and learn) rather than skip

    def isatty(self) -> bool:
        try:
            return self._stream is not None and self._stream.isatty()
        except (OSError, ValueError):
            return False

    @property
    def buffer(self):
        inner = getattr(self._stream, "buffer", None)
        return _Guarded(inner, self._name, self._raises)

    def __getattr__(self, name):
        if self._stream is None:
            raise AttributeError(name)
        return getattr(self._stream, name)


class _WholeWrites(io.RawIOBase):
    """A raw file whose ``write`` writes everything: after a short count it writes the rest, so
    a reader gone mid-write is the next write's BrokenPipeError, not data lost in silence."""

    def __init__(self, raw) -> None:
        super().__init__()
        self._raw = raw

    def writable(self) -> bool:
        return True

    def fileno(self) -> int:
        return self._raw.fileno()

    def isatty(self) -> bool:
        return self._raw.isatty()

    def write(self, data) -> int:
        view = memoryview(data).cast("B")
        done = 0
        while done < len(view):
            written = self._raw.write(view[done:])
            if written is None:  # a non-blocking descriptor that is full: wait until it takes more
                import select

                select.select([], [self._raw], [])
                continue
            done += written
        return done


def _whole(stream):
    """``stream`` with whole writes: as it is when its binary layer is buffered (Python's
    buffered writer writes on after a short count), else rebuilt over ``_WholeWrites``."""
    raw = getattr(stream, "buffer", None)
    if not isinstance(raw, io.RawIOBase) or not isinstance(stream, io.TextIOWrapper):
        return stream
    return io.TextIOWrapper(
        _WholeWrites(raw),
        encoding=stream.encoding,
        errors=stream.errors,
        newline="\n",
        line_buffering=stream.line_buffering,
        write_through=True,
    )


def guard() -> None:
    """Replace ``sys.stdout`` and ``sys.stderr`` by guarded ones (see the module docstring)."""
    sys.stdout = _Guarded(_whole(sys.stdout), "stdout", True)
    sys.stderr = _Guarded(_whole(sys.stderr), "stderr", False)


def finish() -> str | None:
    """Flush stdout at the end of the run.

    Returns
    -------
    str or None
        The error line when stdout could not be written (its pending data is then dropped, so
        that the interpreter's own flush at exit does not fail again), else None.
    """
    try:
        sys.stdout.flush()
        return None
    except OutputError as e:
        return str(e)


def drop_stdout() -> None:
    """Point the stdout descriptor at /dev/null: what is still buffered goes nowhere, quietly."""
    try:
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.close(null)
    except OSError:
        pass
