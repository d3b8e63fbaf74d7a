"""End-to-end time of a column figure against B = `python -c "import numpy, yaml"`, same machine, same run.

The whole process of `cablebot plot routings/paper_mixed.yaml -d 5 -d 10 -d 15 --size column`
(all four panels), and of the one-panel figure `--panels xz`; goal at most 4 B (issue 30). The
commands are run in turn, so that the load of the shared machine (2 cores) falls on all alike;
the medians and their ratios are printed, of the wall time and of the CPU time (which the load
barely moves). Also the figure's own CPU time in this process and how many times it was drawn
(the layout passes), to see where the time goes.

The bytecode is compiled once first, as an ordinary second run would have it (see
bench_startup.py).

Run: .venv/bin/python bench/bench_plot.py [repeats]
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
PLOT = ["plot", "routings/paper_mixed.yaml", "-d", "5", "-d", "10", "-d", "15", "--size", "column"]


def timed(cmd) -> tuple[float, float]:
    """Wall time and CPU time (user + system) of one run, s."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def draws_of_one_figure(panels: tuple[str, ...]) -> tuple[float, int]:
    """CPU time of the figure alone (the shapes solved before), s, and how often it was drawn."""
    from matplotlib.figure import Figure

    import cablebot
    from cablebot.plotting import FigureStyle, profiles_figure

    shapes = list(cablebot.load(ROOT / "routings/paper_mixed.yaml").sweep([0, 5, 10, 15]))
    count = [0]
    original = Figure.draw_without_rendering

    def counted(self):
        count[0] += 1
        return original(self)

    Figure.draw_without_rendering = counted  # type: ignore[method-assign]
    try:
        style = FigureStyle(size="column", panels=panels)
        profiles_figure(shapes, "paper_mixed", Path(tempfile.mkdtemp()) / "w.png", style=style)  # warm
        count[0] = 0
        start = time.process_time()
        profiles_figure(shapes, "paper_mixed", Path(tempfile.mkdtemp()) / "f.png", style=style)
        return time.process_time() - start, count[0] + 1  # and the draw that writes the file
    finally:
        Figure.draw_without_rendering = original  # type: ignore[method-assign]


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 9
    compileall.compile_dir(ROOT / "cablebot", quiet=1)
    out = Path(tempfile.mkdtemp())
    commands = {
        "B": [sys.executable, "-c", "import numpy, yaml"],
        "column figure": [str(CABLEBOT), *PLOT, "-o", str(out / "c.png")],
        "column, --panels xz": [str(CABLEBOT), *PLOT, "--panels", "xz", "-o", str(out / "x.png")],
    }
    for cmd in commands.values():
        timed(cmd)  # warm the file cache
    times: dict = {name: [] for name in commands}
    for _ in range(repeat):
        for name, cmd in commands.items():
            times[name].append(timed(cmd))
    for i, what in enumerate(("wall", "CPU")):
        b = statistics.median(t[i] for t in times["B"])
        said = [f'B = python -c "import numpy, yaml" {b * 1e3:.0f} ms']
        for name in list(commands)[1:]:
            s = statistics.median(t[i] for t in times[name])
            said.append(f"{name} {s * 1e3:.0f} ms = {s / b:.2f} B")
        print(
            f"{what:>4}: "
            + "; ".join(said)
            + f" (medians of {repeat}; goal: at most 4 B; load {os.getloadavg()[0]:.1f})"
        )
    for panels in (("3d", "xz", "yz", "xy"), ("xz",)):
        cpu, draws = draws_of_one_figure(panels)
        print(f"figure alone, --panels {','.join(panels)}: {cpu * 1e3:.0f} ms CPU, drawn {draws} times")


if __name__ == "__main__":
    main()
