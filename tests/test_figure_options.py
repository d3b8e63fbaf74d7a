"""The sweep's figure options (hostile F12): an animation whose frames cannot fit in memory is
refused before any work, with the limit and what fits; a figure option with nothing to shape is
refused rather than ignored; --frames is a count like every other (1e3 notation)."""

from pathlib import Path

import pytest
from click.testing import CliRunner
from PIL import Image

from cablebot.cli import app
from cablebot.cli.limits import MEMORY_BUDGET, frame_pixels
from cablebot.plotting import FigureStyle

MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
#: Taller than wide: the layouts' tallest frames.
STRAIGHT = "robot:\n  L0: 400\n  n: 4\n  a: 8\n  holes: 12\nrouting:\n  phi: 0\n"
SWEEP = ["sweep", "mixed.yaml", "--start", 0, "--stop", 20, "--num", 41, "-o", "sw"]


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mixed.yaml").write_text(MIXED)
    (tmp_path / "straight.yaml").write_text(STRAIGHT)
    return tmp_path


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def refused(work, *args) -> str:
    r = run(*args)
    lines = r.stderr.strip().splitlines()
    assert r.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    assert sorted(p.name for p in work.iterdir()) == ["mixed.yaml", "straight.yaml"]  # nothing was written
    return lines[0]


@pytest.mark.parametrize(
    "extra,said",
    [
        (["--animate", "a.gif", "--size", "page", "--dpi", 2400], "option --animate: 41 frames of up to 17,184 x 15,"),
        (
            ["--animate", "a.gif", "--size", "page", "--dpi", 2400, "--frames", "1e9"],  # a count; as many as the pulls
            "option --animate: 41 frames of up to 17,184 x 15,",
        ),
        (["--animate", "a.gif", "--size", "column", "--dpi", 900], "give --frames 13 or fewer at this size, or --dpi"),
        (["--animate", "a.mp4", "--size", "page", "--dpi", 2400], "need about 5.5 GB to draw"),
    ],
)
def test_an_animation_too_large_for_memory_is_refused_first(work, extra, said):
    line = refused(work, *SWEEP, *extra)
    assert said in line and "at most 2.1 GB may be used" in line, line


@pytest.mark.parametrize(
    "extra,option,needs",
    [
        (["--frames", 10], "--frames", "--animate"),
        (["--frames", 10, "--plot"], "--frames", "--animate"),
        (["--size", "column"], "--size", "--plot or --animate"),
        (["--view", 30, 40], "--view", "--plot or --animate"),
        (["--no-disks"], "--no-disks", "--plot or --animate"),
        (["--title", "T"], "--title", "--plot or --animate"),
        (["--height", 3], "--height", "--plot or --animate"),
        (["--panels", "xz", "--plot"], "--panels", "--animate"),  # the sweep figure's panels are its own
        (["--no-holes", "--plot"], "--no-holes", "--animate"),
        (["--dpi", 100], "--dpi", "a PNG figure or --animate"),
        (["--dpi", 100, "--plot", "--figure", "f.pdf"], "--dpi", "a PNG figure or --animate"),
    ],
)
def test_a_figure_option_with_nothing_to_shape_is_refused(work, extra, option, needs):
    line = refused(work, *SWEEP, *extra)
    assert (
        line == f"error: option {option}: {option} is for {needs}, which is not asked for: add {needs}, or leave "
        f"{option} out"
    )


def test_figure_options_that_are_used_are_taken(work):
    r = run(*SWEEP[:7], 2, "-o", "sw", "--plot", "--size", "column", "--dpi", 40, "--no-disks", "--view", 30, 40)
    assert r.exit_code == 0, r.stderr
    assert (work / "sw" / "sweep.png").exists()


@pytest.mark.parametrize("size", ["column", *(pytest.param(s, marks=pytest.mark.slow) for s in ("page", "screen"))])
def test_the_estimate_bounds_the_frames_drawn(work, size):
    """The estimate is the size of what is drawn: the preset's width, at most its tallest height."""
    r = run(
        "sweep",
        "straight.yaml",
        "--start",
        0,
        "--stop",
        1,
        "--num",
        2,
        "-o",
        "sw",
        "--animate",
        "a.gif",
        "--size",
        size,
        "--dpi",
        24,
    )
    assert r.exit_code == 0, r.stderr
    width, height = Image.open(work / "sw" / "a.gif").size
    most_w, most_h = frame_pixels(FigureStyle(size=size, dpi=24))
    assert abs(width - most_w) <= 1 and height <= most_h + 1
    assert (2 + 3) * 4 * most_w * most_h < MEMORY_BUDGET


@pytest.mark.parametrize("suffix", ["pdf", pytest.param("svg", marks=pytest.mark.slow)])
def test_plot_refuses_a_dpi_for_a_vector_figure(work, suffix):
    """A PDF or SVG has no pixels: --dpi there would be ignored, so it is refused."""
    line = refused(work, "plot", "mixed.yaml", "-d", 5, "--dpi", 100, "-o", f"f.{suffix}")
    assert (
        line == "error: option --dpi: --dpi is for a PNG figure, which is not asked for: add a PNG figure, "
        "or leave --dpi out"
    )
    r = run("plot", "mixed.yaml", "-d", 5, "--dpi", 40, "-o", "f.png", "--size", "column")
    assert r.exit_code == 0, r.stderr
    assert Image.open(work / "f.png").size[0] == 140  # 3.5 in at 40 dpi


def test_a_png_too_big_to_draw_is_refused_before_any_work(tmp_path, monkeypatch):
    """G6: plot --dpi 2400 --size page (17,184 x 15,706 px) needs about 5.5 GB: refused first,
    with a --dpi that fits, and nothing drawn (the drawing is not reached)."""
    from click.testing import CliRunner

    import cablebot.cli.figures as figures
    from cablebot.cli import app
    from cablebot.cli.limits import DRAW_BASE, DRAW_BUFFERS, MEMORY_BUDGET

    monkeypatch.setattr(figures, "profiles_bytes", lambda *a, **k: pytest.fail("drew"))
    mixed = str(Path(__file__).resolve().parent.parent / "routings" / "paper_mixed.yaml")
    r = CliRunner().invoke(
        app, ["plot", mixed, "-d", "5", "-o", str(tmp_path / "x.png"), "--dpi", "2400", "--size", "page"]
    )
    assert r.exit_code == 2 and "option --dpi:" in r.output and "to draw; at most" in r.output, r.output
    lower = int(r.output.split("give --dpi ")[1].split()[0])
    # the advice fits: its tallest page figure, at the measured bytes a pixel, within the budget
    side = lower / 2400
    assert DRAW_BASE + DRAW_BUFFERS * 4 * 17184 * 15706 * side * side <= MEMORY_BUDGET
    assert not (tmp_path / "x.png").exists()


def test_out_of_memory_in_plot_says_what_makes_it_smaller(tmp_path, monkeypatch):
    from click.testing import CliRunner

    import cablebot.cli.figures as figures
    from cablebot.cli import app

    def no_memory(*a, **k):
        raise MemoryError

    monkeypatch.setattr(figures, "profiles_bytes", no_memory)
    mixed = str(Path(__file__).resolve().parent.parent / "routings" / "paper_mixed.yaml")
    r = CliRunner().invoke(app, ["plot", mixed, "-d", "5", "-o", str(tmp_path / "x.png")])
    assert r.exit_code == 1 and "out of memory" in r.output
    assert "--dpi" in r.output and "pulls or elements" not in r.output
