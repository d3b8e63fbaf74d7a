"""One forked process that formats and writes a file's rows while the caller goes on solving.

Formatting numbers as text is about half a big sweep's time (bench/bench_sweep.py), and it needs
nothing but the arrays, so a child process does it: the parent sends each chunk's arrays down a
pipe and goes on solving, and the child formats them, writes the text to the file in order and
reports how many rows it wrote. The pipe holds about two jobs (PIPE_BYTES; a job of 5,000 rows
of one cable is about 0.44 MB): the parent blocks on the next while the child is behind, so
memory stays bounded, and the child finds one waiting when it is done with one. (Solving a chunk
and formatting it take about the same time: the two processes keep two cores busy.)

Stopping: the child ignores SIGINT and SIGTERM (they reach the whole process group); the parent,
unwinding from Ctrl-C or SIGTERM, kills it. If the parent is killed (kill -9), the child gets
SIGKILL too (Linux parent-death signal), or else an end of file on its pipe and stops. Either way
it only ever writes into the temporary folder of the set, which the next run removes.
"""

from __future__ import annotations

import ctypes
import fcntl
import os
import pickle
import signal
import struct

from ..errors import OutputError

_PR_SET_PDEATHSIG = 1
#: The pipe's capacity asked for (Linux's limit for a user, /proc/sys/fs/pipe-max-size, is
#: 1 MiB by default; 64 KiB otherwise): about two jobs of a sweep's arrays (0.44 MB each).
PIPE_BYTES = 1 << 20


def _die_with_parent() -> None:
    try:
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass


def _read_exact(fd: int, size: int) -> bytes:
    parts, got = [], 0
    while got < size:  # pieces of a pipe's size: joined once (adding them up copies each time)
        part = os.read(fd, size - got)
        if not part:
            return b""
        parts.append(part)
        got += len(part)
    return b"".join(parts)


class RowWriter:
    """``send(count, args)``: the child calls ``format_rows(*args)`` and writes the text to
    ``fd``; ``rows`` is the rows written so far; ``close()`` waits for the rest and raises
    OutputError if the child could not write; ``kill()`` stops it at once."""

    def __init__(self, fd: int, format_rows, shown: str) -> None:
        self.rows, self.shown = 0, shown
        self._buffer, self._failed = b"", None
        jobs_r, self._jobs = os.pipe()
        try:
            fcntl.fcntl(self._jobs, fcntl.F_SETPIPE_SZ, PIPE_BYTES)  # Linux only
        except (AttributeError, OSError):  # a lower limit: the default size works, with less slack
            pass
        self._reports, reports_w = os.pipe()
        self.pid: int | None = os.fork()
        if self.pid == 0:  # the child: never returns
            code = 1
            try:
                signal.signal(signal.SIGINT, signal.SIG_IGN)
                signal.signal(signal.SIGTERM, signal.SIG_IGN)
                _die_with_parent()
                os.close(self._jobs)
                os.close(self._reports)
                code = _serve(jobs_r, reports_w, fd, format_rows)
            finally:
                os._exit(code)
        os.close(jobs_r)
        os.close(reports_w)
        os.set_blocking(self._reports, False)

    def send(self, count: int, args) -> None:
        """Hand the child one chunk of rows to format and write.

        Parameters
        ----------
        count : int
            Rows in the chunk.
        args : tuple
            The arguments of ``format_rows``.

        Raises
        ------
        OutputError
            The child stopped (see ``close``).
        """
        data = pickle.dumps((count, args), protocol=pickle.HIGHEST_PROTOCOL)
        try:
            os.write(self._jobs, struct.pack("<Q", len(data)))
            view = memoryview(data)
            while view:
                view = view[os.write(self._jobs, view) :]
        except BrokenPipeError:
            self.close()  # the child stopped: close() says why
        self._collect()

    def _collect(self) -> None:
        while True:
            try:
                data = os.read(self._reports, 8 * 1024)
            except BlockingIOError:
                return
            if not data:
                return
            self._buffer += data
            while len(self._buffer) >= 8:
                (value,), self._buffer = struct.unpack("<q", self._buffer[:8]), self._buffer[8:]
                if value < 0:
                    self._failed = -value
                else:
                    self.rows += value

    def close(self) -> None:
        """Wait until every row is written.

        Raises
        ------
        OutputError
            The child could not write.
        """
        if self.pid is None:
            return
        os.close(self._jobs)
        os.set_blocking(self._reports, True)
        self._collect()
        os.close(self._reports)
        _, status = os.waitpid(self.pid, 0)
        self.pid = None
        failed = self._failed
        if failed is not None or os.waitstatus_to_exitcode(status) != 0:
            reason = os.strerror(failed) if failed else "the writing process stopped"
            raise OutputError(f"cannot write here ({reason})", source=self.shown)

    def kill(self) -> None:
        """Stop the child at once and close the pipes."""
        if self.pid is None:
            return
        try:
            os.kill(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        os.waitpid(self.pid, 0)
        self.pid = None
        for fd in (self._jobs, self._reports):
            try:
                os.close(fd)
            except OSError:
                pass


def _serve(jobs: int, reports: int, fd: int, format_rows) -> int:
    """The child's loop: read a job, write its rows, report the count; 0 at the end of input."""
    while True:
        head = _read_exact(jobs, 8)
        if not head:
            return 0
        count, args = pickle.loads(_read_exact(jobs, struct.unpack("<Q", head)[0]))
        data = format_rows(*args).encode("utf-8")
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(fd, view) :]
        except OSError as e:
            os.write(reports, struct.pack("<q", -(e.errno or 5)))
            return 1
        os.write(reports, struct.pack("<q", count))
