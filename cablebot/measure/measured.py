"""Reading measured robot shapes and target profiles (CSV): backbone points, optionally cable
holes, at any pulls. One reader (``_read_table``) does the file, the header and the numbers for
both kinds of file, so both give the same messages for the same mistakes."""

from __future__ import annotations

import csv
import difflib
import io
import re
from array import array
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

REQUIRED = ("pull_mm", "disk", "x_mm", "y_mm", "z_mm")
CABLE = ("cable_x_mm", "cable_y_mm", "cable_z_mm")
TARGET = ("disk", "x_mm", "y_mm", "z_mm")
#: Columns cablebot's own tables carry that the readers accept and do not read (a ``solve -o``
#: profile, a sweep's profiles.csv): the disk normal, the rod model's cable tension and whether
#: the shape is physically possible.
NOT_READ = ("normal_x", "normal_y", "normal_z", "tension_N", "tension_EI_per_mm2", "physical")
#: Every cable's holes and tension, as ``solve -o`` and ``sweep`` write them for cables of any
#: name (several cables write ``NAME_tension_...``; one cable writes ``tension_...`` in any model):
#: accepted in a measured or target file, not read (a measured file's holes are cable_x_mm...).
NAMED = re.compile(r"(?P<name>.+)_(?:[xyz]_mm|tension_N|tension_EI_per_mm2)")
#: Largest coordinate or pull accepted, mm (1,000 km). Beyond it squared distances in the
#: registration and the errors overflow or lose every digit a robot needs (a double holds about
#: 1e-7 mm at 1e9 mm).
MAX_MM = 1e9
#: Largest measured or target file read, and longest line: reading stops there, so a path to a
#: device (/dev/zero) or to a file that is not a table fails at once, in bounded memory.
MAX_FILE_BYTES = 64 * 2**20
MAX_LINE_BYTES = 64 * 2**10
#: Most rows read (measured points or disks): up to it compare's worst case (every row a distinct
#: pull, cable holes, --register --fit) took 32 s CPU and 820 MB (README); 64 MiB holds 16 times more.
MAX_ROWS = 100_000
#: A number as a person types it (the rule of the command-line options): ASCII digits, one
#: optional point and exponent. float() would also take '1_0', full-width digits and 'nan'.
PLAIN_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", re.ASCII)


@dataclass(frozen=True)
class Measured:
    """Measured points, one row per marker.

    pulls_mm: (M,); disks: (M,) int; points: (M, 3) backbone points, mm; cable: (M, 3) the
    cable's hole in the same disk, mm, or None when the file has no cable columns; lines:
    (M,) the file line of every row (for messages).
    """

    source: str
    pulls_mm: np.ndarray
    disks: np.ndarray
    points: np.ndarray
    cable: np.ndarray | None
    lines: np.ndarray
    #: columns of the file not read: like no known name (a frame number, a time), so not a misspelling
    ignored: tuple[str, ...] = ()

    def check_disks(self, n: int) -> None:
        """Check that every disk index is one of the robot's, 0..n.

        Parameters
        ----------
        n : int
            The robot's segment count.

        Raises
        ------
        InputError
            The first bad index, with its file and line (field ``disk``).
        """
        bad = np.flatnonzero((self.disks < 0) | (self.disks > n))
        if len(bad):
            i = int(bad[0])
            raise InputError(
                f"{int(self.disks[i])} is not a disk of this robot (0 to {n})",
                source=self.source,
                line=int(self.lines[i]),
                field="disk",
            )


def _number(text: str, source: str, line: int, field: str) -> float:
    shown = text.strip() if len(text) <= 40 else text.strip()[:40] + "..."
    if not PLAIN_NUMBER.fullmatch(text.strip()):
        if text.strip().lower().lstrip("+-") in ("nan", "inf", "infinity"):
            raise InputError(
                f"{shown} is not a finite number of mm within +-{MAX_MM:g} (1,000 km)",
                source=source,
                line=line,
                field=field,
            )
        raise InputError(
            f"{shown!r} is not a number (plain ASCII digits, such as 12.5 or 1e-3)",
            source=source,
            line=line,
            field=field,
        )
    value = float(text)
    if not abs(value) <= MAX_MM:
        raise InputError(
            f"{shown} is not a finite number of mm within +-{MAX_MM:g} (1,000 km)",
            source=source,
            line=line,
            field=field,
        )
    return value


def _text(path: Path, source: str) -> str:
    """The file's text, read with bounds (a device such as /dev/zero, or a file that is not a
    table, fails at once instead of filling memory); a UTF-8 byte-order mark is dropped."""
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise InputError("no such file", source=source) from None
    except IsADirectoryError:
        raise InputError("is a folder, not a CSV file", source=source) from None
    except OSError as e:
        raise InputError(f"cannot be read ({e})", source=source) from e
    if (
        len(data) > MAX_LINE_BYTES
        and b"\n" not in data[: MAX_LINE_BYTES + 1]
        and b"\r" not in data[: MAX_LINE_BYTES + 1]
    ):
        raise InputError(
            f"no line break in the first {MAX_LINE_BYTES // 1024} KiB: not a CSV table", source=source, line=1
        )
    if len(data) > MAX_FILE_BYTES:
        raise InputError(
            f"is larger than {MAX_FILE_BYTES // 2**20} MiB: too big for a table of measured points "
            f"(at most {MAX_ROWS:,} rows)",
            source=source,
        )
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        line = data[: e.start].count(b"\n") + 1
        raise InputError(
            f"cannot be read (not UTF-8 text: {e.reason} at byte {e.start})", source=source, line=line
        ) from e


def _lines(text: str, source: str):
    """The file's lines (any line ending), each at most MAX_LINE_BYTES characters."""
    for number, line in enumerate(io.StringIO(text, newline=None), start=1):
        if len(line) > MAX_LINE_BYTES:
            raise InputError(
                f"the line is longer than {MAX_LINE_BYTES // 1024} KiB: not a CSV table of numbers",
                source=source,
                line=number,
            )
        yield line


def _like_cable(name: str) -> bool:
    """A cable name like ``cable`` but not it (cabel, cables): the measured holes' columns misspelled."""
    return name != "cable" and bool(difflib.get_close_matches(name, ["cable"], cutoff=0.75))


def _check_names(header: list[str], read: tuple[str, ...], source: str, strict: bool) -> list[str]:
    """Refuse a column with no name or one like a known name (a misspelled column would otherwise
    be left out without a word), suggesting that name; with ``strict``, any column the reader does
    not know. Known: ``read``, NOT_READ, and every cable's three hole columns and its tension
    (NAMED). Returns the other unknown columns (not ``strict``), which are not read."""
    for k, name in enumerate(header, start=1):
        if not name:
            raise InputError(f"column {k} has no name (a comma at the end of the header?)", source=source, line=1)
    named = {m["name"] for h in header if (m := NAMED.fullmatch(h))}
    whole = {t for t in named if not _like_cable(t) and all(f"{t}_{a}_mm" in header for a in "xyz")}
    ignored = []
    for name in header:
        m = NAMED.fullmatch(name)
        if name in read or name in NOT_READ or (m and m["name"] in whole):
            continue
        if m and name.endswith(("_x_mm", "_y_mm", "_z_mm")) and m["name"] != "cable" and not _like_cable(m["name"]):
            holes = ", ".join(f"{m['name']}_{a}_mm" for a in "xyz")  # another cable's triple, not whole
            raise InputError(
                f"unknown column {name!r} (a cable's holes are three columns: {holes})", source=source, line=1
            )
        close = difflib.get_close_matches(name.lower(), [*read, *NOT_READ], n=1)  # X_mm: x_mm
        if m and not close:  # a triple named like the measured holes' (cabel_x_mm), a lone tension
            close = difflib.get_close_matches(name.lower(), list(CABLE), n=1)
        if strict or close or m:
            hint = f"; did you mean {close[0]!r}?" if close else f" (the columns read: {','.join(read)})"
            raise InputError(f"unknown column {name!r}{hint}", source=source, line=1)
        ignored.append(name)
    return ignored


def _read_table(
    path: str | Path,
    columns: tuple[str, ...],
    optional: tuple[str, ...] = (),
    what: str = "the header needs",
    strict: bool = True,
) -> tuple[np.ndarray, np.ndarray, list[str], list[str]]:
    """Read a CSV of numbers with a header: the ``columns`` (all required) and the ``optional``
    group (all or none), in any order, and no other columns but those _check_names knows
    (accepted, not read).

    Returns the table (R, c) of those columns in that order, the file line of every row (R,), the
    names of the columns read, and those not read (like no known name, for the warning). A UTF-8
    byte-order mark (as spreadsheets write) is allowed; blank lines are skipped. Raises InputError
    naming the file, the line and the column: an unknown or unnamed column, a repeated column, a row
    with more or fewer values than the header, a number that is not plain ASCII (``1_0``, full-width
    digits), a file past the size or line-length bounds.
    """
    path = Path(path)
    source = str(path)
    rows = csv.reader(_lines(_text(path, source), source))
    try:
        header = [h.strip() for h in next(rows, [])]
    except csv.Error as e:
        raise InputError(f"not a CSV table ({e})", source=source, line=1) from None
    if not any(header):
        raise InputError(f"no header (expected {','.join(columns)})", source=source, line=1)
    ignored = _check_names(header, (*columns, *optional), source, strict)
    repeated = sorted({h for h in header if h and header.count(h) > 1})
    if repeated:
        raise InputError(f"column {repeated[0]} is given twice: which one is meant?", source=source, line=1)
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(
            f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} ({what} {','.join(columns)})",
            source=source,
            line=1,
        )
    has = [c in header for c in optional]
    if any(has) and not all(has):
        raise InputError(f"give all three cable columns ({', '.join(optional)}) or none", source=source, line=1)
    names = list(columns) + (list(optional) if all(has) and optional else [])
    where = [header.index(c) for c in names]
    values, lines = array("d"), array("q")
    line = rows.line_num + 1  # where the next row starts (a quoted cell can span lines)
    try:
        for row in rows:
            if any(cell.strip() for cell in row):
                if len(lines) == MAX_ROWS:
                    raise InputError(
                        f"more than {MAX_ROWS:,} rows: too many to compare in reasonable time "
                        "(thin the measurement, or split it)",
                        source=source,
                        line=line,
                    )
                if len(row) != len(header):
                    raise InputError(f"{len(row)} values, the header has {len(header)}", source=source, line=line)
                values.extend(_number(row[i], source, line, c) for c, i in zip(names, where, strict=True))
                lines.append(line)
            line = rows.line_num + 1
    except csv.Error as e:
        raise InputError(f"not a CSV table ({e})", source=source, line=line) from None
    table = np.frombuffer(values, dtype=float).reshape(len(lines), len(names)).copy()
    return table, np.frombuffer(lines, dtype=np.int64).astype(int), names, ignored


def _whole(value: float, source: str, line: int, field: str, what: str) -> int:
    if not float(value).is_integer():
        raise InputError(f"{value:g} is not {what} (a whole number)", source=source, line=line, field=field)
    return int(value)


def load_measured(path: str | Path) -> Measured:
    """Read a measurement CSV (pull_mm, disk, x_mm, y_mm, z_mm, optional cable hole columns).

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.

    Returns
    -------
    Measured
        One row per marker (see the class).

    Raises
    ------
    InputError
        Naming the file, the line and the column: no file, a missing or unknown column, a bad
        number, a negative pull, a disk that is not a whole number, no rows or more than MAX_ROWS.
    """
    source = str(path)
    table, lines, names, ignored = _read_table(path, REQUIRED, CABLE, strict=False)
    if not len(table):
        raise InputError("no measurements (only a header)", source=source, line=1)
    bad = np.flatnonzero((table[:, 0] < 0) | (table[:, 1] != np.floor(table[:, 1])))
    if len(bad):  # the first bad row, its pull before its disk
        (pull, disk), line = table[bad[0], :2].tolist(), int(lines[bad[0]])
        if pull < 0:  # the pulls' one rule (kinematic.forward.check_pulls), at this row
            from ..kinematic.forward import check_pulls

            try:
                check_pulls([pull])
            except InputError as e:
                raise InputError(e.message, source=source, line=line, field="pull_mm") from None
        _whole(disk, source, line, "disk", "a disk index")
    disks = table[:, 1].astype(int)
    return Measured(
        source=source,
        pulls_mm=table[:, 0],
        disks=disks,
        points=table[:, 2:5],
        cable=table[:, 5:8] if len(names) > 5 else None,
        lines=lines,
        ignored=tuple(ignored),
    )


def load_target_profile(path: str | Path, n: int) -> np.ndarray:
    """Read a target profile: a CSV with ``disk,x_mm,y_mm,z_mm``, as ``cablebot solve`` writes.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.
    n : int
        The robot's segment count.

    Returns
    -------
    numpy.ndarray, shape (n+1, 3)
        The disks' points, mm, disk 0 first.

    Raises
    ------
    InputError
        Naming the file and the line: a bad table, a disk outside 0..n or given twice, or a disk
        missing.
    """
    source = str(path)
    table, lines, _, _ = _read_table(path, TARGET, what="a target profile has")
    points: dict[int, np.ndarray] = {}
    for row, line in zip(table, lines.tolist(), strict=True):
        disk = row[0]
        if not disk.is_integer() or not 0 <= disk <= n:
            raise InputError(f"{disk:g} is not a disk of this robot (0 to {n})", source=source, line=line, field="disk")
        if int(disk) in points:
            raise InputError(f"disk {int(disk)} is given twice", source=source, line=line, field="disk")
        points[int(disk)] = row[1:4]
    if len(points) != n + 1:
        raise InputError(
            f"{len(points)} disks given, the robot has {n + 1} (0 to {n}): a target profile gives every disk",
            source=source,
        )
    return np.array([points[k] for k in range(n + 1)])
