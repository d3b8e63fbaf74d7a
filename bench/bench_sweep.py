"""Big sweeps written to disk, the whole process: ``cablebot sweep --num 100001`` from start to
exit, to CSV (tip.csv and profiles.csv) and to npz (sweep.npz), against B, a bare
``python -c "import numpy, yaml"``, all measured in this run (medians), with the peak memory of
the sweep process and the machine's load average; and a 2-pull sweep, the fixed cost. Goals: CSV at
most 30 B, npz at most 5 B.
Also a 1,001-pull sweep against one profile by the per-segment scipy SLSQP baseline of the tests.

Run: .venv/bin/python bench/bench_sweep.py [--million]   (--million adds 1,000,001 pulls to CSV
and to npz: a few minutes; their peak memory is the figure bounded at 1 GiB)
"""

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from timing import CABLEBOT, load, median, peak_children_mib, ratio, run, shown

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from test_cross_check import slsqp_profile  # noqa: E402  the independent solver of the tests

from cablebot import Robot  # noqa: E402


def timed(cmd, repeat: int) -> tuple[float, float | None, float | None]:
    """Median wall time of ``cmd`` (s), its median CPU time (user + system, its children
    included: steadier than wall time on a shared machine) and the largest peak RSS of the
    children so far (MiB); None for what the platform does not count."""
    runs = [run(cmd, cwd=ROOT) for _ in range(repeat)]
    return statistics.median(r[0] for r in runs), median(r[1] for r in runs), peak_children_mib()


def sweep(out: Path, *options: str) -> list[str]:
    """`cablebot sweep` of the paper's mixed routing from 0 to 20 mm into the folder ``out``."""
    pulls = ["--start", "0", "--stop", "20"]
    return [str(CABLEBOT), "sweep", "routings/paper_mixed.yaml", *pulls, *options, "-o", str(out)]


def numbered(num: int, out: Path, fmt: str) -> list[str]:
    """The sweep of ``num`` pulls written in the format ``fmt``."""
    return sweep(out, "--num", str(num), "--format", fmt)


def main() -> None:
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "cablebot")], check=True)
    out = Path(tempfile.mkdtemp())
    bare, bare_cpu, _ = timed([sys.executable, "-c", "import numpy, yaml"], 5)
    print(
        f"B, a bare python -c 'import numpy, yaml': {bare:.3f} s wall, {shown(bare_cpu, '.3f', ' s')} CPU "
        f"(median of 5; {load()})"
    )
    # the part of every sweep that does not grow with the pulls: imports, the CLI, the branch trace
    fixed, fixed_cpu, _ = timed(numbered(2, out / "fixed", "npz"), 3)
    print(
        f"sweep --num 2 --format npz, whole process (the fixed cost): {fixed:.2f} s = {fixed / bare:.1f} B wall; "
        f"{shown(fixed_cpu, '.2f', ' s')} CPU = {ratio(fixed_cpu, bare_cpu, '.1f')} B (median of 3; {load()})"
    )
    for fmt, goal in (("csv", 30), ("npz", 5)):
        big, big_cpu, peak = timed(numbered(100_001, out / fmt, fmt), 3)
        size = sum(p.stat().st_size for p in (out / fmt).iterdir()) / 1e6
        print(
            f"sweep --num 100001 --format {fmt} written to disk, whole process: {big:.2f} s = {big / bare:.1f} B "
            f"wall; {shown(big_cpu, '.2f', ' s')} CPU = {ratio(big_cpu, bare_cpu, '.1f')} B "
            f"(goal: at most {goal} B; median of 3; "
            f"{size:.0f} MB on disk; peak memory {shown(peak, '.0f', ' MiB')}; {load()})"
        )
    if "--million" in sys.argv:
        for fmt in ("csv", "npz"):
            million, million_cpu, peak = timed(numbered(1_000_001, out / f"million-{fmt}", fmt), 1)
            print(
                f"sweep --num 1000001 --format {fmt} written to disk, whole process: {million:.1f} s = "
                f"{million / bare:.0f} B wall, {shown(million_cpu, '.1f', ' s')} CPU; peak memory "
                f"{shown(peak, '.0f', ' MiB')} ({load()})"
            )
    small, _, _ = timed(sweep(out / "small", "--step", "0.02"), 5)
    start = time.perf_counter()
    slsqp_profile(Robot(180, 9, 8, 12), [30, 30, 30, 30, 0, -30, -30, -30, -30], 15.0)
    baseline = time.perf_counter() - start
    print(
        f"cablebot sweep, 1,001 pulls 0..20 mm, end to end with both CSV files: {small:.2f} s (median of 5); "
        f"one profile by per-segment scipy SLSQP: {baseline:.2f} s ({small / baseline:.0%} of it)"
    )


if __name__ == "__main__":
    main()
