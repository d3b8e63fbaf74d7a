"""Physical checks (cablebot/kinematic/physical.py) against brute force: dense sampling of the disks and
an independent polish (scipy), on random poses and on solved shapes."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize

from cablebot import Robot, max_pull, solve, solve_pulls
from cablebot.kinematic.forward import largest_physical_pull
from cablebot.kinematic.physical import (
    check_shapes,
    disk_distance,
    physical_flags,
    physical_warnings,
    thin_disks_intersect,
)

PAPER = Robot(L0=180, n=9, a=8, holes=12)
MIXED = [30, 30, 30, 30, 0, -30, -30, -30, -30]


def random_frame(rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def disk_cloud(centre, frame, radius, rings=16):
    """Points filling a thin disk about evenly (spacing about radius / rings), (N, 3)."""
    pts = [centre[None]]
    for i in range(1, rings + 1):
        rho = radius * i / rings
        t = np.linspace(0, 2 * math.pi, max(6, int(2 * math.pi * i)), endpoint=False)
        pts.append(centre + rho * (np.cos(t)[:, None] * frame[:, 0] + np.sin(t)[:, None] * frame[:, 1]))
    return np.concatenate(pts)


def brute_distance(ca, fa, cb, fb, radius):
    """Smallest distance of two dense clouds, then polished by L-BFGS-B over (r, t) of both disks."""
    a, b = disk_cloud(ca, fa, radius), disk_cloud(cb, fb, radius)
    d2 = ((a[:, None, :] - b[None, :, :]) ** 2).sum(-1)
    i, j = np.unravel_index(np.argmin(d2), d2.shape)

    def point(c, f, r, t):
        return c + r * (math.cos(t) * f[:, 0] + math.sin(t) * f[:, 1])

    def polar(c, f, p):
        v = p - c
        return [math.hypot(v @ f[:, 0], v @ f[:, 1]), math.atan2(v @ f[:, 1], v @ f[:, 0])]

    def fun(z):
        return float(np.sum((point(ca, fa, z[0], z[1]) - point(cb, fb, z[2], z[3])) ** 2))

    z0 = polar(ca, fa, a[i]) + polar(cb, fb, b[j])
    res = minimize(
        fun,
        z0,
        method="L-BFGS-B",
        bounds=[(0, radius), (None, None), (0, radius), (None, None)],
        options={"ftol": 1e-15, "gtol": 1e-12},
    )
    return math.sqrt(min(res.fun, d2[i, j])), math.sqrt(d2[i, j])


@pytest.mark.slow
def test_disk_distance_matches_brute_force_on_random_poses():
    rng = np.random.default_rng(3)
    radius = 10.0
    ca, fa, cb, fb = [], [], [], []
    for _ in range(40):
        ca.append(np.zeros(3))
        fa.append(random_frame(rng))
        cb.append(rng.normal(size=3) * rng.uniform(2, 14))
        fb.append(random_frame(rng))
    ca, fa, cb, fb = map(np.array, (ca, fa, cb, fb))
    ours = disk_distance(ca, fa, cb, fb, radius)
    meets = thin_disks_intersect(ca, fa[:, :, 2], cb, fb[:, :, 2], radius)
    assert meets.sum() >= 10 and (~meets).sum() >= 10  # both kinds are tested
    for k in range(len(ca)):
        polished, cloud = brute_distance(ca[k], fa[k], cb[k], fb[k], radius)
        assert ours[k] <= cloud + 1e-9  # never more than any pair of actual points
        if meets[k]:
            assert ours[k] == 0 and polished < 1e-6
        else:
            assert ours[k] == pytest.approx(polished, abs=1e-6)


def test_parallel_and_coplanar_disks():
    f = np.eye(3)[None]
    c0 = np.zeros((1, 3))
    assert thin_disks_intersect(c0, f[:, :, 2], np.array([[19.0, 0, 0]]), f[:, :, 2], 10.0)[0]
    assert not thin_disks_intersect(c0, f[:, :, 2], np.array([[21.0, 0, 0]]), f[:, :, 2], 10.0)[0]
    assert not thin_disks_intersect(c0, f[:, :, 2], np.array([[0, 0, 1e-3]]), f[:, :, 2], 10.0)[0]
    assert disk_distance(c0, f, np.array([[3.0, 0, 0.5]]), f, 10.0)[0] == pytest.approx(0.5, abs=1e-9)
    assert disk_distance(c0, f, np.array([[24.0, 0, 0]]), f, 10.0)[0] == pytest.approx(4.0, abs=1e-9)


def lowest_point_brute(centre, frame, radius, thickness):
    t = np.linspace(0, 2 * math.pi, 20001)
    rim = centre + radius * (np.cos(t)[:, None] * frame[:, 0] + np.sin(t)[:, None] * frame[:, 1])
    faces = [rim + s * thickness / 2 * frame[:, 2] for s in (-1, 1)]
    return min(f[:, 2].min() for f in faces)


@pytest.mark.parametrize("thickness", [pytest.param(None, marks=pytest.mark.slow), 1.5])
def test_checks_of_solved_shapes_agree_with_brute_force(thickness):
    robot = Robot(L0=180, n=9, a=8, holes=12, disk_radius=11, disk_thickness=thickness)
    t = thickness or 0.0
    rng = np.random.default_rng(11)
    cases = [(MIXED, 60.0), ([0] * 9, 40.0), ([90] * 9, 120.0), ([60, -60, 90, 0, 30, -90, 60, 0, 30], 100.0)]
    for phi, pull in cases:
        routing = robot.routing(phi)
        pull = min(pull, 0.99 * max_pull(robot, routing))
        profile = solve(robot, routing, pull * rng.uniform(0.9, 1.0))
        check = check_shapes(robot, profile.points, profile.frames, keep=100)
        for k in range(1, robot.n + 1):
            low = lowest_point_brute(profile.points[k], profile.frames[k], 11.0, t)
            assert check.disk_low_mm[0, k - 1] == pytest.approx(low, abs=1e-6)
        found = {(i, j) for _, i, j in check.far_pairs.tolist()}
        assert check.far_count[0] == len(found)
        for i, j in zip(*np.triu_indices(robot.n + 1, k=2), strict=True):
            args = (profile.points[i], profile.frames[i], profile.points[j], profile.frames[j], 11.0)
            if np.linalg.norm(profile.points[i] - profile.points[j]) > 2 * math.hypot(11, t / 2):
                assert (i, j) not in found
                continue
            polished, _ = brute_distance(*args)
            if abs(polished - t) > 1e-6:
                assert ((i, j) in found) == (polished < t if t else polished < 1e-9), (phi, i, j)
        # neighbours: the exact half-gap against the thin brute-force distance
        if t == 0:
            for k in range(robot.n):
                polished, _ = brute_distance(
                    profile.points[k], profile.frames[k], profile.points[k + 1], profile.frames[k + 1], 11.0
                )
                gap = check.neighbour_gap_mm[0, k]
                if gap > 1e-6:
                    assert 2 * gap == pytest.approx(polished, abs=1e-6)
                elif gap < -1e-6:
                    assert polished < 1e-6


def test_far_disks_passing_through_each_other_are_found():
    # a 90-degree routing curls up: far disks meet before the backbone reaches the base plane
    routing = PAPER.routing([90] * 9)
    sweep = solve_pulls(PAPER, routing, np.linspace(0, 0.99 * max_pull(PAPER, routing), 200))
    check = check_shapes(PAPER, sweep.points, sweep.frames)
    far = check.far_count > 0
    assert far.any()
    assert np.array_equal(check.valid, physical_flags(PAPER, sweep.points, sweep.frames))
    assert check.valid[0] and not check.valid[-1]
    p = int(np.argmax(far))
    assert any("pass through each other" in w for w in physical_warnings(PAPER, sweep.points[p], sweep.frames[p]))


@pytest.mark.parametrize("phi", [[0] * 9, MIXED, [90] * 9])
def test_largest_physical_pull_is_the_first_change(phi):
    routing = PAPER.routing(phi)
    tol = 1e-4
    limit = largest_physical_pull(PAPER, routing, tol_mm=tol)
    assert 20 < limit < max_pull(PAPER, routing)
    below = solve_pulls(PAPER, routing, np.linspace(0, limit, 300))
    assert physical_flags(PAPER, below.points, below.frames).all()
    beyond = solve(PAPER, routing, limit + 2 * tol)
    assert physical_warnings(PAPER, beyond.points, beyond.frames)


def test_straight_routing_reaches_the_base_plane_where_the_arc_closes():
    # straight routing, thin disks of 1.25 a: the tip disk turns flat onto the base plane when the
    # arc closes, n D = 180 degrees, at pull 2 n a sin(90 / n degrees) (docs/model.md's arc)
    closes = 2 * 9 * 8 * math.sin(math.radians(90 / 9))
    limit = largest_physical_pull(PAPER, PAPER.routing(0), tol_mm=1e-7)
    # far disks never meet first: rims of disks 0 and 9 touch only as the arc closes
    assert limit == pytest.approx(closes, abs=1e-5)


def test_the_command_line_flags_impossible_shapes(tmp_path, monkeypatch):
    import json

    from click.testing import CliRunner

    from cablebot.cli import app

    monkeypatch.chdir(tmp_path)
    (tmp_path / "m.yaml").write_text(
        "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
    )
    routing = PAPER.routing(MIXED)
    limit = largest_physical_pull(PAPER, routing)

    def run(*args):
        return CliRunner().invoke(app, [str(a) for a in args])

    r = run("sweep", "m.yaml", "--start", 0, "--stop", 60, "--num", 61, "-o", "sw")
    assert r.exit_code == 0, r.output
    tip = np.genfromtxt(tmp_path / "sw" / "tip.csv", delimiter=",", names=True)
    assert np.array_equal(tip["physical"], (tip["pull_mm"] <= limit).astype(float))
    r = run("solve", "m.yaml", "-d", 40, "-o", "p.csv", "--json")
    doc = json.loads(r.stdout)
    assert any("below the base plane" in w for w in doc["warnings"])
    assert "below the base plane" in run("solve", "m.yaml", "-d", 40, "-o", "p.csv").stderr
    assert json.loads(run("solve", "m.yaml", "-d", 20, "-o", "p.csv", "--json").stdout)["warnings"] == []
    doc = json.loads(run("info", "m.yaml", "--json").stdout)
    assert doc["max_physical_pull_mm"] == pytest.approx(limit, abs=1e-6)
    assert f"largest physically possible pull: {limit:.4f}" in run("info", "m.yaml").stdout
