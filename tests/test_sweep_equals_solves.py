"""A batched sweep is the single solves stacked: the batch (many problems a call, the problems
of -phi solved as mirrors of those of phi) gives every pull the shape a solve of that pull
alone gives (a handful of problems, another code path), in any order, repeats included."""

from __future__ import annotations

import numpy as np
import pytest

import cablebot
from cablebot.kinematic.segment import DEFAULT_OPTIONS, newton, undeformed_length
from cablebot.robot.cabling import Cable

TOL = 1e-9  # mm


def random_case(rng):
    holes = int(rng.integers(3, 17))
    n = int(rng.integers(1, 13))
    robot = cablebot.Robot(L0=float(rng.uniform(20, 400)), n=n, a=float(rng.uniform(1, 12)), holes=holes)
    largest = (holes - 1) // 2  # |phi| < 180 degrees
    phi = [360.0 / holes * int(k) for k in rng.integers(-largest, largest + 1, size=n)]
    return robot, robot.routing(phi)


@pytest.mark.parametrize("seed", range(6))
def test_a_sweep_equals_single_solves_at_random_unsorted_and_repeated_pulls(seed):
    rng = np.random.default_rng(2500 + seed)
    robot, routing = random_case(rng)
    top = cablebot.max_pull(robot, routing)
    pulls = rng.uniform(0.0, top, size=40)
    pulls = np.concatenate([pulls, [0.0, top], pulls[:5], [top]])  # repeats, the ends, unsorted
    rng.shuffle(pulls)
    sweep = cablebot.solve_pulls(robot, routing, pulls)
    assert np.abs(sweep.residuals).max() <= TOL
    for i, pull in enumerate(pulls):
        alone = cablebot.solve(robot, routing, float(pull))
        for got, want in ((sweep.points, alone.points), (sweep.holes, alone.holes), (sweep.frames, alone.frames)):
            gap = np.abs(got[i] - want).max()
            assert gap <= TOL * max(1.0, robot.L0 / 100), (seed, float(pull), gap)
    # and the several-cables solver (no branch trace, no mirrors) at a few of them: another
    # Newton path stopping at a KKT residual of 1e-10 per segment, up to 12 segments levered
    for pull in pulls[:3]:
        general = cablebot.solve_cables(robot, (Cable("A", 0, routing),), {"A": float(pull)})
        i = int(np.flatnonzero(pulls == pull)[0])
        assert np.abs(general.points - sweep.points[i]).max() <= 10 * TOL * max(1.0, robot.L0 / 100)
    # a repeated pull is the same problem from the same start: the same numbers
    for i, j in [(k, m) for k in range(len(pulls)) for m in range(k) if pulls[k] == pulls[m]]:
        assert np.array_equal(sweep.points[i], sweep.points[j])


def test_the_problem_of_minus_phi_is_the_mirror_of_that_of_phi_bit_for_bit():
    # the batch solves phi once and mirrors it for -phi: this is why that is exact
    rng = np.random.default_rng(7)
    l0, a = 20.0, 8.0
    phi = np.radians(rng.choice([30.0, 60.0, 90.0, 150.0], size=400))
    length = undeformed_length(phi, l0, a) * rng.uniform(0.5, 1.0, size=400)
    start = np.stack([rng.uniform(-0.3, 0.3, 400), rng.uniform(-0.3, 0.3, 400), rng.uniform(-1, 1, 400)], axis=1)
    lam = rng.uniform(-1.0, 1.0, size=400)
    mirror = np.array([1.0, -1.0, -1.0])
    plus = newton(phi, length, l0, a, start, lam, DEFAULT_OPTIONS)
    minus = newton(-phi, length, l0, a, start * mirror, lam, DEFAULT_OPTIONS)
    assert plus.converged.mean() > 0.5  # mostly solved: the comparison covers full solves
    same = np.isfinite(plus.x).all(axis=1)
    assert np.array_equal(plus.x[same] * mirror, minus.x[same])
    assert np.array_equal(plus.lam[same], minus.lam[same])
    assert np.array_equal(plus.iterations, minus.iterations)
    assert np.array_equal(plus.natural, minus.natural)


@pytest.mark.parametrize("seed", range(3))
def test_a_dense_sweep_polished_between_solved_neighbours_equals_single_solves(seed):
    # past _POLISH_FROM distinct pulls a batch solves every _COARSE-th from the traced branch
    # and polishes the rest from between those: the same points as each pull's own solve
    rng = np.random.default_rng(2600 + seed)
    robot, routing = random_case(rng)
    top = cablebot.max_pull(robot, routing)
    pulls = np.concatenate([np.linspace(0.0, top, 90), rng.uniform(0.0, top, size=10)])
    rng.shuffle(pulls)
    sweep = cablebot.solve_pulls(robot, routing, pulls)
    assert np.abs(sweep.residuals).max() <= TOL
    for i, pull in enumerate(pulls):
        alone = cablebot.solve(robot, routing, float(pull))
        gap = max(np.abs(sweep.points[i] - alone.points).max(), np.abs(sweep.frames[i] - alone.frames).max())
        assert gap <= TOL * max(1.0, robot.L0 / 100), (seed, float(pull), gap)


@pytest.mark.parametrize(
    ("routing", "pulls"),
    [
        ("paper_mixed.yaml", {"cable": [3.0, 0.0, 12.5, 7.25]}),  # the one-cable solver, fed the column
        ("two_cables.yaml", {"A": [0.0, 1.0, 2.0], "B": [1.5, 1.5, 0.5]}),  # several cables: step by step
    ],
)
def test_steps_as_columns_give_the_shapes_of_the_same_steps_as_dicts(routing, pulls):
    from pathlib import Path

    from cablebot.api.models import StepColumns

    spec = cablebot.load(Path(__file__).resolve().parents[1] / "routings" / routing)
    if list(pulls) == ["cable"]:
        pulls = {spec.names[0]: pulls["cable"]}
    columns = StepColumns(pulls)
    rows = [({n: float(v[i]) for n, v in pulls.items()}, {}) for i in range(len(next(iter(pulls.values()))))]
    assert columns.rows() == rows and [columns[i] for i in range(len(rows))] == rows
    assert columns[1:].rows() == rows[1:] and len(columns[1:]) == len(rows) - 1
    got, want = spec.sweep_steps(columns), spec.sweep_steps(rows)
    assert np.array_equal(got.points, want.points) and np.array_equal(got.normals, want.normals)
    for a, b in zip(got, want, strict=True):
        assert a.pulls_mm == b.pulls_mm and a.cables == b.cables
        assert all(np.array_equal(a.holes[n], b.holes[n]) for n in b.holes)


def test_step_columns_of_different_lengths_are_refused():
    from cablebot.api.models import StepColumns

    with pytest.raises(cablebot.InputError, match="different lengths"):
        StepColumns({"a": [1.0, 2.0]}, {"b": [1.0]})
