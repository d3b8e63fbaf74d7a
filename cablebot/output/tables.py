"""Result tables as CSV: a profile, a sweep's tip path and profiles (streamed chunk by chunk).

A number below 1e4 in magnitude is written to 14 significant digits (``%.14g``; zero is ``0``),
a larger one exactly (``repr``: the shortest text that reads back as the same float), so a
cable-length constraint recomputed from a written file holds to 1e-9 mm at every accepted robot
size: a coordinate below 1e4 mm moves at most 5e-11 mm, a cable length at most 2e-10 mm.
(12 digits held it only below about 1 m of robot.) Tables are formatted a chunk of rows at a
time: big chunks in numpy (output/g14.py, the same bytes as ``%``), small ones by one ``%``
operation on a whole row template, so a sweep of a million pulls is written at a steady pace and
in bounded memory (see ``SweepTables``).
"""

from __future__ import annotations

import io
from dataclasses import dataclass, field

import numpy as np

TIP_COLUMNS = ["pull_mm", "tip_x_mm", "tip_y_mm", "tip_z_mm", "deflection_mm", "tip_bend_deg"]


#: Significant digits of a number below EXACT_FROM in magnitude: 14 is the most that C's
#: float formatting does on its fast path (15 and more take twice the time, and formatting is
#: about half a big sweep's time: bench/bench_sweep.py).
DIGITS = 14
#: From this magnitude on, numbers are written exactly (a coordinate of a robot longer than
#: 10 m needs more than 14 digits to keep 1e-10 mm).
EXACT_FROM = 1e4
_G = f"%.{DIGITS}g"


def _format(value) -> str:
    """One cell: a whole number as it is, a float by the rule of the module (-0.0 as 0)."""
    if isinstance(value, int):  # a bool as 1 or 0
        return str(int(value))
    value = float(value) + 0.0
    return _G % value if abs(value) < EXACT_FROM else repr(value)


def _cell_format(values: np.ndarray) -> str:
    """The format of every float cell of a block: 14 digits, or exact when one of them is
    EXACT_FROM or larger in magnitude (or not finite: repr writes nan and inf as %g does)."""
    return _G if values.size == 0 or np.abs(values).max() < EXACT_FROM else "%r"


#: Rows formatted per call: bounds the memory of a chunk (about 150 bytes of text and 11
#: Python floats a row) while keeping the per-call cost small; g14's arrays for this many rows
#: stay within a core's cache (2 MiB here): 20,000 rows a call took a tenth more time.
_ROWS_PER_CHUNK = 5_000
#: From this many cells on, a chunk is formatted by output/g14.py, in numpy (its tables take
#: about 6 ms to build, once; below, Python's ``%`` is as quick): a solve's profile is not.
_G14_FROM = 5_000


def _g14_rows(table: np.ndarray) -> str:
    from .g14 import g14_rows  # by big tables only

    return g14_rows(table)


def _numeric_text(table: np.ndarray, integer_columns=()):
    """Rows of a numeric table (R, C) as CSV lines, in chunks of text; ``integer_columns`` hold
    whole numbers (a disk, a 1/0 flag). Each chunk is formatted at once: by g14 when it is big
    and every cell is written with 14 digits (a whole number below 1e14 is the same text by %d
    and %.14g), else by one ``%`` formatting, which does the work in C; adding 0.0 turns -0.0
    into 0 as ``_format`` writes it."""
    table = np.asarray(table, dtype=float)
    floats = [c for c in range(table.shape[1]) if c not in integer_columns]  # (np.setdiff1d imports numpy.ma)
    for start in range(0, len(table), _ROWS_PER_CHUNK):
        chunk = table[start : start + _ROWS_PER_CHUNK] + 0.0
        fmt, whole = _cell_format(chunk[:, floats]), chunk[:, list(integer_columns)]
        if fmt == _G and chunk.size >= _G14_FROM and np.all(np.abs(whole) < 1e14) and np.all(whole == np.trunc(whole)):
            yield _g14_rows(chunk)
            continue
        cells = [fmt] * table.shape[1]
        for column in integer_columns:
            cells[column] = "%d"
        yield ((",".join(cells) + "\n") * len(chunk)) % tuple(chunk.ravel().tolist())


def csv_text(columns: list[str], rows, integer_column: int | None = None) -> str:
    """CSV with a header; numbers by the rule of the module (14 significant digits, exact from
    1e4 on), a text cell as it is.

    Parameters
    ----------
    columns : list of str
    rows : numpy.ndarray, shape (R, c), or iterable of rows
    integer_column : int, optional
        Index of a column of whole numbers, such as disk.

    Returns
    -------
    str
    """
    header = ",".join(columns) + "\n"
    if isinstance(rows, np.ndarray) and rows.dtype.kind in "fiu":
        whole = () if integer_column is None else (integer_column,)
        return header + "".join(_numeric_text(rows.reshape(-1, len(columns)), whole))
    out = io.StringIO()
    out.write(header)
    for row in rows:
        cells = [v if isinstance(v, str) else _format(v) for v in row]
        if integer_column is not None:
            cells[integer_column] = str(int(row[integer_column]))
        out.write(",".join(cells) + "\n")
    return out.getvalue()


def profile_columns(cable_names) -> list[str]:
    """The profile table's header: disk, the backbone point, one triple per cable, the disk normal.

    Parameters
    ----------
    cable_names : iterable of str

    Returns
    -------
    list of str
        ``disk, x_mm, y_mm, z_mm, <name>_x_mm ..., normal_x, normal_y, normal_z``.
    """
    triples = [f"{name}_{axis}_mm" for name in cable_names for axis in "xyz"]
    return ["disk", "x_mm", "y_mm", "z_mm", *triples, "normal_x", "normal_y", "normal_z"]


def tension_column(unit: str) -> str:
    """The tension column's name, with its unit.

    Parameters
    ----------
    unit : str
        ``N`` or ``EI/mm^2``.

    Returns
    -------
    str
        ``tension_N`` or ``tension_EI_per_mm2``.
    """
    return "tension_" + unit.replace("/mm^2", "_per_mm2")


def tension_columns(shape) -> dict:
    """The columns the rod model adds, {name: tension}: ``tension_N`` for one cable, else one
    ``NAME_tension_N`` per cable (``tension_EI_per_mm2`` without E); none for the kinematic model.

    Parameters
    ----------
    shape : api.Shape

    Returns
    -------
    dict of str to float
    """
    if shape.model != "mechanics":
        return {}
    unit = tension_column(shape.tension_unit)
    if shape.single:
        return {unit: next(iter(shape.cables.values())).tension}
    return {f"{name}_{unit}": c.tension for name, c in shape.cables.items()}


def profile_csv(shape) -> str:
    """The profile table of ``cablebot solve``: one row per disk, base (0) to tip (n).

    The mechanics model adds the cable tension (the same on every row); the last column,
    ``physical``, is 1 when the shape is physically possible (nothing below the base plane, no
    disks through each other: no warnings), else 0, on every row, as tip.csv has it per pull.

    Parameters
    ----------
    shape : api.Shape

    Returns
    -------
    str
    """
    extra = tension_columns(shape)
    n1 = len(shape.points)
    disks = np.arange(n1, dtype=float)[:, None]
    extra["physical"] = 0.0 if shape.warnings else 1.0
    rows = np.hstack(
        [disks, shape.points, *shape.holes.values(), shape.normals, *(np.full((n1, 1), v) for v in extra.values())]
    )
    return csv_text(profile_columns(shape.holes) + list(extra), rows, 0)


def tip_csv(pulls_mm, tips, deflection_mm, tip_bend_deg, extra: dict | None = None) -> str:
    """One row per pull: the tip point, its deflection, the tip disk's bend, and ``extra`` columns.

    Parameters
    ----------
    pulls_mm : array_like, shape (P,)
    tips : numpy.ndarray, shape (P, 3)
        mm.
    deflection_mm : array_like, shape (P,)
    tip_bend_deg : array_like, shape (P,)
    extra : dict of str to array_like, shape (P,), optional

    Returns
    -------
    str
    """
    extra = extra or {}
    return csv_text(
        TIP_COLUMNS + list(extra), np.column_stack([pulls_mm, tips, deflection_mm, tip_bend_deg, *extra.values()])
    )


def profiles_columns(cable_names, extra_names=(), key: str = "pull_mm") -> list[str]:
    """The profiles.csv header: pull_mm (or ``key``), then the profile columns, then ``extra_names``.

    Parameters
    ----------
    cable_names : iterable of str
    extra_names : iterable of str, optional
    key : str, optional
        The first column: ``pull_mm``, or ``row`` for a table of inputs (sweep --inputs).

    Returns
    -------
    list of str
    """
    return [key, *profile_columns(cable_names), *extra_names]


def profiles_table(pulls_mm, points, holes: dict, normals, extra: dict) -> np.ndarray:
    """profiles.csv's numbers of some pulls: pull, disk, then the profile columns and the extra
    ones (-0.0 as 0).

    Parameters
    ----------
    pulls_mm : array_like, shape (P,)
    points, normals : numpy.ndarray, shape (P, n+1, 3)
    holes : dict of str to numpy.ndarray, shape (P, n+1, 3)
    extra : dict of str to array_like, shape (P,)

    Returns
    -------
    numpy.ndarray, shape (P * (n+1), 2 + cells)
    """
    n_p, n1 = points.shape[:2]
    parts = [
        points,
        *holes.values(),
        normals,
        *(np.repeat(np.asarray(v, float)[:, None, None], n1, 1) for v in extra.values()),
    ]
    table = np.empty((n_p, n1, 2 + sum(part.shape[2] for part in parts)))
    table[:, :, 0] = np.asarray(pulls_mm, float)[:, None]
    table[:, :, 1] = np.arange(n1)
    table[:, :, 2:] = np.concatenate(parts, axis=2)
    table += 0.0
    return table.reshape(n_p * n1, -1)


def _profiles_rows(table: np.ndarray) -> str:
    """profiles.csv rows from their table (``profiles_table``): by g14 when it is big and every
    number is written with 14 digits; else the pull by ``_format``, the disk as a whole number and the
    other cells by one ``%`` operation, in the block's format."""
    pulls, cells = table[:, 0], table[:, 2:]
    fmt = _cell_format(cells)
    if fmt == _G and _cell_format(pulls) == _G and table.size >= _G14_FROM:
        return _g14_rows(table)
    values = table.astype(object)
    values[:, 0] = [_format(p) for p in pulls.tolist()]
    line = "%s,%d," + ",".join([fmt] * cells.shape[1]) + "\n"
    return (line * len(table)) % tuple(values.ravel().tolist())


def profiles_csv(pulls_mm, points, holes: dict, normals, extra: dict | None = None) -> str:
    """One row per pull and disk: pull_mm followed by the profile columns.

    Parameters
    ----------
    pulls_mm : array_like, shape (P,)
    points, normals : numpy.ndarray, shape (P, n+1, 3)
        Backbone points (mm) and disk normals.
    holes : dict of str to numpy.ndarray, shape (P, n+1, 3)
        mm.
    extra : dict of str to array_like, shape (P,), optional
        One value a pull.

    Returns
    -------
    str
    """
    extra = extra or {}
    out = io.StringIO()
    zeros = np.zeros(len(points))
    SweepTables(io.StringIO(), out, list(holes), list(extra)).add(
        SweepRows(np.asarray(pulls_mm, float), points, holes, normals, zeros, zeros, extra)
    )
    return out.getvalue()


@dataclass(frozen=True)
class SweepRows:
    """The rows of some pulls of a sweep, as every sweep writer takes them (CSV, npz, parquet).

    pulls_mm (P,); points, normals (P, n+1, 3): backbone points (mm) and disk normals;
    holes {cable: (P, n+1, 3)} mm; deflection_mm, tip_bend_deg (P,); extra {name: (P,)} (a column
    of both tables); flags {name: (P,) bool} (tip table only, 1 or 0); labels {name: (P,) str}
    (tip table only, text such as a friction branch).
    """

    pulls_mm: np.ndarray
    points: np.ndarray
    holes: dict
    normals: np.ndarray
    deflection_mm: np.ndarray
    tip_bend_deg: np.ndarray
    extra: dict = field(default_factory=dict)
    flags: dict = field(default_factory=dict)
    labels: dict = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.pulls_mm)

    def part(self, rows: slice) -> SweepRows:
        """These rows' share ``rows`` (a chunk to write).

        Parameters
        ----------
        rows : slice

        Returns
        -------
        SweepRows
        """

        def cut(table: dict) -> dict:
            return {k: np.asarray(v)[rows] for k, v in table.items()}

        return SweepRows(
            np.asarray(self.pulls_mm)[rows],
            self.points[rows],
            cut(self.holes),
            self.normals[rows],
            np.asarray(self.deflection_mm)[rows],
            np.asarray(self.tip_bend_deg)[rows],
            cut(self.extra),
            cut(self.flags),
            cut(self.labels),
        )


class SweepTables:
    """tip.csv and profiles.csv of a sweep, written to two open text files chunk by chunk, as
    the pulls are solved: memory stays bounded by a chunk whatever the number of pulls.

    ``add`` takes the arrays of some pulls: points, normals, holes[name] (P, n+1, 3) mm,
    deflection and bend (P,), extra {name: (P,)} (in both tables), flags {name: (P,) bool}
    (tip.csv only, as 1 or 0), labels {name: (P,) str} (tip.csv only, text such as a friction
    branch; their names in ``label_names``). ``rows`` counts the pulls whose rows are written, and
    ``on_written(rows)`` is called each time it grows (a progress bar that counts written work).
    ``key`` names the first column (``pull_mm``; ``row`` for a table of inputs, whose values
    ``SweepRows.pulls_mm`` then holds).
    """

    def __init__(
        self,
        tip_file,
        profiles_file,
        cable_names,
        extra_names=(),
        flag_names=(),
        on_written=None,
        label_names=(),
        key: str = "pull_mm",
    ) -> None:
        self.tip_file, self.profiles_file = tip_file, profiles_file
        self.rows = 0
        self.on_written = on_written
        names = [key, *TIP_COLUMNS[1:], *extra_names, *flag_names, *label_names]
        tip_file.write(",".join(names) + "\n")
        profiles_file.write(",".join(profiles_columns(cable_names, extra_names, key)) + "\n")

    def _advance(self, rows: int) -> None:
        if rows != self.rows:
            self.rows = rows
            if self.on_written is not None:
                self.on_written(rows)

    def add(self, rows: SweepRows) -> None:
        """Write the rows of some pulls.

        Parameters
        ----------
        rows : SweepRows
        """
        points, extra, flags, labels = rows.points, rows.extra, rows.flags, rows.labels
        pulls = np.asarray(rows.pulls_mm, float)
        table = np.column_stack(
            [
                pulls,
                points[:, -1],
                rows.deflection_mm,
                rows.tip_bend_deg,
                *extra.values(),
                *(np.asarray(v, dtype=float) for v in flags.values()),
            ]
        )
        done = 0
        for text in _numeric_text(table, range(table.shape[1] - len(flags), table.shape[1])):
            if labels:  # text cells after the numbers, row by row (rod sweeps: thousands of rows at most)
                lines = text.splitlines()
                cells = zip(*(np.asarray(v)[done : done + len(lines)].tolist() for v in labels.values()), strict=True)
                text = "".join(f"{line},{','.join(c)}\n" for line, c in zip(lines, cells, strict=True))
                done += len(lines)
            self.tip_file.write(text)
        step = max(1, _ROWS_PER_CHUNK // points.shape[1])
        for start in range(0, len(pulls), step):
            part = rows.part(slice(start, start + step))
            table = profiles_table(part.pulls_mm, part.points, part.holes, part.normals, part.extra)
            self.profiles_file.write(_profiles_rows(table))
        self._advance(self.rows + len(pulls))  # once a call


def number_text(value: float) -> str:
    """A number for a file name, every digit kept so that distinct pulls give distinct names.

    Parameters
    ----------
    value : float

    Returns
    -------
    str
        15 -> '15', 2.5 -> '2.5', 1.0000001 -> '1.0000001' (the shortest text that reads back).
    """
    value = float(value)
    if value.is_integer() and abs(value) < 1e16:
        return str(int(value))
    return repr(value)
