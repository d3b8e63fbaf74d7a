"""Equilibrium of the rod with any number of cables and dead loads (docs/mechanics.md, "Several cables").

Each cable is held at a pull delta (length <= La - delta, tension T >= 0, T (La - delta -
length) = 0: a cable cannot push, it goes slack), pulled with a given tension, or free (T = 0).
The shape makes r(u) = K h u + sum_i T_i dL_i/du - (dead forces' work) - (tip moment's virtual
work) vanish, with the active held cables' lengths as constraints and their tensions as
multipliers: Newton's method on that KKT system with the analytic Jacobian of discrete.py, an
active set for the held cables, and continuation from the unloaded straight robot that ramps
pulls, tensions and loads together (halving the step where Newton fails). Units: lengths mm,
everything else in units of EI (forces 1/mm^2, moments 1/mm). Numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError, SolverError
from ..loads import Loads
from .discrete import Grid, Shape, _cross
from .linear import Jacobian

#: Newton: residual accepted (mm for the cable lengths; relative to the largest generalised
#: force for the equilibrium), iterations per continuation step.
TOL = 1e-10
MAX_ITER = 30
#: A chord Newton step (the last Jacobian reused) must cut the error by this factor for the
#: Jacobian to be reused again; the one of the first, unloaded step (J = K) never is.
CHORD_RATE = 0.1
#: The error accepted is POLISH TOL, or TOL where the rounding errors stop the steps.
POLISH = 0.01
#: Continuation: the largest pull change per step (mm), and the smallest step (as a fraction
#: of the path) before giving up.
PULL_STEP = 10.0
MIN_STEP = 1.0 / 4096
#: A held cable is slack when its multiplier goes below -this (units of EI), taut when its
#: path is longer than its held length by more than this (mm).
_ACTIVE_TOL = 1e-12
#: A state found unstable on a step of MIN_STEP is a loss of stability only if it follows on from
#: the stable one: no frame turned by more than this (rad; an upper bound, h sum |du|). A larger
#: change is Newton landing on another, unstable, equilibrium (a cantilever under a large
#: transverse load, bent back the other way), not buckling.
_JUMP = 0.05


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

    @property
    def loaded(self) -> bool:
        """Dead loads or tension inputs: states that can lose stability (buckle)."""
        return bool(np.any(self.node_phi) or np.any(self.moment) or np.any(self.tensions))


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
        _, g, _ = grid.unit_loads(shape)
        # the dead loads: at the nodes, and the tip moment by virtual work
        w_dead, f_dead = -fraction * prob.moment, np.zeros(3)
        if prob.node_phi.any():
            dead = fraction * prob.node_phi
            w, f = grid.beyond(shape, _cross(shape.p, dead)[None], dead[None])
            w_dead, f_dead = w[0] + w_dead, f[0]
        g_dead = (np.broadcast_to(w_dead, (grid.count, 3))[:, None] @ shape.omega)[:, 0] if w_dead.any() else 0.0
        elastic = grid.k_diag.reshape(-1, 3) * u
        c = len(g)
        residual = elastic + (tensions @ g.reshape(c, -1)).reshape(-1, 3) + g_dead
        scale = (np.abs(elastic).max() + (np.abs(tensions) * np.abs(g).reshape(c, -1).max(axis=1)).max(initial=0.0)
                 + np.abs(g_dead).max() + 1e-300)
        self._last = (shape, fraction, w_dead, f_dead)
        return shape, residual, g, scale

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
        tau = np.repeat(tensions[:, None], grid.n, axis=1)
        last = self._last
        if last is not None and last[0] is shape and last[1] == fraction:
            unit, _, suffix = grid.unit_loads(shape)
            hole_phi = tensions[:, None, None] * unit
            w, f = grid.disk_moments(shape, (tensions @ suffix.reshape(len(tensions), -1)).reshape(-1, 6))
            totals = (w + last[2], f + last[3])
        else:
            hole_phi, totals = grid.cable_point_forces(shape, tau), None
        return grid.jacobian(shape, hole_phi, fraction * prob.node_phi, fraction * prob.moment, tau, totals)


class Kkt:
    """The linear system of a Newton step: the Jacobian, the taut held cables' length gradients
    gmat (k, 3N) and the Schur complement gmat J^-1 gmat^T (k, k); ``sign``: sign of det KKT."""

    def __init__(self, jac, gmat, schur) -> None:
        self.jac, self.gmat, self.schur = jac, gmat, schur

    @property
    def sign(self) -> float:
        """The sign of det KKT: the Jacobian's times that of minus the Schur complement."""
        return self.jac.sign * (np.linalg.slogdet(-self.schur)[0] if len(self.schur) else 1.0)


def _small_solve(a, b):
    """a^-1 b for a (k, k), b (k,): one taut cable (the usual case) without LAPACK's overhead."""
    if len(b) == 1:
        if a[0, 0] == 0 or not np.isfinite(a[0, 0]):
            raise np.linalg.LinAlgError("Singular matrix")
        return b / a[0, 0]
    return np.linalg.solve(a, b)


class _Point:
    """One Newton iterate: curvatures, tensions, shape, residual (N, 3), length gradients, cable
    lengths, the taut held cables' gaps (mm) and the error."""

    def __init__(self, eq: Equations, u, tensions, fraction, idx, targets) -> None:
        self.u, self.tensions = u, tensions
        self.shape, self.residual, self.grads, scale = eq.evaluate(u, tensions, fraction)
        self.lengths = self.shape.lengths(eq.grid)
        self.gaps = self.lengths[idx] - targets[idx]
        self.error = max(np.abs(self.residual).max() / scale, np.abs(self.gaps).max(initial=0.0))


def newton(eq: Equations, u, tensions, active, fraction, watch: bool = False):
    """Solve at one path fraction from (u, tensions) with the held cables in ``active`` as equalities.

    A chord Newton: a Jacobian is factored once and reused while each step cuts the error by
    CHORD_RATE or more; a slower step has it rebuilt at the new iterate, and a step with a reused
    one that does not lower the error is redone with a fresh one. Converged at POLISH TOL (a fresh
    Jacobian's quadratic step lands far below TOL; reused ones converge linearly and land just
    below it, so the answers keep the accuracy Newton's gave them), or at TOL when a step cannot
    lower the error further (rounding).

    Parameters
    ----------
    eq : Equations
    u : numpy.ndarray, shape (N, 3)
        Start curvatures, rad / mm.
    tensions : numpy.ndarray, shape (C,)
        Start tensions, units of EI.
    active : numpy.ndarray of bool, shape (C,)
        Held cables kept at their lengths.
    fraction : float
        Path fraction.
    watch : bool, optional
        Keep the last KKT system.

    Returns
    -------
    tuple (point, steps, kkt) or None
        The final _Point, the steps taken and the last Kkt (None when not ``watch``); None when
        it does not converge.
    """
    grid, prob = eq.grid, eq.problem
    targets = grid.rest_lengths - fraction * prob.pulls
    given = ~prob.held
    tensions = np.where(given, fraction * prob.tensions, np.where(active, tensions, 0.0))
    idx = np.flatnonzero(active)
    n3 = 3 * grid.count
    point = _Point(eq, u, tensions, fraction, idx, targets)
    best = math.inf
    jac: Jacobian | None = None
    kkt: Kkt | None = None
    for it in range(MAX_ITER + 1):
        if point.error <= POLISH * TOL or (it == MAX_ITER and point.error <= TOL):
            break
        if it == MAX_ITER:
            return None
        fresh = jac is None
        if jac is None:
            jac = eq.jacobian(point.shape, point.tensions, fraction).factor()
        gmat = point.grads[idx].reshape(len(idx), n3)
        bmat = eq.columns(point.shape, point.grads)[idx].reshape(len(idx), n3)  # gmat without friction
        sol = jac.solve(np.concatenate([-point.residual.reshape(n3, 1), bmat.T], axis=1))
        du, jg = sol[:, 0], sol[:, 1:]
        d_t = np.zeros(0)
        schur = gmat @ jg
        if len(idx):
            try:
                d_t = _small_solve(schur, gmat @ du + point.gaps)
            except np.linalg.LinAlgError:  # held cables whose lengths cannot move independently here
                if fresh:
                    return None
                jac = None  # perhaps only the reused Jacobian's: try a fresh one
                continue
            du = du - jg @ d_t
        tensions = point.tensions.copy()
        tensions[idx] += d_t
        new = _Point(eq, point.u + du.reshape(point.u.shape), tensions, fraction, idx, targets)
        if not new.error < point.error:  # the step did not help (or nan)
            if point.error <= TOL:  # at the floor of the rounding errors
                break
            if not fresh:  # a reused Jacobian: redo the step with a fresh one
                jac = None
                continue
        if not np.isfinite(new.error) or new.error > 1e6 * best:
            return None
        kkt = Kkt(jac, gmat, schur)
        best = min(best, point.error)
        if new.error > CHORD_RATE * point.error or jac.unloaded:
            jac = None  # slow, or the unloaded K (no load stiffness): a fresh Jacobian next
        point = new
    if watch and kkt is None:  # converged at once: the stability check needs J
        jac = eq.jacobian(point.shape, point.tensions, fraction)
        gmat = point.grads[idx].reshape(len(idx), n3)
        kkt = Kkt(jac, gmat, gmat @ jac.solve(eq.columns(point.shape, point.grads)[idx].reshape(len(idx), n3).T))
    return point, it, kkt if watch else None


def solve_point(eq: Equations, start: State, fraction: float, watch: bool = False):
    """Newton with the active set of the held cables at one path fraction.

    A slack cable (negative multiplier) leaves the set, a stretched one (length above its held
    length) joins it.

    Parameters
    ----------
    eq : Equations
    start : State
    fraction : float
    watch : bool, optional
        Keep the last KKT system (for the stability sign).

    Returns
    -------
    State or None
        None when no active set converges.
    """
    grid, prob = eq.grid, eq.problem
    active = start.active.copy()
    u, tensions = start.u, start.tensions
    total = 0
    for _ in range(2 * int(prob.held.sum()) + 2):
        out = newton(eq, u, tensions, active, fraction, watch)
        if out is None:
            return None
        point, its, kkt = out
        u, tensions, lengths = point.u, point.tensions, point.lengths
        total += its
        slack = active & (tensions < -_ACTIVE_TOL)
        stretched = prob.held & ~active & (lengths > grid.rest_lengths - fraction * prob.pulls + 1e-10)
        if not slack.any() and not stretched.any():
            return State(u, np.where(prob.held & ~active, 0.0, tensions), active, fraction, total, point.shape, kkt)
        if slack.any():
            active[np.argmin(np.where(slack, tensions, np.inf))] = False
        else:
            active[np.argmax(np.where(stretched, lengths - grid.rest_lengths, -np.inf))] = True
    return None


def stability_sign(state: State) -> float:
    """sign(det KKT) (-1)^(taut cables), from the Woodbury solve.

    It changes where an odd number of eigenvalues of the reduced Jacobian cross zero (a limit or
    bifurcation point).

    Parameters
    ----------
    state : State

    Returns
    -------
    float
        +1, -1, or 0 when the state kept no KKT system.
    """
    last = state.kkt
    return last.sign * (-1) ** int(state.active.sum()) if last is not None else 0.0


def stable(state: State) -> bool:
    """Whether the solved state is stable.

    The Jacobian (its symmetric part; exact for conservative loads, an approximation with a tip
    moment) positive definite on the motions that keep the taut cables' lengths (a large penalty
    on the others), by a block Cholesky. The buckling modes of a round rod come in pairs, so the
    sign of the determinant misses them.

    Parameters
    ----------
    state : State

    Returns
    -------
    bool
    """
    last = state.kkt
    if last is None:
        return True
    jac, gmat = last.jac, last.gmat
    weight = 0.0
    if len(gmat):
        weight = 1e4 * np.abs(np.diagonal(jac.blocks, axis1=1, axis2=2)).max() / np.abs(gmat).max() ** 2
    return jac.positive_definite(gmat, weight)


def _between(a, b, s):
    """Friction exponents along the path (None: frictionless)."""
    if a is None and b is None:
        return None
    a = np.zeros_like(b) if a is None else a
    return a + s * ((np.zeros_like(a) if b is None else b) - a)


def _no_equilibrium(describe: Callable[[float], str], s: float) -> SolverError:
    """The error of a path that stops at fraction s without a loss of stability shown."""
    return SolverError(f"the rod found no equilibrium past {describe(s)} (load fraction {s:.6g} of the way "
                       "from the unloaded robot); a load past buckling, or a pull too large for this robot; "
                       "try smaller loads or pulls, or more elements per segment")


def continuation(eq: Equations, start: State, begin: Problem | None, end: Problem,
                 describe: Callable[[float], str], progress: Callable[[float], None] | None = None,
                 previous: State | None = None, behind: float = 0.0) -> State:
    """Follow the equilibrium from ``start`` to ``end``, inputs interpolated, path fraction 0 to 1.

    Pulls, tensions and loads move together.

    Parameters
    ----------
    eq : Equations
    start : State
        Solved for ``begin``.
    begin : Problem or None
        None: the straight robot.
    end : Problem
    describe : callable
        ``describe(s)`` says where path fraction s is, for the error.
    progress : callable, optional
        ``progress(s)`` as the path advances.
    previous : State, optional
        A state solved before ``start`` on the same line of inputs, ``behind`` path fractions
        before it: seeds the secant predictor.
    behind : float, optional

    Returns
    -------
    State

    Raises
    ------
    SolverError
        Saying where it stopped.
    """
    change = np.abs(end.pulls - (begin.pulls if begin is not None else 0.0)).max(initial=0.0)
    step = 1.0 / max(1, math.ceil(change / PULL_STEP - 1e-12))
    state = replace(start, fraction=0.0)
    history = [replace(previous, fraction=-behind), state] if previous is not None and behind > 0 else [state]
    s = 0.0
    base = begin if begin is not None else Problem(end.held, 0 * end.pulls, 0 * end.tensions, 0 * end.node_phi,
                                                   0 * end.moment)
    watch = end.loaded
    reference = stability_sign(start) if begin is not None else 1.0
    if begin is None:  # from the straight robot: the cables to pull are taut from the start
        state = State(state.u, state.tensions, state.active | (end.held & (end.pulls > 0)), state.fraction)
    while s < 1.0:
        target = min(1.0, s + step)
        mix = Problem(end.held, base.pulls + target * (end.pulls - base.pulls),
                      base.tensions + target * (end.tensions - base.tensions),
                      base.node_phi + target * (end.node_phi - base.node_phi),
                      base.moment + target * (end.moment - base.moment), end.tensioned,
                      _between(base.friction, end.friction, target))
        eq.problem = mix
        guess = state
        if len(history) >= 2 and history[-1].fraction != history[-2].fraction:  # secant predictor
            (a, b), t = history[-2:], (target - history[-1].fraction) / (history[-1].fraction - history[-2].fraction)
            guess = State(b.u + t * (b.u - a.u), b.tensions + t * (b.tensions - a.tensions), b.active, b.fraction)
        new = solve_point(eq, guess, 1.0, watch)
        if new is None and guess is not state:
            new = solve_point(eq, state, 1.0, watch)
        if new is None:
            step /= 2
            if step < MIN_STEP:
                raise _no_equilibrium(describe, s)
            continue
        # ramping the loads in from the unloaded robot: the thorough test; later steps of a sweep
        # (loads fixed, inputs moving): a change of the determinant's sign
        sign = stability_sign(new)
        unstable = watch and (not stable(new) if begin is None else (reference and sign and sign != reference))
        if unstable:  # a step too long lands on another, unstable, equilibrium: cut it as far as a failure
            if step > MIN_STEP:
                step /= 2
                continue
            if eq.grid.h * np.linalg.norm(new.u - state.u, axis=1).sum() > _JUMP:
                raise _no_equilibrium(describe, s)
            raise SolverError(f"the rod loses stability (buckles) between {describe(s)} and {describe(target)} "
                              f"(load fraction {s:.6g} to {target:.6g}): past it, no stable shape follows "
                              "continuously from the unloaded robot")
        new.fraction = target
        new.iterations += state.iterations
        s, state = target, new
        reference = sign or reference
        history = [history[-1], new]
        step = min(1.0, step * 2)
        if progress is not None:
            progress(s)
    return state
