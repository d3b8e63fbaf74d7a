"""design's bounds on whole families of routings never exceed the true best (brute force).

halves.family_bound bounds every routing on a ratio interval at once and halves.reach_radius_bound
every routing at any pull; a bound above the true smallest error would make a certificate wrong.
The brute force shares only the forward solver with them: every routing of a small robot is
solved (``solve_pulls``) at a dense grid of pulls inside the interval, and the smallest tip error
seen there is at least the true smallest, so a bound above it is wrong.
"""

import itertools

import numpy as np
import pytest
from marks import first_fast
from test_design_brute import brute_force, tips_and_normals

from cablebot import Robot
from cablebot.inverse.design import design, prune
from cablebot.inverse.halves import Halves, allowed_angles, family_bound, reach_radius_bound
from cablebot.inverse.reach import Target
from cablebot.kinematic.segment import undeformed_length


def _sampled_best(robot, phis, target, lo, hi, count=241):
    """The smallest tip error over every routing of the angles at ``count`` ratios of [lo, hi]
    (each angle's segment solved on its branch at those ratios, every routing composed from them:
    test_design_brute's composition)."""
    phi = np.radians(phis)
    la = undeformed_length(phi, robot.l0, robot.a)
    ends = np.zeros(len(phi))  # every branch reaches the intervals of these cases
    ratios = np.linspace(lo, hi, count)
    rows = np.array(list(itertools.product(range(len(phi)), repeat=robot.n)))
    best = np.inf
    for start in range(0, len(rows), 1500):
        part = rows[start : start + 1500]
        tips, _ = tips_and_normals(robot, phi, la, ends, part, np.broadcast_to(ratios, (len(part), count)))
        best = min(best, float(np.linalg.norm(tips - target, axis=-1).min()))
    return best


CASES = [
    # robot, allowed angles (None: every hole), target, ratio intervals (every branch reaches them)
    (Robot(60, 3, 8, 8), None, (90.0, -20.0, 10.0), [(0.6, 1.0), (0.8, 0.82), (0.9, 0.9005)]),
    (Robot(60, 3, 8, 8), None, (20.0, 10.0, 50.0), [(0.7, 0.75), (0.95, 1.0)]),
    (Robot(80, 4, 8, 8), None, (-70.0, 60.0, 20.0), [(0.6, 0.7), (0.85, 0.851)]),
    (Robot(100, 5, 8, 12), [0, 30, -30, 90, 150], (0.0, 0.0, 160.0), [(0.7, 0.9), (0.95, 0.951)]),
]


@pytest.mark.parametrize("robot,phis,tip,intervals", first_fast(CASES))
def test_the_family_bound_never_exceeds_the_best_routing_on_the_interval(robot, phis, tip, intervals):
    target = Target(tip_mm=np.array(tip))
    angles = allowed_angles(robot, phis_deg=phis)
    halves = Halves(robot, angles, target)
    valid = np.arange(len(angles))
    for lo, hi in intervals:
        bound = family_bound(halves, lo, hi, valid)
        best = _sampled_best(robot, angles, target.tip_mm, lo, hi)
        assert 0.0 <= bound <= best + 1e-9, (lo, hi, bound, best)
        assert reach_radius_bound(robot, target) <= best + 1e-9


def test_the_family_bound_says_something_on_a_far_target():
    """Beyond the robot's reach the bound on a narrow interval comes within a few percent of the
    best there (a bound of 0 would pass the test above and say nothing)."""
    robot = Robot(60, 3, 8, 8)
    target = Target(tip_mm=np.array([90.0, -20.0, 10.0]))
    angles = allowed_angles(robot)
    bound = family_bound(Halves(robot, angles, target), 0.9, 0.9005, np.arange(len(angles)))
    best = _sampled_best(robot, angles, target.tip_mm, 0.9, 0.9005)
    assert bound > 0.95 * best
    assert bound > reach_radius_bound(robot, target) + 1.0  # more than the chain's length says


def test_the_reach_radius_bound_is_the_chain_length():
    robot = Robot(60, 3, 8, 8)
    assert reach_radius_bound(robot, Target(tip_mm=np.array([0.0, 0.0, 100.0]))) == pytest.approx(40.0)
    assert reach_radius_bound(robot, Target(tip_mm=np.array([10.0, 0.0, 30.0]))) == 0.0
    profile = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 20.0], [0.0, 0.0, 40.0], [0.0, 0.0, 100.0]])
    assert reach_radius_bound(robot, Target(profile_mm=profile)) == pytest.approx(40.0 / 2.0)


@pytest.mark.parametrize(
    "robot,tip",
    first_fast(
        [
            (Robot(60, 3, 8, 8), (90.0, -20.0, 10.0)),
            (Robot(80, 4, 8, 8), (120.0, -40.0, 30.0)),
            (Robot(80, 4, 8, 12), (-15.0, 25.0, 65.0)),
        ]
    ),
)
def test_a_search_cut_short_reports_a_lower_bound_below_the_true_best(robot, tip):
    """With almost no work budget the search stops early and its lower bound comes from the
    family bounds of the intervals left: it must stay below the brute force's best, and, for a
    target out of reach, say something."""
    target = np.array(tip)
    ((best, _),) = brute_force(robot, [target])
    result = design(robot, target, top=1, max_passes=1, ratios=8)
    assert result.lower_bound_mm <= best + 1e-6, (result.lower_bound_mm, best)
    assert result.lower_bound_mm <= result.candidates[0].error_mm
    if best > 10.0:  # out of reach: the families bound it well away from 0
        assert result.lower_bound_mm > 0.5 * best


@pytest.mark.slow  # the paper's robot: about two and a half minutes here
def test_the_far_target_of_the_papers_robot_is_certified():
    """(300, 0, 0) is out of reach (the best design is 148.046 mm away): with the work of
    bench/bench_design.py's bound row the lower bound meets the answer to 1e-6 mm, far above
    what the chain's length alone gives (120 mm)."""
    robot = Robot(180, 9, 8, 12)
    result = design(robot, np.array([300.0, 0.0, 0.0]), top=1, max_passes=1000)
    first = result.candidates[0].error_mm
    assert first == pytest.approx(148.04643, abs=1e-4)
    assert result.certified and result.stopped_by is None
    assert first - 1e-6 <= result.lower_bound_mm <= first
    assert result.gap_mm <= 1e-6


def _sampled_errors(robot, phis, rows, target, lo, hi, count=241):
    """Each routing's smallest tip error (C,) at ``count`` ratios of [lo, hi] (test_design_brute's
    composition: every branch of these cases reaches the interval)."""
    phi = np.radians(phis)
    la = undeformed_length(phi, robot.l0, robot.a)
    ratios = np.linspace(lo, hi, count)
    tips, _ = tips_and_normals(robot, phi, la, np.zeros(len(phi)), rows, np.broadcast_to(ratios, (len(rows), count)))
    return np.linalg.norm(tips - target, axis=-1).min(axis=1)


@pytest.mark.parametrize(
    "robot,tip,lo,hi,above",
    first_fast(
        [
            (Robot(60, 3, 8, 8), (90.0, -20.0, 10.0), 0.8, 0.82, 0.5),
            (Robot(80, 4, 8, 8), (-70.0, 60.0, 20.0), 0.6, 0.7, 3.0),
            (Robot(80, 4, 8, 12), (-15.0, 25.0, 65.0), 0.85, 0.87, 2.0),
        ]
    ),
)
def test_prune_keeps_every_routing_that_comes_within_the_radius(robot, tip, lo, hi, above):
    """design.prune may drop a routing only when no ratio of the interval brings it within the
    radius: every routing whose brute-force error at 241 ratios of the interval is below the
    radius is kept, and most of the others are dropped (a prune that keeps all says nothing)."""
    target = Target(tip_mm=np.array(tip))
    angles = allowed_angles(robot)
    rows = np.array(list(itertools.product(range(len(angles)), repeat=robot.n)))
    errors = _sampled_errors(robot, angles, rows, target.tip_mm, lo, hi)
    radius = float(errors.min()) + above
    kept = prune(Halves(robot, angles, target), rows, lo, hi, radius)
    kept_set = set(map(tuple, kept.tolist()))
    needed = rows[errors < radius]
    assert len(needed) > 0
    assert set(map(tuple, needed.tolist())) <= kept_set
    assert len(kept) < 0.5 * len(rows), (len(kept), len(needed), len(rows))


def test_a_pass_at_ratio_one_counts_every_routing_of_the_straight_shape():
    """At ratio 1 every segment is straight, so every routing has the same tip: the pass keeps one
    point for all of them, and still counts and lists each routing."""
    robot = Robot(80, 4, 8, 8)
    angles = allowed_angles(robot)
    target = Target(tip_mm=np.array([10.0, 0.0, 80.0]))
    halves = Halves(robot, angles, target)
    valid = np.arange(len(angles))
    best = halves.best(1.0, valid, keep=5)
    assert best.error == pytest.approx(10.0, abs=1e-9)
    assert all(e == pytest.approx(10.0, abs=1e-9) for e, _ in best.pairs)
    total = len(angles) ** robot.n
    assert halves.count(1.0, valid, 10.5, cap=10 * total) == total
    assert halves.count(1.0, valid, 9.5, cap=10 * total) == 0
    listed = halves.within(1.0, valid, 10.5)
    assert len({tuple(r) for r in listed.tolist()}) == total


@pytest.mark.parametrize(
    "robot,tip,lo,hi,above",
    first_fast(
        [
            (Robot(80, 4, 8, 12), (-15.0, 25.0, 65.0), 0.85, 0.87, 2.0),
            (Robot(60, 3, 8, 8), (90.0, -20.0, 10.0), 0.8, 0.82, 0.5),
            (Robot(80, 4, 8, 8), (-70.0, 60.0, 20.0), 0.6, 0.7, 3.0),
            (Robot(100, 5, 8, 8), (20.0, -30.0, 80.0), 0.9, 0.905, 1.0),
            (Robot(80, 4, 8, 12), (-15.0, 25.0, 65.0), 0.99, 1.0, 1.0),  # straight at ratio 1
        ]
    ),
)
def test_a_spread_bounds_every_routing_on_its_half_interval(robot, tip, lo, hi, above):
    """halves.Spread, from a pass at either end of [lo, hi]: its bound never exceeds the
    brute-force best at 241 ratios, its ball holds every routing whose brute-force error there is
    below the radius, its filter between samples keeps each of them, and the filter drops most
    of the others (one that keeps all would pass and say nothing)."""
    target = Target(tip_mm=np.array(tip))
    angles = allowed_angles(robot)
    rows = np.array(list(itertools.product(range(len(angles)), repeat=robot.n)))  # the halves' order
    errors = _sampled_errors(robot, angles, rows, target.tip_mm, lo, hi)
    radius = float(errors.min()) + above
    needed = np.flatnonzero(errors < radius)
    halves = Halves(robot, angles, target)
    valid = np.arange(len(angles))
    second = len(angles) ** (robot.n - robot.n // 2)
    for end, other in ((lo, hi), (hi, lo)):
        spread = halves.spread(end, other, valid)
        bound = spread.bound(halves.best(end, valid).nearest)
        assert bound <= errors.min() + 1e-9
        if errors.min() > 10.0 and hi - lo <= 0.02 and hi < 1.0:  # out of reach, narrow, not straight
            assert bound > 0.5 * errors.min(), (bound, errors.min())
        count, (a_idx, b_idx) = halves.pairs_within(end, valid, spread.radii(radius), cap=10 * len(rows))
        ball = a_idx * second + b_idx
        assert count == len(ball)
        assert set(needed.tolist()) <= set(ball.tolist())
        kept = ball[spread.close(a_idx, b_idx, radius)]
        assert set(needed.tolist()) <= set(kept.tolist())
        assert len(kept) < 0.5 * len(rows) or len(needed) > 0.25 * len(rows), (len(kept), len(needed), len(rows))
