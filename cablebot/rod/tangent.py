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

__all__ = ["tip_derivative", "tip_jacobian"]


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
    if len(taut):
        d_t = np.linalg.solve(gmat @ jb, gmat @ du - length)
        du = du - jb @ d_t
    tip = tip_derivative(model, shape) @ du  # (3, inputs)
    scale = 1.0 if model.ei is None else model.ei
    return {model.names[j]: tip[:, k] / (1.0 if problem.held[j] else scale) for k, j in enumerate(inputs)}
