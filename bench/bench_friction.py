"""Friction at the holes: one profile and a there-and-back sweep with the capstan law, each
timed against the frictionless rod on the same robot, cables and pulls in the same run
(issue target: within 3x of it).

The robot is routings/two_section.yaml (six cables, a tip load) with cable s2a held and s1b
pulled with 0.5 N; friction mu = 0.2 on every cable. Each figure is the median of several
runs, alternating the two solvers, so that the load of a shared machine falls on both.

Run: .venv/bin/python bench/bench_friction.py [--quick]
"""

import statistics
import sys
import time
from pathlib import Path

import numpy as np

from cablebot.files.routing_file import load_routing_file
from cablebot.rod import solve_rod_cables, sweep_rod_cables

SPEC = load_routing_file(Path(__file__).parents[1] / "routings" / "two_section.yaml")
MU = 0.2


def timed(call, repeats: int):
    """Median seconds of ``call`` against the frictionless run of it, alternating the two."""
    times = {True: [], False: []}
    for _ in range(repeats):
        for friction in (True, False):
            start = time.perf_counter()
            call(friction)
            times[friction].append(time.perf_counter() - start)
    return statistics.median(times[True]), statistics.median(times[False])


def profile(friction: bool):
    return solve_rod_cables(
        SPEC.robot, SPEC.cables, {"s2a": 4.0}, {"s1b": 0.5}, SPEC.loads, friction=MU if friction else 0.0
    )


def there_and_back(friction: bool, steps: int = 20):
    pulls = np.linspace(0.0, 5.0, steps + 1)
    out = [({"s2a": float(p)}, {"s1b": 0.5}) for p in np.concatenate([pulls, pulls[::-1]])]
    return sweep_rod_cables(
        SPEC.robot,
        SPEC.cables,
        out,
        SPEC.loads,
        friction=MU if friction else 0.0,
        branches=["loading"] * len(pulls) + ["unloading"] * len(pulls),
    )


def main(quick: bool) -> None:
    repeats = 3 if quick else 7
    with_f, without = timed(profile, repeats)
    print(
        f"one profile (two_section, s2a held at 4 mm, s1b at 0.5 N, tip load): friction mu {MU}: "
        f"{with_f * 1e3:.1f} ms; frictionless (B, same run): {without * 1e3:.1f} ms; ratio {with_f / without:.2f} "
        "(target <= 3)"
    )
    with_f, without = timed(there_and_back, max(1, repeats // 2))
    count = 2 * 21
    print(
        f"there-and-back sweep, 0 to 5 mm and back in {count} profiles: friction {with_f:.2f} s "
        f"({with_f / count * 1e3:.1f} ms a profile); frictionless (B): {without:.2f} s; ratio {with_f / without:.2f} "
        "(target <= 3)"
    )
    rods = there_and_back(True)
    out, back = rods[20], rods[21]
    print(
        f"  at 5 mm: motor tension loading {out.cables['s2a'].tension:.4f} N, unloading "
        f"{back.cables['s2a'].tension:.4f} N; tips {np.linalg.norm(out.tip - back.tip):.3f} mm apart"
    )


if __name__ == "__main__":
    main("--quick" in sys.argv)
