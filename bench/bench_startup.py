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
import sys
import tempfile
from pathlib import Path

from timing import CABLEBOT, load, median, ms, ratio, run

ROOT = Path(__file__).resolve().parents[1]
REPEAT = 21


def timed(cmd) -> tuple[float, float | None]:
    """Wall time and CPU time (user + system; None where not counted) of one run, s."""
    return run(cmd, cwd=ROOT)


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
        b, s = median(t[i] for t in base), median(t[i] for t in solve)
        print(
            f'{what:>4}: B = python -c "import numpy, yaml" {ms(b)}; cablebot solve '
            f"routings/paper_mixed.yaml -d 15, whole process, {ms(s)} = "
            f"{ratio(s, b)} B (medians of {REPEAT}; goal: at most 2 B; {load()})"
        )


if __name__ == "__main__":
    main()
