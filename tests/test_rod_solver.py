"""The rod solver's shortcuts against plain dense linear algebra: the factored Woodbury solve
and the block positive-definiteness test against numpy on the dense Jacobian, and the chord
Newton (a Jacobian reused over several steps) against a fresh dense Newton solve of the same
equations, from the straight robot."""

import numpy as np
import pytest

from cablebot import Robot
from cablebot.kinematic.cables import Cable
from cablebot.robot.loads import DiskForce, Loads
from cablebot.rod import RodModel, equations, solve_rod_cables
from cablebot.rod.linear import Jacobian, _inverse

SMALL = Robot(100, 4, 6, 12, E=54000, backbone_diameter=1.4)
THREE = (
    Cable("A", 0, SMALL.routing([30, 0, -30, 30])),
    Cable("B", 3, SMALL.routing(0), end_disk=2),
    Cable("C", 7, SMALL.routing(-30)),
)
EVERY_LOAD = Loads(
    tip_force_N=(0.1, -0.2, 0.05),
    tip_moment_Nmm=(3, -2, 1),
    gravity_m_s2=(0, -9.81, 0),
    backbone_mass_g=3,
    disk_mass_g=0.5,
    disk_forces=(DiskForce(2, (0, 0.1, 0)),),
)


def loaded_jacobian():
    """The Jacobian and the length gradient of cable A at a bent state with every kind of load."""
    model = RodModel(SMALL, THREE, EVERY_LOAD, 3)
    eq = equations.Equations(model.grid, model.problem({"A": 2.0}, {"C": 1.5}))
    u = np.random.default_rng(1).normal(size=(model.grid.count, 3)) * 0.01
    tensions = np.array([0.7, 0.3, 0.5]) * 1e-2
    shape, _, grads, _ = eq.evaluate(u, tensions, 1.0)
    return eq.jacobian(shape, tensions, 1.0), grads[:1].reshape(1, -1)


def test_the_blocks_inverse_by_halves_is_the_inverse():
    rng = np.random.default_rng(4)
    blocks = rng.normal(size=(5, 60, 60)) + 8 * np.eye(60)  # unsymmetric, as with a tip moment
    assert np.abs(_inverse(blocks) @ blocks - np.eye(60)).max() < 1e-13
    # a singular first half (an indefinite block of a loaded rod can have one): numpy's whole inverse
    swap = np.zeros((60, 60))
    swap[:30, 30:], swap[30:, :30] = np.eye(30), np.eye(30)
    assert np.abs(np.linalg.inv(swap[None]) - _inverse(swap[None])).max() == 0
    assert np.abs(_inverse(swap[None])[0] @ swap - np.eye(60)).max() < 1e-15


def test_the_factored_solve_is_a_dense_solve():
    jac, _ = loaded_jacobian()
    dense = jac.dense()
    rhs = np.random.default_rng(2).normal(size=(dense.shape[0], 3))
    expected = np.linalg.solve(dense, rhs)
    assert np.abs(jac.solve(rhs) - expected).max() < 1e-10 * np.abs(expected).max()
    jac.factor()
    assert np.abs(jac.solve(rhs) - expected).max() < 1e-10 * np.abs(expected).max()
    assert jac.sign == np.linalg.slogdet(dense)[0]


@pytest.mark.parametrize("penalised", [False, True])
def test_the_block_cholesky_decides_positive_definiteness_as_a_dense_one(penalised):
    jac, gmat = loaded_jacobian()
    dense = jac.dense()
    weight = 1e2 / np.abs(gmat).max() ** 2 if penalised else 0.0
    sym = 0.5 * (dense + dense.T) + weight * gmat.T @ gmat
    eig = np.linalg.eigvalsh(sym)
    gap = eig[1] - eig[0]
    eye = np.eye(jac.blocks.shape[1])
    seen = []
    for shift in (eig[0] - 0.5 * gap, eig[0] + 0.5 * gap, 0.5 * (eig[5] + eig[6]), eig[0] - 10 * abs(eig[0])):
        shifted = Jacobian(jac.blocks - shift * eye, jac.rows, jac.omega, jac.omega_t, jac.cols)
        try:
            np.linalg.cholesky(sym - shift * np.eye(len(sym)))
            dense_says = True
        except np.linalg.LinAlgError:
            dense_says = False
        assert shifted.positive_definite(gmat, weight) == dense_says == (shift < eig[0])
        seen.append(dense_says)
    assert True in seen and False in seen


PAPER = Robot(180, 9, 8, 12)
TWO = Robot(200, 10, 8, 12, E=54000, backbone_diameter=1.4, nu=0.3)
CASES = {
    "one cable, mixed routing": (
        PAPER,
        (Cable("cable", 0, PAPER.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])),),
        {"cable": 10.0},
        {},
        Loads(),
    ),
    "three cables, every load": (SMALL, THREE, {"A": 2.0}, {"C": 1.5}, EVERY_LOAD),
    "two sections, six cables": (
        TWO,
        tuple(Cable(f"c{h}", h, TWO.routing(0), end_disk=5 if h in (3, 7, 11) else None) for h in (3, 11, 7, 1, 5, 9)),
        {"c3": 2.0, "c5": 3.0},
        {"c9": 0.5},
        Loads(tip_force_N=(0, 0.01, -0.02)),
    ),
    "tension only, a large bend": (
        TWO,
        (Cable("A", 0, TWO.routing([30, 30, 0, 0, -30, -30, 0, 30, 0, 0])), Cable("B", 6, TWO.routing(0), end_disk=7)),
        {},
        {"A": 30.0},
        Loads(),
    ),
}


def dense_newton(model, problem, active):
    """Newton on the same equations with the full KKT matrix built densely every step, from the
    straight robot with the full loads; returns the disk centres and the tensions."""
    eq = equations.Equations(model.grid, problem)
    grid = model.grid
    idx = np.flatnonzero(active)
    targets = grid.rest_lengths - problem.pulls
    u = np.zeros((grid.count, 3))
    tensions = np.where(problem.held, 0.0, problem.tensions)
    for _ in range(30):
        shape, residual, grads, scale = eq.evaluate(u, tensions, 1.0)
        gaps = shape.lengths(grid)[idx] - targets[idx]
        if max(np.abs(residual).max() / scale, np.abs(gaps).max(initial=0.0)) < 1e-13:
            return shape.p[grid.disk_nodes], tensions
        jac = eq.jacobian(shape, tensions, 1.0).dense()
        g = grads[idx].reshape(len(idx), u.size)
        kkt = np.block([[jac, g.T], [g, np.zeros((len(idx), len(idx)))]])
        step = np.linalg.solve(kkt, -np.concatenate([residual.ravel(), gaps]))
        u = u + step[: u.size].reshape(u.shape)
        tensions = tensions.copy()
        tensions[idx] += step[u.size :]
    raise AssertionError("dense Newton did not converge")


@pytest.mark.parametrize("name", CASES)
def test_the_chord_newton_lands_on_the_fresh_dense_newton_solution(name, monkeypatch):
    robot, cables, pulls, tensions, loads = CASES[name]
    builds = []
    jacobian = equations.Equations.jacobian
    monkeypatch.setattr(equations.Equations, "jacobian", lambda self, *a: builds.append(1) or jacobian(self, *a))
    rod = solve_rod_cables(robot, cables, pulls, tensions, loads)
    monkeypatch.undo()
    assert rod.iterations > len(builds)  # some steps reused a Jacobian
    model = RodModel(robot, cables, loads)
    points, expected = dense_newton(model, model.problem(pulls, tensions), rod.state.active)
    assert np.abs(rod.points - points).max() < 1e-9
    got = np.array([c.tension for c in rod.cables.values()]) / (robot.bending_stiffness or 1.0)
    assert np.abs(got - expected).max() <= 1e-9 * np.abs(expected).max()
    assert rod.max_residual_mm < 1e-9
