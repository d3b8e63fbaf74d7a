"""Figures of robots far from the paper's size (a 900 m robot, a 10 um one): the lengths in a
unit that keeps tick labels short, no two texts overlapping, the panels' limits the data's
ranges (not a box padded to a fixed size in mm), at every size preset."""

from __future__ import annotations

import numpy as np
import pytest

from cablebot.api import Spec
from cablebot.kinematic.forward import solve_pulls
from cablebot.plotting import PRESETS, FigureStyle, profiles_figure, sweep_figure
from cablebot.plotting.space3d import content_box
from cablebot.plotting.text import length_unit, tick_text
from cablebot.robot.model import Robot, Routing
from tests.marks import first_fast
from tests.test_plotting import drawn_texts, outline, overlap

#: (robot, pull, unit): hostile F11's two robots.
ROBOTS = {
    "big": (Robot(L0=900000.0, n=3, a=1000.0, holes=12), 100.0, "m"),
    "tiny": (Robot(L0=0.01, n=1, a=0.001, holes=12), 0.001, "\u00b5m"),
}


def _shapes(name: str):
    robot, pull, _unit = ROBOTS[name]
    sweep = solve_pulls(robot, Routing.for_robot(robot, 30.0), [0.0, pull])
    return list(Spec.of(sweep.robot, sweep.routing).sweep(sweep.pulls_mm))


def _clashes(fig):
    renderer, drawn = drawn_texts(fig)
    shapes = [(t.get_text(), outline(t, renderer)) for t in drawn]
    return renderer, drawn, [(a, b) for i, (a, p) in enumerate(shapes) for b, q in shapes[i + 1 :] if overlap(p, q)]


def test_the_unit_keeps_tick_labels_short():
    assert length_unit(180) == (1.0, "mm") and length_unit(0) == (1.0, "mm")
    assert length_unit(900000)[1] == "m" and length_unit(5e7)[1] == "km"
    assert length_unit(0.01)[1] == "\u00b5m" and length_unit(5e-5)[1] == "nm"
    for span in 10.0 ** np.arange(-6, 9, 0.5):
        per, _ = length_unit(span)
        assert 0.01 <= span / per < 1e4  # at most four digits before the point, never "0.000x"
    assert tick_text(0.30000000000000004) == "0.3" and tick_text(-1e-17) == "0" and tick_text(-5) == "\u22125"
    assert tick_text(850000, 1000) == "850"


@pytest.mark.parametrize(
    ("name", "size"),
    [
        pytest.param(n, s, marks=[] if (i, s) in {(0, "column"), (len(ROBOTS) - 1, "page")} else [pytest.mark.slow])
        for i, n in enumerate(ROBOTS)
        for s in PRESETS
    ],
)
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


@pytest.mark.parametrize("name", first_fast(list(ROBOTS)))
def test_a_sweep_figure_far_from_the_papers_size(tmp_path, name):
    robot, pull, unit = ROBOTS[name]
    sweep = solve_pulls(robot, Routing.for_robot(robot, 30.0), np.linspace(0.0, pull, 9))
    fig = sweep_figure(
        sweep.pulls_mm,
        sweep.tip,
        sweep.deflection_mm,
        sweep.tip_bend_deg,
        name,
        tmp_path / "s.png",
        style=FigureStyle(size="column", dpi=30),
    )
    _renderer, _drawn, clashes = _clashes(fig)
    assert clashes == []
    ax3 = next(ax for ax in fig.axes if ax.name == "3d")
    assert ax3.get_zlabel() == f"z ({unit})"


def _paper_sweep(name="paper_mixed", count=11):
    from cablebot.files.routing_file import load_routing_file

    spec = load_routing_file(f"routings/{name}.yaml")
    return solve_pulls(spec.robot, spec.routing, np.linspace(0, 20, count))


@pytest.mark.parametrize("size", first_fast(list(PRESETS)))
def test_the_sweep_figure_uses_its_width_and_no_texts_meet(tmp_path, size):
    """audit F9: the 3D tip path took a third of a column; the page's colour bar ticks ran
    together ("0.0 2.5 5.0 ... 20.0")."""
    sweep = _paper_sweep()
    fig = sweep_figure(
        sweep.pulls_mm,
        sweep.tip,
        sweep.deflection_mm,
        sweep.tip_bend_deg,
        "paper_mixed",
        tmp_path / "s.png",
        style=FigureStyle(size=size, dpi=30),
    )
    renderer, drawn, clashes = _clashes(fig)
    assert clashes == []
    ax3 = next(ax for ax in fig.axes if ax.name == "3d")
    box = content_box(ax3, renderer)
    # a column: the path's panel about half the width (it was a third); a wide figure: the
    # panel as tall as the figure allows beside its colour bar, and a third of the width
    assert box.width >= (0.42 if size == "column" else 0.3) * fig.bbox.width
    assert box.height >= (0.4 if size == "column" else 0.7) * fig.bbox.height
    others = [ax.get_tightbbox(renderer) for ax in fig.axes if ax.name != "3d" and ax.axison]  # not its slot
    assert not any(box.overlaps(b) for b in others)  # the 3D labels clear of the curves' panels


def test_an_animation_frame_uses_the_width(tmp_path):
    """audit F8: a tall robot's frame was two thirds white: the projections and the legend
    take the width the 3D view leaves."""
    from PIL import Image

    from cablebot.plotting import animate_sweep

    sweep = _paper_sweep("paper_phi30", 2)
    shapes = list(Spec.of(sweep.robot, sweep.routing).sweep(sweep.pulls_mm))
    animate_sweep(shapes, sweep.pulls_mm, "phi30", tmp_path / "a.gif", style=FigureStyle(size="screen", dpi=20))
    frame = np.asarray(Image.open(tmp_path / "a.gif").convert("L"), dtype=int)
    inked = np.flatnonzero((frame < 200).any(axis=0))
    assert frame.shape == (200, 320) and inked[-1] - inked[0] >= 0.75 * frame.shape[1]


def test_the_animations_pull_stays_clear_of_a_long_title(tmp_path, monkeypatch):
    """The pull in the top left corner, the title wrapped so that it never reaches it."""
    import cablebot.plotting.panels as panels
    from cablebot.plotting import animate_sweep

    made, clashes = panels.new_figure, []

    def keep(style, height=None):
        keep.fig = made(style, height)
        return keep.fig

    monkeypatch.setattr(panels, "new_figure", keep)
    sweep = _paper_sweep("paper_phi30", 2)
    shapes = list(Spec.of(sweep.robot, sweep.routing).sweep(sweep.pulls_mm))
    title = "paper_phi30: a long name of a routing that fills the whole width of the column"
    animate_sweep(
        shapes,
        [0.0, -12.5],
        title,
        tmp_path / "a.gif",
        style=FigureStyle(size="column", dpi=30),
        progress=lambda done, total: clashes.append(_clashes(keep.fig)[2]),
    )
    assert clashes == [[], []]
    texts = [t.get_text() for t in _clashes(keep.fig)[1]]
    assert "pull \u221212.50 mm" in texts or "pull -12.50 mm" in texts


def test_a_bend_along_the_line_of_sight_is_seen_from_across():
    """routings/two_section.yaml pulled s1a=3, s2b=4 bends towards azimuth 115 degrees, nearly
    straight away from the default camera (azimuth -60): its 3D view looked straight. A view
    not given is turned so that no bend is within 35 degrees of the line of sight; a view given
    is kept, and so is the default when it shows the bend."""
    from cablebot.plotting.space3d import DEFAULT_VIEW, turned_view

    style = FigureStyle(size="column")
    for bend in range(-180, 180, 5):
        tip = [np.cos(np.radians(bend)), np.sin(np.radians(bend)), 1.0]
        elev, azim = turned_view(style, [[0, 0, 0], tip]).view
        seen = min(abs((bend - azim + 180) % 360 - 180), abs((bend - azim) % 360 - 180))
        assert elev == DEFAULT_VIEW[0] and seen >= 35 - 2.5, bend  # (the azimuth rounded to 5 degrees)
        if min(abs((bend + 60 + 180) % 360 - 180), abs((bend + 60) % 360 - 180)) >= 35:
            assert azim == DEFAULT_VIEW[1]
    given = FigureStyle(view=(40.0, -60.0))
    assert turned_view(given, [[0, -1, 0]]).view == (40.0, -60.0)
    assert turned_view(style, [[0, 0, 1]]).view == DEFAULT_VIEW  # straight: nothing to turn for
