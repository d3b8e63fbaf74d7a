"""One rule per parameter: the same bad value gives the same message from the Python API, a routing
file and the command line, where the library names its parameter and the command line its option."""

import math
import re

import pytest
from click.testing import CliRunner

from cablebot import Cable, InputError, Robot
from cablebot.cli import app
from cablebot.files.routing_file import load_routing_file
from cablebot.kinematic.forward import pull_grid
from cablebot.rod import solve_rod_cables

ROBOT = Robot(L0=200, n=10, a=8, holes=12)
FRICTION = "1000 is not a friction coefficient (0 <= mu <= 10)"


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.mark.parametrize("mu", [1000, -0.1, float("nan"), float("inf"), "0.1", True])
def test_a_cable_refuses_a_friction_coefficient_the_file_refuses(mu):
    with pytest.raises(InputError) as e:
        Cable(name="A", start_hole=0, routing=ROBOT.routing(0), friction=mu)
    assert e.value.field == "friction" and "is not a friction coefficient (0 <= mu <= 10)" in e.value.message


def test_the_friction_rule_says_the_same_in_the_api_the_file_and_the_command_line(tmp_path):
    with pytest.raises(InputError) as made:
        Cable(name="A", start_hole=0, routing=ROBOT.routing(0), friction=1000)
    assert str(made.value) == f"friction: {FRICTION}"
    cable = Cable(name="A", start_hole=0, routing=ROBOT.routing(0))
    with pytest.raises(InputError) as solved:  # the solvers' own friction parameter
        solve_rod_cables(ROBOT, (cable,), {"A": 1.0}, friction=1000)
    assert str(solved.value) == f"friction: {FRICTION}"
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: {L0: 200, n: 10, a: 8, holes: 12}\nrouting:\n  phi: 0\n  friction: 1000\n")
    with pytest.raises(InputError) as read:
        load_routing_file(bad)
    assert str(read.value) == f"{bad}:4: routing.friction: {FRICTION}"
    good = tmp_path / "good.yaml"
    good.write_text("robot: {L0: 200, n: 10, a: 8, holes: 12}\nrouting: {phi: 0}\n")
    r = run("solve", good, "--model", "mechanics", "-d", 3, "--friction", 1000, "-o", tmp_path / "x.csv")
    assert r.exit_code == 2 and r.stderr.strip() == f"error: option --friction: {FRICTION}"
    r = run("solve", bad, "--model", "mechanics", "-d", 3, "-o", tmp_path / "y.csv")
    assert r.exit_code == 2 and r.stderr.strip() == f"error: {bad}:4: routing.friction: {FRICTION}"
    assert not list(tmp_path.glob("*.csv"))


@pytest.mark.parametrize(
    "grid, field, message, cli, line",
    [
        (
            (5, 1, 1, None),
            "stop",
            "stop 1 is below start 5 (pulls ascend)",
            ["--start", 5, "--stop", 1, "--step", 1],
            "error: option --stop: --stop 1 is below --start 5 (pulls ascend)",
        ),
        (
            (0, 5, 0, None),
            "step",
            "0 is not a positive step in mm",
            ["--start", 0, "--stop", 5, "--step", 0],
            "error: option --step: 0 is not a positive step in mm",
        ),
        (
            (0, 5, None, 0),
            "num",
            "0 is not a positive number of pulls",
            ["--start", 0, "--stop", 5, "--num", 0],
            "error: option --num: 0 is not a positive number of pulls",
        ),
        (
            (0, 5, None, None),
            "pulls",
            "give exactly one of step and num",
            ["--start", 0, "--stop", 5],
            "error: pulls: give exactly one of --step and --num",
        ),
    ],
    ids=["stop below start", "step", "num", "neither"],
)
def test_a_pull_grid_error_names_the_parameter_and_the_command_line_its_option(
    tmp_path, grid, field, message, cli, line
):
    start, stop, step, num = grid
    with pytest.raises(InputError) as e:
        pull_grid(start, stop, step=step, num=num)
    assert (e.value.field, e.value.message) == (field, message)
    good = tmp_path / "good.yaml"
    good.write_text("robot: {L0: 200, n: 10, a: 8, holes: 12}\nrouting: {phi: 0}\n")
    r = run("sweep", good, *cli, "-o", tmp_path / "sw")
    assert r.exit_code == 2 and r.stderr.strip() == line
    assert not (tmp_path / "sw").exists()


PAPER = "routings/paper_mixed.yaml"
TWO = "routings/two_cables.yaml"


def _angles(**kw):
    from cablebot.inverse.design import allowed_angles

    return allowed_angles(ROBOT, **kw)


def _reach_cables(names):
    from cablebot.inverse.reach_cables import reach_cables

    cables = (
        Cable(name="A", start_hole=0, routing=ROBOT.routing(0)),
        Cable(name="B", start_hole=2, routing=ROBOT.routing(0)),
    )
    return reach_cables(ROBOT, cables, names, (0, 0, 190))


def _target(**kw):
    from cablebot.inverse.reach import Target

    return Target(tip_mm=(10, 0, 190), **kw)


@pytest.mark.parametrize(
    "make, field, message, cli, option",
    [
        (
            lambda: _angles(phis_deg=[20]),
            "phis_deg",
            "20 is not on a hole (holes are every 30 degrees; nearest 30)",
            ["design", PAPER, "--tip", 10, 0, 190, "--phi", 20],
            "--phi",
        ),
        (
            lambda: _angles(max_phi_deg=-1),
            "max_phi_deg",
            "-1 is not an angle in [0, 180) degrees",
            ["design", PAPER, "--tip", 10, 0, 190, "--max-phi", -1],
            "--max-phi",
        ),
        (
            lambda: _reach_cables(["zz"]),
            "names",
            "no cable named 'zz' (cables: A, B)",
            ["reach", TWO, "--tip", 10, 0, 190, "--cables", "zz"],
            "--cables",
        ),
        (
            lambda: _reach_cables(["A", "A"]),
            "names",
            "give one to three distinct cables",
            ["reach", TWO, "--tip", 10, 0, 190, "--cables", "A,A"],
            "--cables",
        ),
        (
            lambda: _target(normal=(0, 0, 0)),
            "normal",
            "the tip normal is the zero vector",
            ["design", PAPER, "--tip", 10, 0, 190, "--normal", 0, 0, 0],
            "--normal",
        ),
        (
            lambda: _target(normal=(0, 0, 1), weight_mm=-1.0),
            "weight_mm",
            "-1.0 is not a weight in mm (>= 0)",
            ["reach", PAPER, "--tip", 10, 0, 190, "--normal", 0, 0, 1, "--weight", -1],
            "--weight",
        ),
    ],
    ids=["phi off a hole", "max phi", "unknown cable", "cable twice", "zero normal", "negative weight"],
)
def test_an_inverse_parameter_error_names_the_parameter_and_the_command_line_its_option(
    tmp_path, make, field, message, cli, option
):
    with pytest.raises(InputError) as e:
        make()
    assert (e.value.field, e.value.message) == (field, message)
    out = tmp_path / "out"
    r = run(*cli, "-o", out)
    assert r.exit_code == 2 and r.stderr.strip() == f"error: option {option}: {message}"
    assert not out.exists()


def test_a_figure_format_error_names_the_path_and_the_command_line_its_option(tmp_path):
    from cablebot.plotting import FIGURE_FORMATS, figure_format

    out = tmp_path / "x.xyz"
    message = f"{out}: '.xyz' is not a figure format; use one of .png, .pdf, .svg, .html"
    with pytest.raises(InputError) as e:
        figure_format(out, (*FIGURE_FORMATS, "html"))
    assert (e.value.field, e.value.message) == ("path", message)
    r = run("plot", PAPER, "-d", 1, "-o", out)
    assert r.exit_code == 2 and r.stderr.strip() == f"error: option -o: {message}"
    assert not out.exists()


@pytest.mark.parametrize(
    "style, field, message",
    [
        ({"size": "huge"}, "size", "'huge' is not a size (use column, page, screen)"),
        ({"dpi": 5}, "dpi", "5 dpi is outside 10 to 2400"),
        ({"view": (float("nan"), 0)}, "view", "the view angles must be numbers of degrees"),
    ],
)
def test_a_figure_style_error_names_its_parameter(style, field, message):
    from cablebot.plotting import FigureStyle

    with pytest.raises(InputError) as e:
        FigureStyle(**style)
    assert (e.value.field, e.value.message) == (field, message)


def test_a_library_message_naming_a_parameter_is_shown_with_the_option_on_the_command_line():
    from cablebot.cli.common import for_command_line
    from cablebot.errors import SolverError

    said = for_command_line(SolverError("allow more max_iterations or ask for less", mentions=("max_iterations",)))
    assert type(said) is SolverError and str(said) == "allow more --max-iterations or ask for less"
    filed = InputError("more with fit", source="m.csv", line=3, mentions=("fit",))
    assert str(for_command_line(filed)) == "m.csv:3: more with --fit"
    kept = InputError("a fit of friction", source="m.csv", field="friction")  # a file's field stays
    assert for_command_line(kept) is kept


def _error_texts():
    """Every string literal (and f-string part) given to an error raised by the library, with its place."""
    import ast
    from pathlib import Path

    import cablebot

    root = Path(cablebot.__file__).parent
    for path in sorted(root.rglob("*.py")):
        part = path.relative_to(root).parts[0]
        if part in ("cli", "output"):  # the command line names its options; output/ is being rewritten
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", "")).endswith(
                "Error"
            ):
                for arg in [*node.args, *(k.value for k in node.keywords if k.arg in ("field", "message"))]:
                    for piece in ast.walk(arg):
                        if isinstance(piece, ast.Constant) and isinstance(piece.value, str):
                            yield f"{path.relative_to(root)}:{piece.lineno}", piece.value


def test_the_library_errors_name_no_command_line_option():
    texts = list(_error_texts())
    assert len(texts) > 100  # the scan sees the library's errors
    option = re.compile(r"(^|[\s(])-{1,2}[a-z]|option ")
    offending = [(where, text) for where, text in texts if option.search(text)]
    assert not offending, offending


TWO_SECTION = "routings/two_section.yaml"
PUSH = "is not a tension in newtons (finite, >= 0: a cable cannot push)"


@pytest.mark.parametrize(
    "value, message",
    [
        (-1, f"-1 {PUSH}"),
        (float("nan"), f"nan {PUSH}"),
        (float("inf"), f"inf {PUSH}"),
        (1e308, "1e+308 N is past the largest load cablebot takes (1e+09 N)"),
    ],
)
def test_the_tension_rule_says_the_same_in_the_api_and_on_the_command_line(tmp_path, value, message):
    import cablebot

    spec = cablebot.load(TWO_SECTION)
    with pytest.raises(InputError) as e:
        spec.solve(pulls={"s2a": 1.0}, tensions={"s1a": value}, model="mechanics")
    assert (e.value.field, e.value.message) == ("tension", message)
    if math.isfinite(value):  # the command line refuses nan and inf as numbers first
        r = run(
            "solve", TWO_SECTION, "--model", "mechanics", "-d", "s2a=1", "-t", f"s1a={value}", "-o", tmp_path / "p.csv"
        )
        assert r.exit_code == 2 and r.stderr.strip() == f"error: option -t/--tension: {message}"
        assert not (tmp_path / "p.csv").exists()


def test_tensions_need_the_stiffness_in_the_api_and_on_the_command_line(tmp_path):
    import cablebot

    good = tmp_path / "good.yaml"
    good.write_text("robot: {L0: 200, n: 10, a: 8, holes: 12}\nrouting: {phi: 0}\n")
    message = "tensions in newtons need the robot's E (MPa) and backbone_diameter (mm)"
    with pytest.raises(InputError) as e:
        cablebot.load(good).solve(tensions={"cable": 1.0}, model="mechanics")
    assert (e.value.field, e.value.message) == ("tension", message)
    r = run("solve", good, "--model", "mechanics", "-t", 1, "-o", tmp_path / "p.csv")
    assert r.exit_code == 2 and r.stderr.strip() == f"error: option -t/--tension: {message}"
    assert not (tmp_path / "p.csv").exists()


@pytest.mark.parametrize("elements", [0, 2.5, True, 10_000])
def test_the_elements_rule_is_the_rod_models_and_the_command_line_says_it_with_its_option(tmp_path, elements):
    import cablebot
    from cablebot.rod.model import RodModel

    cable = Cable(name="cable", start_hole=0, routing=ROBOT.routing(0))
    with pytest.raises(InputError) as e:
        RodModel(ROBOT, (cable,), elements_per_segment=elements)
    assert e.value.field == "elements"
    good = tmp_path / "good.yaml"
    good.write_text("robot: {L0: 200, n: 10, a: 8, holes: 12}\nrouting: {phi: 0}\n")
    with pytest.raises(InputError) as solved:
        cablebot.load(good).solve(pulls={"cable": 1.0}, model="mechanics", elements=elements)
    assert (solved.value.field, solved.value.message) == ("elements", e.value.message)
    if elements == 10_000:  # a count the command line parses: the same rule's message, with its option
        assert e.value.message.startswith("10,000 elements per segment make a rod of 100,000 elements")
        r = run("solve", good, "--model", "mechanics", "-d", 1, "--elements", elements, "-o", tmp_path / "p.csv")
        assert r.exit_code == 2 and r.stderr.strip() == f"error: option --elements: {e.value.message}"
        assert not (tmp_path / "p.csv").exists()
    else:
        assert e.value.message == f"{elements!r} is not a number of elements (>= 1)"
