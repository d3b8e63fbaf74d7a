"""Newton's method on the rod's KKT system (equations.py) at one point of a path: a chord Newton
with the analytic Jacobian of discrete.py and Anderson mixing of its steps, an active set for
the held cables, and the stability of a solved state. Numpy only.
"""

from __future__ import annotations

import math

import numpy as np

from .budget import Budget
from .equations import Equations, State
from .linear import Jacobian, Kkt
from .vectors import largest

#: Newton: residual accepted (mm for the cable lengths; relative to the largest generalised
#: force for the equilibrium), iterations per continuation step.
TOL = 1e-10
MAX_ITER = 30
#: A chord Newton step (the last Jacobian reused) must cut the error by this factor for the
#: Jacobian to be reused again. From the straight robot the first Jacobian is K (no load
#: stiffness yet): reused too, unless the stability check needs the load stiffness.
CHORD_RATE = 0.1
#: The error accepted is POLISH TOL, or TOL where the rounding errors stop the steps.
POLISH = 0.01
#: A held cable is slack when its multiplier goes below -this (units of EI), taut when its
#: path is longer than its held length by more than this (mm).
_ACTIVE_TOL = 1e-12


def _small_solve(a, b):
    """a^-1 b for a (k, k), b (k,) or (k, r): one taut cable (the usual case) without LAPACK's overhead."""
    if len(b) == 1:
        pivot = float(a[0, 0])
        if pivot == 0 or not math.isfinite(pivot):
            raise np.linalg.LinAlgError("Singular matrix")
        return b / pivot
    return np.linalg.solve(a, b)


class _Point:
    """One Newton iterate: curvatures, tensions, shape, residual (N, 3), length gradients, cable
    lengths, the taut held cables' gaps (mm) and the error."""

    def __init__(self, eq: Equations, u, tensions, fraction, idx, targets) -> None:
        self.u, self.tensions = u, tensions
        self.shape, self.residual, self.grads, scale = eq.evaluate(u, tensions, fraction)
        self.lengths = self.shape.lengths(eq.grid)
        self.gaps = self.lengths[idx] - targets[idx]
        self.error = max(largest(self.residual) / scale, largest(self.gaps))
        #: (u, tensions) after the chord step from here, when Newton stopped here at once on a
        #: reused Jacobian (``newton``'s ``moved``): a better estimate than the point, unchecked
        self.polished: tuple[np.ndarray, np.ndarray] | None = None
        self.foreseen: np.ndarray | None = None  # and the move its Jacobian's tangent gives for the step's inputs


def kkt_steps(eq: Equations, point: _Point, jac: Jacobian, idx, residuals, gaps):
    """Newton steps of the KKT system with ``jac`` from ``point``, for several right-hand sides.

    Parameters
    ----------
    eq : Equations
    point : _Point
        Its shape and length gradients give the system.
    jac : linear.Jacobian
        Factored.
    idx : numpy.ndarray of int
        The taut held cables.
    residuals : numpy.ndarray, shape (3N, r)
        Equilibrium residuals.
    gaps : numpy.ndarray, shape (len(idx), r)
        The taut cables' length gaps, mm.

    Returns
    -------
    du : numpy.ndarray, shape (3N, r)
    d_t : numpy.ndarray, shape (len(idx), r)
        The taut cables' tension changes.
    gmat : numpy.ndarray, shape (len(idx), 3N)
        Their length gradients.
    schur : numpy.ndarray, shape (len(idx), len(idx))

    Raises
    ------
    numpy.linalg.LinAlgError
        The taut cables' lengths cannot move independently here (a singular Schur complement).
    """
    n3 = residuals.shape[0]
    r = residuals.shape[1]
    gmat = point.grads[idx].reshape(len(idx), n3)
    columns = eq.columns(point.shape, point.grads)
    bmat = gmat if columns is point.grads else columns[idx].reshape(len(idx), n3)  # gmat without friction
    rows = np.empty((r + len(idx), n3))  # the right-hand sides as rows: their transpose is what a solve reads
    np.negative(residuals.T, out=rows[:r])
    rows[r:] = bmat
    sol = jac.solve(rows.T)
    du, jg = sol[:, :r], sol[:, r:]
    schur = gmat.dot(jg)
    d_t = np.zeros((0, r))
    if len(idx):
        d_t = _small_solve(schur, gmat.dot(du) + gaps)
        du = du - jg.dot(d_t)
    return du, d_t, gmat, schur


class _Mixing:
    """Anderson acceleration of the steps taken with one factored Jacobian (a chord): the next
    iterate combines the last three iterates x and steps f, x + f - (dX + dF) gamma, with gamma
    making the combined step dF gamma closest to f (least squares, two unknowns). Without it the
    steps converge linearly at the rate the Jacobian's error sets. On K, at a 10 mm pull of the
    paper's robot, that rate is about 0.08 a step and the mixed steps' about 0.01 (7 residual
    evaluations to 1e-12 instead of 10); a Jacobian from the first iterate converges at about 1e-3
    a step, which the mixing hardly changes. Deeper histories did not save evaluations on the
    paper's routings."""

    def __init__(self) -> None:
        self.last: tuple[np.ndarray, np.ndarray] | None = None
        self.pairs: list[tuple[np.ndarray, np.ndarray, float]] = []  # (dF, dX + dF, dF . dF) of the last two steps

    def clear(self) -> None:
        """Forget the steps: a new Jacobian makes a new fixed-point map."""
        self.last, self.pairs = None, []

    def step(self, x, f):
        """The mixed step from x, given the chord step f there (both (k,))."""
        if self.last is not None:
            d_f = f - self.last[1]
            self.pairs = self.pairs[-1:] + [(d_f, (x - self.last[0]) + d_f, float(d_f.dot(d_f)))]
        self.last = x, f
        if len(self.pairs) == 2:  # the normal equations by hand (numpy's solve costs more than the rest)
            (f1, s1, a11), (f2, s2, a22) = self.pairs
            a12, b1, b2 = float(f1.dot(f2)), float(f1.dot(f)), float(f2.dot(f))
            det = a11 * a22 - a12 * a12
            if det > 1e-12 * a11 * a22:
                return f - ((a22 * b1 - a12 * b2) / det) * s1 - ((a11 * b2 - a12 * b1) / det) * s2
        if self.pairs:  # one step so far, or the two step changes (nearly) parallel: the last alone
            f2, s2, a22 = self.pairs[-1]
            if a22 > 0:
                return f - (float(f2.dot(f)) / a22) * s2
        return f


def newton(
    eq: Equations,
    u,
    tensions,
    active,
    fraction,
    watch: bool = False,
    on_k: bool = False,
    budget: Budget | None = None,
    reuse: Jacobian | None = None,
    chord_only: bool = False,
    ahead: tuple[np.ndarray, np.ndarray] | None = None,
):
    """Solve at one path fraction from (u, tensions) with the held cables in ``active`` as equalities.

    A chord Newton: a Jacobian is factored once and reused while each step cuts the error by
    CHORD_RATE or more, the steps with one Jacobian combined by Anderson mixing (_Mixing). From the
    straight robot (where J = K) and with ``on_k``, unless ``watch``, that Jacobian is K itself,
    which with the mixing converges in fewer operations than building and factoring the loaded one
    (a pull of the paper's robot: seven residual evaluations instead of five and a Jacobian). A
    slower step has it rebuilt at the new iterate, and a step with a reused one that does not
    lower the error is redone with a fresh one. Converged at POLISH TOL (a fresh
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
    on_k : bool, optional
        Start on K, the unloaded Jacobian, instead of a fresh one (a secant prediction); ignored
        when ``watch``, whose stability check needs the load stiffness.
    budget : Budget, optional
        Charged one iteration a step.
    reuse : linear.Jacobian, optional
        A factored Jacobian to start the chord with (a nearby solved state's: a warm step).
    chord_only : bool, optional
        Give up (None) where a fresh Jacobian would be needed: the caller falls back to a path
        whose checks a fresh Jacobian needs.
    ahead : tuple of two numpy.ndarray, shape (C,), optional
        With ``reuse``, the change of the given tensions and of the held pulls since the last
        solved state (a warm step's). The final point's ``polished`` is then the chord step from
        it (not checked: a better estimate to extrapolate from); where the start met the
        tolerance at once, its ``foreseen`` is the move (N, 3) that ``reuse``'s tangent there
        gives for that change (how well ``reuse`` still foresees the path, which no chord step
        showed).

    Returns
    -------
    tuple (point, steps, kkt, first) or None
        The final _Point, the steps taken, the last Kkt (None when not ``watch``) and the
        curvatures after the first step (the start's when it converged at once); None when it
        does not converge.

    Raises
    ------
    BudgetSpent
        The budget ran out.
    """
    grid, prob = eq.grid, eq.problem
    targets = grid.rest_lengths - fraction * prob.pulls
    given = ~prob.held
    tensions = np.where(given, fraction * prob.tensions, np.where(active, tensions, 0.0))
    idx = active.nonzero()[0]
    n3 = 3 * grid.count
    point = _Point(eq, u, tensions, fraction, idx, targets)
    best = math.inf
    jac: Jacobian | None = reuse
    kkt: Kkt | None = None
    first = u
    mixing = _Mixing()
    for it in range(MAX_ITER + 1):
        if point.error <= POLISH * TOL or (it == MAX_ITER and point.error <= TOL):
            break
        if it == MAX_ITER:
            return None
        if budget is not None:
            budget.spend(point.error)
        fresh = jac is None
        if jac is None:
            if chord_only:
                return None
            if on_k and not watch and it == 0:
                jac = eq.grid.unloaded
            else:
                jac = eq.jacobian(point.shape, point.tensions, fraction).factor()
            mixing.clear()
        try:
            steps, d_ts, gmat, schur = kkt_steps(
                eq, point, jac, idx, point.residual.reshape(n3, 1), point.gaps[:, None]
            )
        except np.linalg.LinAlgError:  # held cables whose lengths cannot move independently here
            if fresh or chord_only:
                return None
            jac = None  # perhaps only the reused Jacobian's: try a fresh one
            continue
        x = np.concatenate([point.u.ravel(), point.tensions[idx]])
        x = x + mixing.step(x, np.concatenate([steps[:, 0], d_ts[:, 0]]))  # (not in place: the mixing keeps x)
        tensions = point.tensions.copy()
        tensions[idx] = x[n3:]
        new = _Point(eq, x[:n3].reshape(point.u.shape), tensions, fraction, idx, targets)
        if first is u:
            first = new.u
        if not new.error < point.error:  # the step did not help (or nan)
            if point.error <= TOL:  # at the floor of the rounding errors
                break
            if not fresh:  # a reused Jacobian: redo the step with a fresh one
                if chord_only:
                    return None
                jac = None
                continue
        if not math.isfinite(new.error) or new.error > 1e6 * best:
            return None
        if watch:
            kkt = Kkt(jac, gmat, schur)
        best = min(best, point.error)
        if new.error > CHORD_RATE * point.error or (watch and jac.unloaded):
            jac = None  # slow, or K where the stability check needs the load stiffness: a fresh Jacobian next
        point = new
    if watch and reuse is not None and ahead is not None:  # a warm step's: the chord step from the final point
        c = len(point.grads)
        moves = ahead[0] @ eq.columns(point.shape, point.grads).reshape(c, n3)  # the inputs' residual change here
        try:
            residuals, gaps = np.empty((n3, 2)), np.empty((len(idx), 2))
            residuals[:, 0], residuals[:, 1] = point.residual.ravel(), moves
            gaps[:, 0], gaps[:, 1] = point.gaps, ahead[1][idx]
            steps, d_ts, gmat, schur = kkt_steps(eq, point, reuse, idx, residuals, gaps)
        except np.linalg.LinAlgError:
            return None
        polished = point.tensions.copy()
        polished[idx] += d_ts[:, 0]
        point.polished = (point.u + steps[:, 0].reshape(point.u.shape), polished)
        if kkt is None:  # converged at once
            kkt = Kkt(reuse, gmat, schur)
            point.foreseen = steps[:, 1].reshape(point.u.shape)
    if watch and kkt is None:  # converged at once: the stability check needs J
        jac = reuse if reuse is not None else eq.jacobian(point.shape, point.tensions, fraction)
        gmat = point.grads[idx].reshape(len(idx), n3)
        kkt = Kkt(jac, gmat, gmat @ jac.solve(eq.columns(point.shape, point.grads)[idx].reshape(len(idx), n3).T))
    return point, it, kkt, first


def tangent(eq: Equations, state: State, shape, grads, jac: Jacobian) -> tuple[list[int], np.ndarray, np.ndarray]:
    """d curvatures / d input and d tensions / d input at a solved state, by the implicit function theorem.

    The KKT system of a Newton step with one right-hand side per input (a pulled cable's tension
    column, a held cable's length shortened by its pull), solved with ``jac``: the Jacobian at
    the state gives the exact tangent; a nearby state's factored one (a warm step's) a
    prediction whose error is of the order of the change between the two.

    Parameters
    ----------
    eq : Equations
        At the state's problem.
    state : State
    shape : Shape
        The state's, as ``eq.evaluate`` returned it.
    grads : numpy.ndarray, shape (C, N, 3)
        The cables' length gradients there.
    jac : linear.Jacobian
        Factored.

    Returns
    -------
    inputs : list of int
        The held and the pulled cables, in order.
    du : numpy.ndarray, shape (3N, len(inputs))
        Per mm of a held cable's pull, per unit of EI of a pulled one's tension.
    d_tensions : numpy.ndarray, shape (C, len(inputs))
        Every cable's tension (units of EI) by each input.
    """
    problem = eq.problem
    n3 = 3 * eq.grid.count
    c = len(grads)
    taut = [int(j) for j in np.flatnonzero(problem.held & state.active)]
    columns = eq.columns(shape, grads).reshape(c, n3)
    gmat = grads[taut].reshape(len(taut), n3)
    tensioned = problem.tensioned if problem.tensioned is not None else np.zeros(c, dtype=bool)
    inputs = [j for j in range(c) if problem.held[j] or tensioned[j]]
    # right-hand sides: one column per input, then the taut cables' tension columns
    rhs = np.zeros((n3, len(inputs)))
    length = np.zeros((len(taut), len(inputs)))
    d_tensions = np.zeros((c, len(inputs)))
    for k, j in enumerate(inputs):
        if problem.held[j]:
            if j in taut:
                length[taut.index(j), k] = -1.0
        else:
            rhs[:, k] = -columns[j]
            d_tensions[j, k] = 1.0
    sol = jac.solve(np.concatenate([rhs, columns[taut].T], axis=1))
    du, jb = sol[:, : len(inputs)], sol[:, len(inputs) :]
    if len(taut):
        d_t = np.linalg.solve(gmat @ jb, gmat @ du - length)
        du = du - jb @ d_t
        d_tensions[taut] = d_t
    return inputs, du, d_tensions


def solve_point(
    eq: Equations,
    start: State,
    fraction: float,
    watch: bool = False,
    on_k: bool = False,
    budget: Budget | None = None,
):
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
    on_k : bool, optional
        Start Newton on K (see ``newton``).
    budget : Budget, optional
        Charged every Newton iteration.

    Returns
    -------
    State or None
        None when no active set converges.

    Raises
    ------
    BudgetSpent
        The budget ran out.
    """
    grid, prob = eq.grid, eq.problem
    active = start.active.copy()
    u, tensions = start.u, start.tensions
    total = 0
    first = None
    for _ in range(2 * int(prob.held.sum()) + 2):
        out = newton(eq, u, tensions, active, fraction, watch, on_k, budget)
        if out is None:
            return None
        point, its, kkt, step = out
        first = step if first is None else first
        u, tensions, lengths = point.u, point.tensions, point.lengths
        total += its
        slack = active & (tensions < -_ACTIVE_TOL)
        stretched = prob.held & ~active & (lengths > grid.rest_lengths - fraction * prob.pulls + 1e-10)
        if not slack.any() and not stretched.any():
            return State(
                u, np.where(prob.held & ~active, 0.0, tensions), active, fraction, total, point.shape, kkt, first
            )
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

    The Jacobian (its symmetric part; exact for conservative loads, an approximation with
    friction, only sufficient with a tip moment: see ``diverges``) positive definite on the
    motions that keep the taut cables' lengths (a large penalty on the others), by a block
    Cholesky. The buckling modes of a round rod come in pairs, so the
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


def diverges(state: State, budget: Budget | None = None) -> bool:
    """Whether a real eigenvalue of the reduced Jacobian is at or below zero (divergence).

    The test of a state with a tip moment, whose Jacobian is unsymmetric: the symmetric part
    positive definite (``stable``) rules it out at once (every eigenvalue then has a positive
    real part); else the eigenvalues of J on the motions that keep the taut cables' lengths,
    dense. Complex eigenvalues (flutter-type, dynamic) are not assessed.

    Parameters
    ----------
    state : State
    budget : Budget, optional
        The dense eigenvalues (seconds on a loaded machine) run through ``budget.run``: its time
        limit and Ctrl-C are answered while they are computed.

    Returns
    -------
    bool

    Raises
    ------
    BudgetSpent
        The time ran out.
    """
    last = state.kkt
    if last is None or stable(state):
        return False
    jac = last.jac.dense()
    if len(last.gmat):  # on the null space of the taut cables' length gradients
        basis = np.linalg.qr(last.gmat.T, mode="complete")[0][:, len(last.gmat) :]
        jac = basis.T @ jac @ basis
    values = np.linalg.eigvals(jac) if budget is None else budget.run(np.linalg.eigvals, jac)
    real = np.abs(values.imag) <= 1e-8 * np.abs(values).max()
    return bool(np.any(values.real[real] <= 0))
