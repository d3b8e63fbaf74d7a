"""The near-pair search (cablebot/kinematic/disk_pairs.py) against brute force, and the memory of the
physical check of a long robot (finding G19: every pair of disks was listed, about 4 GB for the
10,000 segments a routing file accepts)."""

import tracemalloc

import numpy as np
import pytest

from cablebot import Robot, solve
from cablebot.kinematic import disk_pairs as dp
from cablebot.kinematic.physical import check_shapes, thin_disks_intersect


def brute_pairs(points, rows, reach):
    """Every pair (p, i, j), i < j - 1, of the shapes rows closer than reach, by comparing all pairs."""
    n1 = len(points)
    i, j = np.triu_indices(n1, k=2)
    out = set()
    for p in rows:
        d = np.linalg.norm(points[j, p] - points[i, p], axis=1)
        out |= {(int(p), int(a), int(b)) for a, b in zip(i[d < reach], j[d < reach], strict=True)}
    return out


def found_pairs(points, rows, reach):
    got = [np.stack(chunk, axis=1) for chunk in dp.near_pairs(points, np.asarray(rows), reach)]
    rows_ = np.concatenate(got) if got else np.zeros((0, 3), dtype=int)
    as_set = {tuple(int(v) for v in r) for r in rows_}
    assert len(as_set) == len(rows_)  # each pair once
    return as_set


def clouds(rng, n1, shapes):
    """Shapes of n1 points, disk-major (n1, shapes, 3): a random walk (a backbone), a tight cluster
    (many points in one cell), points on cell boundaries, and a walk with a huge spread."""
    walk = np.cumsum(rng.normal(size=(n1, shapes, 3)), axis=0)
    cluster = rng.normal(scale=0.3, size=(n1, shapes, 3))
    grid = rng.integers(-4, 5, size=(n1, shapes, 3)).astype(float)  # exactly on multiples of the reach
    spread = walk * 1e7 + cluster  # cell keys past 64 bits: wrapped keys must not lose pairs
    return [walk, cluster, grid, spread]


@pytest.mark.parametrize("n1", [40, 150])  # every pair compared (40 disks), the grid (150)
def test_near_pairs_match_brute_force(n1, monkeypatch):
    rng = np.random.default_rng(5)
    monkeypatch.setattr(dp, "PAIR_CHUNK", 97)  # many chunks, a cell's candidates split among them
    monkeypatch.setattr(dp, "POINT_CHUNK", 2 * n1)  # two shapes per group
    for points in clouds(rng, n1, 5):
        for rows in ([0, 2, 3, 4], [1, 2, 3, 4]):  # gathered shapes, consecutive (sliced) ones
            for reach in (1.0, 2.5):
                want = brute_pairs(points, rows, reach)
                assert found_pairs(points, rows, reach) == want
    assert len(brute_pairs(clouds(rng, n1, 1)[1], [0], 1.0)) > n1  # the cluster has many near pairs


@pytest.mark.slow
def test_a_long_robots_check_needs_memory_for_its_disks_not_its_pairs():
    # 3,001 disks: 4.5 million pairs. Listing them (indices, differences) took 365 MB; the grid
    # compares only disks in neighbouring cells. At this pull the 1,500 mm robot curls up so that
    # thousands of far disks pass through each other (a real search, not an empty one).
    robot = Robot(L0=1500, n=3000, a=5, holes=12)
    profile = solve(robot, robot.routing([30, 0, -30] * 1000), 1700.0)
    tracemalloc.start()
    try:
        check = check_shapes(robot, profile.points, profile.frames, keep=10**6)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 40e6
    # the pairs that meet, by the exact thin-disk test on every pair closer than the disks' reach
    pts, normals, radius = profile.points, profile.frames[:, :, 2], 1.25 * robot.a
    meet = []
    for i in range(len(pts) - 2):
        j = np.arange(i + 2, len(pts))
        j = j[np.linalg.norm(pts[j] - pts[i], axis=1) < 2 * radius]
        hit = thin_disks_intersect(
            np.broadcast_to(pts[i], (len(j), 3)), np.broadcast_to(normals[i], (len(j), 3)), pts[j], normals[j], radius
        )
        meet += [(i, int(b)) for b in j[hit]]
    assert len(meet) > 1000
    assert check.far_count[0] == len(meet)
    assert sorted((a, b) for _, a, b in check.far_pairs.tolist()) == meet
    short = check_shapes(robot, profile.points, profile.frames)  # the warnings keep the first 8
    assert short.far_pairs[:, 1:].tolist() == [list(m) for m in meet[:8]]
    assert f"{len(meet)} pair(s) of disks pass through each other" in short.warnings(0)[-1]
