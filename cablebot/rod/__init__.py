"""The elastic-rod model (docs/mechanics.md): a Kirchhoff rod with sliding cables and dead loads."""

from ..robot.cable_state import CableState
from .api import solve_rod_cables, sweep_rod_cables
from .budget import RodSettings
from .model import DEFAULT_ELEMENTS, RodModel
from .profile import RodProfile

__all__ = [
    "DEFAULT_ELEMENTS",
    "CableState",
    "RodModel",
    "RodProfile",
    "RodSettings",
    "solve_rod_cables",
    "sweep_rod_cables",
]
