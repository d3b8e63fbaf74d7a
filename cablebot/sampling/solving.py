"""Many samples solved through the one path (``Spec.sweep_steps``): in one batch where the model
allows, every sample that cannot be solved kept with its reason."""

from __future__ import annotations

import numpy as np

from ..api.spec import Spec
from ..errors import InputError, SolverError, UnreachablePullError

__all__ = ["failure_reason", "solve_many"]


def failure_reason(error: Exception) -> str:
    """A failed sample's reason: its kind, then the error's words.

    Parameters
    ----------
    error : Exception

    Returns
    -------
    str
        ``unreachable: ...``, ``no equilibrium: ...``, ``conflicting pulls: ...`` or
        ``invalid value: ...``.
    """
    from ..kinematic.cables import ConflictingPullsError

    if isinstance(error, UnreachablePullError):
        kind = "unreachable"
    elif isinstance(error, ConflictingPullsError):
        kind = "conflicting pulls"
    elif isinstance(error, SolverError):
        kind = "no equilibrium"
    elif isinstance(error, InputError):
        kind = "invalid value"
    else:
        kind = "failed"
    return f"{kind}: {error}"


def _failures() -> tuple[type[Exception], ...]:
    from ..kinematic.cables import ConflictingPullsError

    return (UnreachablePullError, ConflictingPullsError, SolverError, InputError)


def solve_many(
    spec: Spec, steps: list[tuple[dict, dict]], model: str, elements: int | None, batch: bool
) -> tuple[np.ndarray, list[str | None]]:
    """Every step's disk points, each step solved on its own (not continued from the one before
    but from the straight robot), or in one batch.

    Parameters
    ----------
    spec : Spec
    steps : list of (dict, dict)
        (pulls_mm, tensions_N) by cable name.
    model : str
    elements : int or None
    batch : bool
        Solve the steps together: the kinematic model's batch (halved where it fails until the
        steps that cannot be solved are alone), or the rod's warm solver from step to step
        (only without friction, where a shape does not depend on the path to it).

    Returns
    -------
    points : numpy.ndarray, shape (S, n + 1, 3)
        NaN where a step failed.
    reasons : list of str or None
        Why each step failed (None: solved).
    """
    points = np.full((len(steps), spec.robot.n + 1, 3), np.nan)
    reasons: list[str | None] = [None] * len(steps)
    failures = _failures()

    def one(i: int) -> None:
        try:
            shape = spec.sweep_steps([steps[i]], model, elements=elements)[0]
        except failures as e:
            reasons[i] = failure_reason(e)
        else:
            points[i] = shape.points

    def together(first: int, stop: int) -> None:
        if stop - first == 1:
            one(first)
            return
        try:
            shapes = spec.sweep_steps(steps[first:stop], model, elements=elements)
        except failures:
            middle = (first + stop) // 2
            together(first, middle)
            together(middle, stop)
        else:
            points[first:stop] = shapes.points

    def warm() -> None:  # the rod without friction: each step from the last by the warm solver
        solver = spec.solver(model=model, elements=elements)
        for i, (pulls, tensions) in enumerate(steps):
            try:
                points[i] = solver.step(pulls=pulls, tensions=tensions).points
            except failures as e:
                reasons[i] = failure_reason(e)
                solver = spec.solver(model=model, elements=elements)  # start the next one afresh

    if not steps:
        return points, reasons
    if batch and model != "kinematic":
        warm()
    elif batch:
        together(0, len(steps))
    else:
        for i in range(len(steps)):
            one(i)
    return points, reasons
