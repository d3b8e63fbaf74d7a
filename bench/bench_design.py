"""`design --tip` on the paper's robot (9 segments, 12 holes: 11^9 routings), and how the search
time scales with n and holes, each measured in this run.

Run: .venv/bin/python bench/bench_design.py
"""

import time

from cablebot import Robot, solve
from cablebot.branch import natural_branches
from cablebot.design import design

MIXED = [30, 30, 30, 30, 0, -30, -30, -30, -30]


def timed(robot, target):
    natural_branches.cache_clear()
    start = time.perf_counter()
    result = design(robot, tip=target, top=5)
    return time.perf_counter() - start, result


def main() -> None:
    paper = Robot(180, 9, 8, 12)
    target = solve(paper, paper.routing(MIXED), 10.0).tip
    seconds, result = timed(paper, target)
    best = result.candidates[0]
    print(f"paper robot (n 9, 12 holes): {result.routings_searched:,} routings x {result.ratios} ratios in "
          f"{seconds:.1f} s; best tip error {best.tip_error_mm:.4f} mm (target: the mixed routing at 10 mm)")
    print("scaling (time, routings):")
    for n, holes in [(5, 12), (7, 12), (9, 8), (9, 12), (10, 12), (9, 16)]:
        robot = Robot(20.0 * n, n, 8, holes)
        target = solve(robot, robot.routing(0), 5.0).tip + [0.0, 3.0, -1.0]
        seconds, result = timed(robot, target)
        print(f"  n {n:2d}, holes {holes:2d}: {seconds:6.1f} s for {result.routings_searched:.2e} routings "
              f"(meet in the middle: {(holes - 1) ** ((n + 1) // 2):.1e} first halves against "
              f"{(holes - 1) ** (n // 2):.1e} second halves per ratio)")


if __name__ == "__main__":
    main()
