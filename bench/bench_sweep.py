"""Big sweeps written to disk, the whole process: ``cablebot sweep --num 100001`` from start to
exit, to CSV (tip.csv and profiles.csv) and to npz (sweep.npz), against B, a bare
``python -c "import numpy, yaml"``, all measured in this run (medians), with the peak memory of
the sweep process and the machine's load average; and a 2-pull sweep, the fixed cost. Goals: CSV at
most 30 B, npz at most 5 B.
Also a 1,001-pull sweep against one profile by the per-segment scipy SLSQP baseline of the tests.

Run: .venv/bin/python bench/bench_sweep.py [--million]   (--million adds 1,000,001 pulls to CSV
and to npz: a few minutes; their peak memory is the figure bounded at 1 GiB)
"""

import os
import resource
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


def timed(cmd, repeat: int) -> tuple[float, float, float]:
    """Median wall time of ``cmd`` (s), its median CPU time (user + system, its children
    included: steadier than wall time on a shared machine) and the largest peak RSS (MiB)."""
    times, cpu = [], []
    for _ in range(repeat):
        before = os.times()
        start = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
        after = os.times()
        cpu.append(after.children_user - before.children_user + after.children_system - before.children_system)
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    return statistics.median(times), statistics.median(cpu), peak


def sweep(num: int, out: Path, fmt: str = "csv") -> list[str]:
    return [
        str(CABLEBOT),
        "sweep",
        "routings/paper_mixed.yaml",
        "--start",
        "0",
        "--stop",
        "20",
        "--num",
        str(num),
        "--format",
        fmt,
        "-o",
        str(out),
    ]


def load() -> str:
    return f"load {os.getloadavg()[0]:.1f}"


def main() -> None:
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "cablebot")], check=True)
    out = Path(tempfile.mkdtemp())
    bare, bare_cpu, _ = timed([sys.executable, "-c", "import numpy, yaml"], 5)
    print(f"B, a bare python -c 'import numpy, yaml': {bare:.3f} s wall, {bare_cpu:.3f} s CPU (median of 5; {load()})")
    # the part of every sweep that does not grow with the pulls: imports, the CLI, the branch trace
    fixed, fixed_cpu, _ = timed(sweep(2, out / "fixed", "npz"), 3)
    print(
        f"sweep --num 2 --format npz, whole process (the fixed cost): {fixed:.2f} s = {fixed / bare:.1f} B wall; "
        f"{fixed_cpu:.2f} s CPU = {fixed_cpu / bare_cpu:.1f} B (median of 3; {load()})"
    )
    for fmt, goal in (("csv", 30), ("npz", 5)):
        big, big_cpu, peak = timed(sweep(100_001, out / fmt, fmt), 3)
        size = sum(p.stat().st_size for p in (out / fmt).iterdir()) / 1e6
        print(
            f"sweep --num 100001 --format {fmt} written to disk, whole process: {big:.2f} s = {big / bare:.1f} B "
            f"wall; {big_cpu:.2f} s CPU = {big_cpu / bare_cpu:.1f} B (goal: at most {goal} B; median of 3; "
            f"{size:.0f} MB on disk; peak memory {peak:.0f} MiB; {load()})"
        )
    if "--million" in sys.argv:
        for fmt in ("csv", "npz"):
            million, million_cpu, peak = timed(sweep(1_000_001, out / f"million-{fmt}", fmt), 1)
            print(
                f"sweep --num 1000001 --format {fmt} written to disk, whole process: {million:.1f} s = "
                f"{million / bare:.0f} B wall, {million_cpu:.1f} s CPU; peak memory {peak:.0f} MiB ({load()})"
            )
    small, _, _ = timed(
        [
            str(CABLEBOT),
            "sweep",
            "routings/paper_mixed.yaml",
            "--start",
            "0",
            "--stop",
            "20",
            "--step",
            "0.02",
            "-o",
            str(out / "small"),
        ],
        5,
    )
    start = time.perf_counter()
    slsqp_profile(Robot(180, 9, 8, 12), [30, 30, 30, 30, 0, -30, -30, -30, -30], 15.0)
    baseline = time.perf_counter() - start
    print(
        f"cablebot sweep, 1,001 pulls 0..20 mm, end to end with both CSV files: {small:.2f} s (median of 5); "
        f"one profile by per-segment scipy SLSQP: {baseline:.2f} s ({small / baseline:.0%} of it)"
    )


if __name__ == "__main__":
    main()
