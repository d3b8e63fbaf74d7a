"""End-to-end time of `cablebot solve` against `python -c "import numpy, yaml"`, same machine, same run.

numpy and yaml come with their bytecode compiled at install; cablebot, installed editable,
gets its bytecode on its first run, as any Python program does. Where PYTHONDONTWRITEBYTECODE
is set (this workplace sets it) that never happens and every run would recompile cablebot, so
the bytecode is compiled once here first, as an ordinary second run would have it.

Run: .venv/bin/python bench/bench_startup.py
"""

import compileall
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CABLEBOT = Path(sys.executable).with_name("cablebot")


def median_time(cmd, repeat=15):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    compileall.compile_dir(ROOT / "cablebot", quiet=1)
    out = Path(tempfile.mkdtemp()) / "p.csv"
    base = median_time([sys.executable, "-c", "import numpy, yaml"])
    solve = median_time([str(CABLEBOT), "solve", "routings/paper_mixed.yaml", "-d", "15", "-o", str(out)])
    print(f'python -c "import numpy, yaml": {base * 1e3:.0f} ms (median of 15)')
    print(f"cablebot solve routings/paper_mixed.yaml -d 15: {solve * 1e3:.0f} ms (median of 15)")
    print(f"ratio: {solve / base:.2f} (target: at most 2.5)")


if __name__ == "__main__":
    main()
