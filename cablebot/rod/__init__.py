"""The elastic-rod model (docs/mechanics.md): a Kirchhoff rod with sliding cables and dead loads."""

from .api import DEFAULT_ELEMENTS, CableState, RodModel, RodProfile, solve_rod_cables, sweep_rod_cables

__all__ = ["DEFAULT_ELEMENTS", "CableState", "RodModel", "RodProfile", "solve_rod_cables", "sweep_rod_cables"]
