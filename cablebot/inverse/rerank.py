"""design --model mechanics: the best kinematic designs re-ranked with the elastic rod.

The kinematic model departs from the rod by several % of the tip deflection on helical
routings (README, contrast), so a kinematic optimum can be a poor real design. Each of the K
best kinematic candidates gets its pull re-optimised with the rod model
(through ``Spec.solve`` with the robot's loads and friction) over the rod's own reachable pulls:
the rod is solved on a grid of pulls from 0 up to the routing's largest kinematic pull, in
order, until the first pull it has no equilibrium for (so the grid brackets the rod's largest
pull), and at the kinematic best pull; then bounded Brent (scipy) around the best grid pull.
Not certified: the rod's error along the pull is searched locally from that grid. A candidate
the rod cannot solve at any pull is dropped and named (``RerankResult.dropped``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..api.spec import Spec
from ..errors import SolverError, UnreachablePullError
from ..kinematic.forward import max_pull
from ..robot.cabling import Cable
from ..robot.loads import NO_LOADS
from .reach import Target

if TYPE_CHECKING:
    from .design import Candidate

#: Pulls of the first grid over [0, the largest kinematic pull], and Brent's tolerance on the
#: pull (mm) and iterations.
_GRID = 9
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


def _rod_error(spec: Spec, pull_mm: float, target: Target):
    """The rod's shape at a pull and the target's error there (mm); (inf, None) where the rod has
    no equilibrium (past its largest pull)."""
    try:
        rod = spec.solve(float(pull_mm), model="mechanics")
    except (SolverError, UnreachablePullError):
        return np.inf, None
    return float(target.error(rod.points, rod.frames)), rod


def _rod_grid(spec: Spec, pulls: np.ndarray, target: Target) -> np.ndarray:
    """The rod's errors at ascending pulls, inf from the first pull it cannot solve on."""
    errors = np.full(len(pulls), np.inf)
    for j, pull in enumerate(pulls):
        errors[j], rod = _rod_error(spec, pull, target)
        if rod is None:
            break
    return errors


def _largest_solved(spec: Spec, solved: float, failed: float, target: Target, halvings: int = 3) -> float:
    """The rod's largest pull, bracketed between one it solves and one it does not (bisection)."""
    for _ in range(halvings):
        mid = 0.5 * (solved + failed)
        if np.isfinite(_rod_error(spec, mid, target)[0]):
            solved = mid
        else:
            failed = mid
    return solved


@dataclass(frozen=True)
class RerankResult:
    """The candidates the rod solved, best rod error first, and the routings (phi, degrees) it
    could not solve at any pull, dropped."""

    candidates: list[RodCandidate]
    dropped: list[tuple[float, ...]]


def rerank(robot, candidates, target: Target, progress=None, loads=NO_LOADS, friction: float = 0.0) -> RerankResult:
    """Re-optimise every candidate's pull with the rod model; best rod error first.

    Parameters
    ----------
    robot : Robot
    candidates : sequence of design.Candidate
        Kinematic candidates (routing, pull and error).
    target : reach.Target
    loads : Loads, optional
        The loads on the robot, which the rod carries.
    friction : float, optional
        The cable's friction coefficient mu at the holes (the robot file's).
    progress : callable, optional
        ``progress(done, total)`` after each candidate.

    Returns
    -------
    RerankResult
        The candidates sorted by ``rod_error_mm``, and those dropped.
    """
    from scipy.optimize import minimize_scalar

    out, dropped = [], []
    for i, cand in enumerate(candidates):
        spec = Spec(robot, (Cable("cable", 0, cand.routing, friction=friction),), loads)
        grid = np.unique(np.append(np.linspace(0.0, max_pull(robot, cand.routing) * (1 - 1e-9), _GRID), cand.pull_mm))
        errors = _rod_grid(spec, grid, target)
        if progress is not None:
            progress(i + 1, len(candidates))
        if not np.isfinite(errors).any():
            dropped.append(cand.routing.phi_deg)
            continue
        j = int(np.argmin(errors))
        lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(grid) - 1)]
        if j + 1 < len(grid) and not np.isfinite(errors[j + 1]):  # the best is the last the rod solved
            hi = _largest_solved(spec, grid[j], grid[j + 1], target)
        found = minimize_scalar(
            lambda p, spec=spec: _rod_error(spec, p, target)[0],
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": _XATOL_MM, "maxiter": _MAX_ITER},
        )
        pull = float(found.x) if found.fun <= errors[j] else float(grid[j])
        error, rod = _rod_error(spec, pull, target)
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
    out.sort(key=lambda c: c.rod_error_mm)
    return RerankResult(out, dropped)
