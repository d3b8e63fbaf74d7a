"""Tolerance runs at scale, beside B = `python -c "import numpy, yaml"` (same machine, same run).

Goals (issue 27): 10,000 kinematic samples (paper_phi30, a pull tolerance) within 3 s; 1,000
rod samples of routings/two_section.yaml (a tension tolerance on s2a) within 10 s in one
process, and within 0.6 of that with --workers 2. The times are of the library's run (drawing,
solving, the sensitivities and the statistics), in-process, CPU and wall; the --workers run's
wall time includes spawning its two processes. The machine (2 cores) is shared, so the load is
printed too.

Run: .venv/bin/python bench/bench_tolerance.py
"""

import statistics
import subprocess
import sys
import time
from pathlib import Path

from timing import load

import cablebot
from cablebot.output import json_text
from cablebot.sampling.tolerance import analyse, plan
from cablebot.sampling.tolerances import Tolerance

ROOT = Path(__file__).resolve().parents[1]


def b_seconds(repeat: int = 7) -> float:
    """B: the median wall time of a bare `python -c "import numpy, yaml"`."""
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", "import numpy, yaml"], check=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def timed(study, workers: int = 1) -> tuple[float, float, dict]:
    cpu = time.process_time()
    start = time.perf_counter()
    result = analyse(study, workers=workers)
    wall = time.perf_counter() - start
    return wall, time.process_time() - cpu, result["document"]


def main() -> None:
    b = b_seconds()
    print(f'B = python -c "import numpy, yaml": {b * 1e3:.0f} ms ({load()})')
    phi30 = cablebot.load(ROOT / "routings" / "paper_phi30.yaml")
    kin = plan(phi30, {"cable": 10.0}, {}, "kinematic", None, (Tolerance("pull_mm", sd=0.1),), 10_000, 0)
    analyse(plan(phi30, {"cable": 10.0}, {}, "kinematic", None, (Tolerance("pull_mm", sd=0.1),), 100, 0))  # warm
    wall, cpu, doc = timed(kin)
    print(
        f"10,000 kinematic samples: {wall:.2f} s wall, {cpu:.2f} s CPU = {wall / b:.0f} B "
        f"(goal 3 s; {doc['solved']} solved)"
    )
    sections = cablebot.load(ROOT / "routings" / "two_section.yaml")
    rod = plan(sections, {}, {"s2a": 1.0}, "mechanics", None, (Tolerance("tension_N", sd=0.02),), 1000, 0)
    wall1, cpu1, doc1 = timed(rod)
    print(
        f"1,000 rod samples, one process: {wall1:.2f} s wall, {cpu1:.2f} s CPU = {wall1 / b:.0f} B "
        f"(goal 10 s; {doc1['solved']} solved; {load()})"
    )
    wall2, _, doc2 = timed(rod, workers=2)
    assert json_text(doc2) == json_text(doc1), "--workers 2 gave other numbers"
    print(
        f"1,000 rod samples, --workers 2: {wall2:.2f} s wall = {wall2 / wall1:.2f} of one process "
        f"(goal 0.6; the same numbers; {load()})"
    )


if __name__ == "__main__":
    main()
