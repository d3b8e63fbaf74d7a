"""Not a test module: `mypy` (in .ci/run) checks that the public API, lazy exports included, is
typed as a user sees it; each assert_type states what a call must give. Running it does the
same calls."""

import dataclasses
from pathlib import Path
from typing import assert_type

import numpy as np

import cablebot
from cablebot import (
    Cable,
    CablebotError,
    CablesProfile,
    CableState,
    InputError,
    Profile,
    Robot,
    RodProfile,
    Routing,
    Shape,
    Shapes,
    SolverOptions,
    Spec,
    Sweep,
    cable_segment_lengths,
    contrast,
    max_pull,
    solve,
    solve_cables,
    solve_cables_many,
    solve_pulls,
    solve_rod,
    solve_rod_pulls,
)
from cablebot.examples import example_names, example_path, starter_text
from cablebot.files.routing_file import load_routing_file

robot = Robot(L0=180, n=9, a=8, holes=12)
routing = robot.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])
tapered = dataclasses.replace(
    robot, a=tuple(8.0 - 0.2 * k for k in range(10)), spacing_mm=(20.0,) * 8 + (21.0,), L0=181.0
)
assert_type(tapered, Robot)
assert_type(tapered.L0, float)
assert_type(tapered.l0, float)
assert_type(tapered.segment_lengths_mm, np.ndarray)
assert_type(tapered.hole_radii_mm, np.ndarray)
assert_type(tapered.hole_offsets_deg, np.ndarray)
assert_type(tapered.disk_radii_mm, np.ndarray | None)
assert_type(tapered.uniform, bool)
assert_type(routing, Routing)
assert_type(routing.mirrored(), Routing)
assert_type(cable_segment_lengths(robot, routing), np.ndarray)
profile = solve(robot, routing, 15.0, SolverOptions())
assert_type(profile, Profile)
assert_type(profile.points, np.ndarray)
assert_type(profile.tip, np.ndarray)
assert_type(profile.deflection_mm, float)
assert_type(solve_pulls(robot, routing, [0.0, 5.0]), Sweep)
assert_type(max_pull(robot, routing), float)

assert_type(solve_rod(robot, routing, 5.0), RodProfile)
assert_type(solve_rod_pulls(robot, routing, [2.0, 5.0]), list[RodProfile])
kinematic, rods, rows = contrast(robot, routing, [5.0])

two = (Cable("A", 0, robot.routing(0)), Cable("B", 3, robot.routing(0)))
assert_type(solve_cables(robot, two, {"A": 8.0, "B": 3.0}), CablesProfile)
assert_type(solve_cables_many(robot, two, [{"A": 1.0}, {"A": 2.0}]), list[CablesProfile])

assert_type(example_names(), list[str])
path = example_path("paper_mixed")
assert_type(path, Path)
spec = load_routing_file(path)
assert_type(spec, Spec)
assert_type(spec.robot, Robot)
assert_type(spec.routing, Routing)
assert_type(cablebot.load(path), Spec)
shape = spec.solve(pulls={"cable": 15.0})
assert_type(shape, Shape)
assert_type(shape.points, np.ndarray)
assert_type(shape.holes, dict[str, np.ndarray])
assert_type(shape.cables["cable"], CableState)
assert_type(shape.cables["cable"].tension_N, float | None)
assert_type(shape.to_dict(), dict)
assert_type(spec.sweep(pulls=[0.0, 5.0]), Shapes)
assert_type(Spec.of(robot, routing).solve(5.0, model="mechanics").tip, np.ndarray)
assert_type(starter_text("mine"), str)
assert_type(cablebot.__version__, str)

try:
    robot.routing(25)
except InputError as e:
    assert_type(e, InputError)
    assert isinstance(e, CablebotError) and e.field == "routing.phi[0]"
