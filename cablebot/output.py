"""Writing results: profile and sweep tables as CSV, summaries as JSON, files atomically."""

from __future__ import annotations

import io
import json
import math
import os
import sys
import tempfile
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from .errors import InputError
from .kinematics import Profile

TIP_COLUMNS = ["pull_mm", "tip_x_mm", "tip_y_mm", "tip_z_mm", "deflection_mm", "tip_bend_deg"]
#: Significant digits in CSV files: 12 keeps picometres on a metre-long robot.
_DIGITS = 12


def _format(value: float) -> str:
    return f"{value:.{_DIGITS}g}" if value != 0 else "0"


def csv_text(columns: list[str], rows, integer_column: int | None = None) -> str:
    """CSV with a header. Numbers get 12 significant digits; ``integer_column`` (an index) holds
    whole numbers, such as disk; a cell that is text is written as it is."""
    out = io.StringIO()
    out.write(",".join(columns) + "\n")
    for row in rows:
        cells = [v if isinstance(v, str) else _format(v) for v in row]
        if integer_column is not None:
            cells[integer_column] = str(int(row[integer_column]))
        out.write(",".join(cells) + "\n")
    return out.getvalue()


def profile_columns(cable_names) -> list[str]:
    """disk, the backbone point, one triple per cable (``<name>_x_mm`` ...), the disk normal."""
    triples = [f"{name}_{axis}_mm" for name in cable_names for axis in "xyz"]
    return ["disk", "x_mm", "y_mm", "z_mm", *triples, "normal_x", "normal_y", "normal_z"]


def cable_holes(shape, name: str = "cable") -> dict:
    """Every cable's holes of a profile or sweep: {name: (..., n+1, 3)} (one cable: ``name``)."""
    return shape.holes if isinstance(shape.holes, dict) else {name: shape.holes}


def tension_column(unit: str) -> str:
    """The tension column's name, with its unit: tension_N, or tension_EI_per_mm2."""
    return "tension_" + unit.replace("/mm^2", "_per_mm2")


def _extra(profile) -> dict:
    """Columns the mechanics model adds (the cable tension), for a profile or None."""
    tension = getattr(profile, "tension", None)
    return {} if tension is None else {tension_column(profile.tension_unit): tension}


def profile_csv(profile, cable_name: str = "cable") -> str:
    """The profile table of ``cablebot solve``: one row per disk, base (0) to tip (n); the
    mechanics model adds the cable tension (the same on every row)."""
    holes = cable_holes(profile, cable_name)
    extra = _extra(profile)
    n1 = len(profile.points)
    disks = np.arange(n1, dtype=float)[:, None]
    rows = np.hstack([disks, profile.points, *holes.values(), profile.normals,
                      *(np.full((n1, 1), v) for v in extra.values())])
    return csv_text(profile_columns(holes) + list(extra), rows, 0)


def tip_csv(pulls_mm, tips, deflection_mm, tip_bend_deg, extra: dict | None = None) -> str:
    """One row per pull: the tip point, its deflection, the tip disk's bend (and ``extra``
    columns, {name: (P,)})."""
    extra = extra or {}
    return csv_text(TIP_COLUMNS + list(extra),
                    np.column_stack([pulls_mm, tips, deflection_mm, tip_bend_deg, *extra.values()]))


def profiles_csv(pulls_mm, points, holes: dict, normals, extra: dict | None = None) -> str:
    """One row per pull and disk: pull_mm followed by the profile columns. points, normals and
    every holes[name] are (P, n+1, 3); ``extra`` columns are {name: (P,)}, one value a pull."""
    extra = extra or {}
    n_p, n1 = points.shape[:2]
    pulls = np.repeat(pulls_mm, n1)[:, None]
    disks = np.tile(np.arange(n1, dtype=float), n_p)[:, None]
    rows = np.hstack([pulls, disks, points.reshape(-1, 3), *(h.reshape(-1, 3) for h in holes.values()),
                      normals.reshape(-1, 3), *(np.repeat(np.asarray(v), n1)[:, None] for v in extra.values())])
    return csv_text(["pull_mm", *profile_columns(holes), *extra], rows, 1)


def profile_summary(profile, solve_time_s: float | None = None, cable_name: str = "cable") -> dict:
    """A JSON-ready summary of one profile (plain floats and lists): one cable or several."""
    holes = cable_holes(profile, cable_name)
    summary = {
        "tip_mm": profile.tip.tolist(),
        "tip_normal": profile.normals[-1].tolist(),
        "tip_deflection_mm": profile.deflection_mm,
        "tip_bend_deg": profile.tip_bend_deg,
        "points_mm": profile.points.tolist(),
        "normals": profile.normals.tolist(),
    }
    if hasattr(profile, "tension"):
        summary = {"pull_mm": profile.pull_mm, "model": "mechanics",
                   "elements_per_segment": profile.elements_per_segment, "tip_cable_mm": profile.holes[-1].tolist()
                   } | summary | {"tension": profile.tension, "tension_unit": profile.tension_unit,
                                  "energy": profile.energy, "energy_unit": profile.energy_unit,
                                  "cable_length_residual_mm": profile.length_residual_mm,
                                  "cable_mm": profile.holes.tolist()}
    elif isinstance(profile, Profile):
        summary = {"pull_mm": profile.pull_mm, "max_pull_mm": profile.max_pull_mm,
                   "cable_length_mm": float(np.linalg.norm(np.diff(profile.holes, axis=0), axis=1).sum()),
                   "tip_cable_mm": profile.holes[-1].tolist()} | summary | {
            "max_cable_residual_mm": profile.max_residual_mm,
            "newton_iterations": int(profile.iterations.max()), "warnings": list(profile.warnings),
            "cable_mm": profile.holes.tolist()}
    else:
        summary = {"pulls_mm": dict(profile.pulls_mm)} | summary | {
            "max_cable_residual_mm": profile.max_residual_mm,
            "slack_mm": dict(profile.slack_mm),
            "cables_mm": {name: h.tolist() for name, h in holes.items()}}
    if solve_time_s is not None:
        summary["solve_time_s"] = solve_time_s
    return summary


def json_text(document) -> str:
    """JSON with numpy values made plain; NaN and infinities are refused rather than written."""
    def plain(value):
        if isinstance(value, np.ndarray):
            return value.tolist()
        if isinstance(value, (np.floating, np.integer)):
            return value.item()
        raise TypeError(f"cannot write {type(value).__name__} as JSON")
    return json.dumps(document, indent=2, allow_nan=False, default=plain) + "\n"


@contextmanager
def atomic_file(path: Path, mode: str = "w"):
    """Open a temporary file beside ``path``; on success rename it to ``path``, else remove it.

    An interrupted or failed run (an exception, Ctrl-C) leaves no half-written file.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    except OSError as e:
        raise InputError(f"cannot write here ({e.strerror})", source=str(path)) from e
    try:
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes it private; a result file is not
        with os.fdopen(fd, mode, **({} if "b" in mode else {"encoding": "utf-8", "newline": ""})) as f:
            yield f
        os.replace(tmp, path)
    except BaseException:
        with _ignored():
            os.unlink(tmp)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def _ignored():
    try:
        yield
    except OSError:
        pass


def write_text(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically, or to stdout when ``path`` is ``-``."""
    if str(path) == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
        return
    with atomic_file(Path(path)) as f:
        f.write(text)


def number_text(value: float) -> str:
    """A pull for a file name: 15 -> '15', 2.5 -> '2.5'."""
    return f"{value:g}" if math.isfinite(value) else str(value)
