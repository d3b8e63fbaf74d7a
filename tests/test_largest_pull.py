"""The largest reachable pull is one value for a robot and routing (hostile F7), and `info`
shows what the routing file says (hostile F14)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import Robot, UnreachablePullError, max_pull, solve, solve_pulls
from cablebot.cli import app
from cablebot.kinematic.branch import natural_branches
from cablebot.kinematic.cables import Cable, ConflictingPullsError, solve_cables
from tests.marks import first_fast

MIXED = "robot: {L0: 180, n: 9, a: 8, holes: 12}\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
PAPER = Robot(180, 9, 8, 12)


def _random_robot(seed):
    rng = np.random.default_rng(seed)
    holes = int(rng.integers(3, 17))
    n = int(rng.integers(2, 12))
    robot = Robot(L0=float(rng.uniform(5, 40)) * n, n=n, a=float(rng.uniform(1, 12)), holes=holes)
    k = (holes - 1) // 2
    return robot, robot.routing([float(rng.integers(-k, k + 1)) * 360 / holes for _ in range(n)])


# a > l0 / 2: every cable pulled to zero length, the largest pull is La; the float just below
# it (ratio 1e-16) failed on this robot, found by a random search
WIDE = Robot(357.52726369279634, 10, 53.33267357411104, 11)
CASES = [
    (PAPER, PAPER.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])),
    _random_robot(3),
    _random_robot(11),
    (WIDE, WIDE.routing([k * 360 / 11 for k in (3, -1, 4, 2, -4, -2, -1, 3, 0, -2)])),
]


def fresh(fun, *args):
    """``fun`` as a new process would run it: nothing traced before."""
    natural_branches.cache_clear()
    return fun(*args)


def assert_solved(robot, routing, pull):
    """The model's cable lengths hold to 1e-9 mm (docs/model.md: la_k (1 - pull / La))."""
    profile = fresh(solve, robot, routing, pull)
    la = np.hypot(robot.l0, 2 * robot.a * np.sin(routing.phi_rad / 2))
    lengths = np.linalg.norm(np.diff(profile.holes, axis=0), axis=1)
    assert np.abs(lengths - la * (1 - pull / la.sum())).max() <= 1e-9


@pytest.mark.parametrize("robot,routing", first_fast(CASES))
def test_one_largest_pull_whatever_was_solved_before(robot, routing):
    limit = fresh(max_pull, robot, routing)
    for first in (0.0, 0.3, 0.999, 0.9999999):  # F7: it moved with the pull solved first
        natural_branches.cache_clear()
        solve(robot, routing, first * limit)
        assert max_pull(robot, routing) == limit
        assert solve(robot, routing, first * limit).max_pull_mm == limit  # solve --json's max_pull_mm
    for pull in (limit, limit * (1 - 1e-9), np.nextafter(limit, 0), limit * (1 - 1e-6)):
        assert_solved(robot, routing, pull)
    for above in (np.nextafter(limit, np.inf), limit + 1e-9, limit * (1 + 1e-9)):
        with pytest.raises(UnreachablePullError) as caught:
            fresh(solve, robot, routing, above)
        assert caught.value.max_pull_mm == limit
    # a sweep to the limit solves every pull on the way, in one batch, from nothing traced
    sweep = fresh(solve_pulls, robot, routing, np.linspace(limit * (1 - 1e-5), limit, 201))
    assert np.abs(sweep.residuals).max() <= 1e-9


def run(*args):
    natural_branches.cache_clear()  # each command as its own process
    return CliRunner().invoke(app, [str(a) for a in args])


def test_every_command_gives_the_same_largest_pull(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "m.yaml").write_text(MIXED)
    info = run("info", "m.yaml", "--json")
    limit = json.loads(info.stdout)["max_pull_mm"]
    assert f"largest reachable pull: {limit!r} mm" in run("info", "m.yaml").stdout
    for pull in (0, 5, 142, 142.2922, limit):
        r = run("solve", "m.yaml", "-d", repr(pull), "--json", "-o", "p.csv")
        assert r.exit_code == 0, r.stderr
        assert json.loads(r.stdout)["max_pull_mm"] == limit
    r = run("solve", "m.yaml", "-d", repr(limit + 1e-9))
    assert r.exit_code == 3 and f"the largest reachable pull for this robot and routing is {limit!r} mm" in r.stderr
    assert f"a pull of {limit + 1e-9!r} mm cannot be reached" in r.stderr  # the pull asked, not rounded to it
    r = run("sweep", "m.yaml", "--start", repr(limit - 1e-4), "--stop", repr(limit), "--num", 4, "-o", "s")
    assert r.exit_code == 0, r.stderr
    assert len(np.loadtxt(tmp_path / "s" / "tip.csv", delimiter=",", skiprows=1)) == 4
    r = run("sweep", "m.yaml", "--start", repr(limit - 1e-4), "--stop", repr(limit + 1e-7), "--num", 3, "-o", "t")
    assert r.exit_code == 3 and f"{limit!r} mm" in r.stderr
    assert len(np.loadtxt(tmp_path / "t" / "tip.csv", delimiter=",", skiprows=1)) == 2


TWO_SECTION = """robot: {L0: 200, n: 10, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4, nu: 0.3}
cables:
  - {name: s1, start_hole: 3, phi: [0, 30, 0, 0, 0, 0, 0, 0, 0, 0], end_disk: 4, friction: 0.2}
  - {name: s2, start_hole: 1, phi: 0}
loads:
  tip_force_N: [0, 0, -0.02]
  disk_forces_N: [{disk: 3, force: [0.1, 0, 0]}]
"""


def test_info_shows_end_disks_the_elastic_constants_and_the_loads(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "t.yaml").write_text(TWO_SECTION)
    doc = json.loads(run("info", "t.yaml", "--json").stdout)
    s1 = doc["cables"]["s1"]
    la30 = np.hypot(20, 2 * 8 * np.sin(np.radians(15)))  # docs/model.md: sqrt(l0^2 + (2 a sin(phi/2))^2)
    assert s1["end_disk"] == 4 and s1["friction"] == 0.2 and s1["phi_deg"] == [0, 30, 0, 0]
    np.testing.assert_allclose(s1["segment_cable_mm"], [20, la30, 20, 20], rtol=0, atol=1e-12)
    assert s1["La_mm"] == pytest.approx(60 + la30, abs=1e-12)
    assert doc["cables"]["s2"]["end_disk"] == 10 and doc["cables"]["s2"]["La_mm"] == pytest.approx(200)
    assert {k: doc["robot"][k] for k in ("E", "backbone_diameter", "nu")} == {
        "E": 54000,
        "backbone_diameter": 1.4,
        "nu": 0.3,
    }
    assert doc["loads"] == {"tip_force_N": [0, 0, -0.02], "disk_forces_N": [{"disk": 3, "force": [0.1, 0, 0]}]}
    text = run("info", "t.yaml").stdout
    for said in (
        "E 54000 MPa",
        "backbone diameter 1.4 mm",
        "nu 0.3",
        "cable s1: starts in hole 3, fixed to disk 4, friction mu 0.2",
        f"La (cable inside the robot): {60 + la30:.6f} mm",
        "load tip_force_N: (0, 0, -0.02)",
        "load disk_forces_N: disk 3: (0.1, 0, 0) N",
    ):
        assert said in text
    assert "      4" not in text.split("cable s2")[0]  # s1's table stops at its end disk


def test_a_lone_cable_fixed_part_way_has_its_largest_pull(tmp_path, monkeypatch):
    # the disks above its end disk do not bend: the largest pull is that of the robot of
    # disks 0..4 (straight routing: just short of 2 n a = 64 mm, where the disks turn over)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "l.yaml").write_text(
        "robot: {L0: 180, n: 9, a: 8, holes: 12}\ncables:\n  - {name: c, start_hole: 0, phi: 0, end_disk: 4}\n"
    )
    limit = json.loads(run("info", "l.yaml", "--json").stdout)["max_pull_mm"]
    assert 64 - 5e-3 < limit <= 64
    cable = (Cable("c", 0, PAPER.routing(0), end_disk=4),)
    holes = solve_cables(PAPER, cable, {"c": limit}).holes["c"][:5]
    assert np.abs(np.linalg.norm(np.diff(holes, axis=0), axis=1) - 20 * (1 - limit / 80)).max() <= 1e-9
    with pytest.raises(ConflictingPullsError):
        solve_cables(PAPER, cable, {"c": limit + 1e-6})
