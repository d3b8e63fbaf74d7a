"""The results of the kinematic model: a Profile (one pull), a Sweep (many pulls, stacked) and
the Shape every single shape offers (the tip, its deflection and bend, and the warnings where a
shape is not physically possible). Numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

from ..robot.model import Robot, Routing
from .branch import max_pull
from .physical import check_shapes
from .segment import SolverOptions


@dataclass(frozen=True)
class _Solution:
    """The fields of a kinematic solution; Sweep has them with a leading pull axis, Profile without."""

    robot: Robot
    routing: Routing
    points: np.ndarray
    holes: np.ndarray
    frames: np.ndarray
    residuals: np.ndarray
    objective: np.ndarray
    iterations: np.ndarray
    disk_gap_mm: np.ndarray | None
    options: SolverOptions

    @cached_property
    def max_pull_mm(self) -> float:
        """The largest reachable pull of this robot and routing, mm (see ``max_pull``); traced
        on first use, as a solve needs the branch only up to its pull."""
        return max_pull(self.robot, self.routing, self.options)


@dataclass(frozen=True)
class Sweep(_Solution):
    """Profiles of one robot and routing at P pulls, stacked.

    pulls_mm: (P,); points: (P, n+1, 3) backbone points (disk centres), mm; holes: (P, n+1, 3)
    the cable's hole in every disk, mm; frames: (P, n+1, 3, 3) disk frames [u v w] (u towards
    the cable's hole, w the disk normal) in the base frame; residuals: (P, n) cable length
    minus its target in every segment, mm; objective: (P, n) the segment objective (rad^2);
    iterations: (P, n) Newton iterations of each segment problem; disk_gap_mm: (P, n) clearance
    between neighbouring disks (negative: they touch), or None when the robot has no disk size.
    """

    pulls_mm: np.ndarray

    def __len__(self) -> int:
        return len(self.pulls_mm)

    @property
    def normals(self) -> np.ndarray:
        """Disk normals, (P, n+1, 3)."""
        return self.frames[..., 2]

    @property
    def tip(self) -> np.ndarray:
        """Tip backbone point, (P, 3) mm."""
        return self.points[:, -1]

    @property
    def deflection_mm(self) -> np.ndarray:
        """Distance of the tip from its unpulled position (0, 0, L0), (P,) mm."""
        return np.linalg.norm(self.tip - np.array([0.0, 0.0, self.robot.L0]), axis=-1)

    @property
    def tip_bend_deg(self) -> np.ndarray:
        """Angle between the tip disk's normal and the base normal z, (P,) degrees."""
        w = self.frames[:, -1, :, 2]
        return np.degrees(np.arctan2(np.hypot(w[:, 0], w[:, 1]), w[:, 2]))

    @cached_property
    def physical(self) -> np.ndarray:
        """(P,) bool: the shape at each pull is physically possible (nothing below the base plane,
        no two disks through each other; see cablebot.physical)."""
        return check_shapes(self.robot, self.points, self.frames, every_pair=False).valid

    def warnings(self, i: int) -> tuple[str, ...]:
        """Human-readable warnings for the i-th pull: shapes that are not physically possible.

        Parameters
        ----------
        i : int
            Index of the pull.

        Returns
        -------
        tuple of str
            Empty when the shape is physically possible.
        """
        return check_shapes(self.robot, self.points[i], self.frames[i]).warnings(0)

    def profile(self, i: int) -> Profile:
        """The i-th pull as a Profile.

        Parameters
        ----------
        i : int
            Index of the pull.

        Returns
        -------
        Profile
        """
        gap = None if self.disk_gap_mm is None else self.disk_gap_mm[i]
        return Profile(
            robot=self.robot,
            routing=self.routing,
            pull_mm=float(self.pulls_mm[i]),
            points=self.points[i],
            holes=self.holes[i],
            frames=self.frames[i],
            residuals=self.residuals[i],
            objective=self.objective[i],
            iterations=self.iterations[i],
            disk_gap_mm=gap,
            options=self.options,
        )


class Shape:
    """What every single shape offers (a Profile, a rod or several cables): needs ``robot``,
    ``points`` (n+1, 3) and ``frames`` (n+1, 3, 3)."""

    if TYPE_CHECKING:  # the fields each shape class declares
        robot: Robot
        points: np.ndarray
        frames: np.ndarray

    @property
    def normals(self) -> np.ndarray:
        """Disk normals, (n+1, 3)."""
        return self.frames[:, :, 2]

    @property
    def tip(self) -> np.ndarray:
        """Tip backbone point, (3,) mm."""
        return self.points[-1]

    @property
    def deflection_mm(self) -> float:
        """Distance of the tip from its unpulled position (0, 0, L0), mm."""
        return float(np.linalg.norm(self.tip - np.array([0.0, 0.0, self.robot.L0])))

    @property
    def tip_bend_deg(self) -> float:
        """Angle between the tip disk's normal and the base normal z, degrees."""
        w = self.frames[-1, :, 2]
        return float(np.degrees(np.arctan2(math.hypot(w[0], w[1]), w[2])))

    @cached_property  # (the summary and the profile CSV's physical column both ask)
    def warnings(self) -> tuple[str, ...]:
        """Human-readable warnings where the shape is not physically possible: the backbone or a
        disk below the base plane, disks through each other (cablebot.physical)."""
        return check_shapes(self.robot, self.points, self.frames).warnings(0)


@dataclass(frozen=True)
class Profile(_Solution, Shape):
    """The robot's shape at one pull: fields as in Sweep without the leading pull axis, and
    the warnings where it is not physically possible."""

    pull_mm: float

    @property
    def max_residual_mm(self) -> float:
        """Largest cable-length residual over the segments, mm."""
        return float(np.abs(self.residuals).max())
