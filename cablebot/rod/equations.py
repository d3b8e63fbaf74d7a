"""The rod's equilibrium equations with any number of cables and dead loads (docs/mechanics.md,
"Several cables"): what is held and applied (Problem), a solved point (State), the loads in the
rod's units, and the residual and Jacobian of the KKT system (Equations).

Each cable is held at a pull delta (length <= La - delta, tension T >= 0, T (La - delta -
length) = 0: a cable cannot push, it goes slack), pulled with a given tension, or free (T = 0).
The shape makes r(u) = K h u + sum_i T_i dL_i/du - (dead forces' work) - (tip moment's virtual
work) vanish, with the active held cables' lengths as constraints and their tensions as
multipliers. Units: lengths mm, everything else in units of EI (forces 1/mm^2, moments 1/mm).
Numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..errors import InputError
from ..robot.loads import Loads
from .discrete import Grid
from .linear import Kkt
from .shape import Shape
from .vectors import cross, largest

_MAXIMUM = np.maximum.reduce
_NONE = np.zeros(3)  # no dead load's moment or force
_NONE.flags.writeable = False


@dataclass
class Problem:
    """What is held and applied, in the rod's units: ``held`` (C,) bool, ``pulls`` (C,) mm for
    the held cables, ``tensions`` (C,) for the others (0: free), the dead loads as phi at the
    nodes (N+1, 3) and the tip moment (3,), both at full load."""

    held: np.ndarray
    pulls: np.ndarray
    tensions: np.ndarray
    node_phi: np.ndarray
    moment: np.ndarray
    tensioned: np.ndarray | None = None  # (C,) bool: the cables given a tension (even 0)
    #: (C,) capstan exponent per radian of turn: -mu pulling, +mu releasing (friction.py); None: none
    friction: np.ndarray | None = None

    @cached_property
    def dead(self) -> bool:
        """Dead loads (at the nodes, or the tip moment)."""
        return bool(self.node_phi.any() or self.moment.any())

    @property
    def loaded(self) -> bool:
        """Dead loads or tension inputs: states that can lose stability (buckle)."""
        return self.dead or bool(self.tensions.any())


@dataclass
class State:
    """A solved point of the path: curvatures (N, 3), every cable's tension (C,), the active
    held cables (C,) bool, and the path fraction reached; the shape there and, for the
    stability checks, the last Newton step's linear system."""

    u: np.ndarray
    tensions: np.ndarray
    active: np.ndarray
    fraction: float
    iterations: int = 0
    shape: Shape | None = field(default=None, repr=False, compare=False)
    kkt: Kkt | None = field(default=None, repr=False, compare=False)
    #: the curvatures after Newton's first step from the start: with a fresh Jacobian at a solved
    #: start, the tangent (Euler) predictor of the step
    first: np.ndarray | None = field(default=None, repr=False, compare=False)


def dead_loads(grid: Grid, loads: Loads, ei: float | None) -> tuple[np.ndarray, np.ndarray]:
    """The loads as phi (minus the force) at every node and the tip moment, in units of EI.

    The backbone's weight is spread over the elements, half of each at either end (the work of a
    uniform load on a straight link).

    Parameters
    ----------
    grid : Grid
    loads : Loads
    ei : float or None
        EI, N mm^2 (None only without loads).

    Returns
    -------
    node_phi : numpy.ndarray, shape (N+1, 3)
        1/mm^2 (N over EI).
    moment : numpy.ndarray, shape (3,)
        1/mm (N mm over EI).

    Raises
    ------
    InputError
        Loads on a robot without E and backbone_diameter.
    """
    node_phi = np.zeros((grid.count + 1, 3))
    moment = np.zeros(3)
    if loads.empty:
        return node_phi, moment
    if ei is None:
        raise InputError("loads in newtons need the robot's E (MPa) and backbone_diameter (mm)", field="loads")
    nodes = grid.disk_nodes
    if loads.tip_force_N is not None:
        node_phi[-1] -= loads.tip_force_N
    if loads.tip_moment_Nmm is not None:
        moment = np.asarray(loads.tip_moment_Nmm, dtype=float)
    for item in loads.disk_forces:
        node_phi[nodes[item.disk]] -= item.force_N
    disk = loads.disk_weights_N()
    if disk is not None:
        node_phi[nodes[1:]] -= disk
    backbone = loads.backbone_weight_N()
    if backbone is not None:
        if np.ndim(grid.h):  # each node carries half of each element beside it
            share = np.zeros(grid.count + 1)
            share[:-1] += 0.5 * grid.h
            share[1:] += 0.5 * grid.h
            share /= grid.h.sum()
        else:
            share = np.full(grid.count + 1, 1.0 / grid.count)
            share[[0, -1]] *= 0.5
        node_phi -= share[:, None] * backbone
    return node_phi / ei, moment / ei


class Equations:
    """The KKT system at one point of the path: residual, error and Jacobian."""

    def __init__(self, grid: Grid, problem: Problem) -> None:
        self.grid, self.problem = grid, problem
        self._last = None  # the last evaluation's load sets, which the Jacobian there reuses

    def evaluate(self, u, tensions, fraction):
        """Shape, the equilibrium residual, each cable's length gradient, and the generalised forces' scale.

        Parameters
        ----------
        u : numpy.ndarray, shape (N, 3)
            Curvatures, rad / mm.
        tensions : numpy.ndarray, shape (C,)
            Units of EI.
        fraction : float
            Share of the dead loads applied.

        Returns
        -------
        shape : Shape
        residual : numpy.ndarray, shape (N, 3)
        grads : numpy.ndarray, shape (C, N, 3)
        scale : float
            For the relative error.
        """
        grid, prob = self.grid, self.problem
        shape = grid.straight if not u.any() else Shape(grid, u)
        c = len(grid.passes)
        g_dead = sums = None
        at_disks = prob.dead and c > 1 and grid.at_disks(prob.node_phi)
        if at_disks:  # the dead loads through the cables' force maps, in their product
            g, g_dead = grid.loads_at_disks(shape, fraction * prob.node_phi[grid.disk_nodes], fraction * prob.moment)
        else:
            g = grid.unit_loads(shape)
        elastic = grid.k_diag.reshape(-1, 3) * u
        residual = tensions.dot(g.reshape(c, -1)).reshape(-1, 3)
        residual += elastic
        if c == 1:  # one cable (a solve_rod): its largest generalised force, without the per-cable maxima
            forces = abs(float(tensions[0])) * largest(g)
        else:
            forces = largest(np.abs(tensions) * _MAXIMUM(np.abs(g).reshape(c, -1), axis=1))
        scale = largest(elastic) + forces
        # the dead loads: at the nodes, and the tip moment by virtual work
        if prob.dead:
            if g_dead is None:
                sums = self._dead(shape, fraction)
                g_dead = (np.broadcast_to(sums[0], (grid.count, 3))[:, None] @ shape.omega)[:, 0]
            residual += g_dead
            scale += largest(g_dead)
        self._last = (shape, fraction, sums)
        return shape, residual, g, scale + 1e-300

    def _dead(self, shape, fraction):
        """w - M and Phi (N, 3) of the dead loads at this shape."""
        prob, grid = self.problem, self.grid
        w_dead, f_dead = -fraction * prob.moment, _NONE
        if prob.node_phi.any():
            dead = fraction * prob.node_phi
            w, f = grid.beyond(shape, cross(shape.p, dead)[None], dead[None])
            w_dead, f_dead = w[0] + w_dead, f[0]
        return w_dead, f_dead

    def columns(self, shape, grads):
        """d residual / d tension of each cable at ``shape``: without friction, its length gradient.

        Parameters
        ----------
        shape : Shape
        grads : numpy.ndarray, shape (C, N, 3)

        Returns
        -------
        numpy.ndarray, shape (C, N, 3)
        """
        return grads

    def jacobian(self, shape, tensions, fraction):
        """The Jacobian at a shape with these cable tensions; the load sets of its evaluation are reused.

        Parameters
        ----------
        shape : Shape
        tensions : numpy.ndarray, shape (C,)
            Units of EI.
        fraction : float
            Share of the dead loads applied.

        Returns
        -------
        linear.Jacobian
        """
        grid, prob = self.grid, self.problem
        if not (tensions.any() or (fraction and (prob.node_phi.any() or prob.moment.any()))):
            return grid.unloaded
        tau = np.repeat(tensions[:, None], grid.n, axis=1)
        last = self._last
        if last is not None and last[0] is shape and last[1] == fraction:
            suffix = grid.unit_suffix(shape)
            hole_phi = tensions[:, None, None] * grid.cable_point_forces(shape, np.ones(grid.passes.shape))
            w, f = grid.disk_moments(shape, (tensions @ suffix.reshape(len(tensions), -1)).reshape(-1, 6))
            dead = last[2] if last[2] is not None or not prob.dead else self._dead(shape, fraction)
            totals = (w, f) if dead is None else (w + dead[0], f + dead[1])
        else:
            hole_phi, totals = grid.cable_point_forces(shape, tau), None
        return grid.jacobian(shape, hole_phi, fraction * prob.node_phi, fraction * prob.moment, tau, totals)
