"""Several cables: the two-cable closed form, free cables, conflicts, files and the command line."""

import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import Robot, solve
from cablebot.cli import app
from cablebot.kinematic.cables import Cable, ConflictingPullsError, solve_cables, solve_cables_many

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
    assert np.abs(general.points[-1] - [43.7484, 103.1470, 113.1978]).max() < 1.5e-4  # docs/model.md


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
    assert header == [
        "disk",
        "x_mm",
        "y_mm",
        "z_mm",
        "A_x_mm",
        "A_y_mm",
        "A_z_mm",
        "B_x_mm",
        "B_y_mm",
        "B_z_mm",
        "normal_x",
        "normal_y",
        "normal_z",
        "physical",
    ]
    doc = json.loads(r.stdout)
    assert doc["pulls_mm"] == {"A": 8.0, "B": 3.0} and doc["max_cable_residual_mm"] < 1e-9
    r = run("solve", "two.yaml", "-d", "A=8")
    assert r.exit_code == 0 and "free cable B" in r.stderr and (tmp_path / "outputs" / "two_dA8.csv").exists()
    for args, code, message in [
        (["-d", "8"], 2, "give -d NAME=MM"),
        (["-d", "Q=1"], 2, "no cable named 'Q'"),
        (["-d", "A=1", "-d", "A=2"], 2, "given twice"),
        (["-d", "A=-1"], 2, "negative"),
    ]:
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
    r = run("plot", "two.yaml", "-d", "A=5", "-d", "B=2", "-o", "two.png", "--panels", "xz")  # (the 3D view: its time)
    assert r.exit_code == 0 and (tmp_path / "two.png").read_bytes()[:4] == b"\x89PNG"
    r = run("info", "two.yaml")
    assert "cable A: starts in hole 0" in r.stdout and "cable B: starts in hole 3" in r.stdout


def rot(axis, angle):
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def arc(start, frame, d, towards, count, l0=20.0):
    """docs/model.md's arc for straight cables: ``count`` segments from ``start`` in ``frame``, each
    disk turned by d towards the direction ``towards`` (rad, in the frame's x-y plane)."""
    points = [start]
    for k in range(count):
        s, c = math.sin((k + 0.5) * d), math.cos((k + 0.5) * d)
        points.append(points[-1] + l0 * frame @ np.array([s * math.cos(towards), s * math.sin(towards), c]))
    return np.array(points[1:]), frame @ rot([-math.sin(towards), math.cos(towards), 0], count * d)


@pytest.mark.parametrize("pulls", [{"A": 0.0, "B": 0.0, "C": 0.0}, {"A": 0.0, "B": 0.0}])
def test_cables_held_at_zero_keep_the_robot_straight(pulls):
    # three straight cables 120 degrees apart held at 0: the unpulled robot satisfies them, though
    # their constraints are dependent to first order (a twist changes no length to first order)
    cables = (straight("A", 0), straight("B", 4), straight("C", 8))
    profile = solve_cables(ROBOT, cables, pulls)
    assert np.abs(profile.points - np.c_[np.zeros((10, 2)), 20 * np.arange(10)]).max() < 1e-12
    assert profile.max_residual_mm < 1e-12


@pytest.mark.parametrize("pull", [4.0, 25.0])
def test_cables_on_the_neutral_axis_held_at_zero_are_consistent(pull):
    # cables at 0 and 180 degrees held at 0 and the one at 90 pulled: the arc towards 90 degrees
    # keeps the two on its neutral axis at their length, so it satisfies all three (the two give
    # dependent constraints there, mirror images of each other)
    cables = (straight("A", 0), straight("B", 3), straight("C", 6))
    profile = solve_cables(ROBOT, cables, {"A": 0.0, "B": pull, "C": 0.0})
    points, _ = arc(np.zeros(3), np.eye(3), 2 * math.asin(pull / (2 * 9 * 8)), math.pi / 2, 9)
    assert np.abs(profile.points[1:] - points).max() < 1e-9
    assert profile.max_residual_mm < 1e-9


def test_a_section_one_cable_pulled_alone_leaves_the_segments_above_its_end_straight():
    cables = (Cable("A", 0, ROBOT.routing(0), end_disk=5), straight("B", 3))
    pull = 12.0
    profile = solve_cables(ROBOT, cables, {"A": pull})
    # it shortens segments 0..4 by pull / 5 each: the arc of docs/model.md there, then straight
    d = 2 * math.asin(pull / 5 / (2 * 8))
    section1, frame5 = arc(np.zeros(3), np.eye(3), d, 0.0, 5)
    assert np.abs(profile.points[1:6] - section1).max() < 1e-9
    for k in range(5, 10):
        assert np.abs(profile.frames[k] - frame5).max() < 1e-9
        assert np.abs(profile.points[k] - (profile.points[5] + (k - 5) * 20 * frame5[:, 2])).max() < 1e-9
    lengths = np.linalg.norm(np.diff(profile.holes["A"][:6], axis=0), axis=1)
    assert np.abs(lengths - 20 * (1 - pull / 100)).max() < 1e-9
    assert profile.residuals["A"].shape == (5,)
    # the free cable B, on the neutral axis of that bend, keeps its length: no slack
    assert profile.slack_mm["B"] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("pa,pb", [(10.0, 6.0), (3.0, 20.0)])
def test_two_straight_cables_ending_at_different_disks_give_two_arcs(pa, pb):
    # A (hole 0) ends at disk 5, B (hole 3, 90 degrees) at the tip. Segments 0..4: both cables,
    # shortened by pa/5 and pb/9 each: one arc towards atan2(pb/9, pa/5). Segments 5..8: B alone,
    # an arc towards B's hole in disk 5's frame.
    cables = (Cable("A", 0, ROBOT.routing(0), end_disk=5), straight("B", 3))
    profile = solve_cables(ROBOT, cables, {"A": pa, "B": pb})
    sa, sb = pa / 5, pb / 9
    d1 = 2 * math.asin(math.hypot(sa, sb) / 16)
    section1, frame5 = arc(np.zeros(3), np.eye(3), d1, math.atan2(sb, sa), 5)
    section2, _ = arc(section1[-1], frame5, 2 * math.asin(sb / 16), math.pi / 2, 4)
    assert np.abs(profile.points[1:] - np.concatenate([section1, section2])).max() < 1e-9
    assert profile.max_residual_mm < 1e-9


@pytest.mark.slow
def test_a_lone_cable_that_ends_part_way_is_solved_with_its_end_disk(tmp_path):
    """A file with one cable fixed to disk 5 of 9: every command solves it with the end disk
    (docs/model.md's arc over disks 0..5, straight above), never as the paper's one cable to the tip."""
    import json

    from click.testing import CliRunner

    from cablebot.cli import app

    n, a, l0, k_end, pull = 9, 8.0, 20.0, 5, 3.0
    (tmp_path / "e.yaml").write_text(
        f"robot: {{L0: {n * l0:g}, n: {n}, a: {a:g}, holes: 12}}\n"
        f"cables:\n  - {{name: A, start_hole: 0, phi: 0, end_disk: {k_end}}}\n"
    )
    turn = 2 * np.arcsin(pull / (2 * k_end * a))
    angles = [(k + 0.5) * turn if k < k_end else k_end * turn for k in range(n)]
    expected = np.cumsum([[0, 0, 0]] + [[l0 * np.sin(t), 0, l0 * np.cos(t)] for t in angles], axis=0)

    def run(*args):
        return CliRunner().invoke(app, [str(v) for v in args])

    r = run("solve", tmp_path / "e.yaml", "-d", pull, "--json", "-o", tmp_path / "p.csv")
    assert r.exit_code == 0, r.output
    np.testing.assert_allclose(json.loads(r.stdout)["points_mm"], expected, atol=1e-9)
    r = run("sweep", tmp_path / "e.yaml", "--start", 0, "--stop", pull, "--num", 2, "-o", tmp_path / "sw")
    assert r.exit_code == 0, r.output
    tip_row = (tmp_path / "sw" / "tip.csv").read_text().splitlines()[-1].split(",")
    np.testing.assert_allclose([float(v) for v in tip_row[1:4]], expected[-1], atol=1e-9)
    r = run("reach", tmp_path / "e.yaml", "--tip", *expected[-1], "--json", "-o", tmp_path / "r.csv")
    assert r.exit_code == 0, r.output
    assert json.loads(r.stdout)["distance_mm"] < 1e-6
    assert run("plot", tmp_path / "e.yaml", "-d", pull, "-o", tmp_path / "e.png").exit_code == 0
