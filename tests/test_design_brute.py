"""design against brute force: every routing of two small robots, every pull.

The brute force shares nothing with the search but the forward solver: each allowed angle's
segment is solved on a dense grid of shortening ratios (branch.solve_on_branch), every routing
is composed at every grid ratio (plain matrix products here), and the routings whose grid
error comes within the grid's own resolution of the best are refined continuously with
scipy's bounded Brent on kinematics.solve.
"""

import numpy as np
import pytest

from cablebot import Robot, max_pull, solve
from cablebot.inverse.design import design
from cablebot.inverse.halves import allowed_angles
from cablebot.inverse.reach import Target
from cablebot.kinematic.branch import natural_branches, solve_on_branch
from cablebot.kinematic.forward import DEFAULT_OPTIONS, largest_physical_pull
from cablebot.kinematic.segment import chord_and_rotation, undeformed_length

GRID = 300
ROBOTS = {"n4_8holes": Robot(80, 4, 8, 8), "n4_12holes": Robot(80, 4, 8, 12)}


def _rz(phi):
    c, s = np.cos(phi), np.sin(phi)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def _tables(robot, phi, la, ends, ratios_of):
    """Segment transforms (rotation, shift) of angle h at the ratios ratios_of[h], on the natural branch."""
    out = {}
    for h, ratios in ratios_of.items():
        x, _, _ = solve_on_branch(phi[h : h + 1], la[h : h + 1], ratios, robot.l0, robot.a, DEFAULT_OPTIONS)
        c, q = chord_and_rotation(x[0])
        out[h] = (_rz(phi[h]) @ q, robot.l0 * c @ _rz(phi[h]).T)
    return out


def tips_and_normals(robot, phi, la, ends, rows, ratios):
    """Tips (C, M, 3) and tip normals (C, M, 3) of routings rows (C, n) at their own ratios
    (C, M); NaN below a branch end."""
    flat = ratios.ravel()
    uniq, inv = np.unique(flat, return_inverse=True)
    inv = inv.reshape(ratios.shape)
    tables = _tables(robot, phi, la, ends, {h: uniq[uniq >= ends[h]] for h in np.unique(rows)})
    frame = np.broadcast_to(np.eye(3), ratios.shape + (3, 3))
    tip = np.zeros(ratios.shape + (3,))
    for k in range(robot.n):
        r_k = np.full(ratios.shape + (3, 3), np.nan)
        s_k = np.full(ratios.shape + (3,), np.nan)
        for h in np.unique(rows[:, k]):
            mine = rows[:, k] == h
            valid = uniq >= ends[h]
            pos = np.cumsum(valid) - 1  # index into the angle's table
            idx = inv[mine]
            ok = valid[idx]
            rr, ss = np.full(idx.shape + (3, 3), np.nan), np.full(idx.shape + (3,), np.nan)
            rr[ok], ss[ok] = tables[h][0][pos[idx[ok]]], tables[h][1][pos[idx[ok]]]
            r_k[mine], s_k[mine] = rr, ss
        tip = tip + np.einsum("cmij,cmj->cmi", frame, s_k)
        frame = frame @ r_k
    return tip, frame[..., :, 2]


def _errors(robot, phi, la, ends, rows, ratios, target):
    """Errors (C, M) from a Target, by its definition, and how far the features move (C, M - 1);
    inf and 0 below a branch end."""
    tip, normal = tips_and_normals(robot, phi, la, ends, rows, ratios)
    f = tip if target.normal is None else np.concatenate([tip, target.weight_mm * normal], axis=-1)
    e = np.linalg.norm(f - target.vector, axis=-1)
    moves = np.linalg.norm(np.diff(f, axis=1), axis=-1)
    return np.where(np.isnan(e), np.inf, e), np.where(np.isnan(moves), 0.0, moves)


def _beside(e, moves):
    """Each row's best grid error, its index and how far the features move in the grid steps
    beside it."""
    side = np.maximum(np.pad(moves, ((0, 0), (1, 0))), np.pad(moves, ((0, 0), (0, 1))))
    j = e.argmin(axis=1)
    cols = np.arange(len(e))
    return e[cols, j], j, side[cols, j]


def _zoomed(robot, phi, la, ends, rows, grids, j, best_e, target, zooms, samples):
    """Each row's best error (R,) zoomed in around its best grid index j on its grid (R, M)."""
    cols = np.arange(len(rows))
    lo = grids[cols, np.maximum(j - 1, 0)]
    hi = grids[cols, np.minimum(j + 1, grids.shape[1] - 1)]
    best_e = best_e.copy()
    for _ in range(zooms):
        rr = lo[:, None] + (hi - lo)[:, None] * np.linspace(0, 1, samples)[None, :]
        e, _ = _errors(robot, phi, la, ends, rows, rr, target)
        at = e.argmin(axis=1)
        best_e = np.minimum(best_e, e[cols, at])
        width = (hi - lo) / (samples - 1)
        lo, hi = np.maximum(rr[cols, at] - width, lo), np.minimum(rr[cols, at] + width, hi)
    return best_e


def brute_force(robot, targets, phis=None, zooms=8, samples=13):
    """The smallest tip error over every routing and pull for each target (3,), with its routing."""
    return [best[0] for best in brute_force_best(robot, targets, 1, phis, zooms, samples)]


def brute_force_best(robot, targets, k, phis=None, zooms=8, samples=13, physical=False):
    """The k smallest errors of distinct routings over every pull for each target (a tip (3,)
    or a Target), each with its routing, best first: every routing on a dense ratio grid, then
    every routing that could still be among the k best zoomed in on around its best grid ratio
    (samples points a level, zooms levels). With ``physical``, each routing's pulls only up to
    its largest physical pull (the constraint's definition), taken for the routings in the
    order of their best without it until no other could enter the list."""
    targets = [t if isinstance(t, Target) else Target(tip_mm=t) for t in targets]
    phis = allowed_angles(robot) if phis is None else np.asarray(phis, dtype=float)
    phi = np.radians(phis)
    la = undeformed_length(phi, robot.l0, robot.a)
    ends = np.array([b.end for b in natural_branches(tuple(phi.tolist()), robot.l0, robot.a, DEFAULT_OPTIONS)])
    r_min = max(ends.min(), 1e-9)
    ratios = np.unique(
        np.concatenate(
            [np.linspace(r_min, 1.0, GRID), ends[ends >= r_min], r_min + (1 - r_min) * np.geomspace(1e-7, 1, 60)]
        )
    )
    count = len(phi) ** robot.n
    digits = np.array(np.unravel_index(np.arange(count), (len(phi),) * robot.n)).T  # (C, n)
    grid_best = np.full((len(targets), count), np.inf)
    grid_at = np.zeros((len(targets), count), dtype=int)
    grid_step = np.zeros((len(targets), count))
    for start in range(0, count, 1500):
        rows = digits[start : start + 1500]
        grids = np.broadcast_to(ratios, (len(rows), len(ratios)))
        for t, target in enumerate(targets):
            e, moves = _errors(robot, phi, la, ends, rows, grids, target)
            best = _beside(e, moves)
            grid_best[t, start : start + 1500], grid_at[t, start : start + 1500], grid_step[t, start : start + 1500] = (
                best
            )
    results = []
    for t, target in enumerate(targets):
        if physical:
            best_e, close = _physical_best(
                robot, phis, phi, la, ends, digits, ratios, grid_best[t] - grid_step[t], target, k, zooms, samples
            )
        else:
            # a routing's best lies beside its best grid point, within a grid step of it
            kth = np.partition(grid_best[t], k - 1)[k - 1]
            close = np.flatnonzero(grid_best[t] - grid_step[t] <= kth)
            grids = np.broadcast_to(ratios, (len(close), len(ratios)))
            best_e = _zoomed(
                robot,
                phi,
                la,
                ends,
                digits[close],
                grids,
                grid_at[t, close],
                grid_best[t, close],
                target,
                zooms,
                samples,
            )
        order = np.argsort(best_e, kind="stable")[:k]
        results.append([(float(best_e[i]), tuple(float(phis[h]) for h in digits[close[i]])) for i in order])
    return results


def _physical_best(robot, phis, phi, la, ends, digits, ratios, lower, target, k, zooms, samples, batch=24):
    """Physical bests (errors, routing indices) of the routings in the order of ``lower`` (each
    one's best without the constraint, about), until the k-th found is below every routing left."""
    order = np.argsort(lower, kind="stable")
    found_e, found_i = [], []
    base = (ratios - ratios[0]) / (1.0 - ratios[0])  # the grid's shape, mapped onto [r_low, 1]
    for start in range(0, len(order), batch):
        if len(found_e) >= k and np.sort(found_e)[k - 1] < lower[order[start]]:
            break
        idx = order[start : start + batch]
        rows = digits[idx]
        limits = [largest_physical_pull(robot, robot.routing([float(phis[h]) for h in row])) for row in rows]
        r_low = 1.0 - np.array(limits) / la[rows].sum(axis=1)
        grids = r_low[:, None] + (1.0 - r_low)[:, None] * base[None, :]
        e, moves = _errors(robot, phi, la, ends, rows, grids, target)
        best, j, _ = _beside(e, moves)
        found_e += list(_zoomed(robot, phi, la, ends, rows, grids, j, best, target, zooms, samples))
        found_i += list(idx)
    return np.array(found_e), np.array(found_i)


def _targets(robot):
    """Tips of known routings at a small, a middle and a nearly largest pull, and an unreachable point."""
    routing = robot.routing([45, 90, -45, 0]) if robot.holes == 8 else robot.routing([30, 90, -60, 0])
    limit = max_pull(robot, routing)
    return {
        "small pull": solve(robot, routing, 0.02 * limit).tip,
        "middle pull": solve(robot, routing, 0.5 * limit).tip,
        "near the largest pull": solve(robot, routing, 0.97 * limit).tip,
        "unreachable": np.array([120.0, -40.0, 30.0]),
    }


#: Each brute force takes 20 to 30 s: heavy cross-checks for the slow set (.ci/run runs it); the
#: fast set keeps the brute force over an allowed set, below.
@pytest.fixture(scope="module", params=[pytest.param(name, marks=[pytest.mark.slow]) for name in ROBOTS])
def case(request):
    robot = ROBOTS[request.param]
    targets = _targets(robot)
    return robot, targets, brute_force(robot, list(targets.values()))


def test_design_is_the_brute_force_optimum(case):
    robot, targets, brute = case
    for (name, target), (best, phi) in zip(targets.items(), brute, strict=True):
        result = design(robot, target, top=1)
        first = result.candidates[0]
        assert result.certified, name
        assert abs(first.error_mm - best) <= 1e-6, (name, first.error_mm, best, first.routing.phi_deg, phi)
        # the answer is an ordinary solve of its routing at its pull
        assert np.linalg.norm(solve(robot, first.routing, first.pull_mm).tip - target) == pytest.approx(
            first.error_mm, abs=1e-9
        )
        if name != "unreachable":
            assert best < 1e-6  # a target built from a known routing is met


def test_design_with_an_allowed_set_is_the_brute_force_optimum_over_that_set():
    robot = ROBOTS["n4_8holes"]
    target = np.array([25.0, 20.0, 60.0])
    ((best, _),) = brute_force(robot, [target], phis=[0, 45, -45])
    result = design(robot, target, top=2, phis_deg=[0, 45, -45])
    assert all(p in (0, 45, -45) for c in result.candidates for p in c.routing.phi_deg)
    assert result.certified and abs(result.candidates[0].error_mm - best) <= 1e-6


def _assert_the_k_best(robot, target, k, phis=None, brute=None):
    """design's top k equals the brute force's k best, error by error, in order (1e-6 mm), and
    each design routing's error is its own (a routing tied with another within 1e-6 may swap)."""
    brute = brute_force_best(robot, [target], k, phis)[0] if brute is None else brute[:k]
    goal = target if isinstance(target, Target) else Target(tip_mm=target)
    result = design(robot, target=goal, top=k, phis_deg=phis)
    got = [c.error_mm for c in result.candidates]
    want = [e for e, _ in brute]
    assert len(got) == len(want) == k
    assert np.allclose(got, want, atol=1e-6), (got, want, [c.routing.phi_deg for c in result.candidates], brute)
    assert result.certified_ranks == k and all(c.certified for c in result.candidates)
    assert len({c.routing.phi_deg for c in result.candidates}) == k  # distinct routings
    for c in result.candidates:  # each an ordinary solve of its routing at its pull
        shape = solve(robot, c.routing, c.pull_mm)
        assert goal.error(shape.points, shape.frames) == pytest.approx(c.error_mm, abs=1e-9)


@pytest.mark.slow  # the brute force over 64,000 routings takes about 25 s
def test_the_top_k_are_the_k_best_of_a_robot_with_40_holes():
    robot = Robot(60, 3, 8, 40)
    routing = robot.routing([27, -99, 45])
    target = solve(robot, routing, 0.6 * max_pull(robot, routing)).tip + np.array([1.0, 0.5, -0.5])
    brute = brute_force_best(robot, [target], 8)[0]  # the 8 best; the 1 and 5 best lead it
    for k in (1, 5, 8):
        _assert_the_k_best(robot, target, k, brute=brute)


@pytest.mark.slow
def test_the_top_k_are_the_k_best_for_a_pose_target():
    robot = ROBOTS["n4_8holes"]
    shape = solve(robot, robot.routing([45, 90, -45, 0]), 9.0)
    tilt = _rz(np.radians(30.0)) @ np.array([0.3, 0.0, 1.0])  # a normal no shape near the tip has
    target = Target(tip_mm=shape.tip + np.array([0.5, -1.0, 0.0]), normal=tilt, weight_mm=20.0)
    brute = brute_force_best(robot, [target], 8)[0]
    for k in (1, 5, 8):
        _assert_the_k_best(robot, target, k, brute=brute)


@pytest.mark.slow
@pytest.mark.parametrize(
    "target",
    [np.array([40.0, 0.0, 10.0]), np.array([30.0, 20.0, 55.0])],
    ids=["the checks change the list", "they do not"],
)
def test_the_physical_top_k_are_the_k_best_physical_shapes_or_say_by_how_much_not(target):
    """A certified rank is the brute force's (every routing, each up to its largest physical
    pull); an uncertified one is no better than the brute force's and its gap covers the
    difference."""
    robot = ROBOTS["n4_8holes"]
    k = 5
    brute = [e for e, _ in brute_force_best(robot, [target], k, physical=True)[0]]
    result = design(robot, target, top=k, physical=True)
    assert len(result.candidates) == k
    for c, want in zip(result.candidates, brute, strict=True):
        assert c.pull_mm <= largest_physical_pull(robot, c.routing) + 1e-9
        assert c.error_mm >= want - 1e-6
        assert c.error_mm - c.gap_mm <= want + 1e-6
        if c.certified:
            assert c.error_mm == pytest.approx(want, abs=1e-6)
    assert result.certified_ranks == k  # both within the longer lists the search tries


@pytest.mark.parametrize("k", [pytest.param(1, marks=pytest.mark.slow), 5, pytest.param(8, marks=pytest.mark.slow)])
def test_the_top_k_are_the_k_best_of_a_small_robot(k):
    robot = Robot(60, 3, 8, 8)
    target = solve(robot, robot.routing([45, -90, 0]), 6.0).tip + np.array([1.5, -0.5, 0.0])
    _assert_the_k_best(robot, target, k)


@pytest.mark.slow
@pytest.mark.parametrize("k", [1, 5, 8])
@pytest.mark.parametrize(
    "robot,target,phis",
    [
        (Robot(80, 4, 8, 12), np.array([-4.377229534232615, -31.16381668762208, 81.97322425495152]), None),
        (Robot(100, 5, 8, 12), np.array([23.352590613970996, 0, 96.49307429590858]), [0, 30, -30, 90]),
        (Robot(80, 4, 8, 8), np.array([25.0, 20.0, 60.0]), None),
    ],
    ids=["issue-case-1", "issue-case-2", "n4_8holes"],
)
def test_the_top_k_are_the_k_best(robot, target, phis, k):
    """The two cases where the list once skipped better routings, and another robot."""
    _assert_the_k_best(robot, target, k, phis)
