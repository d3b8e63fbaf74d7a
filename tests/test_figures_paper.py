"""Figures shaped for a paper and for robots of many cables (issue 30): --panels, --title and
--no-title, --no-holes, --height; cables grouped by section; at least two labelled ticks on
every axis; ``cablebot.plotting.draw`` onto axes of one's own.

Drawn small (dpi 45) and with the kinematic model: what is checked is what a reader checks
(how many panels, whether there is a title, what the legend says, which holes are marked,
that an axis can be read), not pixels."""

from __future__ import annotations

import dataclasses
import io

import numpy as np
import pytest
from click.testing import CliRunner
from matplotlib.colors import to_rgb
from PIL import Image

import cablebot
from cablebot.api import Spec
from cablebot.cli import app
from cablebot.errors import InputError
from cablebot.plotting import FigureStyle, draw, profiles_figure, sweep_figure
from cablebot.plotting.artists import cable_looks, sections
from cablebot.plotting.space3d import content_box
from cablebot.plotting.style import SECTION_FAMILIES
from cablebot.robot.loads import NO_LOADS
from tests.marks import first_fast
from tests.test_plotting import CHROMIUM, drawn_texts, outline, overlap

#: What each multi-cable routing pulls in its figure (the unloaded robot drawn too).
PULLS = {"two_section": {"s1a": 2.0, "s2b": 3.0}, "three_section": {"s1a": 2.0, "s3a": 2.0}}


def shapes_of(name: str, pulls=(0, 5, 10, 15)):
    spec = dataclasses.replace(cablebot.load(f"routings/{name}.yaml"), loads=NO_LOADS)  # kinematic: no loads
    if len(spec.names) == 1:
        return list(spec.sweep(list(pulls)))
    pulled = PULLS[name]
    return list(spec.sweep_steps([(dict.fromkeys(pulled, 0.0), {}), (pulled, {})]))


def figure(name: str, size: str = "column", **style):
    # 45 dpi: at 30 a pixel is a third of an em at column size, too coarse to measure a short
    # 3D axis against its labels
    return profiles_figure(shapes_of(name), name, io.BytesIO(), style=FigureStyle(size=size, dpi=45, **style))


def labelled_ticks(fig) -> dict:
    """{(panel, axis): labelled ticks drawn inside the limits} of every axis that shows labels."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig).draw()
    out = {}
    for n, ax in enumerate(fig.axes):
        if ax.name != "3d" and not ax.axison:  # a laid-out slot (a 3D axes draws its own axes)
            continue
        for name in "xyz" if ax.name == "3d" else "xy":
            axis = getattr(ax, f"{name}axis")
            shows = axis.get_tick_params().get("labelleft" if name == "y" else "labelbottom", True)
            if not axis.get_label_text() or (ax.name != "3d" and not shows):
                # y-z's z labels are x-z's, a shared x's the lower panel's; a colour bar's width
                # and a 3D axis seen end-on show none
                continue
            low, high = sorted(axis.get_view_interval())
            span = high - low
            out[(n, ax.get_title() or ax.name, name)] = sum(
                1
                for t in axis.get_major_ticks()
                if t.label1.get_visible()
                and t.label1.get_text()
                and low - 1e-9 * span <= t.get_loc() <= high + 1e-9 * span
            )
    return out


def readable(fig) -> None:
    """No two texts overlap; the legend inside the figure, clear of every panel; at least two
    labelled ticks on every axis, and none read against an offset ("+1.999e2" by the axis)."""
    renderer, drawn = drawn_texts(fig)
    offsets = [
        (n, name, axis.get_offset_text().get_text())
        for n, ax in enumerate(fig.axes)
        for name in ("xyz" if ax.name == "3d" else "xy")
        if (axis := getattr(ax, f"{name}axis"))
        if axis.get_offset_text().get_text().strip()
    ]
    assert offsets == []
    shapes = [(t.get_text(), outline(t, renderer)) for t in drawn]
    assert [(a, b) for i, (a, p) in enumerate(shapes) for b, q in shapes[i + 1 :] if overlap(p, q)] == []
    page = fig.bbox
    for legend in fig.legends:
        box = legend.get_window_extent(renderer)
        assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1
        for ax in fig.axes:
            panel = content_box(ax, renderer) if ax.name == "3d" else ax.get_tightbbox(renderer)
            assert not panel.overlaps(box), ax.get_title()
    assert {k: v for k, v in labelled_ticks(fig).items() if v < 2} == {}


def test_one_panel_is_one_axes_of_column_size():
    fig = figure("paper_mixed", panels=("xz",))
    assert [ax.get_title() for ax in fig.axes] == ["x-z"]
    width, height = fig.get_size_inches()
    assert width == 3.5 and 2.0 <= height <= 3.2  # the field's one-view figure, not 3.5 x 6.5 in
    readable(fig)
    fig = figure("three_section", panels=("3d",))
    assert [ax.name for ax in fig.axes] == ["3d"]
    readable(fig)


def test_no_title_draws_none_and_a_title_replaces_the_name():
    fig = figure("paper_mixed", panels=("xz",), titled=False)
    assert fig._suptitle is None
    assert "paper_mixed" not in {t.get_text() for t in drawn_texts(fig)[1]}
    fig = figure("paper_mixed", panels=("xz",), title="Fig. 3: mixed routing")
    assert fig._suptitle.get_text() == "Fig. 3: mixed routing"


def test_the_height_is_the_one_given():
    for panels, height in ((("xz", "yz"), 2.6), (("3d", "xz", "yz", "xy"), 7.0)):
        fig = figure("paper_phi30", panels=panels, height_in=height)
        assert tuple(fig.get_size_inches()) == (3.5, height)
        readable(fig)
    with pytest.raises(InputError, match="2.6 in is too low for all four panels at column size"):
        figure("paper_phi30", height_in=2.6)


def test_cables_are_grouped_by_section_and_only_driven_holes_marked():
    shapes = shapes_of("three_section")
    assert [(end, names) for end, names in sections(shapes[1])] == [
        (4, ["s1a", "s1b", "s1c"]),
        (8, ["s2a", "s2b", "s2c"]),
        (12, ["s3a", "s3b", "s3c"]),
    ]
    looks = cable_looks(shapes[1])
    for i, (_end, names) in enumerate(sections(shapes[1])):
        # one hue family a section, and within it no two cables alike
        assert {looks[n][0] for n in names} <= set(SECTION_FAMILIES[i])
        assert len({(looks[n][0], str(looks[n][1])) for n in names}) == len(names)
    hues = [np.array(to_rgb(SECTION_FAMILIES[i][0])) for i in range(3)]
    assert min(np.linalg.norm(a - b) for k, a in enumerate(hues) for b in hues[k + 1 :]) > 0.3
    fig = figure("three_section", panels=("xz",))
    labels = [t.get_text().replace("\n", " ") for t in fig.legends[0].get_texts()]  # a column's breaks
    assert "section 1 (disk 4): s1a, s1b, s1c" in labels and "section 3 (disk 12): s3a, s3b, s3c" in labels
    assert not any(label.startswith("cable s") for label in labels)  # one entry a section, not nine
    (ax,) = fig.axes
    marked = {c.get_gid() for c in ax.collections if (c.get_gid() or "").startswith("holes")}
    assert marked == {"holes s1a", "holes s3a"}  # the pulled ones
    fig = figure("three_section", panels=("xz",), holes=False)
    assert not any((c.get_gid() or "").startswith("holes") for c in fig.axes[0].collections)
    assert "cable holes" not in [t.get_text() for t in fig.legends[0].get_texts()]


@pytest.mark.parametrize(
    ("name", "size"),
    [("three_section", "column"), ("paper_mixed", "page")],
)
def test_every_panel_layout_is_readable(name, size):
    readable(figure(name, size))


@pytest.mark.slow
@pytest.mark.parametrize("size", ["column", "page"])
@pytest.mark.parametrize("name", ["paper_phi30", "paper_phi60", "paper_mixed", "two_section", "three_section"])
@pytest.mark.parametrize("panels", [("3d", "xz", "yz", "xy"), ("xz",), ("3d",), ("3d", "xz"), ("xz", "yz")])
def test_every_figure_of_the_shipped_robots_is_readable(name, size, panels):
    readable(figure(name, size, panels=panels))


@pytest.mark.parametrize(
    "view", first_fast([((-90, 0),), ((0, 0),), ((90, -90),), ((0, 90),), ((45, -30),), ((-30, 150),)])
)
def test_any_view_is_readable(view):
    """Seen from below (z end-on, its label once sat on its one tick), from the side, from above."""
    fig = figure("paper_mixed", view=view)
    readable(fig)
    ax3 = next(ax for ax in fig.axes if ax.name == "3d")
    labelled = {name for name in "xyz" if getattr(ax3, f"{name}axis").get_label_text()}
    assert len(labelled) >= 2  # at most the axis seen end-on goes unlabelled


@pytest.mark.parametrize("size", ["column", "page"])
def test_the_sweep_figure_labels_two_ticks_an_axis(size):
    shapes = shapes_of("paper_phi60", np.linspace(0, 15, 7))
    fig = sweep_figure(
        np.linspace(0, 15, 7),
        np.array([s.points[-1] for s in shapes]),
        [float(np.hypot(*s.points[-1, :2])) for s in shapes],
        np.linspace(0, 40, 7),
        "paper_phi60",
        io.BytesIO(),
        style=FigureStyle(size=size, dpi=30),
    )
    assert {k: v for k, v in labelled_ticks(fig).items() if v < 2} == {}


def test_draw_onto_axes_of_ones_own():
    from matplotlib.figure import Figure

    shapes = shapes_of("two_section")
    fig = Figure(figsize=(6, 3))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax = fig.add_subplot(1, 2, 2)
    handles = draw(shapes, ax3, legend=False)
    assert "section 2 (disk 10): s2a, s2b, s2c" in [h.get_label() for h in handles]
    draw(shapes, ax, view="yz")
    pulled = shapes[1]
    lines = {line.get_gid(): line for line in ax.lines if line.get_gid()}
    # the projection is the holes' y and z, to the cable's last disk
    assert np.allclose(np.column_stack(lines["cable s1b"].get_data()), pulled.holes["s1b"][:6, 1:])
    three = {line.get_gid(): line for line in ax3.lines if line.get_gid()}
    assert np.allclose(np.column_stack(three["cable s2c"].get_data_3d()), pulled.holes["s2c"])
    assert ax.get_xlabel() == "y (mm)" and ax.get_ylabel() == "z (mm)" and ax.get_legend() is not None
    assert ax3.get_legend() is None
    with pytest.raises(ValueError, match="'xw' is not a projection"):
        draw(shapes, ax, view="xw")


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_the_plot_command_takes_the_figure_options(tmp_path):
    out = tmp_path / "f.png"
    r = run(
        "plot", "routings/paper_mixed.yaml", "-d", 10, "--size", "column", "--dpi", 50, "--panels", "xz",
        "--no-title", "--no-holes", "--height", 2.5, "-o", out,
    )  # fmt: skip
    assert r.exit_code == 0, r.stderr
    assert Image.open(out).size == (175, 125)  # 3.5 x 2.5 in at 50 dpi
    svg = tmp_path / "f.svg"
    r = run("plot", "routings/paper_mixed.yaml", "-d", 10, "--size", "column", "--title", "Fig. 3", "-o", svg)
    assert r.exit_code == 0, r.stderr
    assert ">Fig. 3<" in svg.read_text()


@pytest.mark.parametrize(
    ("extra", "said"),
    [
        (["--panels", "xz,xw"], "error: option --panels: 'xw' is not a panel: give one or more of 3d,xz,yz,xy"),
        (["--panels", "xz,xz"], "error: option --panels: a panel repeated: give one or more of 3d,xz,yz,xy"),
        (["--panels", ","], "error: option --panels: no panel: give one or more of 3d,xz,yz,xy"),
        (["--title", "T", "--no-title"], "error: option --no-title: --title draws a title and --no-title none"),
    ],
)
def test_bad_figure_options_are_one_line_and_write_nothing(tmp_path, extra, said):
    out = tmp_path / "f.png"
    r = run("plot", "routings/paper_mixed.yaml", "-d", 10, *extra, "-o", out)
    assert r.exit_code == 2 and r.stderr.strip().startswith(said) and len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize(("shift_mm", "unit"), first_fast([(0.03, "\u00b5m"), (5.0, "mm")]))
def test_compare_draws_each_points_error_and_enlarges_small_vectors(tmp_path, shift_mm, unit):
    from cablebot.measure.compare import compare
    from cablebot.measure.measured import load_measured
    from cablebot.plotting import compare_figure
    from cablebot.plotting.compare import exaggeration
    from tests.test_compare import PHI, ROBOT, synthetic

    spec = Spec.of(ROBOT, ROBOT.routing(PHI))
    measured = load_measured(
        synthetic(tmp_path / "m.csv", [0, 5, 10], shift=np.array([0.0, 0.0, shift_mm])), spec.names
    )
    report = compare(spec, measured)
    fig = compare_figure(report, "t", io.BytesIO(), style=FigureStyle(size="column", dpi=30))
    (strip,) = [ax for ax in fig.axes if ax.get_ylabel().startswith("error")]
    assert strip.get_ylabel() == f"error ({unit})" and strip.get_xlabel() == "disk"
    # one line a configuration and kind; each point its disk and its error (the distance, shift_mm here)
    errors = [line for line in strip.lines if (line.get_gid() or "").startswith("error ")]
    assert len(errors) == 6
    for line in errors:
        assert np.allclose(line.get_ydata(), shift_mm) and list(line.get_xdata()) == list(range(10))
    factor = exaggeration(np.full(3, shift_mm), 1.0)  # the rule itself: 1 at 2 % of the span or more
    assert factor == 1.0 and exaggeration([0.01], 100.0) == 500.0 and exaggeration([0.3], 100.0) == 10.0
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    vectors = next(line for line in fig.axes[1].lines if line.get_gid() == "errors")
    drawn = np.column_stack(vectors.get_data()).reshape(-1, 3, 2)[:, 1]  # each vector's far end, x-z
    lengths = np.abs(drawn[:, 1] - report.nominal.model[:, 2])
    if shift_mm < 0.1:  # under 2 % of the robot: enlarged, and the legend says how much
        (said,) = [t for t in legend if t.startswith("error \u00d7 ")]
        k = float(said.split()[2])
        assert k > 1 and np.allclose(lengths, k * shift_mm)
    else:
        assert "error (model to measured)" in legend and np.allclose(lengths, shift_mm)
    readable(fig)


SLENDER = "name: slender\nrobot: {L0: 300, n: 10, a: 4, holes: 12}\nrouting: {phi: 0}\n"  # 300 mm long, 40 mm of bend


def _plotly_layout(page: str) -> tuple[list, dict]:
    import json

    start = page.index("[", page.index("Plotly.newPlot(") + len("Plotly.newPlot("))
    decoder = json.JSONDecoder()
    traces, end = decoder.raw_decode(page[start:])
    layout, _ = decoder.raw_decode(page[start + end :].lstrip(", "))
    return traces, layout


def _in_view(scene, aspect: float = 1.0) -> np.ndarray:
    """Where plotly's camera draws the scene box's corners, in the view's normalised
    coordinates (-1 to 1 across its width and height): a look-at matrix from the eye to the
    centre with z up, then the perspective plotly.js draws with (45 degrees high)."""
    ratio = np.array([scene["aspectratio"][k] for k in "xyz"])
    eye = np.array([scene["camera"]["eye"][k] for k in "xyz"])
    forward = -eye / np.linalg.norm(eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    look = np.eye(4)
    look[:3, :3] = np.stack([right, up, -forward])
    look[:3, 3] = -look[:3, :3] @ eye
    f, near, far = 1 / np.tan(np.pi / 8), 0.01, 1000.0
    perspective = np.array(
        [
            [f / aspect, 0, 0, 0],
            [0, f, 0, 0],
            [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
            [0, 0, -1, 0],
        ]
    )
    corners = np.array(np.meshgrid(*[(-r / 2, r / 2) for r in ratio], indexing="ij")).reshape(3, -1).T
    clip = perspective @ look @ np.c_[corners, np.ones(8)].T
    return (clip[:2] / clip[3]).T


def _scene_of(shapes, title: str = "t", view=None) -> dict:
    from cablebot.plotting import html_view

    return _plotly_layout(html_view(shapes, title, view=view))[1]["scene"]


def test_the_html_view_fits_its_camera_and_lists_the_cables(tmp_path):
    """True proportions; the box whole in view and filling it (for the nine-cable robot, the
    slender one, and from any side); a legend of the profiles and the cables; title, units."""
    pytest.importorskip("plotly")
    from cablebot.plotting import html_view

    page = html_view(shapes_of("three_section"), "three_section\na description")
    traces, layout = _plotly_layout(page)
    names = [t["name"] for t in traces if t.get("showlegend")]
    assert names[:2] == ["unpulled", "s1a 2 mm, s3a 2 mm"] and "section 2 (disk 8): s2a, s2b, s2c" in names
    scene = layout["scene"]
    ratio = np.array([scene["aspectratio"][k] for k in "xyz"])
    spans = np.array([np.ptp(scene[f"{k}axis"]["range"]) for k in "xyz"])
    assert ratio.max() == pytest.approx(1.0) and np.allclose(ratio, spans / spans.max())  # true proportions
    assert "three_section" in layout["title"]["text"] and "a description" in layout["title"]["text"]
    assert [scene[f"{k}axis"]["title"]["text"] for k in "xyz"] == ["x (mm)", "y (mm)", "z (mm)"]
    (tmp_path / "s.yaml").write_text(SLENDER)
    slender = list(cablebot.load(tmp_path / "s.yaml").sweep([0, 4]))
    for shapes, view in [
        (shapes_of("three_section"), None),
        (slender, None),
        (slender, (60, 20)),
        (slender, (-30, 135)),
    ]:
        drawn = np.abs(_in_view(_scene_of(shapes, view=view)))
        # inside, with room for plotly's tick labels; and no speck far off
        assert drawn.max() <= 0.8 and drawn.max() >= 0.7, (view, drawn.max())
    # a wide window draws it whole as well
    assert np.abs(_in_view(_scene_of(slender), aspect=1.6)).max() <= 0.8


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium or Chrome to render the page (apt-get install chromium)")
def test_a_slender_robot_stays_inside_the_html_view(tmp_path):
    """A 300 x 40 mm robot in a real browser: every pixel of its pull's colour inside the plot
    area, clear of its edges (a camera fixed for the paper's robot cut it off), and filling a
    good part of its height. The page's view is set to 900 x 600 px, so that the plot area is
    known whatever the browser's window adds."""
    from cablebot.plotting.style import pull_colours
    from tests.test_plotting import screenshot

    pytest.importorskip("plotly")
    (tmp_path / "s.yaml").write_text(SLENDER)
    r = run("plot", tmp_path / "s.yaml", "-d", 4, "-o", tmp_path / "view.html")
    assert r.exit_code == 0, r.stderr
    page = (tmp_path / "view.html").read_text()
    assert page.count("height:100vh; width:100%;") == 1
    (tmp_path / "fixed.html").write_text(page.replace("height:100vh; width:100%;", "height:600px; width:900px;"))
    shot = tmp_path / "shot.png"
    screenshot(tmp_path / "fixed.html", shot, (1000, 900))
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=int)[:600, :900]
    pull = np.array(to_rgb(pull_colours(1)[0])) * 255
    ys, xs = np.nonzero(np.abs(pixels - pull).sum(axis=2) < 60)
    assert len(xs) > 100, len(xs)  # the robot is drawn
    top = 24 + 20  # the title's margin
    assert xs.min() > 5 and xs.max() < 900 - 5 and ys.min() > top and ys.max() < 600 - 5
    assert ys.max() - ys.min() > 0.4 * (600 - top)  # not a speck


@pytest.fixture
def draws(monkeypatch):
    """How often any figure is drawn (a layout engine's pass, a measuring draw, the one that
    writes the file): every draw of a figure goes through Figure.draw."""
    from matplotlib.figure import Figure

    count = [0]
    original = Figure.draw

    def counted(self, renderer):
        count[0] += 1
        return original(self, renderer)

    monkeypatch.setattr(Figure, "draw", counted)
    return count


@pytest.mark.parametrize(
    ("size", "panels"), [("column", ("3d", "xz", "yz", "xy")), ("page", ("3d", "xz", "yz", "xy")), ("column", ("xz",))]
)
def test_a_robot_figure_is_drawn_once(draws, size, panels):
    """Placed by hand from measured text: no layout draw, no measuring draw (the 3D panel
    took 17), only the one that writes the file."""
    profiles_figure(shapes_of("paper_mixed"), "m", io.BytesIO(), style=FigureStyle(size=size, dpi=30, panels=panels))
    assert draws[0] == 1


def test_the_other_figure_kinds_take_at_most_two_draws(draws, tmp_path):
    """matplotlib's layout engine and the draw that writes the file: sweep (whose 3D view then
    takes its slot), compare (a robot figure with an error strip), hysteresis."""
    from cablebot.measure.compare import compare
    from cablebot.measure.measured import load_measured
    from cablebot.plotting import compare_figure, hysteresis_figure
    from tests.test_compare import PHI, ROBOT, synthetic

    pulls = np.linspace(0, 15, 7)
    shapes = shapes_of("paper_phi60", pulls)
    tips = np.array([s.points[-1] for s in shapes])
    style = FigureStyle(size="column", dpi=30)
    sweep_figure(pulls, tips, list(np.hypot(*tips[:, :2].T)), np.linspace(0, 40, 7), "s", io.BytesIO(), style=style)
    assert draws[0] <= 2
    draws[0] = 0
    spec = Spec.of(ROBOT, ROBOT.routing(PHI))
    report = compare(spec, load_measured(synthetic(tmp_path / "m.csv", [0, 5, 10], shift=np.zeros(3)), spec.names))
    compare_figure(report, "t", io.BytesIO(), style=style)
    assert draws[0] <= 2
    draws[0] = 0
    out_back = np.r_[pulls, pulls[::-1]]
    branches = ["loading"] * 7 + ["unloading"] * 7
    hysteresis_figure(out_back, out_back / 10, out_back / 5, branches, "N", "h", io.BytesIO(), style=style)
    assert draws[0] <= 2
