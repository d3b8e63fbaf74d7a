"""The kinematics core against the model of docs/model.md: closed forms, checkpoints, invariants."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from cablebot import InputError, Robot, Routing, SolverOptions, UnreachablePullError, max_pull, solve, solve_pulls
from cablebot.kinematic.segment import Cables, kkt_system, newton

PAPER = Robot(L0=180, n=9, a=8, holes=12)
MIXED = [30, 30, 30, 30, 0, -30, -30, -30, -30]


def rz(t):
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def arc_points(robot, pull):
    """docs/model.md's closed form for straight routing."""
    d = 2 * math.asin(pull / (2 * robot.n * robot.a))
    p = [np.zeros(3)]
    for k in range(robot.n):
        p.append(p[-1] + robot.l0 * np.array([math.sin((k + 0.5) * d), 0, math.cos((k + 0.5) * d)]))
    return np.array(p), d


def target_lengths(robot, phi_deg, pull):
    la = np.sqrt(robot.l0**2 + (2 * robot.a * np.sin(np.radians(phi_deg) / 2)) ** 2)
    return la * (1 - pull / la.sum())


@pytest.mark.parametrize("phi", [0, 30, 60, MIXED, [90, -30, 0, 150, -120, 30, 0, 0, 60]])
def test_zero_pull_is_the_straight_robot(phi):
    routing = PAPER.routing(phi)
    profile = solve(PAPER, routing, 0.0)
    k = np.arange(PAPER.n + 1)
    np.testing.assert_allclose(profile.points, np.c_[0 * k, 0 * k, k * PAPER.l0], atol=1e-12)
    alpha = np.concatenate([[0], np.cumsum(np.radians(routing.phi_deg))])
    for i, al in enumerate(alpha):
        np.testing.assert_allclose(profile.frames[i], rz(al), atol=1e-12)
        np.testing.assert_allclose(profile.holes[i], [8 * math.cos(al), 8 * math.sin(al), i * PAPER.l0], atol=1e-12)
    assert profile.deflection_mm < 1e-12


@pytest.mark.parametrize("robot", [PAPER, Robot(L0=100, n=20, a=3, holes=8), Robot(L0=50, n=3, a=10, holes=4)])
@pytest.mark.parametrize("share", [0.01, 0.2, 0.5, 0.8])
def test_straight_routing_is_the_closed_form_arc(robot, share):
    pull = share * min(2 * robot.n * robot.a, robot.L0)
    profile = solve(robot, robot.routing(0), pull)
    points, d = arc_points(robot, pull)
    assert np.abs(profile.points - points).max() < 1e-9
    # every disk turns by D about y, towards the cable
    for k in range(robot.n + 1):
        ang = k * d
        expected = np.array([[math.cos(ang), 0, math.sin(ang)], [0, 1, 0], [-math.sin(ang), 0, math.cos(ang)]])
        assert np.abs(profile.frames[k] - expected).max() < 1e-9


CHECKPOINTS = [  # docs/model.md: routing, La, pull, p_9, h_9 (independent solver, ~1e-5 mm)
    ([0] * 9, 180.0000, 15, (125.0672, 0.0000, 91.4937), (122.6449, 0.0000, 83.8692)),
    ([30] * 9, 183.8180, 10, (10.0187, 57.5474, 163.9981), (10.2201, 49.8588, 166.1992)),
    ([60] * 9, 193.8659, 10, (5.6875, 27.9407, 176.0176), (-2.1154, 29.6833, 175.7369)),
    (MIXED, 183.3938, 10, (34.4584, 77.6923, 147.9473), (41.8066, 76.2227, 145.1466)),
    (MIXED, 183.3938, 15, (43.7484, 103.1470, 113.1978), (50.5444, 100.3083, 110.0744)),
]


@pytest.mark.parametrize("phi,La,pull,tip,tip_hole", CHECKPOINTS)
def test_model_checkpoints(phi, La, pull, tip, tip_hole):
    profile = solve(PAPER, PAPER.routing(phi), pull)
    assert target_lengths(PAPER, phi, 0).sum() == pytest.approx(La, abs=1e-4)
    # the table gives 4 decimals: agreement to rounding plus the solver's 1e-5
    assert np.abs(profile.points[-1] - tip).max() < 1e-4 + 5e-5
    assert np.abs(profile.holes[-1] - tip_hole).max() < 1e-4 + 5e-5


@pytest.mark.parametrize("phi", [[30] * 9, [60] * 9, MIXED, [90, -30, 0, 150, -120, 30, 0, 0, 60]])
def test_mirrored_routing_gives_the_mirrored_shape(phi):
    routing = PAPER.routing(phi)
    a = solve(PAPER, routing, 12.0)
    b = solve(PAPER, routing.mirrored(), 12.0)
    flip = np.array([1.0, -1.0, 1.0])
    assert np.abs(b.points - a.points * flip).max() < 1e-10
    assert np.abs(b.holes - a.holes * flip).max() < 1e-10


@pytest.mark.parametrize("phi", [30, 60, -90, 150])
def test_equal_angles_give_a_regular_discrete_helix(phi):
    profile = solve(PAPER, PAPER.routing(phi), 20.0)
    f, p = profile.frames, profile.points
    moves = [(f[k].T @ f[k + 1], f[k].T @ (p[k + 1] - p[k])) for k in range(PAPER.n)]
    for rot, shift in moves[1:]:
        assert np.abs(rot - moves[0][0]).max() < 1e-12
        assert np.abs(shift - moves[0][1]).max() < 1e-10
    # and it is not the trivial helix: it bends and twists
    assert profile.deflection_mm > 1.0


def random_robot(draw, wide: bool):
    """A robot and routing from hypothesis: any hole circle, or a wide one (a around l0 / 2 and
    above, where cables reach zero length)."""
    holes = draw(st.integers(1, 16))
    n = draw(st.integers(1, 50 if not wide else 30))
    l0 = draw(st.floats(2.0, 40.0))
    a = draw(st.floats(0.45, 1.6)) * l0 if wide else draw(st.floats(1.0, 15.0))
    robot = Robot(L0=l0 * n, n=n, a=a, holes=holes)
    max_k = (holes - 1) // 2  # |phi| < 180
    phi = [draw(st.integers(-max_k, max_k)) * 360.0 / holes for _ in range(n)]
    return robot, robot.routing(phi)


@st.composite
def robots_routings_pulls(draw):
    return *random_robot(draw, wide=False), draw(st.one_of(st.floats(0.0, 0.9), st.just(0.999999)))


@st.composite
def wide_robots_near_the_end(draw):
    return *random_robot(draw, wide=True), draw(st.sampled_from([0.999999, 1 - 1e-9, 1.0]))


RANDOM = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


# a few random robots in the fast set, many in the slow one (which CI runs too)
@settings(RANDOM, max_examples=10)
@given(robots_routings_pulls())
def test_cable_lengths_hold_on_random_routings(case):
    assert_the_model_holds(*case)


@pytest.mark.slow
@settings(RANDOM, max_examples=60)
@given(robots_routings_pulls())
def test_cable_lengths_hold_on_many_random_routings(case):
    assert_the_model_holds(*case)


@settings(RANDOM, max_examples=10)
@given(wide_robots_near_the_end())
def test_pulls_at_the_very_end_solve_on_wide_robots(case):
    assert_the_model_holds(*case)


@pytest.mark.slow
@settings(RANDOM, max_examples=60)
@given(wide_robots_near_the_end())
def test_pulls_at_the_very_end_solve_on_many_wide_robots(case):
    assert_the_model_holds(*case)


def test_the_largest_pull_of_a_wide_single_segment_solves():
    """A case the hypothesis search found: at the branch's very end the KKT determinant's sign
    is rounding, and a Newton step past the tolerance once left the natural branch there."""
    robot = Robot(L0=2.0, n=1, a=3.0, holes=13)
    assert_the_model_holds(robot, robot.routing([166.15384615384616]), 1.0)


def assert_the_model_holds(robot, routing, share):
    """At ``share`` of the largest pull: every cable length to 1e-9 mm, every backbone segment
    l0 long, every chord bisecting the disk normals."""
    pull = share * max_pull(robot, routing)
    profile = solve(robot, routing, pull)
    lengths = np.linalg.norm(np.diff(profile.holes, axis=0), axis=1)
    assert np.abs(lengths - target_lengths(robot, routing.phi_deg, pull)).max() <= 1e-9
    assert np.abs(profile.residuals).max() <= 1e-9
    steps = np.diff(profile.points, axis=0)
    assert np.abs(np.linalg.norm(steps, axis=1) - robot.l0).max() < 1e-9
    w = profile.normals
    bis = w[:-1] + w[1:]
    bis /= np.linalg.norm(bis, axis=1)[:, None]
    assert np.abs(steps / robot.l0 - bis).max() < 1e-9


def test_batched_equals_one_by_one():
    routing = PAPER.routing(MIXED)
    pulls = np.array([0.0, 0.5, 3.0, 7.25, 15.0, 40.0, 80.0])
    batch = solve_pulls(PAPER, routing, pulls)
    for i, pull in enumerate(pulls):
        single = solve(PAPER, routing, pull)
        assert np.abs(batch.points[i] - single.points).max() < 1e-11
        assert np.abs(batch.frames[i] - single.frames).max() < 1e-11
        assert batch.profile(i).deflection_mm == pytest.approx(single.deflection_mm, abs=1e-11)


def test_max_pull_of_straight_routing():
    # the cable shortens by 2 a sin(D/2) per segment: the end is D = 180 degrees ...
    limit = max_pull(PAPER, PAPER.routing(0))
    assert 2 * 9 * 8 - 5e-3 < limit <= 2 * 9 * 8
    # ... unless the cable reaches zero length first (l0 < 2a): all of it pulled in
    short = Robot(L0=90, n=9, a=8, holes=12)
    assert max_pull(short, short.routing(0)) == pytest.approx(90, abs=1e-3)


def test_pulls_near_the_end_still_solve_and_beyond_it_are_refused():
    routing = PAPER.routing(MIXED)
    limit = max_pull(PAPER, routing)
    assert 100 < limit < 180
    profile = solve(PAPER, routing, limit - 1e-3)
    assert np.abs(profile.residuals).max() < 1e-9
    with pytest.raises(UnreachablePullError, match=r"largest reachable pull .* is 142\.\d+ mm"):
        solve(PAPER, routing, limit + 0.01)


def test_negative_and_non_finite_pulls_are_input_errors():
    with pytest.raises(InputError, match="negative: a cable can pull, not push"):
        solve(PAPER, PAPER.routing(30), -3)
    with pytest.raises(InputError, match="not a finite number"):
        solve(PAPER, PAPER.routing(30), float("nan"))


@pytest.mark.parametrize(
    "kwargs,message",
    [
        (dict(L0=0, n=9, a=8, holes=12), "robot.L0: 0 is not positive"),
        (dict(L0=180, n=0, a=8, holes=12), "robot.n: 0 is not a positive integer"),
        (dict(L0=180, n=2.5, a=8, holes=12), "robot.n: 2.5 is not a positive integer"),
        (dict(L0=180, n=9, a=-1, holes=12), "robot.a: -1 is not positive"),
        (dict(L0=180, n=9, a=8, holes=0), "robot.holes: 0 is not a positive integer"),
        (dict(L0=math.inf, n=9, a=8, holes=12), "robot.L0: inf is not finite"),
        (dict(L0=180, n=9, a=8, holes=12, disk_radius=5), "robot.disk_radius: 5 mm does not reach the holes"),
    ],
)
def test_robot_validation(kwargs, message):
    with pytest.raises(InputError, match=message):
        Robot(**kwargs)


@pytest.mark.parametrize(
    "phi,message",
    [
        ([25] + [0] * 8, r"routing.phi\[0\]: 25 is not on a hole \(holes are every 30 degrees; nearest 30\)"),
        ([0] * 8 + [180], r"routing.phi\[8\]: 180 is not within \(-180, 180\)"),
        ([0] * 8, "8 angles given, the robot has n = 9 segments"),
        ([0] * 8 + ["x"], r"routing.phi\[8\]: 'x' is not a number"),
    ],
)
def test_routing_validation(phi, message):
    with pytest.raises(InputError, match=message):
        PAPER.routing(phi)


def test_disk_contact_is_a_warning_where_the_disks_really_touch():
    robot = Robot(L0=180, n=9, a=8, holes=12, disk_radius=10, disk_thickness=2)
    # straight routing: every segment tilts each disk by D/2 against the chord; the upper rim
    # of disk k reaches the mid-plane when (t/2) cos(D/2) + R sin(D/2) = l0/2
    half = [b for b in np.linspace(0.01, 1.5, 2000) if math.cos(b) + 10 * math.sin(b) >= 10][0]
    touching_pull = 2 * 9 * 8 * math.sin(half)

    def touching(pull):  # (the arc has closed by then: the base-plane warnings come too)
        return [w for w in solve(robot, robot.routing(0), pull).warnings if "touch" in w]

    assert touching(touching_pull - 0.5) == []
    warned = touching(touching_pull + 0.5)
    assert len(warned) == 1 and warned[0].startswith("9 pairs of neighbouring disks touch: 0-1, 1-2, 2-3")


@pytest.mark.parametrize("size,m", [(20, 1), (3, 1), (20, 2), (3, 3)])  # array and float paths, 1-3 cables
def test_kkt_derivatives_match_finite_differences(size, m):
    rng = np.random.default_rng(7 + m)
    x = rng.normal(size=(size, 3)) * 0.3
    lam = rng.normal(size=(size, m))
    eta = rng.uniform(-3, 3, (size, m))
    cables = Cables(np.cos(eta), np.sin(eta), rng.uniform(-3, 3, (size, m)), rng.uniform(10, 20, (size, m)))
    _, res, _, jac = kkt_system(x, lam, cables, 20.0, 8.0)
    h = 1e-6
    for j in range(3 + m):
        xp, xm, lp, lm = x.copy(), x.copy(), lam.copy(), lam.copy()
        if j < 3:
            xp[:, j] += h
            xm[:, j] -= h
        else:
            lp[:, j - 3] += h
            lm[:, j - 3] -= h
        numeric = (kkt_system(xp, lp, cables, 20.0, 8.0)[1] - kkt_system(xm, lm, cables, 20.0, 8.0)[1]) / (2 * h)
        assert np.abs(numeric - jac[:, :, j]).max() < 1e-6


def test_solver_reports_failure_instead_of_a_wrong_answer():
    sol = newton(np.array([0.5]), np.array([15.0]), 20.0, 8.0, options=SolverOptions(max_iter=1))
    assert not sol.converged[0] and not sol.natural[0]


def test_routing_value_objects():
    r = Routing((30.0, -30.0))
    assert r.mirrored().phi_deg == (-30.0, 30.0)
    assert PAPER.routing(30).phi_deg == (30.0,) * 9


WIDE = [
    (Robot(L0=180, n=18, a=8, holes=12), 30),
    (Robot(L0=180, n=20, a=15, holes=12), 0),
    (Robot(L0=50, n=3, a=10, holes=4), [90, 0, -90]),
]


@pytest.mark.parametrize("robot,phi", WIDE)
def test_wide_hole_circles_pull_the_cable_to_zero_length(robot, phi):
    # a > l0 / 2: every segment's cable reaches zero length before its disk turns over, so the
    # largest pull is La itself, and every pull up to it solves, to the cable's last micrometre
    routing = robot.routing(phi)
    La = target_lengths(robot, routing.phi_deg, 0).sum()
    assert max_pull(robot, routing) == La
    shapes = {}
    for gone in [1e-1, 1e-4, 1e-7, 1e-10, 1e-13, 0.0]:
        profile = solve(robot, routing, La * (1 - gone))
        lengths = np.linalg.norm(np.diff(profile.holes, axis=0), axis=1)
        assert np.abs(lengths - target_lengths(robot, routing.phi_deg, La * (1 - gone))).max() <= 1e-9
        shapes[gone] = profile.points
    # at zero length the shape is the branch's limit: continuous in the pull
    assert np.abs(shapes[1e-10] - shapes[0.0]).max() < 1e-6
    assert np.abs(shapes[1e-7] - shapes[0.0]).max() < 1e-3
    with pytest.raises(UnreachablePullError, match="largest reachable pull"):
        solve(robot, routing, La * (1 + 1e-12) + 1e-9)


def test_the_largest_pull_is_printed_rounded_down():
    robot, phi = WIDE[0]
    La = max_pull(robot, robot.routing(phi))
    with pytest.raises(UnreachablePullError) as caught:
        solve(robot, robot.routing(phi), La + 1)
    printed = float(str(caught.value).split(" is ")[-1].split()[0])
    assert La - 1e-6 < printed <= La
    solve(robot, robot.routing(phi), printed)  # what is printed can be given back


def test_a_long_thin_robot_still_finds_its_largest_pull():
    # l0 >> a: the whole branch lies within 4 a / la of r = 1 (was: largest pull 0); the model
    # scales, so the largest pull is that of the same robot shrunk by l0, times the scale
    big, small = Robot(L0=9e5, n=9, a=8, holes=12), Robot(L0=9e5 / 1e3, n=9, a=8e-3, holes=12)
    for phi in (0, 30):
        limit = max_pull(big, big.routing(phi))
        assert limit == pytest.approx(1e3 * max_pull(small, small.routing(phi)), rel=1e-5)
        if phi == 0:
            assert 2 * 9 * 8 * (1 - 1e-5) < limit <= 2 * 9 * 8
        profile = solve(big, big.routing(phi), 0.999 * limit)
        assert np.abs(profile.residuals).max() <= 1e-9


def test_the_branches_of_a_routing_with_many_distinct_angles_are_traced_once():
    # 1,000 distinct |phi| (the most a routing file accepts is 1,800): the trace cache held 256,
    # so each solve traced every branch again from zero pull, solve_pulls twice per call
    from cablebot.kinematic.branch import branches, natural_branches
    from cablebot.kinematic.forward import DEFAULT_OPTIONS

    robot = Robot(L0=3000, n=1000, a=5, holes=3600)
    routing = robot.routing([(k + 1) * 0.1 * (-1) ** k for k in range(1000)])
    natural_branches.cache_clear()
    profile = solve(robot, routing, 10.0)
    assert np.abs(profile.residuals).max() <= 1e-9
    before = branches(routing.phi_rad, robot.l0, robot.a, DEFAULT_OPTIONS, 1.0)  # the traces, not extended
    solve(robot, routing, 10.0)
    after = branches(routing.phi_rad, robot.l0, robot.a, DEFAULT_OPTIONS, 1.0)
    assert len(before[0].r) > 1  # traced by the first solve
    assert all(b.trace is c.trace for b, c in zip(before, after, strict=True))


@pytest.mark.slow  # a 1,000-disk robot
def test_a_batch_of_many_distinct_angles_is_solved_in_parts_of_bounded_memory(monkeypatch):
    # every distinct angle is one segment problem per pull: 1,800 angles and a 10,000-pull sweep
    # chunk were 1.8e7 problems in one batch, about 14 GB; the batch is cut by problems now
    import tracemalloc

    from cablebot.kinematic import forward as kinematics

    robot = Robot(L0=3000, n=1000, a=5, holes=3600)
    routing = robot.routing([(k + 1) * 0.1 * (-1) ** k for k in range(1000)])
    pulls = np.linspace(0, 5, 100)
    whole = solve_pulls(robot, routing, pulls)  # 1e5 problems in one batch, the branches traced
    monkeypatch.setattr(kinematics, "PROBLEM_CHUNK", 20_000)  # 20 pulls a batch
    tracemalloc.start()
    try:
        parts = solve_pulls(robot, routing, pulls)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    out = sum(
        v.nbytes for v in (parts.points, parts.holes, parts.frames, parts.residuals, parts.objective, parts.iterations)
    )
    assert peak < out + 35e6  # one batch of 1e5 problems took 85 MB besides the output
    # the whole batch is polished between solved neighbours, the parts of 20 pulls solved from the
    # traced branch: both a step past the tolerance, at rounding level (1.8e-11 mm here)
    assert np.abs(parts.points - whole.points).max() <= 1e-9 and np.abs(parts.frames - whole.frames).max() <= 1e-12
    assert np.abs(parts.residuals).max() <= 1e-9


@pytest.mark.slow  # a 1,000-disk robot
def test_a_sweep_of_a_long_robot_is_solved_in_chunks_of_about_as_many_disks(tmp_path, monkeypatch):
    # memory grows with disks times pulls: 10,000 pulls a chunk of a 10,000-segment robot were
    # 22 GB (refused: "solve fewer pulls, or in parts", though the sweep was in parts)
    from click.testing import CliRunner

    from cablebot.cli import app
    from cablebot.kinematic import forward as kinematics

    chunks = []

    def recorded(robot, routing, pulls, *args, **kwargs):
        chunks.append(len(pulls))
        return solve_pulls(robot, routing, pulls, *args, **kwargs)

    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(kinematics, "solve_pulls", recorded)
    (tmp_path / "long.yaml").write_text("robot: {L0: 5000, n: 1000, a: 5, holes: 12}\nrouting: {phi: 0}\n")
    r = CliRunner().invoke(app, ["sweep", "long.yaml", "--start", "0", "--stop", "10", "--num", "250", "-o", "sw"])
    assert r.exit_code == 0, r.output
    assert chunks == [99, 99, 52]  # SWEEP_CHUNK (10,000) pulls of 10 disks' worth: 99 pulls of 1,001 disks
    profiles = np.genfromtxt(tmp_path / "sw" / "profiles.csv", delimiter=",", names=True)
    assert len(profiles) == 250 * 1001
    # straight routing: docs/model.md's arc, p_{k+1} = p_k + l0 (sin((k + 1/2) D), 0, cos((k + 1/2) D))
    D = 2 * math.asin(10 / (2 * 1000 * 5))
    assert profiles[-1]["x_mm"] == pytest.approx(5 * (1 - math.cos(1000 * D)) / (2 * math.sin(D / 2)), abs=1e-6)
