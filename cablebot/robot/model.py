"""The robot and the cable routing: validated value objects (docs/model.md, "The robot")."""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from typing import NamedTuple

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


class _TotalLength(float):
    """L0 as a built Robot holds it: the total of its segments. ``dataclasses.replace(robot,
    spacing_mm=...)`` passes it back with the new spacing; being of this type, it is then
    recomputed from the spacing rather than checked against it, as an L0 given would be."""

    __slots__ = ()


#: Relative difference allowed between a given L0 and the sum of the given spacing.
_SUM_TOL = 1e-9


def _is_number(value: object) -> bool:
    return not isinstance(value, bool) and isinstance(value, (int, float, np.integer, np.floating))


def _per_disk(value: object, field: str, count: int, what: str, check) -> float | tuple[float, ...]:
    """A scalar, or a list of ``count`` values (one per disk or segment) each checked by
    ``check(value, field)``: a float when every value is the same, else a tuple of floats."""
    if _is_number(value):
        return check(value, field)
    if isinstance(value, (str, bytes, dict)) or not isinstance(value, Iterable):
        raise InputError(f"{_short(value)} is not a number or a list of {count} numbers ({what})", field=field)
    values = list(value)
    if len(values) != count:
        raise InputError(f"{len(values)} values given, expected {count} ({what}) or one number", field=field)
    checked = tuple(check(v, f"{field}[{k}]") for k, v in enumerate(values))
    return checked[0] if all(v == checked[0] for v in checked) else checked


def _check_angle(value: object, field: str) -> float:
    if not _is_number(value):
        raise InputError(f"{_short(value)} is not a number (an angle in degrees)", field=field)
    value = float(value)  # type: ignore[arg-type]
    if not math.isfinite(value):
        raise InputError(f"{value} is not finite (an angle in degrees)", field=field)
    if abs(value) > 360.0:
        raise InputError(f"{value:g} is not within [-360, 360] degrees (a disk's turn)", field=field)
    return value


def _at(values: float | tuple[float, ...] | None, k: int) -> float | None:
    return values[k] if isinstance(values, tuple) else values


@dataclass(frozen=True)
class Robot:
    """A backbone of length ``L0`` (mm) with ``n + 1`` disks, ``holes`` holes on a circle of
    radius ``a`` (mm). ``disk_radius`` and ``disk_thickness`` (mm) are optional: they are used
    for drawing and for the check that neighbouring disks do not touch. For the mechanics model:
    ``nu``, the backbone's Poisson ratio (GJ = EI / (1 + nu)), and optionally ``E`` (MPa) and
    ``backbone_diameter`` (mm), which give EI and so the cable tension in newtons.

    Per-disk geometry (docs/model.md, "Per-disk geometry"): ``spacing_mm``, n segment lengths
    (L0 is then their sum: give L0 = None, or the same total); ``a`` and ``disk_radius``, a
    number or n + 1 values (disk 0 to disk n); ``hole_offset_deg``, a number or n + 1 values:
    disk k's holes turned by its offset about the backbone, right-handed (0: today's robot).
    A list of equal values is stored as the number (and spacing as None), so it is the
    uniform robot exactly; the accessors ``segment_lengths_mm``, ``hole_radii_mm``,
    ``hole_offsets_deg`` and ``disk_radii_mm`` give the per-disk values of any robot."""

    L0: float
    n: int
    a: float | tuple[float, ...]
    holes: int
    disk_radius: float | tuple[float, ...] | None = None
    disk_thickness: float | None = None
    nu: float = 0.35
    E: float | None = None
    backbone_diameter: float | None = None
    spacing_mm: tuple[float, ...] | None = None
    hole_offset_deg: float | tuple[float, ...] = 0.0

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if self.spacing_mm is None:
            if self.L0 is None:
                raise InputError("no length given: give L0 (mm) or spacing_mm (n segment lengths)", field="robot.L0")
            set_(self, "L0", _TotalLength(_check_length(self.L0, "robot.L0")))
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
        if self.spacing_mm is not None:
            self._set_spacing()
        set_(self, "a", _per_disk(self.a, "robot.a", self.n + 1, "a hole radius per disk, mm", _check_length))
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
        lengths, radii = self.segment_lengths_mm, self.hole_radii_mm
        for k in range(self.n + 1):
            # each hole circle against the segments it bounds (disk 0 and n: one segment)
            for j in (k - 1, k) if 0 < k < self.n else ((0,) if k == 0 else (self.n - 1,)):
                ratio = radii[k] / lengths[j]
                if not MIN_A_RATIO <= ratio <= MAX_A_RATIO:
                    where = "l0 = L0 / n" if self.spacing_mm is None else f"spacing_mm[{j}]"
                    raise InputError(
                        f"a / l0 = {ratio:.3g} is outside {MIN_A_RATIO:g} to {MAX_A_RATIO:g} ({where} = "
                        f"{lengths[j]:g} mm): a cable shortens a segment by at most 2 a, which double precision "
                        "stops resolving against l0 past l0 / a = 1e6; wide hole circles are tested up to "
                        "a / l0 = 1e5",
                        field="robot.a" if isinstance(self.a, float) else f"robot.a[{k}]",
                    )
        if self.disk_radius is not None:
            r = _per_disk(
                self.disk_radius, "robot.disk_radius", self.n + 1, "a disk radius per disk, mm", _check_length
            )
            for k in range(self.n + 1):
                rk, ak = _at(r, k), _at(self.a, k)
                assert rk is not None and ak is not None
                if rk <= ak:
                    field = "robot.disk_radius" if isinstance(r, float) else f"robot.disk_radius[{k}]"
                    shown = f"a = {ak:g} mm" if isinstance(self.a, float) else f"a[{k}] = {ak:g} mm"
                    raise InputError(f"{rk:g} mm does not reach the holes (must exceed {shown})", field=field)
                if isinstance(r, float):
                    if isinstance(self.a, float):
                        break
            set_(self, "disk_radius", r)
        if self.disk_thickness is not None:
            t = _check_length(self.disk_thickness, "robot.disk_thickness")
            shortest = float(lengths.min())
            if t >= shortest:
                if self.spacing_mm is None:
                    text = f"{t:g} mm is not less than the disk spacing L0/n = {self.l0:g} mm"
                else:
                    j = int(np.argmin(lengths))
                    text = f"{t:g} mm is not less than the disk spacing spacing_mm[{j}] = {shortest:g} mm"
                raise InputError(text, field="robot.disk_thickness")
            set_(self, "disk_thickness", t)
        set_(
            self,
            "hole_offset_deg",
            _per_disk(self.hole_offset_deg, "robot.hole_offset_deg", self.n + 1, "degrees per disk", _check_angle),
        )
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

    def _set_spacing(self) -> None:
        """Check spacing_mm (n lengths) and L0 against it; uniform spacing is stored as None."""
        field = "robot.spacing_mm"
        value = self.spacing_mm
        if isinstance(value, (str, bytes, dict)) or not isinstance(value, Iterable):
            raise InputError(f"{_short(value)} is not a list of {self.n} segment lengths (mm)", field=field)
        values = list(value)
        if len(values) != self.n:
            raise InputError(f"{len(values)} lengths given, the robot has n = {self.n} segments", field=field)
        checked = tuple(_check_length(v, f"{field}[{k}]") for k, v in enumerate(values))
        total = math.fsum(checked)
        given = self.L0
        if given is not None and not isinstance(given, _TotalLength):
            given = _check_length(given, "robot.L0")
            if abs(given - total) > _SUM_TOL * total:
                raise InputError(
                    f"{given:g} mm is not the sum of spacing_mm ({total:.12g} mm): give one of them, or both equal",
                    field="robot.L0",
                )
        uniform = all(v == checked[0] for v in checked)
        object.__setattr__(self, "L0", _TotalLength(checked[0] * self.n if uniform else total))
        object.__setattr__(self, "spacing_mm", None if uniform else checked)

    @property
    def uniform(self) -> bool:
        """True when every disk is alike: one spacing, one hole radius, one disk radius, no hole offset."""
        return (
            self.spacing_mm is None
            and isinstance(self.a, float)
            and not isinstance(self.disk_radius, tuple)
            and isinstance(self.hole_offset_deg, float)
            and self.hole_offset_deg == 0.0
        )

    @property
    def segment_lengths_mm(self) -> np.ndarray:
        """Backbone length of every segment, mm, shape (n,) (``spacing_mm``, or n times l0)."""
        if self.spacing_mm is None:
            return np.full(self.n, self.l0)
        return np.array(self.spacing_mm)

    @property
    def hole_radii_mm(self) -> np.ndarray:
        """The hole circle's radius of every disk, mm, shape (n+1,), disk 0 first."""
        return np.broadcast_to(np.asarray(self.a, dtype=float), (self.n + 1,)).copy()

    @property
    def hole_offsets_deg(self) -> np.ndarray:
        """Every disk's turn of its holes about the backbone, degrees, shape (n+1,)."""
        return np.broadcast_to(np.asarray(self.hole_offset_deg, dtype=float), (self.n + 1,)).copy()

    @property
    def disk_radii_mm(self) -> np.ndarray | None:
        """Every disk's radius, mm, shape (n+1,), or None when ``disk_radius`` is not given."""
        if self.disk_radius is None:
            return None
        return np.broadcast_to(np.asarray(self.disk_radius, dtype=float), (self.n + 1,)).copy()

    def first_disks(self, last: int) -> Robot:
        """The robot of disks 0 to ``last`` (what bends under a cable fixed to disk ``last``).

        Parameters
        ----------
        last : int
            The last disk kept, 1..n.

        Returns
        -------
        Robot
            ``self`` when ``last`` is n; else the first ``last`` segments with their own values.
        """
        if last == self.n:
            return self

        def cut(values, count):
            return values[:count] if isinstance(values, tuple) else values

        lengths = self.segment_lengths_mm[:last]
        return Robot(
            L0=float(lengths.sum()) if self.spacing_mm is not None else self.l0 * last,
            n=last,
            a=cut(self.a, last + 1),
            holes=self.holes,
            disk_radius=cut(self.disk_radius, last + 1),
            disk_thickness=self.disk_thickness,
            nu=self.nu,
            E=self.E,
            backbone_diameter=self.backbone_diameter,
            spacing_mm=cut(self.spacing_mm, last),
            hole_offset_deg=cut(self.hole_offset_deg, last + 1),
        )

    @property
    def hole_radius_mm(self) -> float:
        """The hole radius, mm, of a robot whose disks all have the same one.

        Raises
        ------
        InputError
            ``a`` is a list of different radii (field ``robot.a``): the caller takes one radius.
        """
        if isinstance(self.a, tuple):
            raise InputError("a list of hole radii is not taken here: give one radius", field="robot.a")
        return self.a

    @property
    def bending_stiffness(self) -> float | None:
        """EI = E pi d^4 / 64, N mm^2, when E and backbone_diameter are given."""
        if self.E is None or self.backbone_diameter is None:
            return None
        return self.E * math.pi * self.backbone_diameter**4 / 64.0

    @property
    def l0(self) -> float:
        """Backbone length of one segment, mm: L0 / n, the mean when ``spacing_mm`` is given
        (``segment_lengths_mm`` has each one)."""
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
        if isinstance(robot.hole_offset_deg, tuple):
            turns = segment_turns_deg(robot, self.phi_deg)
            crossing = np.flatnonzero(np.abs(np.abs(turns) - 180.0) <= _ON_HOLE_TOL_DEG)
            if len(crossing):
                j = int(crossing[0])
                raise InputError(
                    f"{self.phi_deg[j]:g} with the hole offsets of disks {j} and {j + 1} turns the cable by 180 "
                    "degrees: it would cross the backbone",
                    field=f"routing.phi[{j}]",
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

    la_k = sqrt(l0^2 + (2 a sin(phi_k / 2))^2): the cable runs straight from hole to hole
    (with per-disk geometry, from radius a_k to a_{k+1} over l0_k, turned by the segment's
    ``turn_rad`` of ``segment_geometry``).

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
    if robot.uniform:
        return undeformed_length(routing.phi_rad, robot.l0, robot.a)
    return segment_geometry(robot, routing).cable_mm


class SegmentGeometry(NamedTuple):
    """What each segment problem of a robot and routing takes (docs/model.md, "Per-disk geometry").

    turn_rad: (n,) the cable's turn from disk k's hole to disk k+1's, phi_k plus the change of
    the disks' hole offsets, in (-pi, pi); length_mm: (n,) l0_k; radius_from_mm, radius_to_mm:
    (n,) the hole radii a_k and a_{k+1}; cable_mm: (n,) the undeformed cable length la_k.
    """

    turn_rad: np.ndarray
    length_mm: np.ndarray
    radius_from_mm: np.ndarray
    radius_to_mm: np.ndarray
    cable_mm: np.ndarray


def segment_turns_deg(robot: Robot, phi_deg) -> np.ndarray:
    """Each segment's turn of the cable about the backbone: phi_k + o_{k+1} - o_k, in [-180, 180).

    Parameters
    ----------
    robot : Robot
        The robot (its hole offsets o_k, degrees).
    phi_deg : array_like, shape (n,)
        The routing's angles, degrees.

    Returns
    -------
    numpy.ndarray, shape (n,)
        Degrees; exactly ``phi_deg`` when every offset is 0.
    """
    phi = np.asarray(phi_deg, dtype=float)
    if isinstance(robot.hole_offset_deg, float):
        return phi  # one offset for every disk turns the whole robot, not a segment
    offsets = robot.hole_offsets_deg
    turn = phi + np.diff(offsets)
    return np.where(np.abs(turn) < 180.0, turn, (turn + 180.0) % 360.0 - 180.0)


def segment_geometry(robot: Robot, routing: Routing) -> SegmentGeometry:
    """The per-segment values of the segment problem: turn, backbone length, hole radii, cable length.

    Parameters
    ----------
    robot : Robot
    routing : Routing
        n angles.

    Returns
    -------
    SegmentGeometry
    """
    turn = np.radians(segment_turns_deg(robot, routing.phi_deg))
    radii = robot.hole_radii_mm
    a0, a1 = radii[:-1], radii[1:]
    lengths = robot.segment_lengths_mm
    s = np.sin(turn / 2.0)
    # |h_{k+1} - h_k| undeformed, written without cancellation: (a0 - a1)^2 + 4 a0 a1 sin^2(turn / 2)
    cable = np.sqrt(lengths * lengths + (a0 - a1) ** 2 + 4.0 * a0 * a1 * s * s)
    return SegmentGeometry(turn, lengths, a0, a1, cable)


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


def check_uniform(robot: Robot, what: str) -> Robot:
    """Check that a robot's disks are alike, for a computation that takes one of each value.

    Parameters
    ----------
    robot : Robot
        The robot.
    what : str
        The computation, as the message names it.

    Returns
    -------
    Robot
        ``robot`` itself.

    Raises
    ------
    InputError
        The robot has per-disk geometry (field ``robot``).
    """
    if not robot.uniform:
        raise InputError(
            f"{what} takes a robot whose disks are alike; this one has per-disk geometry "
            "(spacing_mm, a or disk_radius lists, or hole_offset_deg)",
            field="robot",
        )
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
