"""The elastic-rod model beside the kinematic one (docs/mechanics.md): the one-cable calls.

A Kirchhoff rod (no shear, no stretch) of length L0, clamped at the base, carries the disks at
s_k = k L0 / n. Its strain energy is U = 1/2 int EI (u1^2 + u2^2) + GJ u3^2 ds with
GJ = EI / (1 + nu). The cable is inextensible and frictionless, straight between holes, fixed
at the tip disk: a pull delta fixes only its total length inside the robot,
sum_k |h_{k+1} - h_k| = La - delta. The shape makes U stationary under that constraint (on
the natural branch, by continuation in the pull); the multiplier is the cable tension T.

The model itself (several cables, end disks, tension input, loads) is in ``cablebot.rod``;
its discretisation and analytic Jacobian in ``cablebot.rod.discrete``. Energies and tensions
are in units of EI (tension in 1/mm^2, energy in 1/mm) unless the robot gives E and
backbone_diameter (then N and N mm).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..kinematic.cables import Cable
from ..kinematic.forward import check_pulls
from ..robot.model import Robot, Routing
from .budget import DEFAULT_SETTINGS, RodSettings
from .equations import State
from .model import DEFAULT_ELEMENTS, RodModel
from .profile import RodProfile

__all__ = ["DEFAULT_ELEMENTS", "RodProfile", "solve_rod", "solve_rod_pulls"]


def solve_rod(
    robot: Robot,
    routing: Routing,
    pull_mm: float,
    elements_per_segment: int = DEFAULT_ELEMENTS,
    start: tuple | None = None,
    settings: RodSettings = DEFAULT_SETTINGS,
) -> RodProfile:
    """The elastic rod's shape at one pull of one cable (start hole 0, fixed at the tip).

    Parameters
    ----------
    robot : Robot
        The robot (lengths in mm; ``nu``, and ``E`` (MPa) with ``backbone_diameter`` (mm) for
        tensions in newtons).
    routing : Routing
        The cable's routing, n angles.
    pull_mm : float
        The cable pull, mm (>= 0).
    elements_per_segment : int, optional
        Elements m per segment (default 20: the tip converged to 0.01 mm on the paper's
        routings).
    start : tuple, optional
        (pull, curvatures, multiplier) of a solved state to continue from (a sweep's previous
        pull).
    settings : RodSettings, optional
        The solver's budget (Newton iterations, time).

    Returns
    -------
    RodProfile
        ``points`` (n+1, 3) and ``holes`` (n+1, 3) mm, ``frames`` (n+1, 3, 3), the cable
        ``tension`` and the elastic ``energy`` (in ``tension_unit`` and ``energy_unit``: N and
        N mm, or units of EI).

    Raises
    ------
    InputError
        A negative pull, or a routing that does not fit the robot.
    SolverError
        The continuation from the straight robot did not converge.
    """
    return solve_rod_pulls(robot, routing, [pull_mm], elements_per_segment, start, settings=settings)[0]


def solve_rod_pulls(
    robot: Robot,
    routing: Routing,
    pulls_mm,
    elements_per_segment: int = DEFAULT_ELEMENTS,
    start: tuple | None = None,
    progress=None,
    settings: RodSettings = DEFAULT_SETTINGS,
) -> list[RodProfile]:
    """Rod shapes at ascending pulls, each continued from the one before (warm starts).

    Parameters
    ----------
    robot : Robot
        The robot, as for ``solve_rod``.
    routing : Routing
        The cable's routing, n angles.
    pulls_mm : array_like, shape (P,)
        Ascending pulls, mm (>= 0).
    elements_per_segment : int, optional
        Elements m per segment.
    start : tuple, optional
        A solved state to continue from, as for ``solve_rod``.
    progress : callable, optional
        ``progress(done, total)`` is called after each pull.
    settings : RodSettings, optional
        The solver's budget for each pull (Newton iterations, time).

    Returns
    -------
    list of RodProfile, length P
        One shape per pull, as ``solve_rod``.

    Raises
    ------
    InputError
        A negative pull, or pulls out of order.
    SolverError
        The continuation did not converge.
    """
    routing.check(robot)
    pulls = check_pulls(pulls_mm)
    if len(pulls) > 1 and np.any(np.diff(pulls) < 0):
        raise InputError("pulls for the mechanics model must be in ascending order", field="pull")
    model = RodModel(
        robot, (Cable("cable", 0, routing),), elements_per_segment=elements_per_segment, routing_given=True
    )
    problems = [model.problem({"cable": float(p)}, {}) for p in pulls]
    state, begin = None, None
    if start is not None:
        pull, u, lam = start
        begin = model.problem({"cable": float(pull)}, {})
        state = State(np.array(u, dtype=float).reshape(-1, 3), np.array([float(lam)]), np.array([lam > 0]), 1.0)
    states = model.solve_path(problems, state, begin, progress, settings)
    return [model.profile(s, p) for s, p in zip(states, problems, strict=True)]
