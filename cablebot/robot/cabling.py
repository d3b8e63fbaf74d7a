"""A robot's cables: what a cable is (name, start hole, routing, end disk, friction), the hole it
uses in every disk, and the checks that a set of cables fits a robot (names, holes, routings,
end disks, no hole shared). Used by the several-cables solver (cablebot/cables.py), the rod
model and the routing-file reader. Numpy only.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .model import Robot, Routing, check_robot

__all__ = [
    "LARGEST_FRICTION",
    "Cable",
    "check_cables",
    "check_friction",
    "check_pull_offset",
    "check_pull_scale",
    "hole_angles",
    "shared_hole",
]

#: The largest friction coefficient: steel on plastic is 0.1 to 0.3; exp(mu theta) stays finite.
LARGEST_FRICTION = 10.0

_NAME = re.compile(r"^[A-Za-z0-9_-]+$")


def _number(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))


def check_friction(mu, field: str = "friction") -> float:
    """The one rule for a friction coefficient mu (the routing file, Cable and the solvers' ``friction``).

    Parameters
    ----------
    mu : float
        The Coulomb coefficient between a cable and the holes.
    field : str, optional
        The parameter named by the error.

    Returns
    -------
    float

    Raises
    ------
    InputError
        mu is not a number, not finite, negative or above LARGEST_FRICTION.
    """
    if not _number(mu):
        raise InputError(f"{mu!r} is not a friction coefficient (0 <= mu <= {LARGEST_FRICTION:g})", field=field)
    if not (math.isfinite(mu) and 0 <= mu <= LARGEST_FRICTION):
        raise InputError(f"{float(mu):g} is not a friction coefficient (0 <= mu <= {LARGEST_FRICTION:g})", field=field)
    return float(mu)


def check_pull_scale(scale, field: str = "pull_scale") -> float:
    """The one rule for a cable's pull scale s (effective pull = max(0, s * given - offset)).

    Parameters
    ----------
    scale : float
        The effective pull per mm of given pull.
    field : str, optional
        The parameter named by the error.

    Returns
    -------
    float

    Raises
    ------
    InputError
        ``scale`` is not a number, not finite or not above 0 (a pull would not shorten the path).
    """
    if not _number(scale) or not (math.isfinite(scale) and scale > 0):
        shown = f"{float(scale):g}" if _number(scale) else repr(scale)
        raise InputError(f"{shown} is not a pull scale (a finite number above 0)", field=field)
    return float(scale)


def check_pull_offset(offset_mm, field: str = "pull_offset_mm") -> float:
    """The one rule for a cable's pull offset o, mm (effective pull = max(0, scale * given - o)).

    Parameters
    ----------
    offset_mm : float
        The given pull taken up before the cable pulls (slack, clearance), mm; negative: a cable
        that starts pre-pulled.
    field : str, optional
        The parameter named by the error.

    Returns
    -------
    float

    Raises
    ------
    InputError
        ``offset_mm`` is not a finite number.
    """
    if not _number(offset_mm) or not math.isfinite(offset_mm):
        shown = f"{float(offset_mm):g}" if _number(offset_mm) else repr(offset_mm)
        raise InputError(f"{shown} is not a pull offset (a finite number of mm)", field=field)
    return float(offset_mm)


def law_given_pull(effective_mm, scale: float, offset_mm: float):
    """The given pull that makes an effective one under the pull law (scale, offset): (effective
    + offset) / scale, the one definition ``Cable.given_pull`` and a shape's ``pull_laws`` use.

    Parameters
    ----------
    effective_mm : float or numpy.ndarray
        Effective pulls, mm.
    scale : float
        The law's ``pull_scale``.
    offset_mm : float
        The law's ``pull_offset_mm``.

    Returns
    -------
    float or numpy.ndarray
        Given pulls, mm, of the same shape.
    """
    given = (np.asarray(effective_mm, dtype=float) + offset_mm) / scale
    return float(given) if given.ndim == 0 else given


@dataclass(frozen=True)
class Cable:
    """A cable: its name, its hole in disk 0 (0 .. holes-1; hole 0 is the x axis), its route and
    the disk it is fixed to, ``end_disk`` (1..n; None: the tip). It passes disks 0..end_disk;
    the routing's angles past its end disk are not used. ``friction``: the Coulomb coefficient
    mu between it and the holes (the rod model's capstan law; 0: frictionless).
    ``pull_scale`` s and ``pull_offset_mm`` o: its pull law, what a given (commanded or measured)
    pull p does to the cable's path: effective pull max(0, s p - o) (what the motor's reading
    leaves out: stretch, clearance, slack); the defaults 1 and 0 give the pull as given."""

    name: str
    start_hole: int
    routing: Routing
    end_disk: int | None = None
    friction: float = 0.0
    pull_scale: float = 1.0
    pull_offset_mm: float = 0.0

    def __post_init__(self) -> None:
        check_friction(self.friction)
        check_pull_scale(self.pull_scale)
        check_pull_offset(self.pull_offset_mm)

    @property
    def has_pull_law(self) -> bool:
        """Whether a given pull differs from the effective one (scale not 1 or offset not 0)."""
        return self.pull_scale != 1.0 or self.pull_offset_mm != 0.0

    def effective_pull(self, given_mm):
        """The pull the models apply for a given one: max(0, scale * given - offset).

        Parameters
        ----------
        given_mm : float or numpy.ndarray
            Given (commanded or measured) pulls, mm.

        Returns
        -------
        float or numpy.ndarray
            Effective pulls, mm, of the same shape.
        """
        if not self.has_pull_law:
            return given_mm
        effective = np.maximum(0.0, self._unclamped(given_mm))
        return float(effective) if effective.ndim == 0 else effective

    def pull_slope(self, given_mm: float) -> float:
        """d effective / d given pull at a given pull: the scale, 0 where the law holds the effective
        pull at 0 (below offset / scale; at it, the scale, the side a pull can go).

        Parameters
        ----------
        given_mm : float
            A given pull, mm.

        Returns
        -------
        float
        """
        return self.pull_scale if float(self._unclamped(given_mm)) >= 0 else 0.0

    def _unclamped(self, given_mm) -> np.ndarray:
        """s p - o: the effective pull before the law holds it at 0."""
        return self.pull_scale * np.asarray(given_mm, dtype=float) - self.pull_offset_mm

    def given_pull(self, effective_mm):
        """The given pull that makes an effective one: (effective + offset) / scale, the inverse of
        ``effective_pull`` (an effective pull of 0 is made by every given pull up to offset/scale:
        this is the largest of them).

        Parameters
        ----------
        effective_mm : float or numpy.ndarray
            Effective pulls, mm.

        Returns
        -------
        float or numpy.ndarray
            Given pulls, mm (negative when the offset is and the effective pull is below -offset).
        """
        if not self.has_pull_law:
            return effective_mm
        return law_given_pull(effective_mm, self.pull_scale, self.pull_offset_mm)

    def last_disk(self, robot: Robot) -> int:
        """The disk the cable is fixed to: ``end_disk``, or n (the tip).

        Parameters
        ----------
        robot : Robot
            The robot.

        Returns
        -------
        int
        """
        return robot.n if self.end_disk is None else self.end_disk


def hole_angles(robot: Robot, cable: Cable) -> np.ndarray:
    """The cable's hole in every disk as an angle from hole 0 (of disk 0, without its offset) in
    the undeformed robot: each disk's holes turned by its ``hole_offset_deg``.

    Parameters
    ----------
    robot : Robot
    cable : Cable

    Returns
    -------
    numpy.ndarray, shape (n+1,)
        Angles, rad (not wrapped to one turn).
    """
    start = math.radians(cable.start_hole * robot.hole_spacing_deg)
    angles = start + np.concatenate([[0.0], np.cumsum(cable.routing.phi_rad)])
    if robot.hole_offset_deg != 0.0:
        angles = angles + np.radians(robot.hole_offsets_deg)
    return angles


def check_cables(robot: Robot, cables: tuple[Cable, ...]) -> None:
    """Names unique and plain, start holes, routings, end disks and friction valid, no hole shared.

    Parameters
    ----------
    robot : Robot
    cables : tuple of Cable

    Raises
    ------
    InputError
        The first check that fails, with its field (``cables[i].name`` and so on).
    """
    check_robot(robot)
    if not isinstance(cables, (tuple, list)) or not all(isinstance(c, Cable) for c in cables):
        raise InputError(f"expected a tuple of Cable, got {type(cables).__name__}", field="cables")
    if not cables:
        raise InputError("no cables", field="cables")
    seen: dict[str, int] = {}
    for i, cable in enumerate(cables):
        where = f"cables[{i}]"
        if not _NAME.match(cable.name):
            raise InputError(f"{cable.name!r} is not a cable name (letters, digits, _ and -)", field=f"{where}.name")
        if cable.name in seen:
            raise InputError(f"{cable.name!r} is used twice (also cables[{seen[cable.name]}])", field=f"{where}.name")
        seen[cable.name] = i
        if not 0 <= cable.start_hole < robot.holes:
            raise InputError(
                f"{cable.start_hole} is not a hole of disk 0 (0 to {robot.holes - 1})", field=f"{where}.start_hole"
            )
        if not isinstance(cable.routing, Routing):
            raise InputError(f"expected a Routing, got {type(cable.routing).__name__}", field=f"{where}.routing")
        try:
            cable.routing.check(robot)
        except InputError as e:
            raise InputError(e.message, field=(e.field or "").replace("routing.", f"{where}.")) from None
        end = cable.end_disk
        whole = isinstance(end, (int, np.integer)) and not isinstance(end, bool)
        if end is not None and not (whole and 1 <= end <= robot.n):
            raise InputError(
                f"{end!r} is not a disk the cable can end at (1 to n = {robot.n})", field=f"{where}.end_disk"
            )
    shared = shared_hole(robot, cables)
    if shared is not None:
        first, second, hole, disk = shared
        raise InputError(
            f"cables {cables[first].name!r} and {cables[second].name!r} both pass through hole {hole} of disk {disk}",
            field="cables",
        )


def shared_hole(robot: Robot, cables) -> tuple[int, int, int, int] | None:
    """The first hole two cables pass through in the same disk (a cable passes disks 0 to its end).

    Parameters
    ----------
    robot : Robot
    cables : sequence of Cable

    Returns
    -------
    tuple of int (first cable, second cable, hole, disk), or None
    """
    step = math.radians(robot.hole_spacing_deg)
    owners: dict[tuple[int, int], int] = {}
    for j, cable in enumerate(cables):
        holes = np.round(hole_angles(robot, cable) / step).astype(int) % robot.holes
        for disk, hole in enumerate(holes[: cable.last_disk(robot) + 1].tolist()):
            other = owners.setdefault((disk, hole), j)
            if other != j:
                return other, j, hole, disk
    return None
