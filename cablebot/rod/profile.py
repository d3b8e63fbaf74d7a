"""What the rod model returns: a RodProfile (the shape at the disks, the cables' states, the
energy) and each cable's CableState."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..kinematic.forward import Shape as ShapeMixin
from ..robot.loads import NO_LOADS, Loads
from ..robot.model import Robot, Routing
from .equations import State


@dataclass(frozen=True)
class CableState:
    """One cable in a rod solution. ``mode``: "held" (at ``pull_mm``), "tension" (pulled with a
    given tension) or "free". pull_mm: how much shorter its path is than unloaded (held: the
    pull given); tension (the motor's: segment 0) and segment_tensions (one per segment it
    passes; all equal without friction, else falling towards the tip when pulling) in the
    profile's ``tension_unit``; slack_mm: held length minus path length (0 when taut; a free
    cable, which slides through the base with no tension: La minus its path, how much cable
    it gives back at the base, negative when its path got longer and it is drawn out); friction: its mu;
    last_disk: the disk it is fixed to (its end_disk, or n): it passes disks 0..last_disk."""

    mode: str
    pull_mm: float | None
    tension: float
    segment_tensions: tuple[float, ...]
    slack_mm: float
    friction: float = 0.0
    last_disk: int | None = None


@dataclass(frozen=True)
class RodProfile(ShapeMixin):
    """The rod's shape: points (n+1, 3), frames (n+1, 3, 3) at the disks; holes: (n+1, 3) for
    one cable given as a routing, else {name: (n+1, 3)}; ``cables``: {name: CableState}; the
    first cable's pull and tension as ``pull_mm`` and ``tension``; the elastic energy; the
    largest cable-length residual of the taut held cables (mm); the loads applied; with
    friction, ``branch``: "loading" (cables sliding towards the base) or "unloading"."""

    robot: Robot
    routing: Routing
    pull_mm: float
    points: np.ndarray
    holes: np.ndarray | dict
    frames: np.ndarray
    tension: float
    energy: float
    tension_unit: str
    energy_unit: str
    length_residual_mm: float
    elements_per_segment: int
    iterations: int
    curvatures: np.ndarray
    cables: dict = field(default_factory=dict)
    loads: Loads = NO_LOADS
    state: State | None = field(default=None, repr=False, compare=False)
    branch: str | None = None

    @property
    def max_residual_mm(self) -> float:
        """The largest cable-length residual over the taut held cables, mm."""
        return abs(self.length_residual_mm)
