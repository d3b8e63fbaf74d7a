"""One rule per parameter: the same bad value gives the same message from the Python API, a routing
file and the command line, where the library names its parameter and the command line its option."""

import pytest
from typer.testing import CliRunner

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
