"""Solver speed on the paper's mixed routing, with the SLSQP baseline measured in the same run.

Run: .venv/bin/python bench/bench_solver.py
"""

import statistics
import subprocess
import sys
import time
import tracemalloc
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_cross_check import slsqp_profile  # noqa: E402  the independent solver of the tests

from cablebot import Robot, solve, solve_pulls  # noqa: E402
from cablebot.kinematic.branch import natural_branches  # noqa: E402

ROBOT = Robot(L0=180, n=9, a=8, holes=12)
PHI = [30, 30, 30, 30, 0, -30, -30, -30, -30]
ROUTING = ROBOT.routing(PHI)


def best_of(fun, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fun()
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times)


#: The first solve() of a fresh process, solver time only (issue 15, row 2).
FIRST_SOLVE = """
import time
from cablebot import Robot, solve
robot = Robot(L0=180, n=9, a=8, holes=12)
routing = robot.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])
start = time.perf_counter()
solve(robot, routing, 15.0)
print(time.perf_counter() - start)
"""


def first_solve_against_b(repeat=15):
    """Median first solve() in a fresh process and B (python -c "import numpy, yaml"), run alternately."""
    base, first = [], []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import numpy, yaml"], check=True)
        base.append(time.perf_counter() - start)
        out = subprocess.run([sys.executable, "-c", FIRST_SOLVE], check=True, capture_output=True, text=True)
        first.append(float(out.stdout))
    return statistics.median(first), statistics.median(base)


def main() -> None:
    first, base = first_solve_against_b()
    print(
        f"first solve() in a fresh process (solver time only, paper mixed routing, 15 mm): {first * 1e3:.1f} ms "
        f"= {first / base:.3f} B, B = {base * 1e3:.0f} ms (medians of 15; target: at most 0.05 B)"
    )
    natural_branches.cache_clear()
    start = time.perf_counter()
    solve(ROBOT, ROUTING, 15.0)
    cold = time.perf_counter() - start
    _, single = best_of(lambda: solve(ROBOT, ROUTING, 15.0), 2000)
    print(
        f"single profile, paper mixed routing, 15 mm: {single * 1e3:.3f} ms (median of 2000; "
        f"the first call, which also traces the natural branches, {cold * 1e3:.1f} ms)"
    )
    pulls = np.linspace(0, 20, 1000)
    _, sweep = best_of(lambda: solve_pulls(ROBOT, ROUTING, pulls), 20)
    print(f"1,000-pull sweep (0 to 20 mm): {sweep * 1e3:.1f} ms (median of 20)")
    pulls = np.linspace(0, 20, 100_000)
    tracemalloc.start()
    start = time.perf_counter()
    result = solve_pulls(ROBOT, ROUTING, pulls)
    big = time.perf_counter() - start
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(
        f"100,000-pull sweep: {big:.2f} s, peak memory {peak / 2**20:.0f} MiB "
        f"(results alone {(result.points.nbytes + result.holes.nbytes + result.frames.nbytes) / 2**20:.0f} MiB)"
    )
    start = time.perf_counter()
    reference = slsqp_profile(ROBOT, PHI, 15.0)
    baseline = time.perf_counter() - start
    agree = np.abs(reference - solve(ROBOT, ROUTING, 15.0).points).max()
    print(f"baseline, per-segment scipy SLSQP with numerical gradients: {baseline:.2f} s (agrees to {agree:.1e} mm)")
    print(f"speed-up on one profile: {baseline / single:,.0f}x (warm), {baseline / cold:,.0f}x (first call)")


if __name__ == "__main__":
    main()
