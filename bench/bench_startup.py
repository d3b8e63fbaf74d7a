"""End-to-end time of `cablebot solve` against B = `python -c "import numpy, yaml"`, same machine, same run.

The whole process of `cablebot solve routings/paper_mixed.yaml -d 15`, goal at most 2 B. The
two commands are run alternately, so that the machine's load (2 cores, shared) falls on both
alike; the medians and their ratio are printed, of the wall time and of the CPU time (which the
load barely moves).

numpy and yaml come with their bytecode compiled at install; cablebot, installed editable,
gets its bytecode on its first run, as any Python program does. Where PYTHONDONTWRITEBYTECODE
is set (this workplace sets it) that never happens and every run would recompile cablebot, so
the bytecode is compiled once here first, as an ordinary second run would have it.

Run: .venv/bin/python bench/bench_startup.py
"""

import compileall
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CABLEBOT = Path(sys.executable).with_name("cablebot")
REPEAT = 21


def timed(cmd) -> tuple[float, float]:
    """Wall time and CPU time (user + system) of one run, s. The CPU time barely moves with the
    load of the shared machine; the wall time is what a user waits."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def main() -> None:
    compileall.compile_dir(ROOT / "cablebot", quiet=1)
    out = Path(tempfile.mkdtemp()) / "p.csv"
    base_cmd = [sys.executable, "-c", "import numpy, yaml"]
    solve_cmd = [str(CABLEBOT), "solve", "routings/paper_mixed.yaml", "-d", "15", "-o", str(out)]
    timed(base_cmd), timed(solve_cmd)  # warm the file cache
    base, solve = [], []
    for _ in range(REPEAT):
        base.append(timed(base_cmd))
        solve.append(timed(solve_cmd))
    for i, what in enumerate(("wall", "CPU")):
        b, s = statistics.median(t[i] for t in base), statistics.median(t[i] for t in solve)
        print(
            f'{what:>4}: B = python -c "import numpy, yaml" {b * 1e3:.0f} ms; cablebot solve '
            f"routings/paper_mixed.yaml -d 15, whole process, {s * 1e3:.0f} ms = {s / b:.2f} B "
            f"(medians of {REPEAT}; goal: at most 2 B; load {os.getloadavg()[0]:.1f})"
        )


if __name__ == "__main__":
    main()
