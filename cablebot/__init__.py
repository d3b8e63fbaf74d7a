"""cablebot: the shape of a cable-driven continuum robot for any disk-and-hole cable routing.

The Python API::

    from cablebot import Robot, solve
    robot = Robot(L0=180, n=9, a=8, holes=12)
    profile = solve(robot, robot.routing(30), pull_mm=10)
    profile.points  # (n+1, 3) backbone points, mm
"""

from typing import TYPE_CHECKING, Any

from .errors import CablebotError, InputError, SolverError, UnreachablePullError
from .kinematics import Profile, Sweep, max_pull, solve, solve_pulls
from .model import Robot, Routing, cable_segment_lengths
from .segment import SolverOptions

if TYPE_CHECKING:  # what _LAZY imports on first use, for type checkers and IDEs (a test keeps the two equal)
    from .cables import Cable, CablesProfile, ConflictingPullsError, solve_cables, solve_cables_many
    from .mechanics import RodProfile, contrast, solve_rod, solve_rod_pulls

#: Imported on first use, so that ``import cablebot`` (and ``cablebot solve``) stays lean.
_LAZY = {name: "cables" for name in ("Cable", "CablesProfile", "ConflictingPullsError", "solve_cables",
                                     "solve_cables_many")}
_LAZY |= {name: "mechanics" for name in ("RodProfile", "contrast", "solve_rod", "solve_rod_pulls")}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib
        return getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
    raise AttributeError(f"module 'cablebot' has no attribute {name!r}")


__version__ = "0.1.0"

__all__ = [
    "Cable", "CablebotError", "CablesProfile", "ConflictingPullsError", "InputError", "Profile", "Robot",
    "RodProfile", "Routing", "SolverError", "SolverOptions", "Sweep", "UnreachablePullError", "__version__",
    "cable_segment_lengths", "contrast", "max_pull", "solve", "solve_cables", "solve_cables_many", "solve_pulls",
    "solve_rod", "solve_rod_pulls",
]
