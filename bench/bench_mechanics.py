"""The rod model's speed, each figure against B = a bare `python -c "import numpy, yaml"` measured
in the same run, and its convergence in the number of elements per segment.

- Issue 15, the rod row: one rod-model profile, warm (paper robot, mixed routing, 10 mm pull);
  target at most 0.015 B.
- Issue 11, the speed point: the two-section robot of routings/two_section.yaml (six cables:
  two held, one pulled with a tension, three free; a tip load): one profile, and a 100-step
  tension sweep; target 20 ms per profile.
- Issue 31: a tip twist of 2000 N mm about the axis of a straight robot with its cable held
  (L0 200, n 10, E 54000, d 1.4; 516 Newton iterations before long steps were accepted).
- What the element count costs: one warm profile at m = 8, 16, 20 (the default), 32.
- The convergence study behind the default m (tip error against m = 1 .. 64 on the paper's
  routings, against the Richardson limit); --slsqp adds a plain scipy SLSQP on the same
  discretised energy (numerical gradients: minutes).

Rounds alternate B and the timed calls, so the load of the shared machine falls on both alike;
each figure is the median over the rounds of the wall time and of the CPU time (which the load
moves far less). Run: .venv/bin/python bench/bench_mechanics.py [--quick] [--slsqp]
"""

import sys
import time
from pathlib import Path

import numpy as np
from timing import median, ms, ratio, run

from cablebot import Robot
from cablebot.files.routing_file import load_routing_file
from cablebot.kinematic.cables import Cable
from cablebot.robot.loads import Loads
from cablebot.rod import solve_rod_cables, sweep_rod_cables
from cablebot.rod.mechanics import DEFAULT_ELEMENTS, solve_rod

ROBOT = Robot(180, 9, 8, 12)
ROUTINGS = {"straight": 0, "phi30": 30, "phi60": 60, "mixed": [30, 30, 30, 30, 0, -30, -30, -30, -30]}
COUNTS = (1, 2, 4, 8, 16, 20, 32, 64)
TWO_SECTION = Path(__file__).resolve().parents[1] / "routings" / "two_section.yaml"
HELD, TENSION = {"s1a": 2.0, "s2b": 3.0}, {"s2c": 0.5}


def bare_python() -> tuple[float, float | None]:
    """B once: wall and CPU time (user + system; None where not counted) of `python -c "import numpy, yaml"`, s."""
    return run([sys.executable, "-c", "import numpy, yaml"])


def timed(call, repeat: int = 1) -> tuple[float, float]:
    """Wall and CPU time of ``call``, s per call, the best of ``repeat`` (each is short: the best
    is the one the machine's other work did not interrupt)."""
    best = (float("inf"), float("inf"))
    for _ in range(repeat):
        wall, cpu = time.perf_counter(), time.process_time()
        call()
        best = min(best, (time.perf_counter() - wall, time.process_time() - cpu))
    return best


def rounds(calls: dict, count: int) -> tuple[tuple[float, float], dict]:
    """Median wall and CPU time of B and of each call over ``count`` alternating rounds."""
    for call, _ in calls.values():
        call()  # warm: the grid is built, numpy's code paths are loaded
    base, seen = [], {name: [] for name in calls}
    for _ in range(count):
        base.append(bare_python())
        for name, (call, repeat) in calls.items():
            seen[name].append(timed(call, repeat))
    medians = lambda ts: (median(t[0] for t in ts), median(t[1] for t in ts))  # noqa: E731
    return medians(base), {name: medians(ts) for name, ts in seen.items()}


def speed(count: int) -> None:
    mixed = ROBOT.routing(ROUTINGS["mixed"])
    spec = load_routing_file(TWO_SECTION)
    steps = [(HELD, {"s2c": t}) for t in np.linspace(0.05, 2.0, 100)]
    calls = {
        "mixed": (lambda: solve_rod(ROBOT, mixed, 10.0), 10),
        "two": (lambda: solve_rod_cables(spec.robot, spec.cables, HELD, TENSION, spec.loads), 3),
        "sweep": (lambda: sweep_rod_cables(spec.robot, spec.cables, steps, spec.loads), 1),
    }
    for m in (8, 16, 32):
        calls[f"m={m}"] = (lambda m=m: solve_rod(ROBOT, mixed, 10.0, m), 5)
    (b_wall, b_cpu), got = rounds(calls, count)
    print(
        f'B = python -c "import numpy, yaml": wall {b_wall * 1e3:.0f} ms, CPU {ms(b_cpu)} '
        f"(medians of {count} rounds, alternating with the figures below)"
    )

    def both(name, per=1):
        wall, cpu = got[name]
        return (
            f"wall {wall / per * 1e3:.2f} ms = {wall / per / b_wall:.4f} B, CPU {cpu / per * 1e3:.2f} ms = "
            f"{ratio(cpu / per, b_cpu, '.4f')} B"
        )

    print(
        f"one rod profile, warm (mixed routing, 10 mm, m = {DEFAULT_ELEMENTS}): {both('mixed')} "
        "(issue 15 target: at most 0.015 B)"
    )
    print(
        f"two-section robot, 6 cables (2 held, 1 tension, 3 free), tip load, one profile: {both('two')} "
        "(issue 11 target: 20 ms)"
    )
    print(f"  the same, 100-step tension sweep (s2c 0.05 .. 2 N), per profile: {both('sweep', len(steps))}")
    print(
        "what the element count costs (mixed, 10 mm, one profile, CPU): "
        + ", ".join(f"m = {m}: {got[f'm={m}'][1] / got['mixed'][1]:.2f}x" for m in (8, 16, 32))
        + f" the default's ({DEFAULT_ELEMENTS})"
    )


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


def slsqp() -> None:
    """A plain SLSQP on the same discretised energy and constraint (numerical gradients)."""
    from scipy.optimize import minimize

    from cablebot.rod.discrete import Grid
    from cablebot.rod.shape import Shape

    routing = ROBOT.routing(ROUTINGS["mixed"])
    alpha = np.concatenate([[0.0], np.cumsum(routing.phi_rad)])
    rod = Grid(ROBOT, alpha[None], [ROBOT.n], DEFAULT_ELEMENTS)
    total = float(rod.rest_lengths[0])
    k = rod.k_diag

    def length(x):
        return float(Shape(rod, x.reshape(-1, 3)).lengths(rod)[0])

    start = time.perf_counter()
    res = minimize(
        lambda x: 0.5 * float(k @ (x * x)),
        np.zeros(3 * rod.count),
        jac=lambda x: k * x,
        constraints=[{"type": "eq", "fun": lambda x: length(x) - (total - 10.0)}],
        method="SLSQP",
        options={"ftol": 1e-14, "maxiter": 1000},
    )
    baseline = time.perf_counter() - start
    tip = Shape(rod, res.x.reshape(-1, 3)).p[-1]
    ours = timed(lambda: solve_rod(ROBOT, routing, 10.0), 10)[0]
    gap = np.linalg.norm(tip - solve_rod(ROBOT, routing, 10.0).tip)
    print(
        f"plain scipy SLSQP on the same discretised energy (mixed, 10 mm): {baseline:.2f} s, "
        f"{baseline / ours:.0f}x the rod solver's; the tips agree to {gap:.1e} mm"
    )


def twist(count: int) -> None:
    """Issue 31's tip twist with the cable held: its time beside B, and its Newton iterations."""
    robot = Robot(200, 10, 8, 12, E=54000, backbone_diameter=1.4)
    cable = (Cable("cable", 0, robot.routing(0)),)
    loads = Loads(tip_moment_Nmm=(0, 0, 2000))
    solve = lambda: solve_rod_cables(robot, cable, {"cable": 0.0}, loads=loads)  # noqa: E731
    (b_wall, b_cpu), got = rounds({"twist": (solve, 1)}, count)
    wall, cpu = got["twist"]
    print(
        f"tip twist 2000 N mm, cable held (issue 31; m = {DEFAULT_ELEMENTS}): {solve().iterations} Newton "
        f"iterations, wall {wall:.2f} s = {wall / b_wall:.1f} B, CPU {cpu:.2f} s = {ratio(cpu, b_cpu, '.1f')} B "
        f"(B here: wall {b_wall * 1e3:.0f} ms, CPU {ms(b_cpu)}; medians of {count} rounds)"
    )


if __name__ == "__main__":
    speed(5 if "--quick" in sys.argv else 15)
    twist(3 if "--quick" in sys.argv else 5)
    if "--quick" not in sys.argv:
        convergence()
    if "--slsqp" in sys.argv:
        slsqp()
