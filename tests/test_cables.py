"""Several cables: the two-cable closed form, free cables, conflicts, files and the command line."""

import json
import math
import os

import numpy as np
import pytest

os.environ["_TYPER_FORCE_DISABLE_TERMINAL"] = "1"
from typer.testing import CliRunner  # noqa: E402

from cablebot import Robot, solve  # noqa: E402
from cablebot.cables import Cable, ConflictingPullsError, solve_cables, solve_cables_many  # noqa: E402
from cablebot.cli import app  # noqa: E402

ROBOT = Robot(180, 9, 8, 12)


def straight(name, hole):
    return Cable(name, hole, ROBOT.routing(0))


@pytest.mark.parametrize("da,db", [(8.0, 3.0), (2.0, 10.0), (5.0, 0.5), (12.0, 12.0)])
def test_two_straight_cables_at_0_and_90_degrees_give_the_closed_form_arc(da, db):
    profile = solve_cables(ROBOT, (straight("A", 0), straight("B", 3)), {"A": da, "B": db})
    d = 2 * math.asin(math.hypot(da, db) / (2 * 9 * 8))
    towards = math.atan2(db, da)
    points = [np.zeros(3)]
    for k in range(9):
        s, c = math.sin((k + 0.5) * d), math.cos((k + 0.5) * d)
        points.append(points[-1] + 20 * np.array([s * math.cos(towards), s * math.sin(towards), c]))
    assert np.abs(profile.points - np.array(points)).max() < 1e-9
    for name, pull in (("A", da), ("B", db)):
        lengths = np.linalg.norm(np.diff(profile.holes[name], axis=0), axis=1)
        assert np.abs(lengths - 20 * (1 - pull / 180)).max() < 1e-9


def test_a_free_cable_beside_a_pulled_one_changes_nothing():
    mixed = ROBOT.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])
    alone = solve(ROBOT, mixed, 10.0)
    both = solve_cables(ROBOT, (Cable("M", 0, mixed), Cable("F", 4, ROBOT.routing(30))), {"M": 10.0})
    assert np.abs(both.points - alone.points).max() < 1e-10
    assert np.abs(both.holes["M"] - alone.holes).max() < 1e-10
    path = np.linalg.norm(np.diff(both.holes["F"], axis=0), axis=1).sum()
    la = 9 * math.sqrt(20**2 + (16 * math.sin(math.radians(15))) ** 2)
    assert both.slack_mm["F"] == pytest.approx(la - path, abs=1e-9)


def test_the_first_cable_may_start_off_the_x_axis():
    # a straight cable in hole 3 (90 degrees): the x axis stays hole 0, the robot bends towards y
    profile = solve_cables(ROBOT, (straight("A", 3),), {"A": 10.0})
    reference = solve(ROBOT, ROBOT.routing(0), 10.0)
    turn = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    assert np.abs(profile.points - reference.points @ turn.T).max() < 1e-10


def test_opposite_cables_both_pulled_conflict():
    with pytest.raises(ConflictingPullsError, match="cables 'A' and 'C' conflict"):
        solve_cables(ROBOT, (straight("A", 0), straight("B", 3), straight("C", 6)), {"A": 5.0, "C": 4.0})


def test_too_many_pulled_cables():
    cables = tuple(straight(n, h) for n, h in zip("ABCD", (0, 2, 5, 8), strict=True))
    with pytest.raises(ConflictingPullsError, match="at most 3 cables can be pulled together"):
        solve_cables(ROBOT, cables, dict.fromkeys("ABCD", 1.0))


def test_three_straight_cables_cannot_all_be_pulled():
    # in a segment with straight cables only two constraints are independent (a bend has two
    # parameters); cables 120 degrees apart cannot all be shortened: a bend lengthens one
    with pytest.raises(ConflictingPullsError, match="no shape satisfies the pulls of A, B, C together"):
        solve_cables(ROBOT, (straight("A", 0), straight("B", 4), straight("C", 8)), {"A": 3.0, "B": 1.0, "C": 0.5})


def test_batched_and_one_by_one_agree():
    cables = (straight("A", 0), Cable("B", 2, ROBOT.routing(30)))
    sets = [{"A": 4.0, "B": b} for b in (0.0, 1.5, 3.0, 6.0)]
    batch = solve_cables_many(ROBOT, cables, sets)
    for pulls, shape in zip(sets, batch, strict=True):
        single = solve_cables(ROBOT, cables, pulls)
        assert np.abs(shape.points - single.points).max() < 1e-10


def test_one_cable_through_the_general_path_is_the_model():
    mixed = ROBOT.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])
    general = solve_cables(ROBOT, (Cable("cable", 0, mixed),), {"cable": 15.0})
    assert np.abs(general.points[-1] - [43.7484, 103.1470, 113.1978]).max() < 1.5e-4  # MODEL.md


TWO = """robot: {L0: 180, n: 9, a: 8, holes: 12}
cables:
  - name: A
    start_hole: 0
    phi: 0
  - name: B
    start_hole: 3
    phi: 0
"""


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_command_line_with_two_cables(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "two.yaml").write_text(TWO)
    r = run("solve", "two.yaml", "-d", "A=8", "-d", "B=3", "--json", "-o", "two.csv")
    assert r.exit_code == 0, r.stderr
    header = (tmp_path / "two.csv").read_text().splitlines()[0].split(",")
    assert header == ["disk", "x_mm", "y_mm", "z_mm", "A_x_mm", "A_y_mm", "A_z_mm", "B_x_mm", "B_y_mm", "B_z_mm",
                      "normal_x", "normal_y", "normal_z"]
    doc = json.loads(r.stdout)
    assert doc["pulls_mm"] == {"A": 8.0, "B": 3.0} and doc["max_cable_residual_mm"] < 1e-9
    r = run("solve", "two.yaml", "-d", "A=8")
    assert r.exit_code == 0 and "free cable B" in r.stderr and (tmp_path / "outputs" / "two_dA8.csv").exists()
    for args, code, message in [(["-d", "8"], 2, "give -d NAME=MM"), (["-d", "Q=1"], 2, "no cable named 'Q'"),
                                (["-d", "A=1", "-d", "A=2"], 2, "given twice"), (["-d", "A=-1"], 2, "negative")]:
        r = run("solve", "two.yaml", *args, "-o", "bad.csv")
        assert r.exit_code == code and message in r.stderr and not (tmp_path / "bad.csv").exists()
    (tmp_path / "opposite.yaml").write_text(TWO.replace("start_hole: 3", "start_hole: 6"))
    r = run("solve", "opposite.yaml", "-d", "A=5", "-d", "B=5", "-o", "bad.csv")
    assert r.exit_code == 3 and "cables 'A' and 'B' conflict" in r.stderr and not (tmp_path / "bad.csv").exists()
    r = run("sweep", "two.yaml", "--cable", "B", "-d", "A=4", "--start", 0, "--stop", 4, "--step", 1, "-o", "sw")
    assert r.exit_code == 0, r.stderr
    tip = np.loadtxt(tmp_path / "sw" / "tip.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(tip[:, 0], [0, 1, 2, 3, 4])
    at_2 = solve_cables(ROBOT, (straight("A", 0), straight("B", 3)), {"A": 4.0, "B": 2.0})
    np.testing.assert_allclose(tip[2, 1:4], at_2.tip, atol=1e-9)
    assert "B_x_mm" in (tmp_path / "sw" / "profiles.csv").read_text().splitlines()[0]
    r = run("sweep", "two.yaml", "--start", 0, "--stop", 4, "--step", 1)
    assert r.exit_code == 2 and "--cable" in r.stderr
    # opposite cables: with A held at its length, C can only stay at 0
    r = run("sweep", "opposite.yaml", "--cable", "B", "-d", "A=0", "--start", 0, "--stop", 2, "--step", 1, "-o", "so")
    assert r.exit_code == 3 and "stopped at B = 0 mm" in r.stderr
    assert np.loadtxt(tmp_path / "so" / "tip.csv", delimiter=",", skiprows=1, ndmin=2)[:, 0].tolist() == [0.0]
    r = run("plot", "two.yaml", "-d", "A=5", "-d", "B=2", "-o", "two.png")
    assert r.exit_code == 0 and (tmp_path / "two.png").read_bytes()[:4] == b"\x89PNG"
    r = run("info", "two.yaml")
    assert "cable A: starts in hole 0" in r.stdout and "cable B: starts in hole 3" in r.stdout
