"""The mechanics model: convergence in the number of elements per segment (1, 2, 4, ..., 64) on
the paper's routings, and the speed of one converged profile and of a warm-started sweep,
compared in the same run with a plain scipy SLSQP on the same discretised energy.

Also the two-section robot of routings/two_section.yaml (six cables, a tip load): one profile
and a 100-step tension sweep; and one warm profile against B, a bare python start-up.

Run: .venv/bin/python bench/bench_mechanics.py [--quick]
"""

import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize

from cablebot import Robot
from cablebot.mechanics import DEFAULT_ELEMENTS, solve_rod, solve_rod_pulls
from cablebot.rod import solve_rod_cables, sweep_rod_cables
from cablebot.rod.discrete import Grid, Shape
from cablebot.routing_file import load_routing_file

ROBOT = Robot(180, 9, 8, 12)
ROUTINGS = {"straight": 0, "phi30": 30, "phi60": 60, "mixed": [30, 30, 30, 30, 0, -30, -30, -30, -30]}
COUNTS = (1, 2, 4, 8, 16, 20, 32, 64)


def convergence() -> None:
    print("tip error against the extrapolated limit (Richardson from m = 32 and 64), mm")
    print(f"{'routing':9s} {'pull':>4s} " + " ".join(f"{f'm={m}':>8s}" for m in COUNTS))
    worst = {m: 0.0 for m in COUNTS}
    for name, phi in ROUTINGS.items():
        for pull in (5.0, 10.0):
            tips = {m: solve_rod(ROBOT, ROBOT.routing(phi), pull, m).tip for m in COUNTS}
            limit = tips[64] + (tips[64] - tips[32]) / 3  # the midpoint rule's error is O(h^2)
            errors = {m: float(np.linalg.norm(tips[m] - limit)) for m in COUNTS}
            for m in COUNTS:
                worst[m] = max(worst[m], errors[m])
            print(f"{name:9s} {pull:4g} " + " ".join(f"{errors[m]:8.4f}" for m in COUNTS))
    print(f"{'worst':14s} " + " ".join(f"{worst[m]:8.4f}" for m in COUNTS))
    print(f"default: {DEFAULT_ELEMENTS} elements per segment, worst error {worst[DEFAULT_ELEMENTS]:.4f} mm")


def slsqp_profile(routing, pull, m):
    """A plain SLSQP on the same discretised energy and constraint (numerical gradients)."""
    alpha = np.concatenate([[0.0], np.cumsum(routing.phi_rad)])
    rod = Grid(ROBOT, alpha[None], [ROBOT.n], m)
    total = float(rod.rest_lengths[0])
    k = rod.k_diag

    def length(x):
        return float(Shape(rod, x.reshape(-1, 3)).lengths(rod)[0])

    res = minimize(lambda x: 0.5 * float(k @ (x * x)), np.zeros(3 * rod.count), jac=lambda x: k * x,
                   constraints=[{"type": "eq", "fun": lambda x: length(x) - (total - pull)}], method="SLSQP",
                   options={"ftol": 1e-14, "maxiter": 1000})
    return Shape(rod, res.x.reshape(-1, 3)).p[-1]


def bare_python() -> float:
    """B: a bare `python -c "import numpy, yaml"`, best of 5, s."""
    best = math.inf
    for _ in range(5):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import numpy, yaml"], check=True)
        best = min(best, time.perf_counter() - start)
    return best


def two_section() -> None:
    """The two-section robot, six cables, a tip load: one profile and a 100-step tension sweep."""
    spec = load_routing_file(Path(__file__).parent.parent / "routings" / "two_section.yaml")
    inputs = {"s1a": 2.0, "s2b": 3.0}
    solve_rod_cables(spec.robot, spec.cables, inputs, {"s2c": 0.5}, spec.loads)
    best = math.inf
    for _ in range(5):
        start = time.perf_counter()
        solve_rod_cables(spec.robot, spec.cables, inputs, {"s2c": 0.5}, spec.loads)
        best = min(best, time.perf_counter() - start)
    steps = [(inputs, {"s2c": t}) for t in np.linspace(0.05, 2.0, 100)]
    start = time.perf_counter()
    sweep_rod_cables(spec.robot, spec.cables, steps, spec.loads)
    per = (time.perf_counter() - start) / len(steps)
    print(f"two-section robot, 6 cables (2 held, 1 tension, 3 free), tip load: one profile {best * 1e3:.1f} ms; "
          f"100-step tension sweep {per * 1e3:.1f} ms per profile (target 20 ms)")


def speed() -> None:
    routing = ROBOT.routing(ROUTINGS["mixed"])
    solve_rod(ROBOT, routing, 10.0)
    single = math.inf
    for _ in range(20):
        start = time.perf_counter()
        profile = solve_rod(ROBOT, routing, 10.0)
        single = min(single, time.perf_counter() - start)
    b = bare_python()
    print(f"B = bare python -c 'import numpy, yaml': {b * 1e3:.0f} ms (this run)")
    print(f"one rod profile, warm (mixed routing, 10 mm): {single * 1e3:.2f} ms = {single / b:.4f} B "
          "(issue 15 target <= 0.015 B)")
    pulls = np.linspace(0, 20, 201)
    start = time.perf_counter()
    solve_rod_pulls(ROBOT, routing, pulls)
    per_pull = (time.perf_counter() - start) / len(pulls)
    start = time.perf_counter()
    tip = slsqp_profile(routing, 10.0, DEFAULT_ELEMENTS)
    baseline = time.perf_counter() - start
    print(f"one converged profile (mixed routing, 10 mm, m = {DEFAULT_ELEMENTS}): {single * 1e3:.1f} ms")
    print(f"warm-started sweep, 201 pulls 0..20 mm: {per_pull * 1e3:.2f} ms per pull")
    print(f"plain scipy SLSQP on the same discretised energy: {baseline:.2f} s "
          f"(tip agrees to {np.linalg.norm(tip - profile.tip):.1e} mm): {baseline / single:.0f}x slower")


if __name__ == "__main__":
    speed()
    two_section()
    if "--quick" not in sys.argv:
        convergence()
