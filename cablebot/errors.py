"""One error family for cablebot; the CLI turns each into a message and an exit code."""

from __future__ import annotations


class CablebotError(Exception):
    """Base of every error cablebot raises on purpose."""

    exit_code = 1


class InputError(CablebotError, ValueError):
    """A value given by the user is wrong: a robot, a routing, a pull or a file.

    ``source`` is the file, ``line`` its 1-based line and ``field`` the dotted field,
    when known; ``str()`` gives ``file:line: field: message``. ``mentions``: other parameters the
    message names by their own words (the command line shows their options there).
    """

    exit_code = 2

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        line: int | None = None,
        field: str | None = None,
        mentions: tuple[str, ...] = (),
    ) -> None:
        self.message = message
        self.mentions = mentions
        self.source = source
        self.line = line
        self.field = field
        super().__init__(str(self))

    def located(self, source: str | None = None, line: int | None = None, field: str | None = None) -> InputError:
        """A copy of this error with the missing parts of its place filled in.

        Parameters
        ----------
        source : str, optional
            The file, used when this error names none.
        line : int, optional
            The 1-based line, used when this error names none.
        field : str, optional
            The dotted field, used when this error names none.

        Returns
        -------
        InputError
            A new error of the same type and message; the parts this error already has are kept.
        """
        return type(self)(
            self.message,
            source=self.source or source,
            line=self.line if self.line is not None else line,
            field=self.field or field,
            mentions=self.mentions,
        )

    def __str__(self) -> str:
        where = ""
        if self.source:
            where = self.source + (f":{self.line}" if self.line is not None else "") + ": "
        field = f"{self.field}: " if self.field else ""
        return f"{where}{field}{self.message}"


class OutputError(InputError):
    """An output cannot be written where it was asked for (a folder that is not writable, a full
    disk): exit 2 like any other unusable option, with the path as its source."""


class SolverError(CablebotError, RuntimeError):
    """The numerical solver did not converge: says which problem and what to try.

    ``mentions``: the parameters the message names (what to try), which the command line shows
    as their options.
    """

    exit_code = 1

    def __init__(self, message: str = "", *, mentions: tuple[str, ...] = ()) -> None:
        self.message = message
        self.mentions = mentions
        super().__init__(message)

    def __reduce__(self):
        # a sweep's worker process sends its error back pickled: keep the mentions
        return _solver_error, (type(self), self.message, self.mentions)


def _solver_error(cls, message: str, mentions: tuple[str, ...]) -> SolverError:
    return cls(message, mentions=mentions)


def floor_text(value: float, digits: int = 6) -> str:
    """A number as text with ``digits`` decimals, rounded down exactly (in decimal).

    A largest pull printed this way can always be given back and solved.

    Parameters
    ----------
    value : float
        The number.
    digits : int, optional
        Decimals kept (default 6).

    Returns
    -------
    str
        ``value`` rounded toward minus infinity to ``digits`` decimals.
    """
    from decimal import ROUND_FLOOR, Decimal

    return str(Decimal(value).quantize(Decimal(1).scaleb(-digits), rounding=ROUND_FLOOR))


def size_text(n: float) -> str:
    """Bytes for a message: 40.6 TB; 1.2e+21 bytes past petabytes; never inf.

    Parameters
    ----------
    n : float
        Bytes.

    Returns
    -------
    str
    """
    import math

    if not math.isfinite(n):
        return "more than any disk holds"
    if n >= 1e18:
        return f"{n:.2g} bytes"
    for unit in ("bytes", "KB", "MB", "GB", "TB", "PB"):
        if n < 1000 or unit == "PB":
            return f"{n:.0f} {unit}" if unit == "bytes" else f"{n:.1f} {unit}"
        n /= 1000
    return ""


def count_text(n: float) -> str:
    """A count for a message: 20,000,000,000; 3.4e+20 past 1e15; never inf.

    Parameters
    ----------
    n : float

    Returns
    -------
    str
    """
    import math

    return f"{n:,.0f}" if n < 1e15 else f"{n:.3g}" if math.isfinite(n) else "more than 1e308"


class UnreachablePullError(CablebotError):
    """A pull lies beyond the end of the natural branch (the largest reachable pull)."""

    exit_code = 3

    def __init__(self, pull_mm: float, max_pull_mm: float) -> None:
        self.pull_mm = float(pull_mm)
        self.max_pull_mm = float(max_pull_mm)
        super().__init__(
            f"a pull of {repr(self.pull_mm).removesuffix('.0')} mm cannot be reached: the largest reachable pull "
            f"for this robot and routing is {self.max_pull_mm!r} mm"
        )
