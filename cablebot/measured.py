"""Reading measured robot shapes and target profiles (CSV): backbone points, optionally cable
holes, at any pulls. One reader (``_read_table``) does the file, the header and the numbers for
both kinds of file, so both give the same messages for the same mistakes."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError

REQUIRED = ("pull_mm", "disk", "x_mm", "y_mm", "z_mm")
CABLE = ("cable_x_mm", "cable_y_mm", "cable_z_mm")
TARGET = ("disk", "x_mm", "y_mm", "z_mm")
#: Largest coordinate or pull accepted, mm (1,000 km). Beyond it squared distances in the
#: registration and the errors overflow or lose every digit a robot needs (a double holds about
#: 1e-7 mm at 1e9 mm).
MAX_MM = 1e9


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
            raise InputError(f"{int(self.disks[i])} is not a disk of this robot (0 to {n})", source=self.source,
                             line=int(self.lines[i]), field="disk")


def _number(text: str, source: str, line: int, field: str) -> float:
    shown = text.strip() if len(text) <= 40 else text.strip()[:40] + "..."
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{shown!r} is not a number", source=source, line=line, field=field) from None
    if not abs(value) <= MAX_MM:  # also NaN
        raise InputError(f"{shown} is not a finite number of mm within +-{MAX_MM:g} (1,000 km)", source=source,
                         line=line, field=field)
    return value


def _read_table(path: str | Path, columns: tuple[str, ...], optional: tuple[str, ...] = (),
               what: str = "the header needs") -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Read a CSV of numbers with a header: the ``columns`` (all required) and the ``optional``
    group (all or none), in any order, among other columns that are ignored.

    Returns the table (R, c) of those columns in that order, the file line of every row (R,),
    and the names of the columns read. A UTF-8 byte-order mark (as spreadsheets write) is
    allowed; blank lines are skipped. Raises InputError naming the file, the line and the column.
    """
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise InputError("no such file", source=source) from None
    except IsADirectoryError:
        raise InputError("is a folder, not a CSV file", source=source) from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot be read ({e})", source=source) from e
    rows = list(csv.reader(text.splitlines()))
    if not rows or not any(cell.strip() for cell in rows[0]):
        raise InputError(f"no header (expected {','.join(columns)})", source=source, line=1)
    header = [h.strip() for h in rows[0]]
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                         f"({what} {','.join(columns)})", source=source, line=1)
    has = [c in header for c in optional]
    if any(has) and not all(has):
        raise InputError(f"give all three cable columns ({', '.join(optional)}) or none", source=source, line=1)
    names = list(columns) + (list(optional) if all(has) and optional else [])
    where = [header.index(c) for c in names]
    values, lines = [], []
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) < len(header):
            raise InputError(f"{len(row)} values, the header has {len(header)}", source=source, line=number)
        values.append([_number(row[i], source, number, c) for c, i in zip(names, where, strict=True)])
        lines.append(number)
    table = np.array(values, dtype=float).reshape(len(values), len(names))
    return table, np.array(lines, dtype=int), names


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
        Naming the file, the line and the column: no file, a missing column, a bad number, a
        negative pull, a disk that is not a whole number, or no rows.
    """
    source = str(path)
    table, lines, names = _read_table(path, REQUIRED, CABLE)
    if not len(table):
        raise InputError("no measurements (only a header)", source=source, line=1)
    for (pull, disk), line in zip(table[:, :2].tolist(), lines.tolist(), strict=True):
        if pull < 0:
            raise InputError(f"{pull:g} mm is negative: a cable can pull, not push", source=source, line=line,
                             field="pull_mm")
        _whole(disk, source, line, "disk", "a disk index")
    disks = table[:, 1].astype(int)
    return Measured(source=source, pulls_mm=table[:, 0], disks=disks, points=table[:, 2:5],
                    cable=table[:, 5:8] if len(names) > 5 else None, lines=lines)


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
    table, lines, _ = _read_table(path, TARGET, what="a target profile has")
    points: dict[int, np.ndarray] = {}
    for row, line in zip(table, lines.tolist(), strict=True):
        disk = row[0]
        if not disk.is_integer() or not 0 <= disk <= n:
            raise InputError(f"{disk:g} is not a disk of this robot (0 to {n})", source=source, line=line,
                             field="disk")
        if int(disk) in points:
            raise InputError(f"disk {int(disk)} is given twice", source=source, line=line, field="disk")
        points[int(disk)] = row[1:4]
    if len(points) != n + 1:
        raise InputError(f"{len(points)} disks given, the robot has {n + 1} (0 to {n}): a target profile "
                         "gives every disk", source=source)
    return np.array([points[k] for k in range(n + 1)])
