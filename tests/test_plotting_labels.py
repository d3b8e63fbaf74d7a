"""The 3D panel's axis labels as a reader sees them (hostile finding G10): upright whatever the
view, beside their own axes, and no panel a sliver, even for a robot 1000 m long and 40 m wide."""

from __future__ import annotations

import numpy as np
import pytest

from cablebot.api import Spec
from cablebot.kinematic.forward import solve_pulls
from cablebot.plotting import FigureStyle, profiles_figure
from cablebot.plotting.labels3d import _axis_ends, upright_angle
from cablebot.plotting.panels import MIN_SHARE, data_bounds
from cablebot.plotting.space3d import fit_3d, renderer_of, setup_3d, turned_view
from cablebot.plotting.style import drawing
from cablebot.robot.model import Robot, Routing


def _reads_upright(rotation: float) -> bool:
    """Left to right, or bottom to top when steep: the text's direction has dx > 0, or dy > 0
    within 20 degrees of vertical (never a text running top to bottom or right to left)."""
    a = (rotation + 180.0) % 360.0 - 180.0  # (-180, 180]
    return -70.0 < a <= 110.0


def _along(rotation: float, d) -> bool:
    """The text's line is parallel to the direction ``d`` (either way), within a degree."""
    gap = (rotation - np.degrees(np.arctan2(d[1], d[0]))) % 180.0
    return min(gap, 180.0 - gap) < 1.0


def test_the_upright_angle_reads_left_to_right_or_bottom_to_top():
    for deg in np.arange(-180.0, 180.0, 2.5):
        d = (np.cos(np.radians(deg)), np.sin(np.radians(deg)))
        a = upright_angle(*d)
        assert _reads_upright(a) and _along(a, d), deg
    assert upright_angle(0.0, -1.0) == pytest.approx(90.0)  # a vertical axis drawn downwards
    assert upright_angle(0.05, -1.0) == pytest.approx(180.0 - np.degrees(np.arctan2(1.0, 0.05)))  # > 90
    assert upright_angle(1.0, -1.0) == pytest.approx(-45.0)  # a slant reads down it, left to right


# (elevation, azimuth): the default, two_section's turned view (G10's upside-down z label),
# and views from every side, above and below
VIEWS = [(18.0, -60.0), (18.0, 25.0), (18.0, 115.0), (18.0, -150.0), (50.0, 160.0), (-25.0, 70.0), (75.0, -20.0)]


@pytest.mark.parametrize("view", VIEWS)
def test_3d_axis_labels_read_upright_along_their_axes(view):
    from matplotlib.figure import Figure

    style = FigureStyle(size="column", dpi=40, view=view)
    with drawing(style):
        fig = Figure(figsize=(3, 4), dpi=40)
        ax = fig.add_axes((0, 0, 1, 1), projection="3d")
        setup_3d(ax, [-40.0, -10.0, 0.0], [30.0, 70.0, 200.0], style)
        fit_3d(ax, (0.0, 0.0, 3.0, 4.0), style, rounds=1)
        fig.draw_without_rendering()
    for k, name in enumerate("xyz"):
        label = getattr(ax, f"{name}axis").label
        assert _reads_upright(label.get_rotation()), (name, view, label.get_rotation())
        assert _along(label.get_rotation(), np.diff(_axis_ends(ax, k), axis=0)[0]), (name, view)


def test_the_view_turned_across_a_bend_never_looks_along_an_axis():
    """A robot bending along y (phi 90) was seen from azimuth 0, straight along x: the x axis a
    stub, its label piled under the y axis's."""
    for bend in range(-180, 180, 5):
        tip = [np.cos(np.radians(bend)), np.sin(np.radians(bend)), 1.0]
        _elev, azim = turned_view(FigureStyle(), [[0, 0, 0], tip]).view
        assert min(abs((azim - a + 180) % 360 - 180) for a in (0, 90, 180, 270)) >= 25.0 - 1e-9, bend


def test_bounds_widen_a_slender_robot_about_its_middle():
    points = np.array([[0.0, 0.0, 0.0], [1.0, 40.0, 1000.0]])
    low, high = data_bounds([points])
    spans = high - low
    assert np.all(spans >= MIN_SHARE * spans.max() * (1 - 1e-12))
    assert np.allclose((low + high) / 2, points.mean(axis=0))
    assert np.all(low <= points.min(axis=0)) and np.all(high >= points.max(axis=0))
    wide = np.array([[0.0, 0.0, 0.0], [120.0, -60.0, 180.0]])  # the paper's robot: kept as it was
    low, high = data_bounds([wide])
    assert high - low == pytest.approx(np.ptp(wide, axis=0) + 0.08 * 180.0)


def _distance_to(point, ends) -> float:
    d = ends[1] - ends[0]
    t = np.clip(np.dot(point - ends[0], d) / np.dot(d, d), 0.0, 1.0)
    return float(np.hypot(*(point - ends[0] - t * d)))


def test_a_slender_huge_robot_in_a_column_labels_beside_axes_and_no_speck_panel(tmp_path):
    """G10: L0 1000 m, a 0.5 mm, pulls 0.5 and 1 mm, column size: the 3D panel's x and y labels
    floated 6 to 8 em off their axes (the x axis drawn 0.7 em long), the z label read upside
    down, and the x-y projection was a box 7 % of the width."""
    robot = Robot(L0=1e6, n=50, a=0.5, holes=4)
    sweep = solve_pulls(robot, Routing.for_robot(robot, 90.0), [0.0, 0.5, 1.0])
    style = FigureStyle(size="column", dpi=40)
    fig = profiles_figure(
        list(Spec.of(sweep.robot, sweep.routing).sweep(sweep.pulls_mm)),
        "a very long name that goes on and on for the title",
        tmp_path / "f.png",
        style=style,
    )
    fig.draw_without_rendering()
    renderer = renderer_of(fig)
    em = style.font_pt / 72 * fig.dpi
    ax3 = next(ax for ax in fig.axes if ax.name == "3d")
    for k, name in enumerate("xyz"):
        label = getattr(ax3, f"{name}axis").label
        ends = _axis_ends(ax3, k)
        box = label.get_window_extent(renderer)
        centre = np.array([(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2])
        assert np.hypot(*(ends[1] - ends[0])) >= 2 * em, name  # an axis, not a stub (it was 0.7 em)
        # tick labels (a few em), the gaps and half the label's height: about 5 em at most
        assert _distance_to(centre, ends) <= 5.5 * em, (name, _distance_to(centre, ends) / em)
        assert _reads_upright(label.get_rotation()), name
    page = fig.bbox
    for ax in fig.axes:
        if ax.name != "3d" and ax.get_title():
            box = ax.get_window_extent(renderer)
            assert min(box.width, box.height) >= 0.9 * MIN_SHARE * max(box.width, box.height), ax.get_title()
            assert min(box.width, box.height) >= 0.15 * page.width, ax.get_title()
