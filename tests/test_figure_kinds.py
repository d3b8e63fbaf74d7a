"""Every figure kind of every command, at column and page size, for the paper's routings, the
two-section robot and the nine-cable three-section one: no two texts overlap, at least two
labelled ticks on every axis, the legend inside the figure (``readable``).

The robot figures of ``solve`` and ``plot`` are test_figures_paper's; here: ``sweep``,
``compare``, the hysteresis of ``sweep --return``, ``track``, ``tolerance``, ``workspace`` and
``plot --inputs``. Their data are the kinematic model's (no loads), so that what is drawn has
each robot's own proportions while a figure takes well under a second."""

from __future__ import annotations

import dataclasses
import io

import numpy as np
import pytest

import cablebot
from cablebot.plotting import FigureStyle, compare_figure, hysteresis_figure, profiles_figure, sweep_figure
from cablebot.plotting.spread import tolerance_figure, workspace_figure
from cablebot.plotting.track import track_figure
from cablebot.robot.loads import NO_LOADS
from tests.marks import first_fast
from tests.test_figures_paper import PULLS, readable

ROUTINGS = ("paper_phi30", "paper_phi60", "paper_mixed", "two_section", "three_section")
KINDS = ("sweep", "compare", "hysteresis", "track", "tolerance", "workspace", "inputs")


def spec_of(name: str):
    return dataclasses.replace(cablebot.load(f"routings/{name}.yaml"), loads=NO_LOADS)


def driven(spec) -> dict:
    """The cables a figure pulls and their largest pull, mm."""
    return {spec.names[0]: 15.0} if len(spec.names) == 1 else {k: 1.5 * v for k, v in PULLS[spec.stem].items()}


def steps(spec, fractions) -> list:
    """Shapes with every driven cable at each fraction of its largest pull."""
    top = driven(spec)
    return list(spec.sweep_steps([({k: f * v for k, v in top.items()}, {}) for f in fractions]))


def measured_file(spec, shapes, path, shift_mm: float = 0.5):
    """A measured table of the shapes' backbone points, moved by ``shift_mm`` along x."""
    names = list(driven(spec))
    inputs = ["pull_mm"] if len(names) == 1 else [f"{n}_pull_mm" for n in names]
    rows = [
        [*(shape.pulls_mm[n] for n in names), disk, *(p + [shift_mm, 0.0, 0.0])]
        for shape in shapes
        for disk, p in enumerate(shape.points)
    ]
    np.savetxt(path, rows, delimiter=",", header=",".join([*inputs, "disk", "x_mm", "y_mm", "z_mm"]), comments="")
    return path


def kind_figure(kind: str, name: str, size: str, tmp_path, dpi: float = 45):
    """The ``kind`` figure of routing ``name`` at ``size`` (drawn into memory)."""
    spec = spec_of(name)
    style = FigureStyle(size=size, dpi=dpi)
    out = io.BytesIO()
    title = spec.name or spec.stem
    if kind == "sweep":
        fractions = np.linspace(0.0, 1.0, 7)
        shapes = steps(spec, fractions)
        tips = np.array([s.points[-1] for s in shapes])
        bend = [float(np.degrees(np.arccos(np.clip(s.normals[-1][2], -1, 1)))) for s in shapes]
        return sweep_figure(15 * fractions, tips, np.hypot(*tips[:, :2].T), bend, title, out, style=style)
    if kind == "compare":
        from cablebot.measure.compare import compare
        from cablebot.measure.measured import load_measured

        shapes = steps(spec, [0.0, 0.5, 1.0])
        measured = load_measured(measured_file(spec, shapes, tmp_path / "m.csv"), spec.names)
        return compare_figure(compare(spec, measured), title, out, style=style)
    if kind == "hysteresis":  # a there-and-back sweep: the way back lags (friction's loop)
        out_back = np.r_[np.linspace(0.0, 15.0, 8), np.linspace(15.0, 0.0, 8)]
        shapes = steps(spec, out_back / 15)
        deflection = np.array([np.hypot(*s.points[-1, :2]) for s in shapes])
        deflection[8:] = np.maximum(deflection[8:], deflection[7] * (1 - (1 - out_back[8:] / 15) ** 2))
        tension = 0.05 * out_back + np.r_[np.zeros(8), np.full(8, -0.2)]
        branches = ["loading"] * 8 + ["unloading"] * 8
        return hysteresis_figure(out_back, deflection, tension, branches, "N", title, out, style=style)
    if kind == "track":  # a short path across the tip: its heights differ in the fifth digit
        shapes = steps(spec, np.linspace(0.0, 0.04, 6))
        targets = np.array([s.points[-1] for s in shapes])
        names = list(driven(spec))
        inputs = np.array([[s.pulls_mm[n] for n in names] for s in shapes])
        reached = np.ones(len(targets), bool)
        reached[-2] = False  # one waypoint missed: its marker and its line on the chart
        tips = targets + np.where(reached[:, None], 0.0, [0.5, 0.0, -0.5])
        return track_figure(targets, tips, inputs, names, "mm", reached, title, out, style=style)
    if kind in ("tolerance", "workspace"):
        rng = np.random.default_rng(3)
        top = driven(spec)
        if kind == "tolerance":
            nominal = steps(spec, [2 / 3])[0].points
            jitter = [({k: 2 / 3 * v + rng.normal(0.0, 0.3) for k, v in top.items()}, {}) for _ in range(40)]
            points = np.array([s.points for s in spec.sweep_steps(jitter)])
            return tolerance_figure(nominal, points, f"{title}: tolerance (40 samples)", out, style=style)
        grid = [({k: v * rng.uniform() for k, v in top.items()}, {}) for _ in range(40)]
        tips = np.array([s.points[-1] for s in spec.sweep_steps(grid)])
        return workspace_figure(tips, f"{title}: workspace of {', '.join(top)}", out, style=style)
    if kind == "inputs":  # plot --inputs: one profile a row of an input table
        return profiles_figure(steps(spec, np.linspace(0.0, 1.0, 6)), title, out, style=style)
    raise ValueError(kind)


#: In the fast set: the figures no other test drew (a short track path gave its z axis an
#: offset); every other case slow.
FAST = [("track", "paper_phi30", "column"), ("hysteresis", "three_section", "column")]
CASES = FAST + [
    (kind, name, size)
    for kind in KINDS
    for name in ROUTINGS
    for size in ("column", "page")
    if (kind, name, size) not in FAST
]


@pytest.mark.parametrize(("kind", "name", "size"), first_fast(CASES, fast=len(FAST)))
def test_every_figure_kind_is_readable(kind, name, size, tmp_path):
    readable(kind_figure(kind, name, size, tmp_path))
