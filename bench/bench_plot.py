"""End-to-end time of a column figure against B = `python -c "import numpy, yaml"`, same machine, same run.

The whole process of `cablebot plot routings/paper_mixed.yaml -d 5 -d 10 -d 15 --size column`
(all four panels), and of the one-panel figure `--panels xz`; goal at most 4 B (issue 30).
Beside them the floor under any figure (matplotlib.figure and the Agg canvas imported) and a
solve with no figure (the command line's own start-up and the model). The commands are run in
turn, so that the load of the shared machine (2 cores) falls on all alike; the medians and
their ratios are printed, of the wall time and of the CPU time (which the load barely moves).
Also the figure's own CPU time in this process, how many times it was drawn (the layout passes
and the draw that writes the file) and how often its 3D panel was measured, to see where the
time goes.

The bytecode is compiled once first, as an ordinary second run would have it (see
bench_startup.py).

Run: .venv/bin/python bench/bench_plot.py [repeats]
"""

import compileall
import sys
import tempfile
import time
from pathlib import Path

from timing import CABLEBOT, load, median, ms, ratio, run

ROOT = Path(__file__).resolve().parents[1]
PLOT = ["plot", "routings/paper_mixed.yaml", "-d", "5", "-d", "10", "-d", "15", "--size", "column"]


def timed(cmd) -> tuple[float, float | None]:
    """Wall time and CPU time (user + system; None where not counted) of one run, s."""
    return run(cmd, cwd=ROOT)


def draws_of_one_figure(panels: tuple[str, ...]) -> tuple[float, int, int]:
    """CPU time of the figure alone (the shapes solved before), s, how often it was drawn (the
    draw that writes the file included) and how often its 3D panel was measured (placed as a
    draw would place it, not drawn: see labels3d.settle)."""
    from matplotlib.figure import Figure

    import cablebot
    from cablebot.plotting import FigureStyle, labels3d, profiles_figure, space3d

    shapes = list(cablebot.load(ROOT / "routings/paper_mixed.yaml").sweep([0, 5, 10, 15]))
    count = [0, 0]
    draw, settle = Figure.draw, labels3d.settle

    def counted_draw(self, renderer):
        count[0] += 1
        return draw(self, renderer)

    def counted_settle(ax):
        count[1] += 1
        return settle(ax)

    Figure.draw = counted_draw  # type: ignore[method-assign]
    labels3d.settle = space3d.settle = counted_settle
    try:
        style = FigureStyle(size="column", panels=panels)
        profiles_figure(shapes, "paper_mixed", Path(tempfile.mkdtemp()) / "w.png", style=style)  # warm
        count[:] = [0, 0]
        start = time.process_time()
        profiles_figure(shapes, "paper_mixed", Path(tempfile.mkdtemp()) / "f.png", style=style)
        return time.process_time() - start, count[0], count[1]
    finally:
        Figure.draw = draw  # type: ignore[method-assign]
        labels3d.settle = space3d.settle = settle


def main() -> None:
    repeat = int(sys.argv[1]) if len(sys.argv) > 1 else 9
    compileall.compile_dir(ROOT / "cablebot", quiet=1)
    out = Path(tempfile.mkdtemp())
    commands = {
        "B": [sys.executable, "-c", "import numpy, yaml"],
        # the floor no figure goes under: matplotlib's Figure and Agg canvas imported (which
        # imports mplot3d too: matplotlib.projections registers Axes3D), nothing drawn
        "matplotlib floor": [sys.executable, "-c", "import matplotlib.figure, matplotlib.backends.backend_agg"],
        # the command line and the model with no figure: what the CLI costs before plotting
        "solve, no figure": [str(CABLEBOT), "solve", "routings/paper_mixed.yaml", "-d", "15", "-o", str(out / "s.csv")],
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
        b = median(t[i] for t in times["B"])
        said = [f'B = python -c "import numpy, yaml" {ms(b)}']
        for name in list(commands)[1:]:
            s = median(t[i] for t in times[name])
            said.append(f"{name} {ms(s)} = {ratio(s, b)} B")
        print(f"{what:>4}: " + "; ".join(said) + f" (medians of {repeat}; goal: at most 4 B; {load()})")
    for panels in (("3d", "xz", "yz", "xy"), ("xz",)):
        cpu, draws, measured = draws_of_one_figure(panels)
        print(
            f"figure alone, --panels {','.join(panels)}: {cpu * 1e3:.0f} ms CPU, drawn {draws} times, "
            f"3D panel measured {measured} times"
        )


if __name__ == "__main__":
    main()
