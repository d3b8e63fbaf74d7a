"""Not a test module: `mypy` (in .ci/run) checks that the public API, lazy exports included, is
typed as a user sees it. Running it does the same calls."""

from typing import assert_type

import numpy as np

from cablebot import (
    Cable,
    CablesProfile,
    Profile,
    Robot,
    RodProfile,
    Routing,
    Sweep,
    max_pull,
    solve,
    solve_cables,
    solve_pulls,
    solve_rod,
)

robot = Robot(L0=180, n=9, a=8, holes=12)
routing = robot.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])
assert_type(routing, Routing)
assert_type(solve(robot, routing, 15.0), Profile)
assert_type(solve_pulls(robot, routing, [0.0, 5.0]), Sweep)
assert_type(max_pull(robot, routing), float)
assert_type(solve(robot, routing, 15.0).points, np.ndarray)
assert_type(solve_rod(robot, routing, 5.0), RodProfile)
two = (Cable("A", 0, robot.routing(0)), Cable("B", 3, robot.routing(0)))
assert_type(solve_cables(robot, two, {"A": 8.0, "B": 3.0}), CablesProfile)
