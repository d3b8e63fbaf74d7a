"""The robot and the cable routing: validated value objects (MODEL.md, "Robot and routing")."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .segment import undeformed_length

_ON_HOLE_TOL_DEG = 1e-9


def _check_positive(value: object, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{value!r} is not a number (a length in mm)", field=field)
    value = float(value)
    if not math.isfinite(value):
        raise InputError(f"{value} is not finite (a length in mm)", field=field)
    if value <= 0:
        raise InputError(f"{value:g} is not positive (a length in mm, > 0)", field=field)
    return value


def _check_count(value: object, field: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{value!r} is not a whole number (a positive integer)", field=field)
    if not float(value).is_integer() or value < 1:
        raise InputError(f"{float(value):g} is not a positive integer", field=field)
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
        set_(self, "L0", _check_positive(self.L0, "robot.L0"))
        set_(self, "n", _check_count(self.n, "robot.n"))
        set_(self, "a", _check_positive(self.a, "robot.a"))
        set_(self, "holes", _check_count(self.holes, "robot.holes"))
        if self.disk_radius is not None:
            r = _check_positive(self.disk_radius, "robot.disk_radius")
            if r <= self.a:
                raise InputError(f"{r:g} mm does not reach the holes (must exceed a = {self.a:g} mm)",
                                 field="robot.disk_radius")
            set_(self, "disk_radius", r)
        if self.disk_thickness is not None:
            t = _check_positive(self.disk_thickness, "robot.disk_thickness")
            if t >= self.l0:
                raise InputError(f"{t:g} mm is not less than the disk spacing L0/n = {self.l0:g} mm",
                                 field="robot.disk_thickness")
            set_(self, "disk_thickness", t)
        if isinstance(self.nu, bool) or not isinstance(self.nu, (int, float, np.integer, np.floating)) \
                or not -1 < float(self.nu) <= 0.5:
            raise InputError(f"{self.nu!r} is not a Poisson ratio (between -1 and 0.5)", field="robot.nu")
        set_(self, "nu", float(self.nu))
        for key in ("E", "backbone_diameter"):
            if getattr(self, key) is not None:
                set_(self, key, _check_positive(getattr(self, key), f"robot.{key}"))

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
        """A routing for this robot: one angle per segment (degrees), or one for all."""
        return Routing.for_robot(self, phi_deg)


@dataclass(frozen=True)
class Routing:
    """One cable's route: ``phi_deg[k]`` turns its hole in disk k+1 from its hole in disk k,
    right-handed about the disk normal (degrees). Build it with ``Routing.for_robot`` (or
    ``robot.routing``), which checks every angle against the robot's holes."""

    phi_deg: tuple[float, ...]

    def __post_init__(self) -> None:
        phis = []
        for k, value in enumerate(self.phi_deg):
            field = f"routing.phi[{k}]"
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise InputError(f"{value!r} is not a number (an angle in degrees)", field=field)
            value = float(value)
            if not math.isfinite(value):
                raise InputError(f"{value} is not finite (an angle in degrees)", field=field)
            if abs(value) >= 180.0:
                raise InputError(f"{value:g} is not within (-180, 180) degrees: at 180 the cable "
                                 "would cross the backbone", field=field)
            phis.append(value)
        if not phis:
            raise InputError("no angles given (one per segment)", field="routing.phi")
        object.__setattr__(self, "phi_deg", tuple(phis))

    @classmethod
    def for_robot(cls, robot: Robot, phi_deg: float | Iterable[float]) -> Routing:
        """Check ``phi_deg`` (one number, or one per segment) against ``robot`` and return it."""
        if isinstance(phi_deg, (int, float, np.integer, np.floating)) and not isinstance(phi_deg, bool):
            phi_deg = [phi_deg] * robot.n
        routing = cls(tuple(phi_deg))
        routing.check(robot)
        return routing

    def check(self, robot: Robot) -> None:
        """Raise InputError unless this routing fits ``robot`` (count, and every angle on a hole)."""
        if len(self.phi_deg) != robot.n:
            raise InputError(f"{len(self.phi_deg)} angles given, the robot has n = {robot.n} segments "
                             f"(give {robot.n} angles, or one for all)", field="routing.phi")
        step = robot.hole_spacing_deg
        for k, value in enumerate(self.phi_deg):
            holes_turned = value / step
            if abs(holes_turned - round(holes_turned)) * step > _ON_HOLE_TOL_DEG:
                near = round(holes_turned) * step
                raise InputError(f"{value:g} is not on a hole (holes are every {step:g} degrees; "
                                 f"nearest {near:g})", field=f"routing.phi[{k}]")

    @property
    def phi_rad(self) -> np.ndarray:
        """The angles in radians, shape (n,)."""
        return np.radians(np.asarray(self.phi_deg, dtype=float))

    def mirrored(self) -> Routing:
        """The routing with every angle negated (its profile is the mirror image in x-z)."""
        return Routing(tuple(-p for p in self.phi_deg))


def cable_segment_lengths(robot: Robot, routing: Routing) -> np.ndarray:
    """Undeformed cable length of every segment, la_k = sqrt(l0^2 + (2 a sin(phi_k/2))^2), mm, (n,)."""
    return undeformed_length(routing.phi_rad, robot.l0, robot.a)
