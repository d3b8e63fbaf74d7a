"""The robot and the cable routing: validated value objects (docs/model.md, "The robot")."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kinematic.segment import undeformed_length

_ON_HOLE_TOL_DEG = 1e-9

#: Lengths accepted, mm. Cable lengths are held to 1e-9 mm and double precision resolves a
#: length L to about 2e-16 L, so beyond 1 km that cannot hold; the solver's tolerances are
#: absolute (1e-10 mm), so below 1 micrometre they would not resolve the shape.
MIN_LENGTH_MM, MAX_LENGTH_MM = 1e-3, 1e6
#: Segments accepted: solving takes about BYTES_PER_DISK per disk and pull at its peak
#: (measured: 142 kept, 210 at the peak), and the disks are placed one after the other.
MAX_SEGMENTS = 10_000
BYTES_PER_DISK = 220
#: Holes accepted (0.1 degree apart): an angle is on a hole to 1e-9 degrees, and design
#: searches every hole.
MAX_HOLES = 3600
#: a / l0 accepted: a cable shortens a segment by at most 2 a, which double precision stops
#: resolving against l0 past l0 / a = 1e6; wide hole circles are tested up to a / l0 = 1e5.
MIN_A_RATIO, MAX_A_RATIO = 1e-6, 1e5


def _check_positive(value: object, field: str, what: str = "a length in mm") -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{_short(value)} is not a number ({what})", field=field)
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{value} is not finite ({what})", field=field)
    if value <= 0:
        raise InputError(f"{value:g} is not positive ({what}, > 0)", field=field)
    return value


def memory_text(size: float) -> str:
    """A size in bytes as a message gives it (kB, MB, GB or TB).

    Parameters
    ----------
    size : float
        Bytes.

    Returns
    -------
    str
    """
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6)):
        if size >= scale:
            return f"{size / scale:.3g} {unit}"
    return f"{size / 1e3:.3g} kB"


def _short(value: object) -> str:
    """A value as a message shows it: its repr, cut to 40 characters."""
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _check_length(value: object, field: str) -> float:
    value = _check_positive(value, field)
    if value > MAX_LENGTH_MM:
        raise InputError(
            f"{value:g} mm is more than {MAX_LENGTH_MM:g} mm (1 km): cable lengths are held to "
            "1e-9 mm, and double precision resolves a length L only to about 2e-16 L",
            field=field,
        )
    if value < MIN_LENGTH_MM:
        raise InputError(
            f"{value:g} mm is less than {MIN_LENGTH_MM:g} mm (1 micrometre): the solver's "
            "tolerances are absolute (1e-10 mm) and would not resolve the shape",
            field=field,
        )
    return value


def _check_count(value: object, field: str, limit: int, why) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{_short(value)} is not a whole number (a positive integer)", field=field)
    if not math.isfinite(value) or not float(value).is_integer() or value < 1:
        raise InputError(f"{float(value):g} is not a positive integer", field=field)
    if value > limit:
        raise InputError(f"{float(value):g} is more than {limit}: {why(float(value))}", field=field)
    return int(value)


@dataclass(frozen=True)
class Robot:
    """A backbone of length ``L0`` (mm) with ``n + 1`` disks, ``holes`` holes on a circle of
    radius ``a`` (mm). ``disk_radius`` and ``disk_thickness`` (mm) are optional: they are used
    for drawing and for the check that neighbouring disks do not touch. For the mechanics model:
    ``nu``, the backbone's Poisson ratio (GJ = EI / (1 + nu)), and optionally ``E`` (MPa) and
    ``backbone_diameter`` (mm), which give EI and so the cable tension in newtons."""

    L0: float
    n: int
    a: float
    holes: int
    disk_radius: float | None = None
    disk_thickness: float | None = None
    nu: float = 0.35
    E: float | None = None
    backbone_diameter: float | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        set_(self, "L0", _check_length(self.L0, "robot.L0"))
        set_(
            self,
            "n",
            _check_count(
                self.n,
                "robot.n",
                MAX_SEGMENTS,
                lambda n: (
                    f"every profile keeps about {BYTES_PER_DISK} bytes per disk, so one profile would need "
                    f"about {memory_text(n * BYTES_PER_DISK)} (and as much again per pull of a sweep), and "
                    "the disks are placed one after the other"
                ),
            ),
        )
        set_(self, "a", _check_length(self.a, "robot.a"))
        set_(
            self,
            "holes",
            _check_count(
                self.holes,
                "robot.holes",
                MAX_HOLES,
                lambda _: (
                    "holes at most 0.1 degree apart (an angle lies on a hole to 1e-9 degrees, and design "
                    "searches every hole)"
                ),
            ),
        )
        ratio = self.a / self.l0
        if not MIN_A_RATIO <= ratio <= MAX_A_RATIO:
            raise InputError(
                f"a / l0 = {ratio:.3g} is outside {MIN_A_RATIO:g} to {MAX_A_RATIO:g} (l0 = L0 / n = "
                f"{self.l0:g} mm): a cable shortens a segment by at most 2 a, which double precision "
                "stops resolving against l0 past l0 / a = 1e6; wide hole circles are tested up to "
                "a / l0 = 1e5",
                field="robot.a",
            )
        if self.disk_radius is not None:
            r = _check_length(self.disk_radius, "robot.disk_radius")
            if r <= self.a:
                raise InputError(
                    f"{r:g} mm does not reach the holes (must exceed a = {self.a:g} mm)", field="robot.disk_radius"
                )
            set_(self, "disk_radius", r)
        if self.disk_thickness is not None:
            t = _check_length(self.disk_thickness, "robot.disk_thickness")
            if t >= self.l0:
                raise InputError(
                    f"{t:g} mm is not less than the disk spacing L0/n = {self.l0:g} mm", field="robot.disk_thickness"
                )
            set_(self, "disk_thickness", t)
        if (
            isinstance(self.nu, bool)
            or not isinstance(self.nu, (int, float, np.integer, np.floating))
            or not -1 < float(self.nu) <= 0.5
        ):
            raise InputError(f"{self.nu!r} is not a Poisson ratio (between -1 and 0.5)", field="robot.nu")
        set_(self, "nu", float(self.nu))
        if self.E is not None:
            set_(self, "E", _check_positive(self.E, "robot.E", "a modulus in MPa"))
        if self.backbone_diameter is not None:
            set_(self, "backbone_diameter", _check_length(self.backbone_diameter, "robot.backbone_diameter"))

    @property
    def bending_stiffness(self) -> float | None:
        """EI = E pi d^4 / 64, N mm^2, when E and backbone_diameter are given."""
        if self.E is None or self.backbone_diameter is None:
            return None
        return self.E * math.pi * self.backbone_diameter**4 / 64.0

    @property
    def l0(self) -> float:
        """Backbone length of one segment, mm."""
        return self.L0 / self.n

    @property
    def hole_spacing_deg(self) -> float:
        """Angle between neighbouring holes, degrees."""
        return 360.0 / self.holes

    def routing(self, phi_deg: float | Iterable[float]) -> Routing:
        """A routing for this robot, its angles checked against the holes.

        Parameters
        ----------
        phi_deg : float or iterable of float, shape (n,)
            The turn of the cable's hole from disk k to disk k+1, degrees, for every segment, or
            one angle for all. Each is a multiple of ``hole_spacing_deg``, |phi| < 180.

        Returns
        -------
        Routing
            The checked routing.

        Raises
        ------
        InputError
            The count is not n, or an angle is not on a hole or not within (-180, 180).
        """
        return Routing.for_robot(self, phi_deg)


@dataclass(frozen=True)
class Routing:
    """One cable's route: ``phi_deg[k]`` turns its hole in disk k+1 from its hole in disk k,
    right-handed about the disk normal (degrees). Build it with ``Routing.for_robot`` (or
    ``robot.routing``), which checks every angle against the robot's holes."""

    phi_deg: tuple[float, ...]

    def __post_init__(self) -> None:
        if isinstance(self.phi_deg, (str, bytes)) or not isinstance(self.phi_deg, Iterable):
            raise InputError(
                f"{_short(self.phi_deg)} is not a list of angles (degrees, one per segment)", field="routing.phi"
            )
        phis = []
        for k, value in enumerate(self.phi_deg):
            field = f"routing.phi[{k}]"
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise InputError(f"{_short(value)} is not a number (an angle in degrees)", field=field)
            value = float(value)
            if not math.isfinite(value):
                raise InputError(f"{value} is not finite (an angle in degrees)", field=field)
            if abs(value) >= 180.0:
                raise InputError(
                    f"{value:g} is not within (-180, 180) degrees: at 180 the cable would cross the backbone",
                    field=field,
                )
            phis.append(value)
        if not phis:
            raise InputError("no angles given (one per segment)", field="routing.phi")
        object.__setattr__(self, "phi_deg", tuple(phis))

    @classmethod
    def for_robot(cls, robot: Robot, phi_deg: float | Iterable[float]) -> Routing:
        """Check angles against a robot and make the routing.

        Parameters
        ----------
        robot : Robot
            The robot whose holes the angles must land on.
        phi_deg : float or iterable of float, shape (n,)
            Degrees per segment, or one number for all segments.

        Returns
        -------
        Routing
            The checked routing.

        Raises
        ------
        InputError
            ``robot`` is not a Robot, an angle is not a finite number, or as ``check``.
        """
        check_robot(robot)
        if isinstance(phi_deg, (int, float, np.integer, np.floating)) and not isinstance(phi_deg, bool):
            phi_deg = [phi_deg] * robot.n
        if isinstance(phi_deg, (str, bytes)) or not isinstance(phi_deg, Iterable):
            raise InputError(f"{_short(phi_deg)} is not an angle or a list of angles (degrees)", field="routing.phi")
        routing = cls(tuple(phi_deg))
        routing.check(robot)
        return routing

    def check(self, robot: Robot) -> None:
        """Check that this routing fits a robot: n angles, every one on a hole.

        Parameters
        ----------
        robot : Robot
            The robot.

        Raises
        ------
        InputError
            The count of angles is not ``robot.n``, or an angle is not a multiple of the hole
            spacing (the message names the nearest one).
        """
        if len(self.phi_deg) != robot.n:
            raise InputError(
                f"{len(self.phi_deg)} angles given, the robot has n = {robot.n} segments "
                f"(give {robot.n} angles, or one for all)",
                field="routing.phi",
            )
        step = robot.hole_spacing_deg
        for k, value in enumerate(self.phi_deg):
            holes_turned = value / step
            if abs(holes_turned - round(holes_turned)) * step > _ON_HOLE_TOL_DEG:
                near = round(holes_turned) * step
                raise InputError(
                    f"{value:g} is not on a hole (holes are every {step:g} degrees; nearest {near:g})",
                    field=f"routing.phi[{k}]",
                )

    @property
    def phi_rad(self) -> np.ndarray:
        """The angles in radians, shape (n,)."""
        return np.radians(np.asarray(self.phi_deg, dtype=float))

    def mirrored(self) -> Routing:
        """The routing with every angle negated.

        Returns
        -------
        Routing
            The mirrored routing: its profile is the mirror image of this one's in the x-z plane
            (y -> -y).
        """
        return Routing(tuple(-p for p in self.phi_deg))


def cable_segment_lengths(robot: Robot, routing: Routing) -> np.ndarray:
    """The undeformed cable length of every segment.

    la_k = sqrt(l0^2 + (2 a sin(phi_k / 2))^2): the cable runs straight from hole to hole.

    Parameters
    ----------
    robot : Robot
        The robot (l0 and a in mm).
    routing : Routing
        The routing, n angles.

    Returns
    -------
    numpy.ndarray, shape (n,)
        la_k, mm; their sum is La, the cable inside the robot.
    """
    return undeformed_length(routing.phi_rad, robot.l0, robot.a)


def check_robot(robot: object) -> Robot:
    """Check that ``robot`` is a Robot.

    Parameters
    ----------
    robot : object
        The value given as the robot.

    Returns
    -------
    Robot
        ``robot`` itself.

    Raises
    ------
    InputError
        ``robot`` is not a Robot (field ``robot``).
    """
    if not isinstance(robot, Robot):
        raise InputError(f"expected a Robot, got {type(robot).__name__} {_short(robot)}", field="robot")
    return robot


def check_model(robot: object, routing: object) -> None:
    """Check that ``robot`` is a Robot and ``routing`` a Routing that fits it.

    Parameters
    ----------
    robot : object
        The value given as the robot.
    routing : object
        The value given as the routing.

    Raises
    ------
    InputError
        Either is of the wrong type, or the routing does not fit the robot (see ``Routing.check``).
    """
    checked = check_robot(robot)
    if not isinstance(routing, Routing):
        raise InputError(
            f"expected a Routing (robot.routing(phi_deg)), got {type(routing).__name__} {_short(routing)}",
            field="routing",
        )
    routing.check(checked)
