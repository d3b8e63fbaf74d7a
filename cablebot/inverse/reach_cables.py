"""reach with several cables: the pulls of the named cables that bring the tip closest to a point.

The other cables stay free (cablebot/cables.py). Not certified: the pulls are searched on a grid
over the box [0, each cable's largest pull alone], sets of pulls that no shape satisfies
together are skipped, and the best grid points are refined by a projected Gauss-Newton
iteration with the tip's derivatives from the KKT system (sensitivity.cables_tip_jacobian).
Numpy only.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kinematic.cables import CablesProfile, ConflictingPullsError, solve_cables, solve_cables_many
from ..kinematic.forward import max_pull
from ..robot.model import check_uniform
from .sensitivity import cables_tip_jacobian

#: Grid points per pulled cable (one, two or three cables).
_GRID = {1: 17, 2: 5, 3: 4}
#: Grid points refined, and Gauss-Newton iterations each.
_STARTS, _ITERATIONS = 4, 40


@dataclass(frozen=True)
class CablesReach:
    """The pulls found ({name: mm}: given pulls, each cable's pull law inverted), the shape there
    (cables.CablesProfile, at the effective pulls), the tip's distance to the target (mm), and the
    number of shapes solved. ``certified`` is always False here."""

    pulls_mm: dict
    profile: CablesProfile
    distance_mm: float
    evaluations: int
    certified: bool = False


def _solve_sets(robot, cables, sets: list[dict]) -> list[CablesProfile | None]:
    """Shapes of every set of pulls (None where the pulls conflict): in one batch, or set by set
    when some set fails."""
    try:
        return list(solve_cables_many(robot, cables, sets, explain=False))
    except ConflictingPullsError:
        out: list[CablesProfile | None] = []
        for s in sets:
            try:
                out.append(solve_cables_many(robot, cables, [s], explain=False)[0])
            except ConflictingPullsError:
                out.append(None)
        return out


def reach_cables(robot, cables, names: list[str], tip) -> CablesReach:
    """The pulls of the named cables (the others free) whose tip comes closest to a point.

    A grid over each cable's pulls up to its one-cable largest pull, then a local refinement from
    the best few: not certified.

    Parameters
    ----------
    robot : Robot
    cables : tuple of cables.Cable
        The robot's cables.
    names : list of str
        One to three cable names to pull.
    tip : array_like, shape (3,)
        Target tip point, mm.

    Returns
    -------
    CablesReach
        The pulls ({name: mm}), the shape there and the distance left, mm.

    Raises
    ------
    InputError
        No names, an unknown or repeated name, or more than three (field ``names``).
    ConflictingPullsError
        No set of pulls on the grid can be solved.
    """
    check_uniform(robot, "reach")
    tip = np.asarray(tip, dtype=float)
    known = [c.name for c in cables]
    if not names:
        raise InputError("name the cables to pull", field="names")
    for name in names:
        if name not in known:
            raise InputError(f"no cable named {name!r} (cables: {', '.join(known)})", field="names")
    if len(set(names)) != len(names) or len(names) > 3:
        raise InputError("give one to three distinct cables", field="names")
    by_name = {c.name: c for c in cables}
    limits = np.array([max_pull(robot, by_name[n].routing) for n in names])
    axes = [np.linspace(0.0, lim, _GRID[len(names)]) for lim in limits]
    sets = [dict(zip(names, map(float, p), strict=True)) for p in itertools.product(*axes)]
    shapes = _solve_sets(robot, cables, sets)
    evaluations = len(sets)
    scored = sorted((float(np.linalg.norm(s.tip - tip)), i) for i, s in enumerate(shapes) if s is not None)
    if not scored:
        raise ConflictingPullsError(f"no set of pulls of {', '.join(names)} on the grid can be solved")
    solved = {i: s for i, s in enumerate(shapes) if s is not None}
    best = (scored[0][0], sets[scored[0][1]], solved[scored[0][1]])
    for _, i in scored[:_STARTS]:
        found, count = _refine(robot, cables, names, limits, sets[i], solved[i], tip)
        evaluations += count
        if found[0] < best[0]:
            best = found
    given = {n: given_pull(by_name[n], p) for n, p in best[1].items()}
    return CablesReach(pulls_mm=given, profile=best[2], distance_mm=best[0], evaluations=evaluations)


def given_pull(cable, effective_mm: float) -> float:
    """The given (commanded) pull that makes the effective pull a search found: the cable's pull
    law inverted, refused when it would be negative (a negative pull offset).

    Parameters
    ----------
    cable : Cable
    effective_mm : float
        The effective pull, mm.

    Returns
    -------
    float
        mm.

    Raises
    ------
    InputError
        The given pull would be below 0.
    """
    given = float(cable.given_pull(effective_mm))
    if given < 0:
        raise InputError(
            f"cable {cable.name!r}: the best effective pull {effective_mm:.6g} mm needs a given pull of "
            f"{given:.6g} mm, below 0 (its pull_offset_mm is {cable.pull_offset_mm:g})",
            field="pull",
        )
    return given


def _refine(robot, cables, names, limits, pulls, shape, tip):
    """Projected Gauss-Newton on the box from one start, halving a step that does not improve."""
    p = np.array([pulls[n] for n in names])
    dist = float(np.linalg.norm(shape.tip - tip))
    count = 0
    for _ in range(_ITERATIONS):
        jac = cables_tip_jacobian(robot, cables, shape)
        j = np.stack([jac[n] for n in names], axis=1)  # (3, m)
        step = np.linalg.lstsq(j, tip - shape.tip, rcond=None)[0]
        t, improved = 1.0, False
        while t > 1e-6:
            trial = np.clip(p + t * step, 0.0, limits)
            try:
                new = solve_cables(robot, cables, dict(zip(names, map(float, trial), strict=True)))
            except ConflictingPullsError:
                new = None
            count += 1
            if new is not None and np.linalg.norm(new.tip - tip) < dist:
                p, shape, dist, improved = trial, new, float(np.linalg.norm(new.tip - tip)), True
                break
            t /= 2
        if not improved or np.abs(t * step).max() < 1e-10:
            break
    return (dist, dict(zip(names, map(float, p), strict=True)), shape), count
