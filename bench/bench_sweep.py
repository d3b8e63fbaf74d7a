"""A 1,001-pull sweep end to end (the command line, files included) against one profile solved
by the per-segment scipy SLSQP baseline, both measured in this run.

Run: .venv/bin/python bench/bench_sweep.py
"""

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from test_cross_check import slsqp_profile  # noqa: E402  the independent solver of the tests

from cablebot import Robot  # noqa: E402

CABLEBOT = Path(sys.executable).with_name("cablebot")


def main() -> None:
    out = Path(tempfile.mkdtemp())
    cmd = [str(CABLEBOT), "sweep", "routings/paper_mixed.yaml", "--start", "0", "--stop", "20", "--step", "0.02",
           "-o", str(out)]
    times = []
    for _ in range(5):
        start = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
    sweep = statistics.median(times)
    start = time.perf_counter()
    slsqp_profile(Robot(180, 9, 8, 12), [30, 30, 30, 30, 0, -30, -30, -30, -30], 15.0)
    baseline = time.perf_counter() - start
    print(f"cablebot sweep, 1,001 pulls 0..20 mm, end to end with both CSV files: {sweep:.2f} s (median of 5)")
    print(f"one profile by per-segment scipy SLSQP with numerical gradients: {baseline:.2f} s")
    print(f"the whole sweep takes {sweep / baseline:.0%} of one SLSQP profile")


if __name__ == "__main__":
    main()
