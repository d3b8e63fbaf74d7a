"""What the rod model returns: a RodProfile (the shape at the disks, the cables' states, the
energy)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..kinematic.forward import Shape as ShapeMixin
from ..robot.loads import NO_LOADS, Loads
from ..robot.model import Robot, Routing
from .equations import State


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
