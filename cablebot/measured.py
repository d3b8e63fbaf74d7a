"""Reading measured robot shapes (CSV): backbone points, optionally cable holes, at any pulls."""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import InputError

REQUIRED = ("pull_mm", "disk", "x_mm", "y_mm", "z_mm")
CABLE = ("cable_x_mm", "cable_y_mm", "cable_z_mm")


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
        """Every disk index must be one of the robot's, 0..n."""
        bad = np.flatnonzero((self.disks < 0) | (self.disks > n))
        if len(bad):
            i = int(bad[0])
            raise InputError(f"{int(self.disks[i])} is not a disk of this robot (0 to {n})", source=self.source,
                             line=int(self.lines[i]), field="disk")


def _number(text: str, source: str, line: int, field: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{text.strip()!r} is not a number", source=source, line=line, field=field) from None
    if not math.isfinite(value):
        raise InputError(f"{text.strip()} is not a finite number", source=source, line=line, field=field)
    return value


def load_measured(path: str | Path) -> Measured:
    """Read a measurement CSV; raises InputError naming the file, the line and the column."""
    path = Path(path)
    source = str(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("no such file", source=source) from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot be read ({e})", source=source) from e
    rows = list(csv.reader(text.splitlines()))
    if not rows or not any(cell.strip() for cell in rows[0]):
        raise InputError(f"no header (expected {','.join(REQUIRED)})", source=source, line=1)
    header = [h.strip() for h in rows[0]]
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise InputError(f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                         f"(the header needs {','.join(REQUIRED)})", source=source, line=1)
    has_cable = [c in header for c in CABLE]
    if any(has_cable) and not all(has_cable):
        raise InputError("give all three cable columns (cable_x_mm, cable_y_mm, cable_z_mm) or none",
                         source=source, line=1)
    columns = list(REQUIRED) + (list(CABLE) if all(has_cable) else [])
    where = [header.index(c) for c in columns]
    values, lines = [], []
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) < len(header):
            raise InputError(f"{len(row)} values, the header has {len(header)}", source=source, line=number)
        record = [_number(row[i], source, number, c) for c, i in zip(columns, where, strict=True)]
        if record[0] < 0:
            raise InputError(f"{record[0]:g} mm is negative: a cable can pull, not push", source=source,
                             line=number, field="pull_mm")
        if not float(record[1]).is_integer():
            raise InputError(f"{record[1]:g} is not a disk index (a whole number)", source=source, line=number,
                             field="disk")
        values.append(record)
        lines.append(number)
    if not values:
        raise InputError("no measurements (only a header)", source=source, line=1)
    table = np.array(values)
    return Measured(source=source, pulls_mm=table[:, 0], disks=table[:, 1].astype(int), points=table[:, 2:5],
                    cable=table[:, 5:8] if table.shape[1] > 5 else None, lines=np.array(lines))


def load_target_profile(path: str | Path, n: int) -> np.ndarray:
    """Read a target profile (a CSV with ``disk,x_mm,y_mm,z_mm``, as ``cablebot solve`` writes):
    one row for each disk 0..n -> (n+1, 3) mm."""
    path = Path(path)
    source = str(path)
    try:
        rows = list(csv.reader(path.read_text(encoding="utf-8").splitlines()))
    except FileNotFoundError:
        raise InputError("no such file", source=source) from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError(f"cannot be read ({e})", source=source) from e
    columns = ("disk", "x_mm", "y_mm", "z_mm")
    header = [h.strip() for h in rows[0]] if rows else []
    missing = [c for c in columns if c not in header]
    if missing:
        raise InputError(f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} "
                         f"(a target profile has {','.join(columns)})", source=source, line=1)
    where = [header.index(c) for c in columns]
    points: dict[int, np.ndarray] = {}
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) < len(header):
            raise InputError(f"{len(row)} values, the header has {len(header)}", source=source, line=number)
        disk, x, y, z = (_number(row[i], source, number, c) for c, i in zip(columns, where, strict=True))
        if not disk.is_integer() or not 0 <= disk <= n:
            raise InputError(f"{disk:g} is not a disk of this robot (0 to {n})", source=source, line=number,
                             field="disk")
        if int(disk) in points:
            raise InputError(f"disk {int(disk)} is given twice", source=source, line=number, field="disk")
        points[int(disk)] = np.array([x, y, z])
    if len(points) != n + 1:
        raise InputError(f"{len(points)} disks given, the robot has {n + 1} (0 to {n}): a target profile "
                         "gives every disk", source=source)
    return np.array([points[k] for k in range(n + 1)])
