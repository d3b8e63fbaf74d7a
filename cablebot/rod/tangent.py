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
from .model import RodModel
from .shape import Shape
from .vectors import cross

__all__ = ["input_jacobian", "tip_derivative", "tip_jacobian"]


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


def tip_jacobian(model: RodModel, state: State, problem: Problem) -> dict:
    """d tip / d input of every held and every pulled cable at a solved state.

    Parameters
    ----------
    model : RodModel
    state : State
        Solved at ``problem`` (path fraction 1).
    problem : Problem

    Returns
    -------
    dict of str to numpy.ndarray, shape (3,)
        By cable name: mm per mm of pull for a held cable (0 while it is slack), mm per N of
        tension for a pulled one (mm per unit of EI without E). Free cables are left out.
    """
    names, tip, _ = input_jacobian(model, state, problem)
    return {name: tip[:, k] for k, name in enumerate(names)}


def input_jacobian(model: RodModel, state: State, problem: Problem) -> tuple[list[str], np.ndarray, np.ndarray]:
    """d tip / d input and d tension / d input of the held and pulled cables at a solved state.

    Parameters
    ----------
    model : RodModel
    state : State
        Solved at ``problem`` (path fraction 1).
    problem : Problem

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
    grid = model.grid
    eq = (FrictionEquations if model.friction else Equations)(grid, problem)
    shape, _residual, grads, _scale = eq.evaluate(state.u, state.tensions, 1.0)
    jac = eq.jacobian(shape, state.tensions, 1.0).factor()
    n3 = 3 * grid.count
    c = len(model.cables)
    taut = [int(j) for j in np.flatnonzero(problem.held & state.active)]
    columns = eq.columns(shape, grads).reshape(c, n3)
    gmat = grads[taut].reshape(len(taut), n3)
    tensioned = problem.tensioned if problem.tensioned is not None else np.zeros(c, dtype=bool)
    inputs = [j for j in range(c) if problem.held[j] or tensioned[j]]
    # right-hand sides: one column per input, then the taut cables' tension columns
    rhs = np.zeros((n3, len(inputs)))
    length = np.zeros((len(taut), len(inputs)))
    for k, j in enumerate(inputs):
        if problem.held[j]:
            if j in taut:
                length[taut.index(j), k] = -1.0
        else:
            rhs[:, k] = -columns[j]
    sol = jac.solve(np.concatenate([rhs, columns[taut].T], axis=1))
    du, jb = sol[:, : len(inputs)], sol[:, len(inputs) :]
    d_tensions = np.zeros((c, len(inputs)))
    for k, j in enumerate(inputs):
        if not problem.held[j]:
            d_tensions[j, k] = 1.0
    if len(taut):
        d_t = np.linalg.solve(gmat @ jb, gmat @ du - length)
        du = du - jb @ d_t
        d_tensions[taut] = d_t
    tip = tip_derivative(model, shape) @ du  # (3, inputs)
    ei = 1.0 if model.ei is None else model.ei
    # the solver's tensions are in units of EI: per N of a pulled cable, N per mm of a held one
    held = np.array([bool(problem.held[j]) for j in inputs], dtype=bool)
    tip = tip * np.where(held, 1.0, 1.0 / ei)
    d_tensions = d_tensions * np.where(held, ei, 1.0)
    return [model.names[j] for j in inputs], tip, d_tensions
