"""Figures of robots far from the paper's size (a 900 m robot, a 10 um one): the lengths in a
unit that keeps tick labels short, no two texts overlapping, the panels' limits the data's
ranges (not a box padded to a fixed size in mm), at every size preset."""

from __future__ import annotations

import numpy as np
import pytest

from cablebot.kinematics import solve_pulls
from cablebot.model import Robot, Routing
from cablebot.plotting import PRESETS, FigureStyle, profiles_figure, sweep_figure
from cablebot.plotting.space3d import content_box
from cablebot.plotting.text import length_unit, tick_text
from tests.test_plotting import drawn_texts, outline, overlap

#: (robot, pull, unit): hostile F11's two robots.
ROBOTS = {"big": (Robot(L0=900000.0, n=3, a=1000.0, holes=12), 100.0, "m"),
          "tiny": (Robot(L0=0.01, n=1, a=0.001, holes=12), 0.001, "\u00b5m")}


def _shapes(name: str):
    robot, pull, _unit = ROBOTS[name]
    sweep = solve_pulls(robot, Routing.for_robot(robot, 30.0), [0.0, pull])
    return [sweep.profile(i) for i in range(len(sweep))]


def _clashes(fig):
    renderer, drawn = drawn_texts(fig)
    shapes = [(t.get_text(), outline(t, renderer)) for t in drawn]
    return renderer, drawn, [(a, b) for i, (a, p) in enumerate(shapes) for b, q in shapes[i + 1:] if overlap(p, q)]


def test_the_unit_keeps_tick_labels_short():
    assert length_unit(180) == (1.0, "mm") and length_unit(0) == (1.0, "mm")
    assert length_unit(900000)[1] == "m" and length_unit(5e7)[1] == "km"
    assert length_unit(0.01)[1] == "\u00b5m" and length_unit(5e-5)[1] == "nm"
    for span in 10.0 ** np.arange(-6, 9, 0.5):
        per, _ = length_unit(span)
        assert 0.01 <= span / per < 1e4  # at most four digits before the point, never "0.000x"
    assert tick_text(0.30000000000000004) == "0.3" and tick_text(-1e-17) == "0" and tick_text(-5) == "\u22125"
    assert tick_text(850000, 1000) == "850"


@pytest.mark.parametrize(("name", "size"), [(n, s) for n in ROBOTS for s in PRESETS])
def test_far_from_the_papers_size_texts_apart_and_data_filling_the_box(tmp_path, name, size):
    style = FigureStyle(size=size, dpi=30)
    fig = profiles_figure(_shapes(name), name, tmp_path / "f.png", style=style)
    renderer, drawn, clashes = _clashes(fig)
    assert clashes == []
    page = fig.bbox
    for text in drawn:  # every text on the paper
        box = text.get_window_extent(renderer)
        assert page.x0 - 1 <= box.x0 and box.x1 <= page.x1 + 1 and page.y0 - 1 <= box.y0 and box.y1 <= page.y1 + 1
    ax3 = next(ax for ax in fig.axes if ax.name == "3d")
    c3 = content_box(ax3, renderer)
    assert page.x0 <= c3.x0 and c3.x1 <= page.x1 and page.y0 <= c3.y0 and c3.y1 <= page.y1
    unit = ROBOTS[name][2]
    assert {ax3.get_xlabel(), ax3.get_zlabel()} == {f"x ({unit})", f"z ({unit})"}
    labels = [t.get_text() for t in drawn]
    assert not any(len(t.lstrip("\u2212")) > 5 for t in labels if t.lstrip("\u2212").replace(".", "").isdigit())
    # the limits are the data's ranges, padded by a few percent of the largest: not a box of fixed mm
    points = np.concatenate([s.points for s in _shapes(name)])
    data = np.ptp(points, axis=0)
    shown = np.ptp(np.array([ax3.get_xlim(), ax3.get_ylim(), ax3.get_zlim()]), axis=1)
    assert np.all(shown <= data + 0.4 * data.max())  # disks rims (1.25 a) and the pad
    assert shown[2] <= 1.1 * data[2]
    aspect = np.asarray(ax3.get_box_aspect())
    assert aspect / aspect.max() == pytest.approx(shown / shown.max(), rel=1e-6)
    for ax in fig.axes:
        if ax.name != "3d" and ax.get_title():
            assert ax.get_xlabel().endswith(f"({unit})")


@pytest.mark.parametrize("name", list(ROBOTS))
def test_a_sweep_figure_far_from_the_papers_size(tmp_path, name):
    robot, pull, unit = ROBOTS[name]
    sweep = solve_pulls(robot, Routing.for_robot(robot, 30.0), np.linspace(0.0, pull, 9))
    fig = sweep_figure(sweep.pulls_mm, sweep.tip, sweep.deflection_mm, sweep.tip_bend_deg, name,
                       tmp_path / "s.png", style=FigureStyle(size="column", dpi=30))
    _renderer, _drawn, clashes = _clashes(fig)
    assert clashes == []
    ax3 = next(ax for ax in fig.axes if ax.name == "3d")
    assert ax3.get_zlabel() == f"z ({unit})"
