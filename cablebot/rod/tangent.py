"""The derivative of a solved rod's tip by its inputs (a held cable's pull, a pulled cable's
tension), by the implicit function theorem on the KKT system the Newton solver solves.

At an equilibrium r(u, T) = 0 with the taut held cables' lengths fixed, a change of input moves
the curvatures and the taut cables' tensions so that both stay satisfied:

    [J  B^T] [du ]   [-c_i]   (a tension input: c_i its column d r / d T_i)
    [G   0 ] [dT ] = [-e_j]   (a held pull: its length shortens by the pull)

with J the Jacobian of r, G the taut cables' length gradients and B their tension columns (G
without friction). The tip moves by (d p_tip / du) du, whose rows are the generalised forces of
a unit force at the tip node (the same map that applies a dead load). Numpy only.
"""

from __future__ import annotations

import numpy as np

from .equations import Equations, Problem, State
from .friction import FrictionEquations
from .linear import Jacobian
from .model import RodModel
from .newton import tangent
from .shape import Shape
from .vectors import cross

__all__ = ["input_jacobian", "normal_derivative", "normal_jacobian", "tip_derivative", "tip_jacobian"]


def tip_derivative(model: RodModel, shape: Shape) -> np.ndarray:
    """d tip / d curvatures at a shape: the generalised forces of unit forces at the tip node.

    Parameters
    ----------
    model : RodModel
    shape : Shape

    Returns
    -------
    numpy.ndarray, shape (3, 3N)
        mm per (rad / mm) of each element's curvature.
    """
    grid = model.grid
    phi = np.zeros((3, grid.count + 1, 3))
    phi[:, grid.disk_nodes[-1]] = np.eye(3)
    w, _ = grid.beyond(shape, cross(shape.p, phi), phi)
    return grid.project(shape, w).reshape(3, -1)


def normal_derivative(model: RodModel, shape: Shape) -> np.ndarray:
    """d tip normal / d curvatures at a shape.

    The rows of the tip frame's rotation are the generalised forces of unit moments at the tip
    node (virtual work M . d theta); the normal n turns by d theta x n = -[n]x d theta.

    Parameters
    ----------
    model : RodModel
    shape : Shape

    Returns
    -------
    numpy.ndarray, shape (3, 3N)
        Per (rad / mm) of each element's curvature.
    """
    grid = model.grid
    moments = np.zeros((3, grid.count + 1, 3))
    moments[:, grid.disk_nodes[-1]] = np.eye(3)
    w, _ = grid.beyond(shape, moments, np.zeros_like(moments))
    turn = grid.project(shape, w).reshape(3, -1)
    n = shape.t[grid.disk_nodes[-1]]
    skew = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
    return -skew @ turn


def normal_jacobian(model: RodModel, state: State, problem: Problem, factor: Jacobian | None = None) -> dict:
    """d tip normal / d input of every held and every pulled cable at a solved state.

    Parameters
    ----------
    model : RodModel
    state : State
        Solved at ``problem`` (path fraction 1).
    problem : Problem
    factor : linear.Jacobian, optional
        As in ``input_jacobian``.

    Returns
    -------
    dict of str to numpy.ndarray, shape (3,)
        By cable name: per mm of pull for a held cable, per N of tension for a pulled one.
    """
    names, normal, _ = _by_inputs(model, state, problem, factor, normal_derivative)
    return {name: normal[:, k] for k, name in enumerate(names)}


def tip_jacobian(model: RodModel, state: State, problem: Problem, factor: Jacobian | None = None) -> dict:
    """d tip / d input of every held and every pulled cable at a solved state.

    Parameters
    ----------
    model : RodModel
    state : State
        Solved at ``problem`` (path fraction 1).
    problem : Problem
    factor : linear.Jacobian, optional
        As in ``input_jacobian``.

    Returns
    -------
    dict of str to numpy.ndarray, shape (3,)
        By cable name: mm per mm of pull for a held cable (0 while it is slack), mm per N of
        tension for a pulled one (mm per unit of EI without E). Free cables are left out.
    """
    names, tip, _ = input_jacobian(model, state, problem, factor)
    return {name: tip[:, k] for k, name in enumerate(names)}


def input_jacobian(
    model: RodModel, state: State, problem: Problem, factor: Jacobian | None = None
) -> tuple[list[str], np.ndarray, np.ndarray]:
    """d tip / d input and d tension / d input of the held and pulled cables at a solved state.

    Parameters
    ----------
    model : RodModel
    state : State
        Solved at ``problem`` (path fraction 1).
    problem : Problem
    factor : linear.Jacobian, optional
        A factored Jacobian of a nearby state (the warm solver's) to solve with instead of the
        state's own: no Jacobian is built, and the answer is a prediction whose error is of the
        order of the change between the two states (a Gauss-Newton search's slope). Needs the
        state's shape.

    Returns
    -------
    names : list of str
        The inputs: every held and every pulled cable, in the model's order.
    tip : numpy.ndarray, shape (3, len(names))
        mm per mm of pull (a held cable; 0 while it is slack), mm per N of tension (a pulled one).
    tensions : numpy.ndarray, shape (C, len(names))
        Every cable's tension by each input: N per mm, or N per N (1 for a pulled cable's own).
        Units of EI instead of N without E.
    """
    return _by_inputs(model, state, problem, factor, tip_derivative)


def _by_inputs(model: RodModel, state: State, problem: Problem, factor: Jacobian | None, derivative):
    """The inputs' names, d (``derivative``'s quantity) / d input and d tensions / d input, per
    mm of a held cable's pull and per N of a pulled one's tension (see ``input_jacobian``);
    ``derivative(model, shape)`` is the quantity's (3, 3N) derivative by the curvatures."""
    eq = (FrictionEquations if model.friction else Equations)(model.grid, problem)
    if factor is not None and state.shape is not None:
        shape, jac = state.shape, factor
        grads = model.grid.unit_loads(shape)
    else:
        shape, _residual, grads, _scale = eq.evaluate(state.u, state.tensions, 1.0)
        jac = eq.jacobian(shape, state.tensions, 1.0).factor()
    inputs, du, d_tensions = tangent(eq, state, shape, grads, jac)
    ei = 1.0 if model.ei is None else model.ei
    # the solver's tensions are in units of EI: per N of a pulled cable, N per mm of a held one
    held = np.array([bool(problem.held[j]) for j in inputs], dtype=bool)
    out = (derivative(model, shape) @ du) * np.where(held, 1.0, 1.0 / ei)
    return [model.names[j] for j in inputs], out, d_tensions * np.where(held, ei, 1.0)
