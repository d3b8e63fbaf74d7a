"""External loads on the rod model (docs/mechanics.md, "Several cables"): a validated value object.

All loads are dead loads in the base frame: a tip force (N) at the tip disk centre, a tip
moment (N mm) about it, gravity (m/s^2) acting on the backbone's mass (g, spread evenly along
L0) and on each of disks 1..n (g each), and point forces (N) at disk centres.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .model import Robot

#: g m/s^2 is this many newtons.
_G_M_S2_TO_N = 1e-3
#: The largest magnitude of a load's number (N, N mm, m/s^2, g), as for coordinates (1e9 mm): no
#: robot carries more, and past it the rod's sums leave the floating-point range.
LARGEST_LOAD = 1e9


def check_tension(value, field: str = "tension") -> float:
    """The one rule for a cable's tension in newtons (the solvers' ``tensions``, the command line's -t).

    Parameters
    ----------
    value : float
        N.
    field : str, optional
        The parameter named by the error.

    Returns
    -------
    float

    Raises
    ------
    InputError
        Not a number, not finite, negative (a cable cannot push) or past LARGEST_LOAD.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{value!r} is not a tension in newtons (finite, >= 0: a cable cannot push)", field=field)
    value = float(value)
    if not (math.isfinite(value) and value >= 0):
        raise InputError(f"{value:g} is not a tension in newtons (finite, >= 0: a cable cannot push)", field=field)
    if value > LARGEST_LOAD:
        raise InputError(f"{value:g} N is past the largest load cablebot takes ({LARGEST_LOAD:g} N)", field=field)
    return value


def check_tensions(robot: Robot, tensions: dict) -> dict[str, float]:
    """Tensions for ``robot``'s cables: each by ``check_tension``, and a robot that can take newtons.

    Parameters
    ----------
    robot : Robot
    tensions : dict of str to float
        N by cable name.

    Returns
    -------
    dict of str to float

    Raises
    ------
    InputError
        Tensions for a robot without E and backbone_diameter, or a tension ``check_tension`` refuses.
    """
    if tensions and robot.bending_stiffness is None:
        raise InputError("tensions in newtons need the robot's E (MPa) and backbone_diameter (mm)", field="tension")
    return {name: check_tension(value) for name, value in tensions.items()}


def _vector(value, field: str) -> tuple[float, float, float] | None:
    if value is None:
        return None
    try:
        items = list(value)
    except TypeError:
        raise InputError(f"{value!r} is not a vector (three numbers [x, y, z])", field=field) from None
    if len(items) != 3:
        raise InputError(f"{len(items)} numbers given, a vector has three ([x, y, z])", field=field)
    out = []
    for i, item in enumerate(items):
        if isinstance(item, bool) or not isinstance(item, (int, float, np.integer, np.floating)):
            raise InputError(f"{item!r} is not a number", field=f"{field}[{i}]")
        if not math.isfinite(float(item)):
            raise InputError(f"{item} is not a finite number", field=f"{field}[{i}]")
        if abs(float(item)) > LARGEST_LOAD:
            raise InputError(
                f"{float(item):g} is past the largest load cablebot takes ({LARGEST_LOAD:g})", field=f"{field}[{i}]"
            )
        out.append(float(item))
    return (out[0], out[1], out[2])


def _mass(value, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise InputError(f"{value!r} is not a mass in grams", field=field)
    value = float(value)
    if not math.isfinite(value) or value < 0:
        raise InputError(f"{value:g} is not a mass in grams (>= 0)", field=field)
    if value > LARGEST_LOAD:
        raise InputError(f"{value:g} g is past the largest load cablebot takes ({LARGEST_LOAD:g})", field=field)
    return value


@dataclass(frozen=True)
class DiskForce:
    """A point force (N, base frame) at the centre of disk ``disk`` (1..n)."""

    disk: int
    force_N: tuple[float, float, float]


@dataclass(frozen=True)
class Loads:
    """Dead loads in the base frame; every field optional (None or 0: absent).

    tip_force_N: (3,) N at the tip disk centre; tip_moment_Nmm: (3,) N mm about it;
    gravity_m_s2: (3,) with backbone_mass_g (spread evenly along L0) and disk_mass_g (each of
    disks 1..n); disk_forces: point forces at disk centres. ``check(robot)`` says whether they
    fit a robot (disks, and E and backbone_diameter to turn newtons into the rod's units).
    """

    tip_force_N: tuple[float, float, float] | None = None
    tip_moment_Nmm: tuple[float, float, float] | None = None
    gravity_m_s2: tuple[float, float, float] | None = None
    backbone_mass_g: float = 0.0
    disk_mass_g: float = 0.0
    disk_forces: tuple[DiskForce, ...] = ()

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        for key in ("tip_force_N", "tip_moment_Nmm", "gravity_m_s2"):
            set_(self, key, _vector(getattr(self, key), f"loads.{key}"))
        for key in ("backbone_mass_g", "disk_mass_g"):
            set_(self, key, _mass(getattr(self, key), f"loads.{key}"))
        forces = []
        for i, item in enumerate(self.disk_forces):
            if not isinstance(item, DiskForce):
                raise InputError(f"{item!r} is not a disk force", field=f"loads.disk_forces[{i}]")
            disk = item.disk
            if isinstance(disk, bool) or not isinstance(disk, (int, np.integer, float)) or not float(disk).is_integer():
                raise InputError(f"{disk!r} is not a disk number", field=f"loads.disk_forces[{i}].disk")
            force = _vector(item.force_N, f"loads.disk_forces[{i}].force")
            if force is None:
                raise InputError("missing (a disk force needs a force)", field=f"loads.disk_forces[{i}].force")
            forces.append(DiskForce(int(disk), force))
        set_(self, "disk_forces", tuple(forces))
        masses = self.backbone_mass_g > 0 or self.disk_mass_g > 0
        if masses and self.gravity_m_s2 is None:
            raise InputError(
                "masses are given but no gravity_m_s2 (e.g. [0, 0, -9.81])",
                field="loads.backbone_mass_g" if self.backbone_mass_g > 0 else "loads.disk_mass_g",
            )
        if self.gravity_m_s2 is not None and not masses and any(self.gravity_m_s2):
            raise InputError(
                "gravity without a mass does nothing: give backbone_mass_g or disk_mass_g", field="loads.gravity_m_s2"
            )

    @property
    def empty(self) -> bool:
        """True when no load acts."""
        return not (
            any(self.tip_force_N or ())
            or any(self.tip_moment_Nmm or ())
            or self.disk_forces
            or (self.gravity_m_s2 is not None and any(self.gravity_m_s2))
        )

    def check(self, robot: Robot) -> None:
        """Check that these loads fit ``robot``: disks 1..n, and E and backbone_diameter given.

        The rod's stiffness EI turns newtons into its shape.

        Parameters
        ----------
        robot : Robot

        Raises
        ------
        InputError
            A force on a disk outside 1..n, or loads on a robot without E or backbone_diameter.
        """
        for i, item in enumerate(self.disk_forces):
            if not 1 <= item.disk <= robot.n:
                raise InputError(
                    f"{item.disk} is not a disk a force can act on (1 to n = {robot.n})",
                    field=f"loads.disk_forces[{i}].disk",
                )
        if not self.empty and robot.bending_stiffness is None:
            raise InputError("loads in newtons need the robot's E (MPa) and backbone_diameter (mm)", field="loads")

    def disk_weights_N(self) -> np.ndarray | None:
        """The weight of one disk.

        Returns
        -------
        numpy.ndarray, shape (3,), or None
            N; None without gravity or disk mass.
        """
        if self.gravity_m_s2 is None or self.disk_mass_g == 0:
            return None
        return np.asarray(self.gravity_m_s2) * self.disk_mass_g * _G_M_S2_TO_N

    def backbone_weight_N(self) -> np.ndarray | None:
        """The backbone's whole weight.

        Returns
        -------
        numpy.ndarray, shape (3,), or None
            N; None without gravity or backbone mass.
        """
        if self.gravity_m_s2 is None or self.backbone_mass_g == 0:
            return None
        return np.asarray(self.gravity_m_s2) * self.backbone_mass_g * _G_M_S2_TO_N

    def summary(self) -> dict:
        """The loads as given, JSON-ready (absent ones left out).

        Returns
        -------
        dict
            ``tip_force_N``, ``tip_moment_Nmm``, ``gravity_m_s2`` (lists), masses (g) and
            ``disk_forces_N`` (a list of {disk, force}), each only when given.
        """
        out: dict = {}
        for key in ("tip_force_N", "tip_moment_Nmm", "gravity_m_s2"):
            if getattr(self, key) is not None:
                out[key] = list(getattr(self, key))
        for key in ("backbone_mass_g", "disk_mass_g"):
            if getattr(self, key):
                out[key] = getattr(self, key)
        if self.disk_forces:
            out["disk_forces_N"] = [{"disk": f.disk, "force": list(f.force_N)} for f in self.disk_forces]
        return out


NO_LOADS = Loads()
