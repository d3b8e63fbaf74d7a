"""The rod model's public calls for real robots: several cables (held at a pull, pulled with a
tension, or free), cables ending at any disk, and dead loads; one shape or a sweep."""

from __future__ import annotations

from collections.abc import Callable

from ..errors import InputError
from ..kinematic.cables import Cable
from ..robot.loads import NO_LOADS, Loads
from ..robot.model import Robot
from .budget import DEFAULT_SETTINGS, RodSettings
from .model import DEFAULT_ELEMENTS, RodModel
from .profile import RodProfile

__all__ = ["DEFAULT_ELEMENTS", "RodModel", "RodProfile", "RodSettings", "solve_rod_cables", "sweep_rod_cables"]


def solve_rod_cables(
    robot: Robot,
    cables: tuple[Cable, ...],
    pulls_mm: dict | None = None,
    tensions_N: dict | None = None,
    loads: Loads = NO_LOADS,
    elements_per_segment: int = DEFAULT_ELEMENTS,
    friction: float | dict | None = None,
    unloading: bool = False,
    settings: RodSettings = DEFAULT_SETTINGS,
) -> RodProfile:
    """The rod's equilibrium with held, tensioned and free cables under loads.

    Continued from the unloaded straight robot (and mu = 0).

    Parameters
    ----------
    robot : Robot
    cables : tuple of Cable
    pulls_mm : dict of str to float, optional
        Cables held at their pulls, mm.
    tensions_N : dict of str to float, optional
        Cables pulled with their tensions (the motor's, with friction), N; the others are free.
    loads : Loads, optional
    elements_per_segment : int, optional
    friction : float or dict of str to float, optional
        mu for every cable, or by name; default each cable's own ``friction``.
    unloading : bool, optional
        The releasing branch (cables sliding towards the tip) instead of the pulling one.
    settings : RodSettings, optional
        The solver's budget (Newton iterations, time).

    Returns
    -------
    RodProfile

    Raises
    ------
    InputError
        Bad input.
    ConflictingPullsError
        Held cables lock the robot.
    SolverError
        No equilibrium follows, or the budget ran out (saying where it stopped).
    """
    return sweep_rod_cables(
        robot,
        cables,
        [(pulls_mm or {}, tensions_N or {})],
        loads,
        elements_per_segment,
        friction=friction,
        branches=["unloading" if unloading else "loading"],
        settings=settings,
    )[0]


def sweep_rod_cables(
    robot: Robot,
    cables: tuple[Cable, ...],
    inputs: list[tuple[dict, dict]],
    loads: Loads = NO_LOADS,
    elements_per_segment: int = DEFAULT_ELEMENTS,
    progress: Callable[[int, int], None] | None = None,
    friction: float | dict | None = None,
    branches: list[str] | None = None,
    settings: RodSettings = DEFAULT_SETTINGS,
) -> list[RodProfile]:
    """Shapes at a sequence of inputs, each continued from the one before.

    The first is continued from the unloaded robot, ramping the loads in. Every input must hold
    and pull the same cables.

    Parameters
    ----------
    robot : Robot
    cables : tuple of Cable
    inputs : list of (dict, dict)
        (pulls_mm, tensions_N) of each shape, mm and N.
    loads : Loads, optional
    elements_per_segment : int, optional
    progress : callable, optional
        ``progress(done, total)`` after each shape.
    friction : float or dict of str to float, optional
        As in ``solve_rod_cables``.
    branches : list of str or dict, optional
        "loading" or "unloading" for each input (default loading): a there-and-back sweep turns
        from one to the other at the reversal; or a dict of either by cable name (cables not
        named: loading), each cable on the branch of its own direction of change.
    settings : RodSettings, optional
        The solver's budget for each shape (Newton iterations, time).

    Returns
    -------
    list of RodProfile

    Raises
    ------
    InputError
        Bad input, no inputs, or inputs that hold or pull different cables.
    ConflictingPullsError
        Held cables lock the robot.
    SolverError
        No equilibrium follows, or the budget ran out.
    """
    model = RodModel(robot, tuple(cables), loads, elements_per_segment, friction=friction)
    branches = ["loading"] * len(inputs) if branches is None else list(branches)
    kinds = {k for b in branches for k in (b.values() if isinstance(b, dict) else [b])}
    if len(branches) != len(inputs) or not kinds <= {"loading", "unloading"}:
        raise InputError("branches: one of 'loading' or 'unloading' for every input", field="branch")
    problems = [
        model.problem(p, t, {n: v == "unloading" for n, v in b.items()} if isinstance(b, dict) else b == "unloading")
        for (p, t), b in zip(inputs, branches, strict=True)
    ]
    if not problems:
        raise InputError("no inputs to solve", field="pull")
    keys = [(set(p), set(t)) for p, t in inputs]
    if any(k != keys[0] for k in keys):
        raise InputError("every step of a sweep must hold and pull the same cables", field="pull")
    states = model.solve_path(problems, progress=progress, settings=settings)
    return [model.profile(s, p) for s, p in zip(states, problems, strict=True)]
