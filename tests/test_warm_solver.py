"""The warm solver of a control loop (``Spec.solver``) and the rod's tip Jacobian.

References: ``Spec.solve`` from the unloaded robot (the one path) for every step, and central
differences of independent solves for the Jacobians.
"""

from __future__ import annotations

import numpy as np
import pytest

import cablebot
from cablebot.api.models import branches_of
from cablebot.errors import InputError
from tests.marks import first_fast

ROBOT = "routings/two_section.yaml"  # with its 2 g payload


def central(spec, model, pulls, tensions, name, h, elements=4):
    """d tip / d input of ``name`` by central differences of solves from the unloaded robot."""

    def tip(d):
        p, t = dict(pulls), dict(tensions)
        (p if name in p else t)[name] += d
        return spec.solve(p or None, t or None, model=model, elements=elements if model == "mechanics" else None).tip

    return (tip(h) - tip(-h)) / (2 * h)


@pytest.mark.parametrize(
    ("friction", "pulls", "tensions"),
    first_fast(
        [
            (None, {}, {"s1a": 0.5, "s2b": 0.3}),
            (None, {"s1a": 2.0}, {"s2b": 0.3}),
            (0.1, {}, {"s1a": 0.5, "s2b": 0.3}),
            (0.1, {"s1a": 2.0}, {"s2b": 0.3}),
        ]
    ),
)
def test_rod_jacobian_against_central_differences(friction, pulls, tensions):
    spec = cablebot.load(ROBOT).with_friction(friction)
    solver = spec.solver(model="mechanics", elements=4)
    solver.step(pulls, tensions)
    jacobian = solver.jacobian()
    assert set(jacobian) == set(pulls) | set(tensions)
    for name, column in jacobian.items():
        reference = central(spec, "mechanics", pulls, tensions, name, 1e-4)
        assert np.abs(column - reference).max() <= 1e-6 * np.abs(reference).max()


def test_kinematic_jacobian_against_central_differences():
    spec = cablebot.load("routings/two_cables.yaml")
    solver = spec.solver()
    pulls = {"A": 2.0, "B": 3.0}
    solver.step(pulls)
    for name, column in solver.jacobian().items():
        reference = central(spec, "kinematic", pulls, {}, name, 1e-5)
        assert np.abs(column - reference).max() <= 1e-6 * np.abs(reference).max()


def test_rod_steps_equal_solves():
    """Each warm step lands on the equilibrium a solve from the unloaded robot finds."""
    spec = cablebot.load(ROBOT)
    solver = spec.solver(model="mechanics", elements=4)
    for t in (0.1, 0.4, 0.2, 0.2, 0.6):
        tensions = {"s1a": t, "s2b": 0.3}
        shape = solver.step(tensions=tensions)
        reference = spec.solve(tensions=tensions, model="mechanics", elements=4)
        assert np.abs(shape.points - reference.points).max() < 1e-9
        assert shape.tensions == tensions and solver.shape is shape


def test_kinematic_steps_equal_solves():
    spec = cablebot.load("routings/two_cables.yaml")
    solver = spec.solver()
    for a, b in ((0.0, 1.0), (2.0, 1.5), (4.0, 0.0)):
        shape = solver.step({"A": a, "B": b})
        assert np.abs(shape.points - spec.solve({"A": a, "B": b}).points).max() < 1e-9


def test_friction_branch_follows_each_cable():
    """Pulling one cable while releasing another puts each on its own branch, as a solve on
    that cable's branch says: 0 -> 10 -> 5 of one cable ends on the releasing branch."""
    spec = cablebot.load(ROBOT).with_friction(0.1)
    solver = spec.solver(model="mechanics", elements=4)
    for t in (0.0, 0.5, 0.25):
        shape = solver.step(tensions={"s1a": t})
    released = spec.solve(tensions={"s1a": 0.25}, model="mechanics", elements=4, unloading=True)
    pulled = spec.solve(tensions={"s1a": 0.25}, model="mechanics", elements=4)
    assert np.abs(shape.points - released.points).max() < 1e-6
    assert np.abs(shape.points - pulled.points).max() > 1e-3


def test_branches_of():
    steps = [({"A": v}, {"T": t}) for v, t in ((0, 0), (5, 1), (5, 0.5), (2, 0.5), (2, 2))]
    assert branches_of(steps) == [
        {"A": "loading", "T": "loading"},
        {"A": "loading", "T": "loading"},
        {"A": "loading", "T": "unloading"},
        {"A": "unloading", "T": "unloading"},
        {"A": "unloading", "T": "loading"},
    ]


def test_refuses():
    spec = cablebot.load(ROBOT)
    solver = spec.solver(model="mechanics", elements=4)
    with pytest.raises(InputError, match="step"):
        solver.jacobian()
    solver.step(tensions={"s1a": 0.2})
    with pytest.raises(InputError, match="same cables"):
        solver.step(pulls={"s1a": 1.0})
    with pytest.raises(InputError, match="no forces"):
        spec.solver()  # the payload needs the rod
    with pytest.raises(InputError, match="rod solver"):
        cablebot.load("routings/two_cables.yaml").solver(elements=4)


@pytest.mark.parametrize(
    ("friction", "held"),
    first_fast([(None, False), (None, True), (0.1, True)]),
)
def test_warm_steps_equal_cold_solves_after_many_steps(monkeypatch, friction, held):
    """Chord steps on a reused factored Jacobian land where a cold solve does; a big jump falls
    back to the full continuation (fresh Jacobians) and lands there too."""
    from cablebot.rod.model import RodModel

    spec = cablebot.load(ROBOT).with_friction(friction)
    full = []
    solve_path = RodModel.solve_path

    def counted(self, *args, **kwargs):
        full.append(1)
        return solve_path(self, *args, **kwargs)

    monkeypatch.setattr(RodModel, "solve_path", counted)
    solver = spec.solver(model="mechanics", elements=4)

    def inputs(t):
        pulls = {"s1a": 1.0 + 0.5 * t} if held else {}
        return pulls, {"s2b": 0.1 + 0.05 * t, **({} if held else {"s1a": 0.3 + 0.1 * t})}

    steps = [*np.linspace(0.0, 1.0, 40), 150.0, 150.01]  # many small moves, a big jump, a small one
    for k, t in enumerate(steps):
        pulls, tensions = inputs(t)
        before = len(full)
        shape = solver.step(pulls, tensions)
        if k in (0, len(steps) - 2):
            assert len(full) == before + 1  # the first step and the jump: the full continuation
        else:
            assert len(full) == before  # a chord step on the last factor
        if k in (20, 39, len(steps) - 2, len(steps) - 1):
            monkeypatch.setattr(RodModel, "solve_path", solve_path)
            cold = spec.solve(pulls or None, tensions, model="mechanics", elements=4)
            monkeypatch.setattr(RodModel, "solve_path", counted)
            assert np.abs(shape.points - cold.points).max() < 1e-9
            for name in cold.cables:
                assert shape.cables[name].tension == pytest.approx(cold.cables[name].tension, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("still", [0, 2])
def test_smooth_inputs_cost_one_residual_a_step(monkeypatch, still):
    """Inputs sampled from a smooth path (a curve in the two tensions), after ``still`` steps at
    its start (a kink): past the first steps the extrapolated state meets the tolerance at once,
    one residual a step, and lands where a cold solve does."""
    from cablebot.rod.equations import Equations

    spec = cablebot.load(ROBOT)
    solver = spec.solver(model="mechanics", elements=4)
    counts = []
    evaluate = Equations.evaluate

    def counted(self, *args):
        counts[-1] += 1
        return evaluate(self, *args)

    monkeypatch.setattr(Equations, "evaluate", counted)
    for t in [0.0] * still + list(np.linspace(0.0, 0.02, 12)):
        tensions = {"s1a": 0.3 + t, "s2b": 0.2 + 2 * t * t}
        counts.append(0)
        shape = solver.step(tensions=tensions)
    assert counts[still + 5 :] == [1] * (len(counts) - still - 5)
    monkeypatch.setattr(Equations, "evaluate", evaluate)
    cold = spec.solve(tensions=tensions, model="mechanics", elements=4)
    assert np.abs(shape.points - cold.points).max() < 1e-9


def test_a_factor_that_does_not_foresee_the_path_is_refused():
    """A prediction that meets the tolerance at once is taken only while the chord's factor
    foresees the step (its tangent to newton.CHORD_RATE): with twice the Jacobian it does not."""
    import copy

    from cablebot.rod.linear import Jacobian

    spec = cablebot.load(ROBOT)
    solver = spec.solver(model="mechanics", elements=4)
    for t in np.linspace(0.0, 0.01, 6):
        solver.step(tensions={"s1a": 0.3 + t, "s2b": 0.2})
    rod, (state, begin) = solver._rod, solver._last[:2]
    new = rod.problem({}, {"s1a": 0.312, "s2b": 0.2})
    good = copy.copy(solver._chord)
    stepped = rod.warm_step(good, state, begin, new)
    assert stepped is not None and stepped.iterations == state.iterations  # at once: no chord step
    bad = copy.copy(solver._chord)
    j = bad.jac
    bad.jac = Jacobian(2 * j.blocks, 2 * j.rows, j.omega, 2 * j.omega_t, j.cols).factor()  # 2 J
    assert np.allclose(
        bad.jac.solve(np.eye(len(state.u.ravel()))[:, :3]), 0.5 * j.solve(np.eye(len(state.u.ravel()))[:, :3])
    )
    assert rod.warm_step(bad, state, begin, new) is None


def test_a_one_cable_robot_steps_with_a_bare_value_as_solve_takes_it():
    spec = cablebot.load("routings/paper_phi30.yaml")
    solver = spec.solver()
    for pull in (2.0, 5.0):
        assert np.abs(solver.step(pulls=pull).points - spec.solve(pulls=pull).points).max() < 1e-9
    with pytest.raises(InputError, match="no cable named 'B'"):
        solver.step(pulls={"B": 1.0})
    with pytest.raises(InputError, match="give pulls by name"):
        cablebot.load("routings/two_cables.yaml").solver().step(pulls=1.0)
