"""cablebot: the shape of a cable-driven continuum robot for any disk-and-hole cable routing.

The Python API::

    from cablebot import Robot, solve
    robot = Robot(L0=180, n=9, a=8, holes=12)
    profile = solve(robot, robot.routing(30), pull_mm=10)
    profile.points  # (n+1, 3) backbone points, mm
"""

from .errors import CablebotError, InputError, SolverError, UnreachablePullError
from .kinematics import Profile, Sweep, max_pull, solve, solve_pulls
from .model import Robot, Routing, cable_segment_lengths
from .segment import SolverOptions

__version__ = "0.1.0"

__all__ = [
    "CablebotError", "InputError", "Profile", "Robot", "Routing", "SolverError", "SolverOptions",
    "Sweep", "UnreachablePullError", "__version__", "cable_segment_lengths", "max_pull", "solve",
    "solve_pulls",
]
