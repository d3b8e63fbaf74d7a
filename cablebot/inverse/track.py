"""track: the inputs that carry the tip along a path of waypoints, each solved from the last.

The first waypoint is reached as ``reach`` would (the kinematic model's certified one-cable
search or its grid over several cables; the rod's search from a few starts); every later one
by Gauss-Newton from the inputs before it on one warm solver (its tangent the slope), with a
local bounded search where that falls short, so that the table of inputs is continuous. A
waypoint left further than ``tol_mm`` is unreached: its closest inputs are kept and the next
waypoint starts from them.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .reach_rod import InputSearch

#: A waypoint is reached when the tip comes this close, mm.
TRACK_TOL_MM = 1e-6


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
    """

    names: list
    kind: str
    inputs: np.ndarray
    tips: np.ndarray
    errors_mm: np.ndarray
    reached: np.ndarray
    shapes_solved: int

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

    Returns
    -------
    Track

    Raises
    ------
    InputError
        No waypoints, an unknown cable, tensions with the kinematic model.
    """
    points = np.asarray(path, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or not len(points):
        raise InputError("expected waypoints (W, 3), mm", field="path")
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
    search = InputSearch(spec, names, kind, model, elements, settings)
    x = _first(spec, names, points[0], model, kind, upper, elements, settings, search, high)
    inputs, tips, errors = [], [], []
    for i, target in enumerate(points):
        distance, x = search.follow(x, target, high, tol_mm)
        inputs.append(x.copy())
        tips.append(search.at(x).tip.copy())
        errors.append(distance)
        if progress is not None:
            progress(i + 1, len(points))
    errors_mm = np.array(errors)
    return Track(
        names=list(names),
        kind=kind,
        inputs=np.array(inputs),
        tips=np.array(tips),
        errors_mm=errors_mm,
        reached=errors_mm <= tol_mm,
        shapes_solved=search.count,
    )


def _first(spec, names, target, model, kind, upper, elements, settings, search, high) -> np.ndarray:
    """The inputs of the first waypoint: the kinematic one-cable reach (certified), else the
    best of local searches from a few starts (as the rod's reach)."""
    lone = len(spec.cables) == 1 and spec.cables[0].last_disk(spec.robot) == spec.robot.n
    if model == "kinematic" and lone and names == [spec.cables[0].name]:
        from .reach import Target, reach_lone_cable

        found, _shape = reach_lone_cable(spec, Target(tip_mm=target))
        return np.minimum(np.array([found.pull_mm]), high)
    return search.from_starts(target, high)[1]
