"""Figures: formats by suffix, print sizes, the visual grammar, animations and the HTML view.

Figures are drawn small (column size, low dpi) to keep the suite fast; what is checked is
what a reader or a journal would check: the file's format, the page size, the text size,
that no two texts overlap, that the projections share one scale."""

from __future__ import annotations

import colorsys
import io
import os
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from matplotlib.colors import to_rgb
from PIL import Image

from cablebot.api import Spec
from cablebot.cli import app
from cablebot.files.routing_file import load_routing_file
from cablebot.kinematic.forward import solve_pulls
from cablebot.plotting import PRESETS, FigureStyle, animate_sweep, frame_indices, profiles_figure, sweep_figure
from cablebot.plotting.panels import data_bounds
from cablebot.plotting.style import pull_colours

ROUTINGS = "routings"
YAML = """name: cost $x^2$ and $\\frac{a}{ robot
robot: {L0: 180, n: 9, a: 8, holes: 12}
routing: {phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]}
"""
MAGIC = {"png": b"\x89PNG\r\n\x1a\n", "pdf": b"%PDF-", "svg": b"<?xml"}


def run(*args, env=None):
    return CliRunner().invoke(app, [str(a) for a in args], env=env)


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.yaml").write_text(YAML)
    return tmp_path


def profiles(name: str, pulls=(0, 5, 10, 15)):
    spec = load_routing_file(f"{ROUTINGS}/{name}.yaml")
    sweep = solve_pulls(spec.robot, spec.routing, list(pulls))
    return list(Spec.of(sweep.robot, sweep.routing).sweep(sweep.pulls_mm))


def drawn_texts(fig):
    """The renderer of the figure as saved (Agg, at its dpi) and every text it drew."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    seen = {}
    draw_text = renderer.draw_text

    def record(gc, x, y, s, prop, angle, ismath=False, mtext=None):
        if mtext is not None and s.strip():
            seen[id(mtext)] = mtext
        return draw_text(gc, x, y, s, prop, angle, ismath=ismath, mtext=mtext)

    renderer.draw_text = record
    fig.draw(renderer)
    return renderer, list(seen.values())


def texts(fig):
    return drawn_texts(fig)[1]


def outline(text, renderer) -> np.ndarray:
    """The corners (4, 2) of a drawn text's own rectangle, rotated as drawn (pixels): its
    axis-aligned box would claim space a slanted label does not use."""
    box = text.get_window_extent(renderer)
    angle = text.get_rotation()
    text.set_rotation(0)
    flat = text.get_window_extent(renderer)
    text.set_rotation(angle)
    half = np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]]) * [flat.width / 2, flat.height / 2]
    c, s = np.cos(np.radians(angle)), np.sin(np.radians(angle))
    return np.array([(box.x0 + box.x1) / 2, (box.y0 + box.y1) / 2]) + half @ np.array([[c, s], [-s, c]])


def overlap(a: np.ndarray, b: np.ndarray, slack: float = 1.0) -> bool:
    """Two convex outlines overlap by more than ``slack`` pixels on every separating axis."""
    for poly in (a, b):
        for k in range(len(poly)):
            edge = poly[(k + 1) % len(poly)] - poly[k]
            axis = np.array([-edge[1], edge[0]]) / np.hypot(*edge)
            pa, pb = a @ axis, b @ axis
            if min(pa.max(), pb.max()) - max(pa.min(), pb.min()) <= slack:
                return False
    return True


@pytest.mark.parametrize("fmt", ["png", "pdf", "svg"])
def test_each_suffix_gives_its_format(work, fmt):
    dpi = ["--dpi", 50] if fmt == "png" else []  # a vector figure has no pixels (--dpi is refused there)
    r = run("plot", "r.yaml", "-d", 5, "--size", "column", *dpi, "-o", f"fig.{fmt}")
    assert r.exit_code == 0, r.stderr
    data = (work / f"fig.{fmt}").read_bytes()
    assert data.startswith(MAGIC[fmt])
    if fmt == "svg":
        # the name is text, not mathtext: its dollars and backslash survive as written
        assert "cost $x^2$ and $\\frac{a}{ robot" in data.decode()


def test_unknown_suffix_is_refused_before_any_work(work):
    for args in (
        ("plot", "r.yaml", "-d", 5, "-o", "fig.jpg"),
        ("sweep", "r.yaml", "--start", 0, "--stop", 5, "--num", 3, "-o", "sw", "--figure", "sw.eps"),
        ("sweep", "r.yaml", "--start", 0, "--stop", 5, "--num", 3, "-o", "sw", "--animate", "a.avi"),
        ("contrast", "r.yaml", "-d", 5, "-o", "ct", "--figure", "c.tiff"),
    ):
        r = run(*args)
        assert r.exit_code == 2, (args, r.stderr)
        line = r.stderr.strip()
        assert "\n" not in line and "Traceback" not in r.output
        assert (".png, .pdf, .svg" in line) or (".gif, .mp4" in line), line
    assert sorted(p.name for p in work.iterdir()) == ["r.yaml"]  # nothing written, not even a sweep's CSVs


def test_mp4_without_ffmpeg_says_so(work):
    empty = work / "bin"
    empty.mkdir()
    r = run(
        "sweep",
        "r.yaml",
        "--start",
        0,
        "--stop",
        5,
        "--num",
        3,
        "-o",
        "sw",
        "--animate",
        "a.mp4",
        env={"PATH": str(empty)},
    )
    assert r.exit_code == 2 and "ffmpeg" in r.stderr and ".gif" in r.stderr
    assert not (work / "sw").exists() and not (work / "a.mp4").exists()


@pytest.mark.parametrize(("size", "width_in"), [("column", 3.5), pytest.param("page", 7.16, marks=pytest.mark.slow)])
def test_print_presets_give_their_width_in_a_pdf(work, size, width_in):
    r = run("plot", "r.yaml", "-d", 10, "--size", size, "-o", "fig.pdf")
    assert r.exit_code == 0, r.stderr
    box = re.search(rb"/MediaBox\s*\[\s*0\s+0\s+([\d.]+)\s+([\d.]+)\s*\]", (work / "fig.pdf").read_bytes())
    assert box is not None
    assert float(box.group(1)) == pytest.approx(72 * width_in, abs=0.01)
    assert 2.5 * 72 < float(box.group(2)) < 9 * 72  # fits a page


def test_screen_is_1920_by_1200(work):
    r = run("plot", "r.yaml", "-d", 10, "-o", "-")
    assert r.exit_code == 0, r.stderr
    image = Image.open(io.BytesIO(r.stdout_bytes))  # -o - writes the PNG to stdout
    assert image.format == "PNG" and image.size == (1920, 1200)


#: Two sizes in the fast set (about 3 s a figure), the others with -m slow.
FAST_LEGIBLE = {("paper_phi30", "column"), ("paper_phi60", "page")}


@pytest.mark.parametrize(
    ("name", "size"),
    [
        pytest.param(n, s, marks=[] if (n, s) in FAST_LEGIBLE else [pytest.mark.slow])
        for n in ("paper_phi30", "paper_phi60")
        for s in PRESETS
    ]
    + [("straight", "column")],
)
def test_text_is_legible_and_nothing_overlaps(tmp_path, size, name):
    style = FigureStyle(size=size, dpi=40)
    fig = profiles_figure(
        profiles(name, (0, 5, 10, 15) if name != "straight" else (0,)),
        f"{name}\na description of the routing",
        tmp_path / "f.png",
        style=style,
    )
    renderer, drawn = drawn_texts(fig)
    assert min(t.get_fontsize() for t in drawn) >= style.font_pt >= 7
    shapes = [(t.get_text(), outline(t, renderer)) for t in drawn]
    clashes = [(a, b) for i, (a, p) in enumerate(shapes) for b, q in shapes[i + 1 :] if overlap(p, q)]
    assert clashes == []
    legend = (
        [t.get_text() for t in fig.legends[0].get_texts()]
        if fig.legends
        else [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    )
    assert "disks (radius 10 mm)" in legend and "unpulled" in legend
    width, height = fig.get_size_inches()
    assert height <= 9 if size != "screen" else (width, height) == (16, 10)  # fits a page


@pytest.mark.parametrize("size", ["column", "screen"])
def test_projections_share_one_scale_and_the_3d_box_is_the_data(tmp_path, size):
    fig = profiles_figure(profiles("paper_phi60"), "phi60", tmp_path / "f.png", style=FigureStyle(size=size, dpi=40))
    ax3, *axes2 = fig.axes[:1] + [ax for ax in fig.axes if ax.get_title() and ax.name != "3d"]
    assert len(axes2) == 3
    renderer, _ = drawn_texts(fig)
    scales = []
    for ax in axes2:
        ax.apply_aspect()
        box = ax.get_window_extent(renderer)
        scales += [box.width / np.ptp(ax.get_xlim()), box.height / np.ptp(ax.get_ylim())]
    assert max(scales) / min(scales) == pytest.approx(1.0, abs=0.01)  # pixels per mm, every panel and axis
    # the 3D box in proportion to the ranges it shows: this robot is a tall column, not a cube
    ranges = np.ptp(np.array([ax3.get_xlim(), ax3.get_ylim(), ax3.get_zlim()]), axis=1)
    aspect = np.asarray(ax3.get_box_aspect())
    assert aspect / aspect.max() == pytest.approx(ranges / ranges.max(), rel=1e-6)
    assert ranges[2] > 2.5 * ranges[0]


def test_bounds_of_a_point_or_a_line_are_a_box():
    for points in (np.zeros((3, 3)), np.array([[0, 0, 0], [0, 0, 180.0]])):
        low, high = data_bounds([points])
        assert np.all(np.isfinite(low)) and np.all(high - low > 0)


def test_pull_palette_is_sequential_and_never_green_or_red():
    for count in range(1, 12):
        colours = [to_rgb(c) for c in pull_colours(count)]
        hues = [360 * colorsys.rgb_to_hsv(*c)[0] for c in colours]
        assert all(195 <= h <= 290 for h in hues), hues  # blue to purple; green is ~120, red ~0
        light = [0.2126 * r + 0.7152 * g + 0.0722 * b for r, g, b in colours]
        assert all(a > b for a, b in zip(light, light[1:], strict=False))  # a larger pull is darker


def test_no_disks_and_the_view(tmp_path):
    shapes = profiles("paper_phi30", (0, 10))
    with_disks = profiles_figure(shapes, "t", tmp_path / "a.png", style=FigureStyle(size="column", dpi=30))
    without = profiles_figure(
        shapes, "t", tmp_path / "b.png", style=FigureStyle(size="column", dpi=30, disks=False, view=(40.0, 30.0))
    )
    assert len(without.axes[0].lines) == len(with_disks.axes[0].lines) - 2  # one rim line per profile
    labels = [t.get_text() for legend in without.legends for t in legend.get_texts()]
    assert labels and not any("disks" in t for t in labels)
    assert (without.axes[0].elev, without.axes[0].azim) == (40.0, 30.0)


def test_sweep_figure_marks_pulls_and_draws_the_bend(tmp_path):
    spec = load_routing_file(f"{ROUTINGS}/paper_phi30.yaml")
    sweep = solve_pulls(spec.robot, spec.routing, np.linspace(0, 20, 41))
    fig = sweep_figure(
        sweep.pulls_mm,
        sweep.tip,
        sweep.deflection_mm,
        sweep.tip_bend_deg,
        "phi30",
        tmp_path / "s.pdf",
        style=FigureStyle(size="column"),
        fmt="pdf",
    )
    labels = {ax.get_ylabel() for ax in fig.axes}
    assert {"tip deflection (mm)", "tip bend (deg)"} <= labels
    ax3 = next(ax for ax in fig.axes if ax.name == "3d")
    marks = ax3.collections[0].get_offsets()  # the 3D path's pull marks, at round pulls
    assert 3 <= len(marks) <= 8
    bend = next(ax for ax in fig.axes if ax.get_ylabel() == "tip bend (deg)")
    assert bend.lines[0].get_ydata() == pytest.approx(sweep.tip_bend_deg)
    assert min(t.get_fontsize() for t in texts(fig)) >= 7


def test_frames_are_sampled_evenly_first_and_last_kept():
    assert frame_indices(5, 60).tolist() == [0, 1, 2, 3, 4]
    picked = frame_indices(101, 7)
    assert len(picked) == 7 and picked[0] == 0 and picked[-1] == 100
    assert np.ptp(np.diff(picked)) <= 1


@pytest.mark.slow
def test_animation_has_the_requested_frames(work):
    r = run(
        "sweep",
        "r.yaml",
        "--start",
        0,
        "--stop",
        10,
        "--num",
        11,
        "-o",
        "sw",
        "--animate",
        "a.gif",
        "--frames",
        4,
        "--size",
        "column",
        "--dpi",
        30,
        "--figure",
        "sweep.svg",
    )
    assert r.exit_code == 0, r.stderr
    gif = Image.open(work / "sw" / "a.gif")  # a name: one file of the sweep's set, with its figure
    assert gif.format == "GIF" and gif.n_frames == 4
    assert sorted(p.name for p in (work / "sw").iterdir()) == [
        "a.gif",
        "profiles.csv",
        "run.json",
        "sweep.svg",
        "tip.csv",
    ]
    r = run(
        "sweep",
        "r.yaml",
        "--start",
        0,
        "--stop",
        2,
        "--num",
        3,
        "-o",
        "sw",
        "--animate",
        "movies/b.gif",
        "--size",
        "column",
        "--dpi",
        30,
    )
    assert r.exit_code == 0, r.stderr
    assert Image.open(work / "movies" / "b.gif").n_frames == 3  # a path: written where it says
    names = sorted(p.name for p in (work / "sw").iterdir())
    assert names == ["profiles.csv", "run.json", "tip.csv"]  # sweep.svg and a.gif went with the old set: the
    # old run.json lists them as that run's own files (a user's note would be kept)


def test_animation_frames_differ_and_axes_stay(tmp_path):
    shapes = profiles("paper_phi30", (0, 10, 20))
    animate_sweep(shapes, [0, 10, 20], "phi30", tmp_path / "a.gif", style=FigureStyle(size="column", dpi=30))
    gif = Image.open(tmp_path / "a.gif")
    frames = []
    for k in range(gif.n_frames):
        gif.seek(k)
        frames.append(np.asarray(gif.convert("RGB"), dtype=int))
    assert gif.n_frames == 3 and all(f.shape == frames[0].shape for f in frames)
    assert all(np.abs(a - b).sum() > 0 for a, b in zip(frames, frames[1:], strict=False))


def test_html_view_is_one_self_contained_page(work):
    pytest.importorskip("plotly")
    (work / "x.yaml").write_text(YAML.replace("cost $x^2$ and $\\frac{a}{ robot", "<b>bold</b> & co"))
    r = run("plot", "x.yaml", "-d", 10, "-o", "view.html")
    assert r.exit_code == 0, r.stderr
    page = (work / "view.html").read_text()
    assert page.lstrip().lower().startswith("<!doctype html>") and page.rstrip().endswith("</html>")
    assert not re.search(r"<script[^>]+src=", page)  # plotly.js is inside the page: no network
    assert len(page) > 1_000_000 and "Plotly.newPlot" in page
    assert "&lt;b&gt;bold&lt;" in page and "&amp; co" in page and "<b>bold" not in page
    assert '"aspectmode":"manual"' in page.replace(" ", "")


def test_html_without_plotly_names_the_extra(work, monkeypatch):
    monkeypatch.setitem(sys.modules, "plotly", None)
    monkeypatch.setitem(sys.modules, "plotly.graph_objects", None)
    r = run("plot", "r.yaml", "-d", 10, "-o", "view.html")
    assert r.exit_code == 2 and "cablebot[html]" in r.stderr
    assert not (work / "view.html").exists()


@pytest.mark.skipif(shutil.which("ffmpeg") is None, reason="ffmpeg is not on the PATH")
def test_mp4_through_ffmpeg(tmp_path):
    shapes = profiles("paper_mixed", (0, 10, 20))
    with open(tmp_path / "a.mp4", "wb") as f:
        assert animate_sweep(shapes, [0, 10, 20], "mixed", f, style=FigureStyle(size="column", dpi=40), fmt="mp4") == 3
    data = (tmp_path / "a.mp4").read_bytes()
    assert data[4:8] == b"ftyp"  # an ISO media file


#: A browser to render the HTML view: a fresh machine has none, and its tests are then skipped.
CHROMIUM = next(
    (found for name in ("chromium", "chromium-browser", "google-chrome") if (found := shutil.which(name))), None
)


def screenshot(page: Path, shot: Path, size: tuple[int, int] = (1000, 800)) -> None:
    """``page`` drawn by the headless browser into the PNG ``shot``, offline."""
    import subprocess

    subprocess.run(
        [
            str(CHROMIUM),
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={shot.parent / 'profile'}",
            f"--window-size={size[0]},{size[1]}",
            "--virtual-time-budget=5000",
            f"--screenshot={shot}",
            page.as_uri(),
        ],
        check=True,
        capture_output=True,
        timeout=120,
    )


@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium or Chrome to render the page (apt-get install chromium)")
@pytest.mark.slow  # a browser run
def test_html_view_renders_in_headless_chromium(work):
    """The page drawn by a real browser: WebGL paints the profiles (the darkest pull's purple
    and the green backbone markers show in the screenshot), with no network."""
    pytest.importorskip("plotly")
    assert run("plot", "r.yaml", "-d", 5, "-d", 15, "-o", "view.html").exit_code == 0
    shot = work / "shot.png"
    screenshot(work / "view.html", shot)
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=int)
    purple = (np.abs(pixels - [0x2D, 0x00, 0x4B]).sum(axis=2) < 60).sum()
    green = ((pixels[..., 1] > pixels[..., 0] + 60) & (pixels[..., 1] > pixels[..., 2] + 40)).sum()
    assert purple > 200 and green > 50, (purple, green)


@pytest.mark.slow
def test_the_same_figure_gives_the_same_bytes(tmp_path):
    """README: "the same figure gives the same bytes", in every format, across processes (a
    different hash seed each: no set order, date or id leaks into the file)."""
    import subprocess

    code = (
        "import sys\nfrom cablebot.plotting import FigureStyle, profiles_figure\n"
        "from tests.test_plotting import profiles\n"
        "shapes = profiles('paper_mixed', (0, 5))\n"
        "for fmt in ('png', 'pdf', 'svg'):\n"
        "    profiles_figure(shapes, 'mixed', f'{sys.argv[1]}/f.{fmt}', fmt=fmt,\n"
        "                    style=FigureStyle(size='column', dpi=40), description='a description')\n"
    )
    root = Path(__file__).resolve().parents[1]
    for seed in ("1", "2"):
        (tmp_path / seed).mkdir()
        env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": str(root)}
        r = subprocess.run(
            [sys.executable, "-c", code, str(tmp_path / seed)], cwd=root, env=env, capture_output=True, text=True
        )
        assert r.returncode == 0, r.stderr
    for fmt in ("png", "pdf", "svg"):
        first, second = ((tmp_path / seed / f"f.{fmt}").read_bytes() for seed in ("1", "2"))
        assert first.startswith(MAGIC[fmt]) and first == second, fmt
