"""track: the inputs that carry the tip along a path of waypoints, each solved from the last.

The first waypoint is reached as ``reach`` would (the kinematic model's certified one-cable
search or its grid over several cables; the rod's search from a few starts); every later one
by Gauss-Newton from the inputs before it on one warm solver (its tangent the slope), with a
local bounded search where that falls short, so that the table of inputs is continuous. A
waypoint left further than ``tol_mm`` is unreached: its closest inputs are kept and the next
waypoint starts from them.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .reach_rod import InputSearch

#: A waypoint is reached when the tip comes this close, mm.
TRACK_TOL_MM = 1e-6
#: With a pose, and when the tip normal comes this close, degrees.
TRACK_TOL_DEG = 1e-6
#: The default weight of a pose's normal miss, mm per unit of |n - n_target| (as reach's --weight).
WEIGHT_MM = 10.0


@dataclass(frozen=True)
class Track:
    """The inputs along a path.

    Attributes
    ----------
    names : list of str
        The cables that act.
    kind : str
        "tension" (N) or "pull" (given pulls, mm).
    inputs : numpy.ndarray, shape (W, m)
        Each waypoint's inputs, in the order of ``names``.
    tips : numpy.ndarray, shape (W, 3)
        The tips reached, mm.
    errors_mm : numpy.ndarray, shape (W,)
        Each tip's distance to its waypoint.
    reached : numpy.ndarray of bool, shape (W,)
    shapes_solved : int
    normals : numpy.ndarray, shape (W, 3), or None
        With a pose: the tip normals reached.
    angle_errors_deg : numpy.ndarray, shape (W,), or None
        With a pose: each tip normal's angle to its waypoint's.
    """

    names: list
    kind: str
    inputs: np.ndarray
    tips: np.ndarray
    errors_mm: np.ndarray
    reached: np.ndarray
    shapes_solved: int
    normals: np.ndarray | None = None
    angle_errors_deg: np.ndarray | None = None

    @property
    def unreached(self) -> list[int]:
        """The waypoints not reached, by index from 0."""
        return [int(i) for i in np.flatnonzero(~self.reached)]


def track(
    spec,
    names: list[str],
    path,
    model: str = "kinematic",
    kind: str = "pull",
    upper: float | None = None,
    elements: int | None = None,
    settings=None,
    progress: Callable[[int, int], None] | None = None,
    tol_mm: float = TRACK_TOL_MM,
    normals=None,
    weight_mm: float = WEIGHT_MM,
) -> Track:
    """The inputs of the named cables that bring the tip to each waypoint in turn.

    Parameters
    ----------
    spec : api.Spec
    names : list of str
        The cables that act (the others free).
    path : array_like, shape (W, 3)
        Waypoints, mm.
    model : str, optional
        "kinematic" or "mechanics".
    kind : str, optional
        "pull" or (mechanics) "tension".
    upper : float, optional
        The inputs' upper bound, N or mm (the kinematic model: at most each cable's largest pull).
    elements : int, optional
    settings : rod.RodSettings, optional
    progress : callable, optional
        ``progress(done, total)`` after each waypoint.
    tol_mm : float, optional
        The distance that counts as reached.
    normals : array_like, shape (W, 3), optional
        A pose: each waypoint's tip normal too (any length), its miss weighed as ``Target``
        weighs it; reached also needs the normal within ``TRACK_TOL_DEG``.
    weight_mm : float, optional
        With normals: mm of error per unit of normal mismatch |n - n_target|.

    Returns
    -------
    Track

    Raises
    ------
    InputError
        No waypoints, an unknown cable, tensions with the kinematic model, normals not one
        nonzero vector a waypoint, a weight not above 0.
    """
    points = np.asarray(path, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or not len(points):
        raise InputError("expected waypoints (W, 3), mm", field="path")
    unit = None
    if normals is not None:
        unit = np.asarray(normals, dtype=float)
        size = np.linalg.norm(unit, axis=1) if unit.ndim == 2 else None
        if unit.shape != points.shape or size is None or not (size > 1e-12).all() or not np.isfinite(unit).all():
            raise InputError("expected a nonzero tip normal (W, 3) for every waypoint", field="normals")
        if not (math.isfinite(weight_mm) and weight_mm > 0):
            raise InputError(f"{weight_mm} is not a weight in mm (> 0)", field="weight_mm")
        unit = unit / size[:, None]
    if model == "kinematic" and kind != "pull":
        raise InputError("the kinematic model has no forces: its inputs are pulls", field="inputs")
    known = spec.names
    for name in names:
        if name not in known:
            raise InputError(f"no cable named {name!r} (cables: {', '.join(known)})", field="names")
    m = len(names)
    high = np.full(m, np.inf if upper is None else float(upper))
    if model == "kinematic":
        from ..kinematic.forward import max_pull

        by_name = {c.name: c for c in spec.cables}
        largest = [by_name[n].given_pull(max_pull(spec.robot, by_name[n].routing)) for n in names]
        high = np.minimum(high, largest)
    search = InputSearch(spec, names, kind, model, elements, settings, None if unit is None else weight_mm)
    targets = points if unit is None else np.hstack([points, weight_mm * unit])
    first = None if unit is None else unit[0]
    x = _first(spec, names, targets[0], first, weight_mm, model, kind, upper, elements, settings, search, high)
    inputs, tips, reached_normals = [], [], []
    enough = tol_mm if unit is None else min(tol_mm, weight_mm * math.radians(TRACK_TOL_DEG))
    for i, target in enumerate(targets):
        _distance, x = search.follow(x, target, high, enough)
        shape = search.at(x)
        inputs.append(x.copy())
        tips.append(shape.tip.copy())
        reached_normals.append(shape.normals[-1].copy())
        if progress is not None:
            progress(i + 1, len(points))
    tips_mm = np.array(tips)
    errors_mm = np.linalg.norm(tips_mm - points, axis=1)
    reached = errors_mm <= tol_mm
    angles = None
    if unit is not None:
        got = np.array(reached_normals)
        # the angle from |cross| and dot: accurate at the small angles the tolerance asks of it
        angles = np.degrees(np.arctan2(np.linalg.norm(np.cross(got, unit), axis=1), np.sum(got * unit, axis=1)))
        reached &= angles <= TRACK_TOL_DEG
    return Track(
        names=list(names),
        kind=kind,
        inputs=np.array(inputs),
        tips=tips_mm,
        errors_mm=errors_mm,
        reached=reached,
        shapes_solved=search.count,
        normals=None if unit is None else np.array(reached_normals),
        angle_errors_deg=angles,
    )


def _first(spec, names, target, normal, weight_mm, model, kind, upper, elements, settings, search, high) -> np.ndarray:
    """The inputs of the first waypoint: the kinematic one-cable reach (certified), else the
    best of local searches from a few starts (as the rod's reach)."""
    lone = len(spec.cables) == 1 and spec.cables[0].last_disk(spec.robot) == spec.robot.n
    if model == "kinematic" and lone and names == [spec.cables[0].name]:
        from .reach import Target, reach_lone_cable

        goal = Target(tip_mm=target[:3], normal=normal, weight_mm=weight_mm if normal is not None else 0.0)
        found, _shape = reach_lone_cable(spec, goal)
        return np.minimum(np.array([found.pull_mm]), high)
    return search.from_starts(target, high)[1]
