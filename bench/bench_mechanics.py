"""The mechanics model: convergence in the number of elements per segment (1, 2, 4, ..., 64) on
the paper's routings, and the speed of one converged profile and of a warm-started sweep,
compared in the same run with a plain scipy SLSQP on the same discretised energy.

Run: .venv/bin/python bench/bench_mechanics.py
"""

import time

import numpy as np
from scipy.optimize import minimize

from cablebot import Robot
from cablebot.mechanics import DEFAULT_ELEMENTS, _Rod, solve_rod, solve_rod_pulls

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
    rod = _Rod(ROBOT, routing, m)
    total = float(sum(np.linalg.norm(np.diff(rod.holes(*rod.shape(np.zeros((1, rod.count, 3)))[:2])[0], axis=0),
                                     axis=1)))
    k = np.tile(rod.h * rod.stiffness, rod.count)

    def length(x):
        frames, nodes, _, _ = rod.shape(x.reshape(1, -1, 3))
        return float(np.linalg.norm(np.diff(rod.holes(frames, nodes)[0], axis=0), axis=1).sum())

    res = minimize(lambda x: 0.5 * float(k @ (x * x)), np.zeros(3 * rod.count), jac=lambda x: k * x,
                   constraints=[{"type": "eq", "fun": lambda x: length(x) - (total - pull)}], method="SLSQP",
                   options={"ftol": 1e-14, "maxiter": 1000})
    frames, nodes, _, _ = rod.shape(res.x.reshape(1, -1, 3))
    return nodes[0, -1]


def speed() -> None:
    routing = ROBOT.routing(ROUTINGS["mixed"])
    solve_rod(ROBOT, routing, 10.0)
    start = time.perf_counter()
    for _ in range(10):
        profile = solve_rod(ROBOT, routing, 10.0)
    single = (time.perf_counter() - start) / 10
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
    convergence()
    speed()
