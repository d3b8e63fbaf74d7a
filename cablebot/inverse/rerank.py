"""design --model mechanics: the best kinematic designs re-ranked with the elastic rod.

The kinematic model departs from the rod by several % of the tip deflection on helical
routings (README, contrast), so a kinematic optimum can be a poor real design. Each of the K
best kinematic candidates gets its pull re-optimised with the rod model
(through ``Spec.solve`` with the robot's loads): the rod's error on a grid of pulls over
[0, 1.5 x the kinematic best pull + 2 mm] and at the kinematic best pull, then bounded Brent
(scipy) around the best of them. Not certified: the rod's error along the pull is searched
locally from that grid.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..api.spec import Spec
from ..kinematic.forward import max_pull
from ..robot.loads import NO_LOADS
from .reach import Target

if TYPE_CHECKING:
    from .design import Candidate

#: Pulls of the first grid, and Brent's tolerance on the pull (mm) and iterations.
_GRID = 6
#: The rod's pull is searched in [0, _SPAN * kinematic pull + _MARGIN_MM] (within the largest pull).
_SPAN, _MARGIN_MM = 1.5, 2.0
_XATOL_MM = 1e-3
_MAX_ITER = 14


@dataclass(frozen=True)
class RodCandidate:
    """A kinematic design re-solved with the rod: the kinematic pull and error, and the rod's best
    pull, its error and shape (api.Shape). Errors in mm, as the target defines them."""

    candidate: Candidate
    kinematic_pull_mm: float
    kinematic_error_mm: float
    rod_pull_mm: float
    rod_error_mm: float
    rod_profile: Any


def _rod_error(robot, routing, pull_mm: float, target: Target, loads=NO_LOADS):
    """The rod's shape at a pull and the target's error there (mm)."""
    rod = Spec.of(robot, routing, loads).solve(float(pull_mm), model="mechanics")
    return float(target.error(rod.points, rod.frames)), rod


def rerank(robot, candidates, target: Target, progress=None, loads=NO_LOADS) -> list[RodCandidate]:
    """Re-optimise every candidate's pull with the rod model; best rod error first.

    Parameters
    ----------
    robot : Robot
    candidates : sequence of design.Candidate
        Kinematic candidates (routing, pull and error).
    target : reach.Target
    loads : Loads, optional
        The loads on the robot, which the rod carries.
    progress : callable, optional
        ``progress(done, total)`` after each candidate.

    Returns
    -------
    list of RodCandidate
        Sorted by ``rod_error_mm``.

    Raises
    ------
    SolverError
        A rod solve did not converge.
    """
    from scipy.optimize import minimize_scalar

    out = []
    for i, cand in enumerate(candidates):
        # the rod's best pull is searched near the kinematic one: the same cable shortening bends
        # both models alike, and the rod's solves grow long at large pulls
        limit = min(max_pull(robot, cand.routing) * (1 - 1e-9), _SPAN * cand.pull_mm + _MARGIN_MM)
        grid = np.unique(np.append(np.linspace(0.0, limit, _GRID), cand.pull_mm))
        errors = [_rod_error(robot, cand.routing, p, target, loads)[0] for p in grid]
        j = int(np.argmin(errors))
        lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
        routing = cand.routing
        found = minimize_scalar(
            lambda p, routing=routing: _rod_error(robot, routing, p, target, loads)[0],
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": _XATOL_MM, "maxiter": _MAX_ITER},
        )
        pull = float(found.x) if found.fun <= errors[j] else float(grid[j])
        error, rod = _rod_error(robot, cand.routing, pull, target, loads)
        out.append(
            RodCandidate(
                candidate=cand,
                kinematic_pull_mm=cand.pull_mm,
                kinematic_error_mm=cand.error_mm,
                rod_pull_mm=pull,
                rod_error_mm=error,
                rod_profile=rod,
            )
        )
        if progress is not None:
            progress(i + 1, len(candidates))
    out.sort(key=lambda c: c.rod_error_mm)
    return out
