"""Inverse problems: reach (global, with its bound), derivatives, design's options and commands."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import Cable, InputError, Robot, max_pull, solve, solve_pulls
from cablebot.cli import app
from cablebot.files.routing_file import load_routing_file
from cablebot.inverse.certify import bounds, minimise
from cablebot.inverse.design import design
from cablebot.inverse.halves import allowed_angles
from cablebot.inverse.reach import Target, reach, tip_jacobian
from cablebot.inverse.reach_cables import reach_cables
from cablebot.inverse.sensitivity import cables_tip_jacobian
from cablebot.kinematic.cables import solve_cables

PAPER = Robot(180, 9, 8, 12)
SMALL = Robot(80, 4, 8, 8)
MIXED = [30, 30, 30, 30, 0, -30, -30, -30, -30]


def _dense_best(robot, routing, target, count=50_001):
    """Brute force: the target's tip error at a dense grid of pulls, then two zooms on the best."""
    limit = max_pull(robot, routing)
    pulls = np.linspace(0.0, limit, count)
    errors = np.linalg.norm(solve_pulls(robot, routing, pulls).tip - target, axis=1)
    best, grid, e = float(errors.min()), pulls, errors
    for _ in range(2):
        i = int(np.argmin(e))
        grid = np.linspace(grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)], 2001)
        e = np.linalg.norm(solve_pulls(robot, routing, grid).tip - target, axis=1)
        best = min(best, float(e.min()))
    return best, errors


@pytest.mark.parametrize("phi,pull", [(MIXED, 12.345), ([60] * 9, 7.5), (0, 3.0)])
def test_reach_finds_the_pull_of_a_known_profile(phi, pull):
    routing = PAPER.routing(phi)
    found = reach(PAPER, routing, solve(PAPER, routing, pull).tip)
    assert found.pull_mm == pytest.approx(pull, abs=1e-5)
    assert found.error_mm < 1e-6 and found.certified


def test_reach_of_an_unreachable_point_is_the_closest():
    found = reach(PAPER, PAPER.routing(0), np.array([0.0, 0.0, 500.0]))
    assert found.pull_mm == pytest.approx(0.0, abs=1e-6) and found.error_mm == pytest.approx(320.0, abs=1e-6)


def test_reach_on_the_spiral_of_the_straight_routing():
    """At large pulls the straight routing's tip path curls back near itself: a target between two
    far-apart stretches of the path has two basins of nearly the same depth; reach must take the
    deeper, as a dense scan says."""
    routing = PAPER.routing(0)
    limit = max_pull(PAPER, routing)
    pulls = np.linspace(0.0, limit, 4001)
    tips = solve_pulls(PAPER, routing, pulls).tip
    i, j = np.triu_indices(len(pulls), k=800)  # pulls at least a fifth of the range apart
    gaps = np.linalg.norm(tips[i] - tips[j], axis=1)
    k = int(np.argmin(gaps))
    assert gaps[k] < 20.0  # the path does come back near itself
    a, b = tips[i[k]], tips[j[k]]
    for offset in (0.3, -0.2):
        target = 0.5 * (a + b) + offset * (b - a) / np.linalg.norm(b - a) + np.array([0.0, 1.5, 0.0])
        best, errors = _dense_best(PAPER, routing, target)
        near_a = errors[: len(errors) // 2].min() if i[k] < len(pulls) // 2 else errors.min()
        assert near_a < best + 0.5 * gaps[k]  # two basins close in depth: the trap the old grid fell into
        found = reach(PAPER, routing, target)
        assert found.certified
        assert abs(found.error_mm - best) <= 1e-6
        assert found.lower_bound_mm <= best + 1e-9
        assert np.linalg.norm(solve(PAPER, routing, found.pull_mm).tip - target) == pytest.approx(
            found.error_mm, abs=1e-9
        )


def test_certify_bounds_hold_on_a_helix():
    """The interval bounds never exceed the true minimum on a curve known in closed form."""
    rng = np.random.default_rng(3)

    def f(r):
        return np.stack([30 * np.cos(7 * r), 30 * np.sin(7 * r), 50 * r], axis=-1)

    def df(r):
        return np.stack([-210 * np.sin(7 * r), 210 * np.cos(7 * r), 50 + 0 * r], axis=-1)

    for _ in range(50):
        a = rng.uniform(0, 1)
        b = a + rng.uniform(1e-4, 0.05)
        target = f(np.array([rng.uniform(a, b)]))[0] + rng.normal(0, 5, 3)
        lower, _, _ = bounds(
            np.array([a]),
            np.array([b]),
            f(np.array([a])),
            f(np.array([b])),
            df(np.array([a])),
            df(np.array([b])),
            target,
        )
        s = np.linspace(a, b, 20001)
        assert lower[0] <= np.linalg.norm(f(s) - target, axis=1).min() + 1e-12
    # and the search finds the deeper of two basins of a helix passing a point twice
    target = np.array([30.0, 0.0, 50 * np.pi / 7 * 1.0])

    def evaluate(ids, r):
        return f(r), df(r)

    found = minimise(evaluate, np.array([0]), [np.linspace(0, 1, 5)], target)
    s = np.linspace(0, 1, 2_000_001)
    assert abs(found.error - np.linalg.norm(f(s) - target, axis=1).min()) < 1e-6 and found.certified


def test_tip_jacobian_is_the_finite_difference_one_cable():
    routing = PAPER.routing(MIXED)
    for pull in (0.5, 10.0, 25.0):
        h = 1e-5
        fd = (solve(PAPER, routing, pull + h).tip - solve(PAPER, routing, pull - h).tip) / (2 * h)
        assert np.abs(tip_jacobian(PAPER, routing, pull) - fd).max() < 1e-7


def test_tip_jacobian_is_the_finite_difference_several_cables():
    cables = (
        Cable("A", 0, PAPER.routing(0)),
        Cable("B", 3, PAPER.routing(MIXED)),
        Cable("C", 8, PAPER.routing(0)),
        Cable("D", 10, PAPER.routing([30, 0, 0, 0, 0, 0, 0, 0, 0]), end_disk=5),
    )
    for pulls in ({"A": 5.0}, {"A": 5.0, "B": 3.0}, {"B": 4.0, "C": 2.0}, {"A": 3.0, "D": 2.0}):
        jac = cables_tip_jacobian(PAPER, cables, solve_cables(PAPER, cables, pulls))
        assert set(jac) == set(pulls)
        for name in pulls:
            h = 1e-5
            up, down = dict(pulls), dict(pulls)
            up[name] += h
            down[name] -= h
            fd = (solve_cables(PAPER, cables, up).tip - solve_cables(PAPER, cables, down).tip) / (2 * h)
            assert np.abs(jac[name] - fd).max() < 1e-7, (pulls, name)


def test_solve_jacobian_in_the_json(tmp_path):
    (tmp_path / "one.yaml").write_text("robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: 30\n")
    (tmp_path / "two.yaml").write_text(
        "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\ncables:\n"
        "  - name: A\n    start_hole: 0\n    phi: 0\n"
        "  - name: B\n    start_hole: 3\n    phi: 0\n"
    )
    r = CliRunner().invoke(
        app, ["solve", str(tmp_path / "one.yaml"), "-d", "7", "--jacobian", "--json", "-o", str(tmp_path / "p.csv")]
    )
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    fd = (solve(PAPER, PAPER.routing(30), 7 + 1e-5).tip - solve(PAPER, PAPER.routing(30), 7 - 1e-5).tip) / 2e-5
    assert np.abs(np.array(doc["tip_jacobian_mm_per_mm"]["cable"]) - fd).max() < 1e-7
    r = CliRunner().invoke(
        app,
        [
            "solve",
            str(tmp_path / "two.yaml"),
            "-d",
            "A=4",
            "-d",
            "B=2",
            "--jacobian",
            "--json",
            "-o",
            str(tmp_path / "q.csv"),
        ],
    )
    assert r.exit_code == 0, r.stderr
    assert set(json.loads(r.stdout)["tip_jacobian_mm_per_mm"]) == {"A", "B"}


@pytest.mark.slow
def test_reach_with_several_cables_recovers_the_pulls():
    cables = (
        Cable("A", 0, SMALL.routing(0)),
        Cable("B", 2, SMALL.routing([45, 0, 0, 0])),
        Cable("C", 4, SMALL.routing(0)),
    )
    target = solve_cables(SMALL, cables, {"A": 3.0, "B": 2.0}).tip
    found = reach_cables(SMALL, cables, ["A", "B"], target)
    assert found.distance_mm < 1e-6
    assert found.pulls_mm == pytest.approx({"A": 3.0, "B": 2.0}, abs=1e-5)
    with pytest.raises(InputError, match="no cable named 'Z'"):
        reach_cables(SMALL, cables, ["Z"], target)


@pytest.mark.slow
def test_reach_command_on_several_cables_needs_the_names(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(
        "robot:\n  L0: 80\n  n: 4\n  a: 8\n  holes: 8\ncables:\n  - name: A\n    start_hole: 0\n"
        "    phi: 0\n  - name: B\n    start_hole: 2\n    phi: 0\n"
    )
    r = CliRunner().invoke(app, ["reach", str(path), "--tip", "10", "5", "70", "-o", str(tmp_path / "x.csv")])
    assert r.exit_code == 2 and "name the cables to pull with --cables" in r.stderr
    assert not (tmp_path / "x.csv").exists()
    r = CliRunner().invoke(
        app, ["reach", str(path), "--tip", "10", "5", "70", "--cables", "B", "--json", "-o", str(tmp_path / "x.csv")]
    )
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert set(doc["pulls_mm"]) == {"B"} and doc["certified"] is False
    assert (tmp_path / "x.csv").read_text().startswith("disk,x_mm,")


def test_allowed_angles():
    assert list(allowed_angles(PAPER)) == [-150, -120, -90, -60, -30, 0, 30, 60, 90, 120, 150]
    assert list(allowed_angles(PAPER, 60)) == [-60, -30, 0, 30, 60]
    assert list(allowed_angles(PAPER, phis_deg=[30, 0, -30, 30])) == [-30, 0, 30]
    with pytest.raises(InputError, match="25 is not on a hole"):
        allowed_angles(PAPER, phis_deg=[0, 25])
    with pytest.raises(InputError, match="within"):
        allowed_angles(PAPER, phis_deg=[180])


@pytest.mark.slow
def test_design_pose_target():
    routing = SMALL.routing([45, 90, -45, 0])
    shape = solve(SMALL, routing, 9.0)
    target = Target(tip_mm=shape.tip, normal=shape.normals[-1] * 3.0, weight_mm=20.0)
    result = design(SMALL, target=target, top=2)
    first = result.candidates[0]
    assert result.certified and first.error_mm < 1e-6
    again = solve(SMALL, first.routing, first.pull_mm)
    assert np.linalg.norm(again.normals[-1] - shape.normals[-1]) < 1e-6
    # with the normal asked for, the best tip alone can lose to a pose that matches both
    tilted = Target(tip_mm=shape.tip, normal=np.array([0.0, 0.0, 1.0]), weight_mm=50.0)
    pose = reach(SMALL, routing, target=tilted)
    tip_only = reach(SMALL, routing, shape.tip)
    assert pose.certified and pose.error_mm >= tip_only.error_mm
    pulls = np.linspace(0, max_pull(SMALL, routing), 100_001)
    sweep = solve_pulls(SMALL, routing, pulls)
    brute = np.min(tilted.error(sweep.points, sweep.frames))
    assert pose.error_mm <= brute + 1e-6 and pose.error_mm >= brute - 1e-3


@pytest.mark.slow
def test_design_physical_rejects_impossible_shapes():
    from cablebot.kinematic.forward import largest_physical_pull
    from cablebot.kinematic.physical import physical_flags

    target = np.array([40.0, 0.0, 10.0])  # near the base plane: impossible shapes come closest
    free = design(SMALL, target, top=2)
    kept = design(SMALL, target, top=2, physical=True)
    for c in kept.candidates:
        assert c.pull_mm <= largest_physical_pull(SMALL, c.routing) + 1e-9
        assert physical_flags(SMALL, c.profile.points[None], c.profile.frames[None])[0]
    best_free = free.candidates[0].profile
    assert not physical_flags(SMALL, best_free.points[None], best_free.frames[None])[0]
    assert kept.candidates[0].error_mm > free.candidates[0].error_mm


@pytest.mark.slow  # about 3 s here
def test_design_asked_for_more_ranks_than_routings_does_the_work_of_all_of_them():
    """With more ranks than routings there is no K-th best to prune against: the list is every
    routing, searched no more than when asked for exactly that many (not every interval one by
    one: on one routing of n = 3, 190 searches and eight times the time)."""
    robot, target = Robot(40, 2, 8, 8), np.array([10.0, 5.0, 30.0])
    alone = design(robot, target, top=1, phis_deg=[45], ratios=4)
    more = design(robot, target, top=3, phis_deg=[45], ratios=4)
    assert len(more.candidates) == 1 and more.certified and more.certified_ranks == 1
    assert more.candidates[0].error_mm == pytest.approx(alone.candidates[0].error_mm, abs=1e-9)
    assert (more.survivors, more.work) == (alone.survivors, alone.work)


@pytest.mark.slow
def test_design_asked_for_more_ranks_than_its_nine_routings_lists_them_as_for_nine():
    robot, target = Robot(40, 2, 8, 8), np.array([10.0, 5.0, 30.0])
    nine = design(robot, target, top=9, phis_deg=[0, 45, 90], ratios=8)
    many = design(robot, target, top=20, phis_deg=[0, 45, 90], ratios=8)
    assert [c.routing.phi_deg for c in many.candidates] == [c.routing.phi_deg for c in nine.candidates]
    assert many.certified_ranks == len(many.candidates) == 9
    assert (many.survivors, many.work) == (nine.survivors, nine.work)


def test_design_refuses_a_search_too_big_before_allocating(tmp_path):
    (tmp_path / "big.yaml").write_text("robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 36\n")
    r = CliRunner().invoke(
        app, ["design", str(tmp_path / "big.yaml"), "--tip", "10", "10", "150", "-o", str(tmp_path / "d")]
    )
    assert r.exit_code == 2
    assert "GiB" in r.stderr and "the limit is 2 GiB" in r.stderr and "--phi" in r.stderr
    assert not (tmp_path / "d").exists()


def test_design_progress_tracks_the_work():
    calls = []
    target = solve(SMALL, SMALL.routing([45, 90, -45, 0]), 9.0).tip + np.array([0.5, 0.0, 0.0])
    design(SMALL, target, top=1, progress=lambda done, total: calls.append((done, total)))
    done = [d / t for d, t in calls]
    assert len(calls) > 10 and done[-1] == 1.0
    assert sum(0.05 < f < 0.95 for f in done) > 5  # not 0 % then 100 %
    assert all(d <= t for d, t in calls)


@pytest.mark.slow
def test_design_mechanics_reranks_with_both_distances(tmp_path):
    (tmp_path / "robot.yaml").write_text("robot:\n  L0: 80\n  n: 4\n  a: 8\n  holes: 8\n")
    target = solve(SMALL, SMALL.routing([45, 45, 45, 45]), 8.0).tip
    r = CliRunner().invoke(
        app,
        [
            "design",
            str(tmp_path / "robot.yaml"),
            "--tip",
            *map(str, target),
            "--top",
            "2",
            "--model",
            "mechanics",
            "--candidates",
            "3",
            "--json",
            "-o",
            str(tmp_path / "d"),
        ],
    )
    assert r.exit_code == 0, r.stderr
    from cablebot.rod.mechanics import solve_rod

    doc = json.loads(r.stdout)
    for e in doc["designs"]:
        assert {"kinematic_pull_mm", "kinematic_error_mm", "rod_pull_mm", "rod_error_mm"} <= set(e)
        rod = solve_rod(SMALL, SMALL.routing(e["phi"]), e["rod_pull_mm"])
        assert np.linalg.norm(rod.tip - target) == pytest.approx(e["rod_error_mm"], abs=1e-6)
        at_kinematic = solve_rod(SMALL, SMALL.routing(e["phi"]), e["kinematic_pull_mm"])
        assert e["rod_error_mm"] <= np.linalg.norm(at_kinematic.tip - target) + 1e-9  # re-optimised, not worse
    assert doc["designs"][0]["rod_error_mm"] <= doc["designs"][1]["rod_error_mm"]


def test_design_and_reach_commands(tmp_path):
    (tmp_path / "robot.yaml").write_text("robot:\n  L0: 80\n  n: 4\n  a: 8\n  holes: 8\n")
    target = solve(SMALL, SMALL.routing([45, 90, -45, 0]), 6.0)
    r = CliRunner().invoke(
        app,
        [
            "design",
            str(tmp_path / "robot.yaml"),
            "--tip",
            *map(str, target.tip),
            "--top",
            "2",
            "--phi",
            "-45,0,45,90",
            "--json",
            "-o",
            str(tmp_path / "des"),
        ],
    )
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    found = doc["designs"]
    assert len(found) == 2 and {"phi", "pull_mm", "tip_error_mm", "file"} <= set(found[0])
    assert doc["search"]["certified"] is True and doc["search"]["allowed_phi_deg"] == [-45, 0, 45, 90]
    assert "certified: the first design meets the target to 1e-06 mm (no error is below 0)" in r.stderr
    spec = load_routing_file(found[0]["file"])  # what `cablebot solve` reads
    assert list(spec.routing.phi_deg) == found[0]["phi"]
    r2 = CliRunner().invoke(
        app, ["solve", found[0]["file"], "-d", str(found[0]["pull_mm"]), "--json", "-o", str(tmp_path / "p.csv")]
    )
    tip = json.loads(r2.stdout)["tip_mm"]
    assert np.linalg.norm(np.array(tip) - target.tip) == pytest.approx(found[0]["tip_error_mm"], abs=1e-6)
    r = CliRunner().invoke(app, ["design", str(tmp_path / "robot.yaml"), "--tip", "1", "2", "70", "--phi", "0,20"])
    assert r.exit_code == 2 and "option --phi: 20 is not on a hole" in r.stderr
    (tmp_path / "r.yaml").write_text(
        "robot:\n  L0: 80\n  n: 4\n  a: 8\n  holes: 8\nrouting:\n  phi: [45, 90, -45, 0]\n"
    )
    r = CliRunner().invoke(
        app,
        [
            "reach",
            str(tmp_path / "r.yaml"),
            "--tip",
            *map(str, target.tip),
            "--json",
            "-o",
            str(tmp_path / "reach.csv"),
        ],
    )
    doc = json.loads(r.stdout)
    assert doc["pull_mm"] == pytest.approx(6.0, abs=1e-5) and doc["distance_mm"] < 1e-6 and doc["certified"]
    assert doc["speed_bound_mm_per_mm"] > 0 and doc["lower_bound_mm"] <= doc["distance_mm"]
    assert (tmp_path / "reach.csv").read_text().startswith("disk,x_mm,")


def test_an_absurd_design_size_is_said_in_three_digits(tmp_path):
    """n = 200 with 4 holes: 3^100 halves; the estimate reads 7.31e+42 GiB, not 43 digits."""
    (tmp_path / "r.yaml").write_text("robot:\n  L0: 2000\n  n: 200\n  a: 8\n  holes: 4\n")
    r = CliRunner().invoke(app, ["design", str(tmp_path / "r.yaml"), "--tip", "10", "0", "1900"])
    assert r.exit_code == 2 and "need about 7.31e+42 GiB" in r.stderr, r.stderr


def test_a_search_that_cannot_settle_a_fold_says_so_not_that_work_ran_out(tmp_path):
    """The best pull of this robot lies at a routing's largest pull, where the branch folds and
    the tip moves without bound: the 1-D search's finest step leaves it unsettled (a gap of
    0.037 mm). It said the work budget ran out; more work changes nothing."""
    robot = Robot(44.5, 4, 9.66, 5)
    tip = np.array([-34.22559171727636, -8.560031282383864, -45.44751690420273])
    short, long = design(robot, tip, top=1), design(robot, tip, top=1, max_passes=3000)
    first = short.candidates[0]
    assert first.pull_mm == pytest.approx(max_pull(robot, first.routing), abs=1e-9)
    assert not short.certified and short.stopped_by == "resolution"
    assert (long.work, long.gap_mm, long.stopped_by) == (short.work, short.gap_mm, "resolution")
    assert short.lower_bound_mm <= first.error_mm <= short.lower_bound_mm + short.gap_mm + 1e-12
    path = tmp_path / "r.yaml"
    path.write_text("robot:\n  L0: 44.5\n  n: 4\n  a: 9.66\n  holes: 5\n")
    args = ["design", str(path), "--tip", *map(str, tip), "--top", "1", "-o", str(tmp_path / "d")]
    r = CliRunner().invoke(app, [*args, "--json"])
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["search"]["stopped_by"] == "resolution"
    assert "could not be settled at the finest step" in r.stderr and "work budget" not in r.stderr
