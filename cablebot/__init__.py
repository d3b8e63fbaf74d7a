"""cablebot: the shape of a cable-driven continuum robot for any disk-and-hole cable routing.

The Python API::

    import cablebot
    spec = cablebot.load("routings/two_section.yaml")  # robot, cables, loads
    shape = spec.solve(pulls={"s1a": 2}, tensions={"s2a": 1.5}, model="mechanics")
    shape.points  # (n+1, 3) backbone points, mm; shape.holes, shape.cables, shape.to_dict()

or, for the paper's one-cable robot::

    from cablebot import Robot, solve
    robot = Robot(L0=180, n=9, a=8, holes=12)
    profile = solve(robot, robot.routing(30), pull_mm=10)

Every name is imported on first use: ``import cablebot`` imports nothing else, so that the
``cablebot`` command can handle Ctrl-C from its first line (cablebot/entry.py), before numpy.
"""

#: False when run; type checkers take it as true (``typing`` is not imported: it costs start-up).
TYPE_CHECKING = False
if TYPE_CHECKING:  # what _LAZY imports on first use, for type checkers and IDEs (a test keeps the two equal)
    from .api import Shape, Shapes, Spec
    from .errors import CablebotError, InputError, SolverError, UnreachablePullError
    from .files.routing_file import load
    from .kinematic.cables import Cable, CablesProfile, ConflictingPullsError, solve_cables, solve_cables_many
    from .kinematic.forward import Profile, Sweep, max_pull, solve, solve_pulls
    from .kinematic.segment import SolverOptions
    from .measure.contrast import contrast
    from .robot.cable_state import CableState
    from .robot.model import Robot, Routing, cable_segment_lengths
    from .rod.mechanics import RodProfile, solve_rod, solve_rod_pulls

#: Every public name and the module it comes from, imported on first use.
_LAZY = {
    name: "kinematic.cables"
    for name in ("Cable", "CablesProfile", "ConflictingPullsError", "solve_cables", "solve_cables_many")
}
_LAZY |= {name: "errors" for name in ("CablebotError", "InputError", "SolverError", "UnreachablePullError")}
_LAZY |= {name: "kinematic.forward" for name in ("Profile", "Sweep", "max_pull", "solve", "solve_pulls")}
_LAZY |= {name: "rod.mechanics" for name in ("RodProfile", "solve_rod", "solve_rod_pulls")}
_LAZY |= {"contrast": "measure.contrast"}
_LAZY |= {name: "robot.model" for name in ("Robot", "Routing", "cable_segment_lengths")}
_LAZY |= {"SolverOptions": "kinematic.segment", "CableState": "robot.cable_state", "load": "files.routing_file"}
_LAZY |= {name: "api" for name in ("Shape", "Shapes", "Spec")}


def __getattr__(name: str) -> object:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(f".{_LAZY[name]}", __name__), name)
        globals()[name] = value  # found once: later lookups do not come here
        return value
    raise AttributeError(f"module 'cablebot' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


__version__ = "0.1.0"

__all__ = [
    "Cable",
    "CableState",
    "CablebotError",
    "CablesProfile",
    "ConflictingPullsError",
    "InputError",
    "Profile",
    "Robot",
    "RodProfile",
    "Routing",
    "Shape",
    "Shapes",
    "SolverError",
    "SolverOptions",
    "Spec",
    "Sweep",
    "UnreachablePullError",
    "__version__",
    "cable_segment_lengths",
    "load",
    "contrast",
    "max_pull",
    "solve",
    "solve_cables",
    "solve_cables_many",
    "solve_pulls",
    "solve_rod",
    "solve_rod_pulls",
]
