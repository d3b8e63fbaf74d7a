"""Continuation of the rod's equilibrium (docs/mechanics.md, "Several cables"): from the unloaded
straight robot, or a solved state, to the inputs asked, ramping pulls, tensions and loads
together, halving the step where Newton (newton.py) fails, lands on an unstable state or off the
branch followed (too far from the predictor), and stopping where the rod loses stability. Numpy only.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from ..errors import SolverError
from .budget import DEFAULT_SETTINGS, Budget, BudgetSpent, RodSettings
from .equations import Equations, Problem, State
from .linear import Jacobian
from .newton import CHORD_RATE, diverges, newton, solve_point, stability_sign, stable, tangent
from .vectors import dot

#: Continuation: the largest pull change per step (mm), and the smallest step (as a fraction
#: of the path) before giving up.
PULL_STEP = 10.0
MIN_STEP = 1.0 / 4096
#: A state found unstable on a step of MIN_STEP is a loss of stability only if it follows on from
#: the stable one: no frame turned by more than this (rad; an upper bound, h sum |du|). A larger
#: change is Newton landing on another, unstable, equilibrium (a cantilever under a large
#: transverse load, bent back the other way), not buckling.
_JUMP = 0.05
#: A step counts only if Newton's state follows on from the predictor (as the kinematic solver's
#: steps): the secant through the last two states, or else the tangent (Newton's first step from
#: the last state, a fresh Jacobian there). No disk frame may turn from the predictor's by more than
#: this (rad; the bound h sum |du|, which times the robot's length bounds the points' moves). Past
#: it, halve the step as for a failed Newton: a long first step from the straight robot can land
#: on the mirror branch.
_FOLLOW = 0.25
#: ... or, on a long step, within this share of the step itself (the turn from the last state to
#: the predictor, and to Newton's state, both): a predictor's error grows with the square of the
#: step, so a long step landing this close is on the path followed, while the mirror branch lies
#: about twice the step away. A twist about the backbone turns every frame: ramped in at once, a
#: 2000 N mm twist of a 200 mm robot turns its tip by 53 rad, which the bound alone cut into
#: about ninety steps (516 Newton iterations); the predictor foresaw it to a tenth.
_SHARE = 0.25
#: A warm step extrapolates the last states by the polynomial through them where the new inputs
#: lie this close to the same extrapolation of the last inputs, as a share of the step: the
#: inputs are then smooth in the steps (samples of a smooth path).
_SMOOTH = 0.25
#: ... through up to this many of the last states (a polynomial of one degree less): on the
#: two-section robot, tension steps of 3% met the tolerance at once through five, 0.03% through
#: three.
_TRAIL = 5


def _extrapolation(count: int) -> np.ndarray:
    """The weights of ``count`` equally spaced samples, oldest first, that give the value one
    step past the newest of the polynomial through them."""
    return np.array([(-1.0) ** (count - 1 - j) * math.comb(count, j) for j in range(count)])


#: _extrapolation's weights through 3 to _TRAIL samples, made once (every warm step uses them)
_WEIGHTS = {count: _extrapolation(count) for count in range(3, _TRAIL + 1)}
_ANY = np.logical_or.reduce  # of a 1-D bool array, without np.any's Python layers


def _equal(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two 1-D arrays of one length are equal everywhere (np.array_equal less its checks)."""
    return a is b or (a.shape == b.shape and not _ANY(a != b))


def _turn(h, du) -> float:
    """h sum |du_j|: a bound on how far any frame turns (rad) between curvatures du (N, 3) apart
    (h one element length, or each element's)."""
    if isinstance(h, np.ndarray) and h.ndim:
        return float((h * np.sqrt(dot(du, du))).sum())
    return h * float(np.sqrt(dot(du, du)).sum())


def _follows(h, last, predicted, new) -> bool:
    """Whether Newton's state ``new`` follows on from the predictor (_FOLLOW, _SHARE), from the
    state ``last``: curvatures (N, 3) each."""
    miss = _turn(h, new - predicted)
    return miss <= _FOLLOW or miss <= _SHARE * min(_turn(h, new - last), _turn(h, predicted - last))


def _between(a, b, s):
    """Friction exponents along the path (None: frictionless)."""
    if a is None and b is None:
        return None
    a = np.zeros_like(b) if a is None else a
    return a + s * ((np.zeros_like(a) if b is None else b) - a)


def _no_equilibrium(describe: Callable[[float], str], s: float) -> SolverError:
    """The error of a path that stops at fraction s without a loss of stability shown."""
    where = (
        f"past {describe(s)} (load fraction {s:.6g} of the way from the unloaded robot)"
        if s > 0
        else (f"at any step from {describe(s)}")
    )
    return SolverError(
        f"the rod found no equilibrium {where}; a load past buckling, or a pull too large for this robot; "
        "try smaller loads or pulls, or more elements per segment"
    )


def continuation(
    eq: Equations,
    start: State,
    begin: Problem | None,
    end: Problem,
    describe: Callable[[float], str],
    progress: Callable[[float], None] | None = None,
    previous: State | None = None,
    behind: float = 0.0,
    settings: RodSettings = DEFAULT_SETTINGS,
) -> State:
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
    settings : RodSettings, optional
        The budget of this path (Newton iterations, time).

    Returns
    -------
    State

    Raises
    ------
    SolverError
        Saying where it stopped (the budget spent: how far it got, and the residual there).
    """
    budget = Budget(settings)
    try:
        return _continue(eq, start, begin, end, describe, progress, previous, behind, budget)
    except BudgetSpent as e:
        s = budget.reached
        raise SolverError(
            f"the rod stopped at {e.what}, {100 * s:.4g}% of the way from the "
            f"{'unloaded robot' if begin is None else 'last shape'} ({describe(s)}); Newton's residual on the "
            f"step past it {e.residual:.2g}: allow more max_iterations or ask for less",
            mentions=("max_iterations",),
        ) from None


def _continue(eq, start, begin, end, describe, progress, previous, behind, budget: Budget) -> State:
    """``continuation``'s path, charged to ``budget`` (whose ``reached`` follows the fraction done)."""
    change = np.abs(end.pulls - (begin.pulls if begin is not None else 0.0)).max(initial=0.0)
    step = 1.0 / max(1, math.ceil(change / PULL_STEP - 1e-12))
    state = replace(start, fraction=0.0)
    history = [replace(previous, fraction=-behind), state] if previous is not None and behind > 0 else [state]
    s = 0.0
    base = (
        begin
        if begin is not None
        else Problem(end.held, 0 * end.pulls, 0 * end.tensions, 0 * end.node_phi, 0 * end.moment)
    )
    watch = end.loaded
    # a tip moment of fixed direction is not conservative in 3D: the symmetric part of J is then
    # no stability test (an end moment bending a rod into a circle fails it); a real eigenvalue
    # of J at or below zero (crossed at a limit or bifurcation point) is
    moment = begin is None and bool(end.moment.any())
    reference = stability_sign(start) if begin is not None else 1.0
    if begin is None:  # from the straight robot: the cables to pull are taut from the start
        state = State(state.u, state.tensions, state.active | (end.held & (end.pulls > 0)), state.fraction)
    while s < 1.0:
        target = min(1.0, s + step)
        if begin is None and target == 1.0:  # the whole way from the unloaded robot: 0 + 1 (end - 0) is end
            mix = end
        else:
            mix = Problem(
                end.held,
                base.pulls + target * (end.pulls - base.pulls),
                base.tensions + target * (end.tensions - base.tensions),
                base.node_phi + target * (end.node_phi - base.node_phi),
                base.moment + target * (end.moment - base.moment),
                end.tensioned,
                _between(base.friction, end.friction, target),
            )
        eq.problem = mix
        guess = state
        if len(history) >= 2 and history[-1].fraction != history[-2].fraction:  # secant predictor
            (a, b), t = history[-2:], (target - history[-1].fraction) / (history[-1].fraction - history[-2].fraction)
            guess = State(b.u + t * (b.u - a.u), b.tensions + t * (b.tensions - a.tensions), b.active, b.fraction)
        new = solve_point(eq, guess, 1.0, watch, guess is not state, budget)
        if new is None and guess is not state:
            guess, new = state, solve_point(eq, state, 1.0, watch, budget=budget)
        # the predictor: the secant's, or from a solved state the tangent (Newton's first step there)
        predicted = guess.u if guess is not state or new is None else new.first
        if new is not None and not _follows(eq.grid.h, state.u, predicted, new.u):
            new = None  # another branch, not the one followed
        if new is None:
            step /= 2
            if step < MIN_STEP:
                raise _no_equilibrium(describe, s)
            continue
        # ramping conservative loads in from the unloaded robot: the thorough test; later steps
        # of a sweep (loads fixed, inputs moving): a change of det J's sign
        sign = stability_sign(new)
        if moment:
            unstable = diverges(new, budget)
        else:
            unstable = watch and (not stable(new) if begin is None else bool(reference and sign and sign != reference))
        if unstable:  # a step too long lands on another, unstable, equilibrium: cut it as far as a failure
            if step > MIN_STEP:
                step /= 2
                continue
            if _turn(eq.grid.h, new.u - state.u) > _JUMP:
                raise _no_equilibrium(describe, s)
            raise SolverError(
                f"the rod loses stability (buckles) between {describe(s)} and {describe(target)} "
                f"(load fraction {s:.6g} to {target:.6g}): past it, no stable shape follows "
                "continuously from the unloaded robot"
            )
        new.fraction = target
        new.iterations += state.iterations
        s, state = target, new
        budget.reached = s
        reference = sign or reference
        history = [history[-1], new]
        step = min(1.0, step * 2)
        if progress is not None:
            progress(s)
    return state


class Chord:
    """Warm steps of a sequence of inputs by a chord Newton on one factored Jacobian.

    Each step predicts the state at the new inputs and corrects it by Newton steps with ``jac``
    itself, never a fresh one. The prediction moves the last state along its slope in the
    inputs (the Euler predictor: at first the tangent by the implicit function theorem with
    ``jac``, then corrected by Broyden's rank-one secant update after every step, so that the
    last move is foreseen exactly although ``jac`` ages). Where the inputs follow their own
    polynomial extrapolation from the last three to five (a control loop's smooth inputs, as
    sampled; the most points they follow, so that a kink in them is soon left behind) it is
    the same extrapolation of the last states, with the slope taking the inputs' departure
    from it: its error is of the order of the step to the power of the
    points, so that a small step's prediction meets the tolerance at once and costs one
    residual. The states extrapolated from are each polished by the chord step from it (an
    unchecked but better estimate: extrapolating from the checked states alone amplifies their
    errors, within the tolerance, from step to step).

    ``step`` gives None (the caller then continues with fresh Jacobians and every check, and
    makes a new Chord) when a Newton step cuts the error by less than newton.CHORD_RATE, the
    friction branch changes, the held cables' active set changes or the state does not follow
    on from the prediction; where the prediction met the tolerance at once, when ``jac``'s
    tangent at the new state foresees the move just made less well than to CHORD_RATE. The
    stability test needs nothing more: a chord iteration contracts only while every
    eigenvalue of jac^-1 J lies within the unit circle about 1, so det J keeps the sign of
    det jac, which the state had (its kkt is jac's).

    Parameters
    ----------
    jac : linear.Jacobian
        Factored, of a state on the friction branch of the steps.
    """

    def __init__(self, jac: Jacobian) -> None:
        self.jac = jac
        self.slope: tuple[np.ndarray, np.ndarray] | None = None  # the inputs; d (u, tensions) / d input
        # the last (up to three) states' (u, tensions) as one vector, polished, and their inputs;
        # ``last`` the state the newest was returned as (the next step must start from it)
        self.trail: list[tuple[np.ndarray, np.ndarray]] = []
        self.last: State | None = None

    def step(self, eq: Equations, state: State, begin: Problem, budget: Budget) -> State | None:
        """The state at ``eq.problem`` from ``state``, solved at ``begin``; None where the chord fails.

        Parameters
        ----------
        eq : Equations
            At the new problem.
        state : State
            Solved at ``begin``, with its shape.
        begin : Problem
        budget : Budget

        Returns
        -------
        State or None
        """
        end, jac, grid = eq.problem, self.jac, eq.grid
        if state.shape is None or jac.unloaded or not _equal(begin.held, end.held):
            return None
        if begin.friction is not None or end.friction is not None:
            if begin.friction is None or end.friction is None or not _equal(begin.friction, end.friction):
                return None
            kept = getattr(state.shape, "friction", None)  # the shape's capstan factors must be of this branch
            if kept is None or not _equal(kept[2], end.friction):
                return None
        n3 = 3 * grid.count
        if self.slope is None:
            eq.problem = begin  # the tangent's right-hand sides are the state's own
            which, du, d_t = tangent(eq, state, state.shape, grid.unit_loads(state.shape), jac)
            eq.problem = end
            self.slope = np.array(which, dtype=np.intp), np.concatenate([du, d_t])
        inputs, slope = self.slope
        there = np.where(end.held, end.pulls, end.tensions)[inputs]
        if self.last is not state:  # (a new chord, or the caller went on from another state)
            self.trail = [
                (
                    np.concatenate([state.u.ravel(), state.tensions]),
                    np.where(begin.held, begin.pulls, begin.tensions)[inputs],
                )
            ]
        x, here = self.trail[-1]  # (the last step's inputs are ``begin``'s)
        change = there - here
        linear = slope @ change
        predicted = None
        # the inputs' polynomial extrapolation, and the states': through the most points the inputs follow
        if len(self.trail) >= 3:
            given = np.array([p for _, p in self.trail])
            bound = _SMOOTH * _SMOOTH * change.dot(change)
            for count in range(len(self.trail), 2, -1):
                weights = _WEIGHTS[count]
                miss = there - weights @ given[-count:]
                if miss.dot(miss) <= bound:
                    predicted = weights @ np.array([xi for xi, _ in self.trail[-count:]]) + slope @ miss
                    break
        if predicted is None:
            predicted = x + linear
        u = predicted[:n3].reshape(state.u.shape)
        tensions = predicted[n3:]
        ahead = (
            np.where(end.held, 0.0, end.tensions - begin.tensions),
            np.where(end.held, end.pulls - begin.pulls, 0.0),
        )
        out = newton(
            eq, u, tensions, state.active, 1.0, watch=True, budget=budget, reuse=jac, chord_only=True, ahead=ahead
        )
        if out is None:
            return None
        point, its, kkt, first = out
        if _ANY(state.active & (point.tensions < -1e-12)):
            return None
        slack = end.held & ~state.active
        if _ANY(slack & (point.lengths > grid.rest_lengths - end.pulls + 1e-10)):
            return None
        if its and not _follows(grid.h, state.u, u, point.u):  # (with no step taken, the prediction itself)
            return None
        if point.foreseen is not None:  # no chord step showed that jac still contracts: its tangent must foresee
            moved = point.u - x[:n3].reshape(state.u.shape)  # from the polished last state, as predicted
            if _turn(grid.h, point.foreseen - moved) > CHORD_RATE * _turn(grid.h, moved):
                return None
        tensions = np.where(slack, 0.0, point.tensions)
        new = State(point.u, tensions, state.active.copy(), 1.0, state.iterations + its, point.shape, kkt, first)
        best_u, best_t = point.polished if point.polished is not None else (point.u, tensions)
        best = np.concatenate([best_u.ravel(), np.where(slack, 0.0, best_t)])
        size = float(change @ change)
        if size > 0:  # Broyden: the slope takes the step just made exactly
            self.slope = inputs, slope + np.multiply.outer(best - x - linear, change / size)
        self.trail = self.trail[1 - _TRAIL :] + [(best, there)]
        self.last = new
        return new
