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
from dataclasses import dataclass

import numpy as np

from ..errors import SolverError
from ..loads import Loads
from .discrete import Grid, Shape

#: Newton: residual accepted (mm for the cable lengths; relative to the largest generalised
#: force for the equilibrium), iterations per continuation step.
TOL = 1e-10
MAX_ITER = 30
#: Continuation: the largest pull change per step (mm), and the smallest step (as a fraction
#: of the path) before giving up.
PULL_STEP = 10.0
MIN_STEP = 1.0 / 4096
#: A held cable is slack when its multiplier goes below -this (units of EI), taut when its
#: path is longer than its held length by more than this (mm).
_ACTIVE_TOL = 1e-12
#: A loss of stability is located to this fraction of the path.
_LOCATE = 1.0 / 64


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

    @property
    def loaded(self) -> bool:
        """Dead loads or tension inputs: states that can lose stability (buckle)."""
        return bool(np.any(self.node_phi) or np.any(self.moment) or np.any(self.tensions))


@dataclass
class State:
    """A solved point of the path: curvatures (N, 3), every cable's tension (C,), the active
    held cables (C,) bool, and the path fraction reached."""

    u: np.ndarray
    tensions: np.ndarray
    active: np.ndarray
    fraction: float
    iterations: int = 0


def dead_loads(grid: Grid, loads: Loads, ei: float | None) -> tuple[np.ndarray, np.ndarray]:
    """The loads as phi (minus the force) at every node (N+1, 3) and the tip moment (3,), in
    units of EI. The backbone's weight is spread over the elements, half of each at either end
    (the work of a uniform load on a straight link)."""
    node_phi = np.zeros((grid.count + 1, 3))
    moment = np.zeros(3)
    if loads.empty:
        return node_phi, moment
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
        c, n1 = len(grid.last), grid.n + 1
        self._unit = np.zeros((c + 1, c, n1, 3))  # load sets: each cable at unit tension, then the dead loads
        self._nodes = np.zeros((c + 1, grid.count + 1, 3))

    def evaluate(self, u, tensions, fraction):
        """Shape, the equilibrium residual (N, 3), each cable's length gradient (C, N, 3), and the
        scale of the generalised forces (for the relative error)."""
        grid, prob = self.grid, self.problem
        shape = Shape(grid, u)
        unit = grid.cable_point_forces(shape, np.ones_like(grid.passes, dtype=float))
        c = len(unit)
        sets = self._unit
        sets[:] = 0.0
        sets[np.arange(c), np.arange(c)] = unit
        self._nodes[-1] = fraction * prob.node_phi
        w, _ = grid.moments(shape, sets, self._nodes)
        w[-1] -= fraction * prob.moment
        g = grid.project(shape, w)  # (C+1, N, 3)
        elastic = grid.k_diag.reshape(-1, 3) * u
        forces = np.einsum("c,cnj->nj", tensions, g[:-1])
        residual = elastic + forces + g[-1]
        scale = (np.abs(elastic).max() + (np.abs(tensions)[:, None] * np.abs(g[:-1]).reshape(c, -1)).max(initial=0.0)
                 + np.abs(g[-1]).max() + 1e-300)
        return shape, residual, g[:-1], scale

    def jacobian(self, shape, tensions, fraction):
        grid = self.grid
        tau = np.repeat(tensions[:, None], grid.n, axis=1)
        hole_phi = grid.cable_point_forces(shape, tau)
        return grid.jacobian(shape, hole_phi, fraction * self.problem.node_phi, fraction * self.problem.moment, tau)


def newton(eq: Equations, u, tensions, active, fraction, watch: bool = False):
    """Solve at one path fraction from (u, tensions) with the held cables in ``active`` as
    equalities. Returns (u, tensions, iterations, cable lengths, sign of det KKT (0 when not
    ``watch``ed)) or None when it does not converge."""
    grid, prob = eq.grid, eq.problem
    targets = grid.rest_lengths - fraction * prob.pulls
    given = ~prob.held
    tensions = np.where(given, fraction * prob.tensions, np.where(active, tensions, 0.0))
    idx = np.flatnonzero(active)
    n3 = 3 * grid.count
    previous, kkt = math.inf, 0
    for it in range(MAX_ITER + 1):
        shape, residual, grads, scale = eq.evaluate(u, tensions, fraction)
        gaps = shape.lengths(grid)[idx] - targets[idx]
        error = max(np.abs(residual).max() / scale, np.abs(gaps).max(initial=0.0))
        if not np.isfinite(error) or error > 1e6 * previous:
            return None
        if error <= TOL:
            if watch and not isinstance(kkt, tuple):  # converged at once: the stability check needs J
                jac = eq.jacobian(shape, tensions, fraction)
                gmat = grads[idx].reshape(len(idx), n3)
                jg = jac.solve(gmat.T, True)
                kkt = (jac, gmat, jac.sign * (np.linalg.slogdet(-gmat @ jg)[0] if len(idx) else 1.0))
            return u, tensions, it, shape.lengths(grid), kkt
        previous = min(previous, error)
        jac = eq.jacobian(shape, tensions, fraction)
        gmat = grads[idx].reshape(len(idx), n3)
        sol = jac.solve(np.concatenate([-residual.reshape(n3, 1), gmat.T], axis=1), watch)
        du, jg = sol[:, 0], sol[:, 1:]
        d_t = np.zeros(0)
        kkt = (jac, gmat, jac.sign) if watch else 0
        if len(idx):
            schur = gmat @ jg
            try:
                d_t = np.linalg.solve(schur, gmat @ du + gaps)
            except np.linalg.LinAlgError:  # held cables whose lengths cannot move independently here
                return None
            du = du - jg @ d_t
            if watch:
                kkt = (jac, gmat, jac.sign * np.linalg.slogdet(-schur)[0])
        u = u + du.reshape(u.shape)
        tensions = tensions.copy()
        tensions[idx] += d_t
    return None


def solve_point(eq: Equations, start: State, fraction: float, watch: bool = False):
    """Newton with the active set of the held cables at one path fraction: a slack cable
    (negative multiplier) leaves the set, a stretched one (length above its held length)
    joins it. Returns the new State or None."""
    grid, prob = eq.grid, eq.problem
    active = start.active.copy()
    u, tensions = start.u, start.tensions
    total = 0
    for _ in range(2 * int(prob.held.sum()) + 2):
        out = newton(eq, u, tensions, active, fraction, watch)
        if out is None:
            return None
        u, tensions, its, lengths, kkt = out
        total += its
        slack = active & (tensions < -_ACTIVE_TOL)
        stretched = prob.held & ~active & (lengths > grid.rest_lengths - fraction * prob.pulls + 1e-10)
        if not slack.any() and not stretched.any():
            state = State(u, np.where(prob.held & ~active, 0.0, tensions), active, fraction, total)
            state.kkt = kkt  # type: ignore[attr-defined]
            return state
        if slack.any():
            active[np.argmin(np.where(slack, tensions, np.inf))] = False
        else:
            active[np.argmax(np.where(stretched, lengths - grid.rest_lengths, -np.inf))] = True
    return None


def stability_sign(state: State) -> float:
    """sign(det KKT) (-1)^(taut cables): it changes where an odd number of eigenvalues of the
    reduced Jacobian cross zero (a limit or bifurcation point). Cheap: from the Woodbury solve."""
    last = getattr(state, "kkt", 0)
    return last[2] * (-1) ** int(state.active.sum()) if isinstance(last, tuple) else 0.0


def stable(state: State) -> bool:
    """Whether the solved state is stable: the Jacobian (its symmetric part; exact for
    conservative loads, an approximation with a tip moment) positive definite on the motions
    that keep the taut cables' lengths (a large penalty on the others), by a dense Cholesky.
    The buckling modes of a round rod come in pairs, so the sign of the determinant misses them."""
    last = getattr(state, "kkt", 0)
    if not isinstance(last, tuple):
        return True
    jac, gmat, _ = last
    dense = jac.dense()
    sym = 0.5 * (dense + dense.T)
    if len(gmat):
        scale = np.abs(np.diag(sym)).max()
        sym = sym + 1e4 * scale * (gmat.T @ gmat) / np.abs(gmat).max() ** 2
    try:
        np.linalg.cholesky(sym)
    except np.linalg.LinAlgError:
        return False
    return True


def continuation(eq: Equations, start: State, begin: Problem, end: Problem,
                 describe: Callable[[float], str], progress: Callable[[float], None] | None = None) -> State:
    """Follow the equilibrium from ``start`` (solved for ``begin`` at fraction 1, or the straight
    robot at fraction 0 when begin is None) to ``end`` at fraction 1: pulls, tensions and loads
    interpolated together. Raises SolverError saying where it stopped."""
    change = np.abs(end.pulls - (begin.pulls if begin is not None else 0.0)).max(initial=0.0)
    step = 1.0 / max(1, math.ceil(change / PULL_STEP - 1e-12))
    s, state, history = 0.0, start, [start]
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
                      base.moment + target * (end.moment - base.moment), end.tensioned)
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
                raise SolverError(f"the rod found no equilibrium past {describe(s)} (load fraction {s:.4g} of "
                                  "the way from the unloaded robot); a load past buckling, or a pull too large "
                                  "for this robot; try smaller loads or pulls, or more elements per segment")
            continue
        # ramping the loads in from the unloaded robot: the thorough test; later steps of a sweep
        # (loads fixed, inputs moving): a change of the determinant's sign
        sign = stability_sign(new)
        unstable = watch and (not stable(new) if begin is None else (reference and sign and sign != reference))
        if unstable:
            if step > _LOCATE:
                step /= 2
                continue
            raise SolverError(f"the rod loses stability (buckles) between {describe(s)} and {describe(target)} "
                              f"(load fraction {s:.4g} to {target:.4g}): past it, no stable shape follows "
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
