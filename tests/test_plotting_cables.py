"""Cables in figures: a cable fixed part-way (end_disk) is drawn on the disks it passes only,
in every kind of figure, and every cable of a robot with many is told apart by its colour and
its line pattern, none of them the backbone's green, the holes' red or a pull's blue."""

from __future__ import annotations

import base64
import dataclasses
import json

import numpy as np
import pytest
from matplotlib.colors import to_rgb

from cablebot.api import Spec
from cablebot.kinematic.cables import Cable
from cablebot.plotting import FigureStyle, animate_sweep, html_view, profiles_figure
from cablebot.plotting.artists import legend_handles
from cablebot.plotting.profiles import shape_styles
from cablebot.plotting.space3d import content_box
from cablebot.plotting.style import BACKBONE, ERROR, HOLE, UNPULLED, cable_style, pull_colours
from cablebot.robot.loads import NO_LOADS
from cablebot.robot.model import Robot

ROBOT = Robot(L0=200, n=10, a=8, holes=12)
# the two-section robot of routings/two_section.yaml, without its load (the kinematic model takes none)
CABLES = tuple(
    Cable(name, hole, ROBOT.routing(0), end_disk=end)
    for name, hole, end in (
        ("s1a", 3, 5),
        ("s1b", 11, 5),
        ("s1c", 7, 5),
        ("s2a", 1, None),
        ("s2b", 5, None),
        ("s2c", 9, None),
    )
)
LAST = {c.name: c.last_disk(ROBOT) for c in CABLES}
STYLE = FigureStyle(size="column", dpi=30)


def shapes(model: str):
    if model == "kinematic":
        return list(Spec(ROBOT, CABLES).sweep({"s1a": [0.0, 2.0]}))
    return [Spec(ROBOT, CABLES).solve({"s1a": p}, model="mechanics", elements=4) for p in (0.0, 2.0)]


def drawn_lines(fig):
    """{gid: [(points (k, 2 or 3), panel)]} of every line and marker set a figure drew with a gid."""
    out: dict = {}
    for ax in fig.axes:
        for line in ax.lines:
            if line.get_gid():
                data = np.column_stack(line.get_data_3d() if ax.name == "3d" else line.get_data())
                out.setdefault(line.get_gid(), []).append(data)
        for coll in ax.collections:
            if coll.get_gid() and ax.name != "3d":  # a 3D scatter keeps projected offsets
                out.setdefault(coll.get_gid(), []).append(np.asarray(coll.get_offsets()))
    return out


@pytest.mark.parametrize("model", ["kinematic", "mechanics"])
def test_a_cable_is_drawn_to_its_end_disk_only(tmp_path, model):
    robots = shapes(model)
    pulled = robots[1]
    assert np.linalg.norm(pulled.points[-1, :2]) > 1.0  # s1a pulled: the robot bends
    fig = profiles_figure(robots, "two sections", tmp_path / "f.png", style=STYLE)
    lines = drawn_lines(fig)
    for name, last in LAST.items():
        # two shapes in four panels (3D, x-z, y-z, x-y): every cable line and its hole markers
        # stop at the cable's last disk; only the pulled cable's holes are marked
        assert len(lines[f"cable {name}"]) == 8 and len(lines.get(f"holes {name}", [])) == (6 if name == "s1a" else 0)
        assert all(len(data) == last + 1 for data in lines[f"cable {name}"] + lines.get(f"holes {name}", []))
        three = lines[f"cable {name}"][1]  # the pulled robot in 3D: its very holes
        assert np.allclose(three, pulled.holes[name][: last + 1])
    # the pulled robot in the pull palette, the other as the unpulled one (the rod's too)
    assert [faded for _c, _l, faded in shape_styles(robots)] == [True, False]
    ends = {h.get_label() for h in legend_handles([], STYLE, pulled, None)}
    assert {"section 1 (disk 5): s1a, s1b, s1c", "section 2 (disk 10): s2a, s2b, s2c"} <= ends


def test_the_projections_draw_the_holes_it_passes(tmp_path):
    pulled = shapes("kinematic")[1]
    fig = profiles_figure([pulled], "t", tmp_path / "f.png", style=STYLE)
    lines = drawn_lines(fig)
    for name, last in LAST.items():
        three, xz, yz, xy = lines[f"cable {name}"]
        holes = pulled.holes[name][: last + 1]
        assert np.allclose(three, holes)
        assert np.allclose(xz, holes[:, [0, 2]]) and np.allclose(yz, holes[:, [1, 2]])
        assert np.allclose(xy, holes[:, [0, 1]])


def test_the_animation_draws_a_cable_to_its_end_disk(tmp_path, monkeypatch):
    import cablebot.plotting.panels as panels

    made, frames = panels.new_figure, []

    def keep(style, height=None):
        keep.fig = made(style, height)
        return keep.fig

    monkeypatch.setattr(panels, "new_figure", keep)  # the animation's figure, to look at every frame
    animate_sweep(
        shapes("kinematic"),
        [0.0, 2.0],
        "t",
        tmp_path / "a.gif",
        style=STYLE,
        progress=lambda done, total: frames.append(drawn_lines(keep.fig)),
    )
    assert len(frames) == 2
    for lines in frames:
        assert {g: len(d[-1]) for g, d in lines.items() if g.startswith("cable")} == {
            f"cable {n}": last + 1 for n, last in LAST.items()
        }


def _array(value) -> np.ndarray:
    """A plotly trace array: a list, or a typed array {"dtype", "bdata"} (base64)."""
    if isinstance(value, dict):
        return np.frombuffer(base64.b64decode(value["bdata"]), dtype=np.dtype(value["dtype"]))
    return np.asarray(value, dtype=float)


def test_the_html_view_draws_a_cable_to_its_end_disk():
    pytest.importorskip("plotly")
    pulled = shapes("kinematic")[1]
    page = html_view([pulled], "t", ["s1a 2 mm"])
    start = page.index("[", page.index("Plotly.newPlot(") + len("Plotly.newPlot("))
    traces, _ = json.JSONDecoder().raw_decode(page[start:])
    cables = {t["name"].split("cable ")[1]: t for t in traces if ": cable " in t["name"]}
    assert set(cables) == set(LAST)
    for name, last in LAST.items():
        z = _array(cables[name]["z"])
        assert len(z) == last + 1 and z[-1] == pytest.approx(pulled.holes[name][last, 2])
    dashes = [cables[c.name]["line"]["dash"] for c in CABLES]
    assert len(set(zip(dashes, [cables[c.name]["line"]["color"] for c in CABLES], strict=True))) == 6


def _lab(colour) -> np.ndarray:
    """CIE L*a*b* (D65) of an sRGB colour: distances in it follow what the eye tells apart."""
    rgb = np.asarray(to_rgb(colour))
    linear = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
    xyz = np.array([[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]) @ linear
    t = xyz / np.array([0.95047, 1.0, 1.08883])
    f = np.where(t > (6 / 29) ** 3, np.cbrt(t), t / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def test_every_cable_is_told_apart_and_none_looks_like_a_marker_or_a_pull():
    for count in range(1, 13):
        looks = [cable_style(k) for k in range(count)]
        pairs = {(colour, str(dash)) for colour, dash, _ in looks}
        assert len(pairs) == count  # no two cables alike, colour and pattern taken together
        for a, b in zip(looks, looks[1:], strict=False):  # cables listed together differ in both
            assert a[0] != b[0] and str(a[1]) != str(b[1])
    colours = {cable_style(k)[0] for k in range(12)}
    others = [BACKBONE, HOLE, ERROR, UNPULLED, *pull_colours(6)]
    for colour in colours:
        assert min(np.linalg.norm(_lab(colour) - _lab(o)) for o in others) > 20, colour
        assert min(np.linalg.norm(_lab(colour) - _lab(c)) for c in colours - {colour}) > 20, colour
    # no cable pattern is the (4, 2) dash that marks a second model (the rod, compare's nominal)
    assert all(cable_style(k)[1] != (0, (4, 2)) for k in range(12))


def _figure_of(name: str, size: str, tmp_path):
    """The plot command's figure of a shipped routing file, its own name and description as the
    title (several cables: one pulled; a file's loads left out, the kinematic model has none)."""
    from cablebot.files.routing_file import load_routing_file
    from cablebot.kinematic.forward import solve_pulls

    spec = load_routing_file(f"routings/{name}.yaml")
    if len(spec.cables) == 1:
        sweep = solve_pulls(spec.robot, spec.routing, [0, 5, 10, 15])
        shapes = list(Spec.of(sweep.robot, sweep.routing).sweep(sweep.pulls_mm))
    else:
        pulled = {spec.cables[-1].name: 3.0}
        unloaded = dataclasses.replace(spec, loads=NO_LOADS)  # the kinematic model takes no loads
        shapes = list(unloaded.sweep_steps([(dict.fromkeys(pulled, 0.0), {}), (pulled, {})]))
    return profiles_figure(
        shapes,
        spec.name or name,
        tmp_path / "f.png",
        style=FigureStyle(size=size, dpi=30),
        description=spec.description,
    ), spec


SHIPPED = [
    (n, "column") for n in ("paper_phi30", "paper_phi60", "paper_mixed", "straight", "two_cables", "two_section")
] + [(n, s) for n in ("paper_mixed", "two_section") for s in ("page", "screen")]


#: Two of them in the fast set (about 3 s a figure), the rest with -m slow.
FAST_SHIPPED = {("paper_mixed", "column"), ("two_section", "page")}


@pytest.mark.parametrize(
    ("name", "size"),
    [pytest.param(*c, marks=[] if c in FAST_SHIPPED else [pytest.mark.slow]) for c in SHIPPED],
)
def test_shipped_titles_fit_and_touch_nothing(tmp_path, name, size):
    """The shipped routings' real names and descriptions: the title within the figure, clear of
    the legend and every panel, wrapped without a word alone on a line; the legend inside the
    figure, clear of its edges; no two texts overlapping."""
    from tests.test_plotting import drawn_texts, outline, overlap

    fig, spec = _figure_of(name, size, tmp_path)
    renderer, drawn = drawn_texts(fig)
    shapes = [(t.get_text(), outline(t, renderer)) for t in drawn]
    assert [(a, b) for i, (a, p) in enumerate(shapes) for b, q in shapes[i + 1 :] if overlap(p, q)] == []
    page = fig.bbox
    title = fig._suptitle.get_window_extent(renderer)
    legend = fig.legends[0].get_window_extent(renderer)
    assert page.x0 <= title.x0 and title.x1 <= page.x1 and title.y1 <= page.y1
    # what each panel draws: a 2D panel with its labels; the 3D view's box and labels (its
    # axes' square is empty paper)
    drawn_boxes = [content_box(ax, renderer) if ax.name == "3d" else ax.get_tightbbox(renderer) for ax in fig.axes]
    for box in [legend, *drawn_boxes]:
        assert not title.overlaps(box)
    for box in drawn_boxes:
        assert not box.overlaps(legend)
    edge = 0.09 * fig.dpi  # about a tenth of an inch of paper around the legend
    assert legend.x0 >= edge and legend.y0 >= edge and legend.x1 <= page.x1 - edge and legend.y1 <= page.y1 - edge
    lines = fig._suptitle.get_text().splitlines()
    assert lines[0] == spec.name
    assert all(len(line.split()) > 1 for line in lines[1:]), lines  # no word alone ("12)")
    if FigureStyle(size=size).print:
        assert len(lines) == 1  # a print figure: the name; the description is the caption's


def test_a_long_title_breaks_between_phrases():
    """compare's title at column width: each clause whole on its line, not split mid-phrase."""
    from cablebot.plotting.text import text_width_in, wrap_lines

    errors = "fitted pull: max error 0.71 mm, RMS 0.37 mm; nominal: max error 16.40 mm, RMS 5.67 mm"
    lines = wrap_lines(f"paper_mixed: model and measurement\n{errors}", 8.0, 3.5 - 4 * 7 / 72)
    assert lines == [
        "paper_mixed: model and measurement",
        "fitted pull: max error 0.71 mm, RMS 0.37 mm;",
        "nominal: max error 16.40 mm, RMS 5.67 mm",
    ]
    # contrast's title: after the name, not inside "kinematic model (solid)"
    lines = wrap_lines("paper_phi30: kinematic model (solid) and elastic rod (dashed)", 8.0, 3.5 - 4 * 7 / 72)
    assert lines == ["paper_phi30:", "kinematic model (solid) and elastic rod (dashed)"]
    words = ("30, 30, 30, 30, 0, -30, -30, -30, -30 (the paper's Fig. 12) " * 2).split()
    lines = wrap_lines(" ".join(words), 8.0, 3.0)
    widths = [text_width_in(line, 8.0) for line in lines]
    assert max(widths) <= 3.0 and min(widths) > 0.6 * max(widths)  # balanced: no short last line
    assert " ".join(lines).split() == words
