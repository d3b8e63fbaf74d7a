"""Reading measured robot shapes and target profiles (CSV). A measured file gives, per row, the
inputs of any robot's cables (held at a pull, pulled with a tension), a backbone point and
optionally cable holes; rows with equal inputs are one configuration. The same bounded reading
(``_header``, ``_numbers``) does the file and the numbers for both kinds of file, so both give
the same messages for the same mistakes."""

from __future__ import annotations

import csv
import difflib
import io
import re
from array import array
from collections.abc import Sequence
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
#: accepted in a target profile, not read (a measured file reads them by the robot's cables).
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
#: pull, cable holes, --register --fit) takes about a minute and under 1 GB (docs/inverse.md);
#: 64 MiB holds 16 times more.
MAX_ROWS = 100_000
#: A number as a person types it (the rule of the command-line options): ASCII digits, one
#: optional point and exponent. float() would also take '1_0', full-width digits and 'nan'.
PLAIN_NUMBER = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?", re.ASCII)


@dataclass(frozen=True)
class Configuration:
    """One set of inputs at which points were measured (rows with equal inputs).

    pulls_mm: cable name -> the pull it is held at (``NAME_pull_mm``, or ``pull_mm``);
    tensions_N: cable name -> the tension it is pulled with (``NAME_tension_N``). A cable in
    neither is free (or held by the caller's ``-d``/``-t``, see ``Measured.with_held``).
    """

    pulls_mm: dict[str, float]
    tensions_N: dict[str, float]

    def label(self) -> str:
        """The inputs in words, for tables and figures: ``A 3 mm, B 0.5 N`` (``free`` for none).

        Returns
        -------
        str
        """
        said = [f"{n} {v:g} mm" for n, v in self.pulls_mm.items()]
        said += [f"{n} {v:g} N" for n, v in self.tensions_N.items()]
        return ", ".join(said) or "free"


@dataclass(frozen=True)
class Measured:
    """Measured points, one row per marker, grouped into configurations (equal inputs).

    configurations: the distinct input sets, in the order of their first row; configuration:
    (M,) each row's index into them; disks: (M,) int; points: (M, 3) backbone points, mm
    (camera frame as read); holes: cable name -> (M, 3) that cable's hole at the row's disk, mm;
    lines: (M,) the file line of every row (for messages).
    """

    source: str
    configurations: tuple[Configuration, ...]
    configuration: np.ndarray
    disks: np.ndarray
    points: np.ndarray
    holes: dict[str, np.ndarray]
    lines: np.ndarray
    #: columns of the file not read: like no known name (a frame number, a time), so not a misspelling
    ignored: tuple[str, ...] = ()
    #: the cable ``pull_mm`` pulls (the one-cable form), else None
    pulled: str | None = None
    #: the file's input columns, in its order (``pull_mm``, ``NAME_pull_mm``, ``NAME_tension_N``)
    columns: tuple[str, ...] = ()
    #: the holes read from the one-cable form's ``cable_x_mm...`` columns (their cable), else None
    cable_columns: str | None = None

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

    def input_table(self) -> tuple[list[str], np.ndarray]:
        """The file's input columns of every row, as read.

        Returns
        -------
        columns : list of str
            ``pull_mm``, ``NAME_pull_mm`` or ``NAME_tension_N``, in the file's order.
        values : numpy.ndarray, shape (M, len(columns))
            mm or N.
        """
        per = np.array([[input_value(c, col, self.pulled) for col in self.columns] for c in self.configurations])
        return list(self.columns), per.reshape(len(self.configurations), len(self.columns))[self.configuration]

    def with_held(self, pulls_mm: dict | None = None, tensions_N: dict | None = None) -> tuple[Configuration, ...]:
        """Every configuration with the cables the file has no column for held at ``pulls_mm`` or
        pulled with ``tensions_N`` (the command line's -d and -t, the same in every row).

        Parameters
        ----------
        pulls_mm, tensions_N : dict of str to float, optional
            By cable name.

        Returns
        -------
        tuple of Configuration
            In the order of ``configurations``; the file's inputs first, then the held ones.

        Raises
        ------
        InputError
            A cable given here that has a column in the file (its inputs are the file's).
        """
        pulls_mm, tensions_N = dict(pulls_mm or {}), dict(tensions_N or {})
        first = self.configurations[0]
        for field, given in (("held_pulls", pulls_mm), ("held_tensions", tensions_N)):
            for name in given:
                if name in first.pulls_mm or name in first.tensions_N:
                    column = next((f" ({c})" for c in self.columns if input_cable(c, self.pulled) == name), "")
                    raise InputError(
                        f"cable {name!r} has a column in {self.source}{column}: its inputs are the file's; "
                        "hold only the cables the file does not give",
                        field=field,
                    )
        return tuple(
            Configuration(pulls_mm=c.pulls_mm | pulls_mm, tensions_N=c.tensions_N | tensions_N)
            for c in self.configurations
        )


def input_cable(column: str, pulled: str | None) -> str:
    """The cable an input column gives: ``pull_mm`` is ``pulled``'s, ``NAME_...`` NAME's.

    Parameters
    ----------
    column : str
        An input column (``pull_mm``, ``NAME_pull_mm`` or ``NAME_tension_N``).
    pulled : str or None
        The cable ``pull_mm`` pulls.

    Returns
    -------
    str
    """
    if column == "pull_mm":
        return str(pulled)
    return column.rsplit("_", 2)[0]


def input_value(c: Configuration, column: str, pulled: str | None) -> float:
    """A configuration's value of an input column (mm or N).

    Parameters
    ----------
    c : Configuration
    column : str
        An input column.
    pulled : str or None
        The cable ``pull_mm`` pulls.

    Returns
    -------
    float
    """
    name = input_cable(column, pulled)
    return c.tensions_N[name] if column.endswith("_tension_N") else c.pulls_mm[name]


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
            f"{shown} is not a finite number within +-{MAX_MM:g} N"
            if field.endswith("_N")
            else f"{shown} is not a finite number of mm within +-{MAX_MM:g} (1,000 km)",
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


def _header(path: str | Path):
    """The file's rows (a csv reader) and its header, read with the bounds of _text and _lines."""
    source = str(path)
    rows = csv.reader(_lines(_text(Path(path), source), source))
    try:
        header = [h.strip() for h in next(rows, [])]
    except csv.Error as e:
        raise InputError(f"not a CSV table ({e})", source=source, line=1) from None
    return rows, header


def _unnamed(header: list[str], source: str) -> None:
    for k, name in enumerate(header, start=1):
        if not name:
            raise InputError(f"column {k} has no name (a comma at the end of the header?)", source=source, line=1)


def _repeated(header: list[str], source: str) -> None:
    repeated = sorted({h for h in header if h and header.count(h) > 1})
    if repeated:
        raise InputError(f"column {repeated[0]} is given twice: which one is meant?", source=source, line=1)


def _numbers(rows, header: list[str], names: list[str], source: str) -> tuple[np.ndarray, np.ndarray]:
    """The ``names`` columns of every row (R, len(names)) and each row's file line (R,); blank
    lines skipped; a row of the wrong length, a number that is not plain, more than MAX_ROWS
    rows are errors naming the line (and the column)."""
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
    return table, np.frombuffer(lines, dtype=np.int64).astype(int)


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
    source = str(path)
    rows, header = _header(path)
    if not any(header):
        raise InputError(f"no header (expected {','.join(columns)})", source=source, line=1)
    ignored = _check_names(header, (*columns, *optional), source, strict)
    _repeated(header, source)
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
    table, lines = _numbers(rows, header, names, source)
    return table, lines, names, ignored


def _whole(value: float, source: str, line: int, field: str, what: str) -> int:
    if not float(value).is_integer():
        raise InputError(f"{value:g} is not {what} (a whole number)", source=source, line=line, field=field)
    return int(value)


#: A measured file's columns about one cable: its input (held at a pull, pulled with a tension),
#: its holes, or the rod's tension in EI/mm^2 (written by a sweep, not read).
CABLE_COLUMN = re.compile(r"(?P<name>.+)_(?P<kind>pull_mm|tension_N|tension_EI_per_mm2|[xyz]_mm)")


@dataclass
class _Columns:
    """What a measured file's header says: its input columns (column -> cable), its hole
    triples (cable -> the three columns), the cable pull_mm pulls, the cable the cable_*_mm
    columns are about, and the columns not read."""

    inputs: dict[str, str]
    holes: dict[str, tuple[str, ...]]
    pulled: str | None
    cable_columns: str | None
    ignored: list[str]


def _measured_columns(header: list[str], cables: Sequence[str], pulled: str | None, source: str) -> _Columns:
    """Sort a measured file's header into inputs, coordinates and holes, refusing an unknown
    cable, a misspelled or half column set, a cable both pulled and tensioned, or a ``pull_mm``
    (or ``cable_x_mm``) whose cable is not said."""
    names = list(cables)
    listed = ", ".join(names)
    known = [*TARGET, "pull_mm", *CABLE, *NOT_READ]
    known += [f"{n}_{k}" for n in names for k in ("pull_mm", "tension_N", "x_mm", "y_mm", "z_mm")]
    inputs: dict[str, str] = {}
    parts: dict[str, list[str]] = {}
    ignored: list[str] = []

    def refuse(message: str, field: str | None = None) -> None:
        raise InputError(message, source=source, line=1, field=field)

    for name in header:
        m = CABLE_COLUMN.fullmatch(name)
        if name in TARGET or name in NOT_READ:
            continue
        if name == "pull_mm":
            inputs[name] = ""  # its cable is settled below
            continue
        if name in CABLE and "cable" not in names:
            parts.setdefault("", []).append(name)
            continue
        if m and m["name"] in names:
            if m["kind"] in ("pull_mm", "tension_N"):
                inputs[name] = m["name"]
            elif m["kind"] != "tension_EI_per_mm2":
                parts.setdefault(m["name"], []).append(name)
            continue
        if m and m["kind"] in ("x_mm", "y_mm", "z_mm") and not _like_cable(m["name"]):
            triple = [f"{m['name']}_{a}_mm" for a in "xyz"]
            if not all(t in header for t in triple):
                refuse(f"unknown column {name!r} (a cable's holes are three columns: {', '.join(triple)})")
        if m and _like_cable(m["name"]):  # cabel_x_mm: the one-cable form's holes misspelled
            close = difflib.get_close_matches(name.lower(), list(CABLE), n=1) or ["cable_" + m["kind"]]
            refuse(f"unknown column {name!r}; did you mean {close[0]!r}?")
        if m:  # another cable's column: say so, suggesting a cable of a like name (s2bb: s2b)
            near = difflib.get_close_matches(m["name"], names, n=1)
            hint = f"; did you mean {near[0] + '_' + m['kind']!r}?" if near else ""
            refuse(f"unknown column {name!r}: no cable named {m['name']!r} (cables: {listed}){hint}")
        lower = {k.lower(): k for k in known}  # X_mm: x_mm; A_pul_mm: A_pull_mm
        close = difflib.get_close_matches(name.lower(), list(lower), n=1)
        if close:
            refuse(f"unknown column {name!r}; did you mean {lower[close[0]]!r}?")
        ignored.append(name)
    holes: dict[str, tuple[str, ...]] = {}
    for cable, given in parts.items():
        three = tuple(f"{cable or 'cable'}_{a}_mm" for a in "xyz")
        if len(given) != 3:
            what = "cable columns" if cable in ("", "cable") else f"hole columns of cable {cable}"
            refuse(f"give all three {what} ({', '.join(three)}) or none")
        holes[cable] = three
    if pulled is not None and pulled not in names:
        raise InputError(f"no cable named {pulled!r} (cables: {listed})", field="cable")
    lone = pulled or (names[0] if len(names) == 1 else None)
    if "pull_mm" in inputs:
        if lone is None:
            refuse(
                f"this robot has cables {listed}: name the cable pull_mm pulls (--cable), "
                "or give each pulled cable's NAME_pull_mm column",
                "pull_mm",
            )
        inputs["pull_mm"] = str(lone)
    cable_columns = None
    if "" in holes:
        if lone is None:
            refuse(
                f"this robot has cables {listed}: whose holes are these? Name the measured cable "
                "(--cable), or give NAME_x_mm,NAME_y_mm,NAME_z_mm columns",
                "cable_x_mm",
            )
        if lone in holes:
            refuse(f"cable {lone}'s holes are given twice (cable_x_mm... and {lone}_x_mm...): which ones are meant?")
        holes[str(lone)] = holes.pop("")
        cable_columns = lone
    elif "cable" in holes:
        cable_columns = "cable"
    by_cable: dict[str, list[str]] = {}
    for column, cable in inputs.items():
        by_cable.setdefault(cable, []).append(column)
    for cable, columns in by_cable.items():
        if len(columns) > 1:
            pulls = [c for c in columns if c.endswith("pull_mm")]
            if len(pulls) > 1:
                refuse(f"cable {cable}'s pull is given twice ({', '.join(pulls)}): which one is meant?")
            refuse(
                f"cable {cable} is both held at a pull ({pulls[0]}) and pulled with a tension "
                f"({cable}_tension_N): give one of the two (a held cable's tension is the model's to find)",
                f"{cable}_tension_N",
            )
    return _Columns(inputs, holes, inputs.get("pull_mm"), cable_columns, ignored)


def load_measured(path: str | Path, cables: Sequence[str], pulled: str | None = None) -> Measured:
    """Read a measurement CSV: input columns, ``disk,x_mm,y_mm,z_mm``, optional hole columns.

    An input column is ``NAME_pull_mm`` (the cable held at that pull) or ``NAME_tension_N`` (pulled
    with that tension); rows with equal inputs form one configuration. The one-cable form
    ``pull_mm`` (with ``cable_x_mm,cable_y_mm,cable_z_mm``) gives ``pulled``'s pull and holes. A
    cable's holes are ``NAME_x_mm,NAME_y_mm,NAME_z_mm``. A cable with no column is free here.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.
    cables : sequence of str
        The robot's cable names (``Spec.names``): a column of another name is refused.
    pulled : str, optional
        The cable ``pull_mm`` and ``cable_*_mm`` are about; default the only cable (a cable named
        ``cable`` has the ``cable_*_mm`` columns in any case).

    Returns
    -------
    Measured
        One row per marker (see the class).

    Raises
    ------
    InputError
        Naming the file, the line and the column: no file, a missing or unknown column (an
        unknown cable), a cable both pulled and tensioned, half a hole triple, ``pull_mm`` with
        several cables and none named, a bad number, a negative pull or tension, a disk that is
        not a whole number, no rows or more than MAX_ROWS.
    """
    from ..kinematic.forward import check_pulls
    from ..robot.loads import check_tension

    source = str(path)
    rows, header = _header(path)
    if not any(header):
        raise InputError(f"no header (expected {','.join(REQUIRED)})", source=source, line=1)
    _unnamed(header, source)
    found = _measured_columns(header, cables, pulled, source)
    _repeated(header, source)
    missing = [c for c in TARGET if c not in header]
    if missing:
        needs = (
            "the header needs pull_mm,disk,x_mm,y_mm,z_mm"
            if "pull_mm" in header or not found.inputs
            else "the header needs disk,x_mm,y_mm,z_mm besides the inputs"
        )
        raise InputError(
            f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)} ({needs})", source=source, line=1
        )
    columns = [c for c in header if c in found.inputs]
    triples = [c for t in found.holes.values() for c in t]
    table, lines = _numbers(rows, header, [*columns, *TARGET, *triples], source)
    if not len(table):
        raise InputError("no measurements (only a header)", source=source, line=1)
    c = len(columns)
    inputs, disk = table[:, :c], table[:, c]
    tensions = np.array([col.endswith("_tension_N") for col in columns], bool)
    bad = np.flatnonzero((inputs < 0).any(axis=1) | (disk != np.floor(disk)))
    if len(bad):  # the first bad row: its inputs before its disk, each by the one rule of its kind
        row, line = int(bad[0]), int(lines[bad[0]])
        for k, column in enumerate(columns):
            try:
                check_tension(float(inputs[row, k])) if tensions[k] else check_pulls([float(inputs[row, k])])
            except InputError as e:
                raise InputError(e.message, source=source, line=line, field=column) from None
        _whole(float(disk[row]), source, line, "disk", "a disk index")
    distinct, first, index = np.unique(inputs, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first, kind="stable")  # configurations in the order of their first row
    rank = np.empty(len(order), int)
    rank[order] = np.arange(len(order))
    configurations = tuple(_configuration(distinct[i], columns, found.inputs) for i in order.tolist())
    holes = {cable: table[:, c + 4 + 3 * k : c + 7 + 3 * k] for k, cable in enumerate(found.holes)}
    return Measured(
        source=source,
        configurations=configurations,
        configuration=rank[np.asarray(index).reshape(-1)],
        disks=disk.astype(int),
        points=table[:, c + 1 : c + 4],
        holes=holes,
        lines=lines,
        ignored=tuple(found.ignored),
        pulled=found.pulled,
        columns=tuple(columns),
        cable_columns=found.cable_columns,
    )


def _configuration(values: np.ndarray, columns: list[str], cables: dict[str, str]) -> Configuration:
    """The configuration of one distinct row of input values."""
    pairs = list(zip(columns, values.tolist(), strict=True))
    return Configuration(
        pulls_mm={cables[col]: float(v) for col, v in pairs if col.endswith("pull_mm")},
        tensions_N={cables[col]: float(v) for col, v in pairs if col.endswith("_tension_N")},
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


@dataclass(frozen=True)
class InputTable:
    """A table of inputs, one set a row (``sweep --inputs``, ``plot --inputs``, track's output).

    Attributes
    ----------
    columns : tuple of str
        The input columns, in the file's order (``NAME_pull_mm``, ``NAME_tension_N``; ``pull_mm``
        for a one-cable robot), read by the rule of a measured file (``input_cable``).
    cables : tuple of str
        The cable of each column.
    values : numpy.ndarray, shape (R, len(columns))
        mm or N.
    lines : numpy.ndarray, shape (R,)
        Each row's line in the file.
    """

    columns: tuple[str, ...]
    cables: tuple[str, ...]
    values: np.ndarray
    lines: np.ndarray

    def __len__(self) -> int:
        return len(self.lines)

    def steps(self) -> list[tuple[dict, dict]]:
        """Each row as (pulls_mm, tensions_N) by cable name, what ``Spec.sweep_steps`` takes.

        Returns
        -------
        list of (dict, dict)
        """
        tensioned = [c.endswith("_tension_N") for c in self.columns]
        return [
            (
                {n: float(v) for n, v, t in zip(self.cables, row, tensioned, strict=True) if not t},
                {n: float(v) for n, v, t in zip(self.cables, row, tensioned, strict=True) if t},
            )
            for row in self.values
        ]


#: Columns of an input table that are not inputs: its row, and what track writes beside them.
INPUT_TABLE_NOT_READ = ("row", "error_mm", "reached")
#: A path's columns (``track``).
PATH_COLUMNS = ("tip_x_mm", "tip_y_mm", "tip_z_mm")
#: A pose's tip normal in a path (optional, all three).
NORMAL_COLUMNS = ("normal_x", "normal_y", "normal_z")


def load_path(path: str | Path) -> tuple[np.ndarray, np.ndarray | None]:
    """Read a path of tip waypoints: ``tip_x_mm,tip_y_mm,tip_z_mm``, optionally a pose's tip
    normal ``normal_x,normal_y,normal_z`` (any length, normalised here) and ``row``.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    tips : numpy.ndarray, shape (W, 3)
        mm.
    normals : numpy.ndarray, shape (W, 3), or None
        Unit tip normals, None without normal columns.

    Raises
    ------
    InputError
        Naming the file, the line and the column: a missing, unknown or repeated column, a
        value that is not a number, no rows, some but not all normal columns, a zero normal.
    """
    source = str(path)
    _rows, header = _header(path)
    given = [c for c in NORMAL_COLUMNS if c in header]
    if given and len(given) != len(NORMAL_COLUMNS):
        raise InputError(f"give all three normal columns ({', '.join(NORMAL_COLUMNS)}) or none", source=source, line=1)
    columns = PATH_COLUMNS + (NORMAL_COLUMNS if given else ()) + (("row",) if "row" in header else ())
    table, lines, _names, _ignored = _read_table(path, columns)
    if not len(lines):
        raise InputError("no waypoints under the header", source=source, line=2)
    if not given:
        return table[:, :3], None
    normals = table[:, 3:6]
    size = np.linalg.norm(normals, axis=1)
    bad = np.flatnonzero(~(size > 1e-12))
    if len(bad):
        raise InputError("the tip normal is the zero vector", source=source, line=int(lines[bad[0]]), field="normal_x")
    return table[:, :3], normals / size[:, None]


def load_inputs(path: str | Path, cables: Sequence[str]) -> InputTable:
    """Read a table of inputs: ``NAME_pull_mm`` and ``NAME_tension_N`` columns (a one-cable
    robot's ``pull_mm`` or ``cable_pull_mm``), and optionally ``row``, one set of inputs a row.

    Parameters
    ----------
    path : str or pathlib.Path
    cables : sequence of str
        The robot's cable names.

    Returns
    -------
    InputTable

    Raises
    ------
    InputError
        Naming the file, the line and the column: no header, an unknown or repeated column, no
        input column, a cable given twice, no rows, a value that is not a number or is below 0.
    """
    source = str(path)
    rows, header = _header(path)
    expected = "NAME_pull_mm and NAME_tension_N columns"
    if not any(header):
        raise InputError(f"no header (expected {expected})", source=source, line=1)
    _unnamed(header, source)
    _repeated(header, source)
    found = _measured_columns(header, cables, None, source)
    for name in header:
        if name not in found.inputs and name not in INPUT_TABLE_NOT_READ:
            raise InputError(
                f"unknown column {name!r} (an input table has {expected}, and optionally row)", source=source, line=1
            )
    columns = [h for h in header if h in found.inputs]
    if not columns:
        raise InputError(f"no input column (expected {expected})", source=source, line=1)
    values, lines = _numbers(rows, header, columns, source)
    if not len(lines):
        raise InputError("no rows of inputs under the header", source=source, line=2)
    below = np.argwhere(values < 0)
    if len(below):
        i, k = below[0]
        what = "a cable cannot push" if columns[k].endswith("_tension_N") else "a pull shortens the cable"
        raise InputError(f"{values[i, k]:g} is below 0 ({what})", source=source, line=int(lines[i]), field=columns[k])
    return InputTable(tuple(columns), tuple(found.inputs[c] for c in columns), values, lines)
