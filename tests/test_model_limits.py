"""Sizes no one can mean and values of the wrong type: refused before any work, as InputError
naming the field (exit 2 from the command line, one line, no traceback, no file)."""

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import InputError, Robot, Routing, SolverOptions, max_pull, solve, solve_pulls
from cablebot.cli import app

PAPER = Robot(L0=180, n=9, a=8, holes=12)
STRAIGHT = PAPER.routing(0)


@pytest.mark.parametrize(
    "robot,message",
    [
        ("n: 1e8", r"robot.n: 1e\+08 is more than 10000: .* about 22 GB"),
        ("n: 1e300", r"robot.n: 1e\+300 is more than 10000"),
        ("L0: 1e150", r"robot.L0: 1e\+150 mm is more than 1e\+06 mm \(1 km\): cable lengths are held to 1e-9 mm"),
        ("L0: 1e7", r"robot.L0: 1e\+07 mm is more than 1e\+06 mm"),
        ("a: 1e-300", r"robot.a: 1e-300 mm is less than 0.001 mm"),
        ("holes: 1e9", r"robot.holes: 1e\+09 is more than 3600"),
        ("a: 1e-3\n  L0: 1e5\n  n: 1", r"robot.a: a / l0 = 1e-08 is outside 1e-06 to 100000"),
        ("disk_radius: 1e200", r"robot.disk_radius: 1e\+200 mm is more than 1e\+06 mm"),
    ],
)
def test_sizes_no_one_can_mean_are_refused_before_any_work(tmp_path, robot, message):
    base = {"L0": "180", "n": "9", "a": "8", "holes": "12"}
    lines = [f"  {k}: {v}" for k, v in base.items() if f"{k}:" not in robot] + [f"  {robot}"]
    path = tmp_path / "big.yaml"
    path.write_text("robot:\n" + "\n".join(lines) + "\nrouting:\n  phi: 0\n")
    for command in (["info", path], ["solve", path, "-d", "1", "-o", tmp_path / "out.csv"]):
        r = CliRunner().invoke(app, [str(c) for c in command])
        assert r.exit_code == 2, r.output
        assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.output
        assert __import__("re").search(message, r.stderr), r.stderr
        assert not (tmp_path / "out.csv").exists()


def test_a_sweep_too_big_for_memory_is_refused_before_allocating():
    with pytest.raises(InputError, match=r"pull: 2000000 pulls of a robot with 10 disks would need about 4.4 GB"):
        solve_pulls(PAPER, STRAIGHT, np.zeros(2_000_000))


@pytest.mark.parametrize(
    "call,field",
    [
        (lambda: solve(PAPER, "x", 5), "routing: expected a Routing"),
        (lambda: solve(PAPER, [0] * 9, 5), "routing: expected a Routing"),
        (lambda: solve("robot", STRAIGHT, 5), "robot: expected a Robot"),
        (lambda: solve(PAPER, STRAIGHT, "5"), "pull: 5 is not a number of mm"),
        (lambda: solve(PAPER, STRAIGHT, None), "pull: None is not a number of mm"),
        (lambda: solve_pulls(PAPER, STRAIGHT, [[1], [2, 3]]), "pull: .* is not a number of mm"),
        (lambda: solve_pulls(PAPER, STRAIGHT, ["1", "2"]), "pull: .* is not a number of mm"),
        (lambda: solve(PAPER, STRAIGHT, 5, options="fast"), "options: expected SolverOptions"),
        (lambda: max_pull(PAPER, None), "routing: expected a Routing"),
        (lambda: Robot(L0="a", n=9, a=8, holes=12), "robot.L0: 'a' is not a number"),
        (lambda: Robot(L0=180, n=[9], a=8, holes=12), r"robot.n: \[9\] is not a whole number"),
        (lambda: Robot(L0=180, n=9, a=8, holes=12, E="x"), r"robot.E: 'x' is not a number \(a modulus in MPa\)"),
        (lambda: Routing(30), "routing.phi: 30 is not a list of angles"),
        (lambda: PAPER.routing("30"), "routing.phi: '30' is not an angle or a list of angles"),
        (lambda: PAPER.routing(None), "routing.phi: None is not an angle"),
        (lambda: Routing.for_robot(None, 30), "robot: expected a Robot"),
        (lambda: SolverOptions(tol=-1), r"options.tol: -1 is not in \(0, 1\]"),
        (lambda: SolverOptions(max_iter=2.5), "options.max_iter: 2.5 is not a whole number"),
    ],
)
def test_wrong_types_in_the_api_are_input_errors_naming_the_field(call, field):
    with pytest.raises(InputError, match=field):
        call()
