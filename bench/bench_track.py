"""track and the warm solver against B = `python -c "import numpy, yaml"`, same machine, same run.

Issue #28's targets: track of 100 waypoints on the two-section robot (routings/two_section.yaml,
its 2 g payload, tensions of s1a and s2b, the rod at its default 20 elements a segment) within
5 s, and a warm ``step`` within 2 ms. The path is made from known tensions, so every waypoint is
reachable. Each figure (wall and CPU time) is printed beside B (a bare interpreter with numpy and yaml, timed
alternately with the rest so that the shared machine's load falls on both).

Run: .venv/bin/python bench/bench_track.py [--quick]
"""

import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from timing import load

import cablebot
from cablebot.inverse.track import track

ROOT = Path(__file__).resolve().parents[1]
SPEC = cablebot.load(ROOT / "routings" / "two_section.yaml")


def base_s() -> float:
    """One B, s."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import numpy, yaml"], check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    quick = "--quick" in sys.argv
    count = 20 if quick else 100
    s = np.linspace(0.0, 1.0, count)
    solver = SPEC.solver(model="mechanics")
    path = np.array([solver.step(tensions={"s1a": 0.1 + 0.3 * t, "s2b": 0.05 + 0.2 * t}).tip for t in s])
    bases = [base_s() for _ in range(5)]
    start, cpu = time.perf_counter(), time.process_time()
    found = track(SPEC, ["s1a", "s2b"], path, model="mechanics", kind="tension")
    tracked, tracked_cpu = time.perf_counter() - start, time.process_time() - cpu
    bases += [base_s() for _ in range(5)]
    steps, cpus = [], []
    for k in range(50 if quick else 200):  # small moves, as a control loop's
        begin, cpu = time.perf_counter(), time.process_time()
        solver.step(tensions={"s1a": 0.4 - 1e-4 * k, "s2b": 0.25}).tip  # noqa: B018 (what a loop reads)
        steps.append(time.perf_counter() - begin)
        cpus.append(time.process_time() - cpu)
    b = statistics.median(bases)
    print(f"B = python -c 'import numpy, yaml': {b * 1e3:.0f} ms (median of {len(bases)}; {load()})")
    print(
        f"track, {count} waypoints, two-section robot: {tracked:.2f} s = {tracked / b:.1f} B, "
        f"CPU {tracked_cpu:.2f} s ({found.shapes_solved} shapes, largest error {found.errors_mm.max():.1e} mm; "
        "goal 5 s for 100)"
    )
    warm, warm_cpu = statistics.median(steps), statistics.median(cpus)
    print(
        f"warm step: {warm * 1e3:.2f} ms = {warm / b:.3f} B, CPU {warm_cpu * 1e3:.2f} ms "
        f"(median of {len(steps)}; goal 2 ms)"
    )


if __name__ == "__main__":
    main()
