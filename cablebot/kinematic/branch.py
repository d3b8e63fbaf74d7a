"""The natural branch: continuation of the segment problems from zero pull (docs/model.md).

A segment problem depends only on its phi and the shortening ratio r = 1 - pull/La (and on
l0 and a), so its natural branch is traced in r, from r = 1 (the undeformed pose, x = 0)
down, and kept. It is traced only as far as a solve needs, and on to its end only when the
largest pull is asked for; its points do not depend on where it was stopped and resumed, so
the end (the largest pull) is one value whatever was solved first. Every solve starts from
the traced branch, interpolated at its ratio, and Newton's method finishes the job. The
problems of phi and -phi are mirror images (c2 and psi change sign), so one trace serves
both. Numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from ..errors import SolverError
from ..robot.model import MAX_HOLES, Robot, Routing, cable_segment_lengths, check_model, segment_geometry
from .continuation import MIN_C3, MIN_STEP, PREDICTOR_TOL, STEP_MAX_ITER, trace
from .segment import (
    DEFAULT_OPTIONS,
    Cables,
    SolverOptions,
    check_options,
    newton,
    newton_cables,
    objective,
    undeformed_length,
    zero_length_pose,
)

__all__ = ["Branch", "branches", "natural_branches", "solve_on_branch", "trace"]

#: Cable lengths (mm) below which a branch that ends at zero length is taken at its end.
_ZERO_LENGTH_MM = 1e-12
#: Mirror of a solution x = (c1, c2, psi): the problem of -phi.
_MIRROR = np.array([1.0, -1.0, -1.0])


def _step_scale(la, a) -> np.ndarray:
    """The range of r over which a branch changes, as a share of the whole (0, 1]: a cable
    shortens by at most about 2 a per segment, so for l0 >> a the branch lies within 4 a / la
    of r = 1 and the steps in r shrink with it (else a long robot's branch is one step)."""
    return np.minimum(1.0, 4.0 * np.asarray(a, dtype=float) / np.asarray(la, dtype=float))


class _Trace:
    """The traced part of one natural branch (for phi >= 0), extended in place."""

    def __init__(self) -> None:
        self.r, self.x, self.lam = [1.0], [np.zeros(3)], [0.0]
        self.end: float | None = None  # None: not traced to its end yet
        self.step: float | None = None  # the step the trace goes on with (None: the first)
        self._arrays = None

    def arrays(self):
        if self._arrays is None or len(self._arrays[0]) != len(self.r):
            self._arrays = (np.array(self.r), np.array(self.x), np.array(self.lam))
        return self._arrays

    def reaches(self, ratio: float) -> bool:
        return self.r[-1] <= ratio or self.end is not None


@dataclass(frozen=True)
class Branch:
    """The traced natural branch of one segment problem.

    r: (M,) shortening ratios, decreasing from 1; x: (M, 3) and lam: (M,) the solutions there;
    end: the smallest ratio the branch reaches (0 where the cable reaches zero length), or None
    while it has not been traced to its end.
    """

    trace: _Trace
    sign: float

    @property
    def r(self) -> np.ndarray:
        """Shortening ratios 1 - pull/La of the traced points, (M,), decreasing from 1."""
        return self.trace.arrays()[0]

    @property
    def x(self) -> np.ndarray:
        """Solutions (c1, c2, psi) at the traced points, (M, 3), psi in rad (mirrored for phi < 0)."""
        x = self.trace.arrays()[1]
        return x if self.sign > 0 else x * _MIRROR

    @property
    def lam(self) -> np.ndarray:
        """Lagrange multipliers at the traced points, (M,), rad^2 / mm."""
        return self.trace.arrays()[2]

    @property
    def end(self) -> float | None:
        """The smallest ratio the branch reaches (0 at zero cable length), or None while not traced to its end."""
        return self.trace.end

    def at(self, ratios: np.ndarray):
        """Linear interpolation of the traced solutions at some ratios.

        Parameters
        ----------
        ratios : numpy.ndarray, shape (P,)
            Shortening ratios 1 - pull/La (outside the traced range, the nearest end's values).

        Returns
        -------
        x : numpy.ndarray, shape (P, 3)
            (c1, c2, psi), psi in rad.
        lam : numpy.ndarray, shape (P,)
            Multipliers, rad^2 / mm.
        """
        r, x, lam = self.trace.arrays()
        rr = r[::-1]
        x = np.stack([np.interp(ratios, rr, x[::-1, i]) for i in range(3)], axis=1)
        return (x if self.sign > 0 else x * _MIRROR), np.interp(ratios, rr, lam[::-1])


def _single_cable(phi, la, rho=1.0):
    """The problems of ``trace`` for one cable: U segments with angles phi, lengths la."""

    def at(idx, r):
        return Cables.single(phi[idx], la[idx] * r, rho)

    return at


def _extend(
    traces: list[_Trace], phi: np.ndarray, l0: float, a: float, options: SolverOptions, down_to: float, rho: float
) -> None:
    """Trace the branches of angles phi (>= 0, rad) on to ratio ``down_to``, or to their ends
    (down_to = 0). The trace goes on from where it stopped with the step it had, and stops at
    its first point at or below down_to, so its points are the same however it is cut into
    calls. A branch stopped short of down_to has ended there (its end is then located by
    ``_locate_ends``); one that got within MIN_STEP of zero length ends at zero length, its
    last point solved exactly."""
    todo = [u for u, tr in enumerate(traces) if not tr.reaches(down_to)]
    if not todo:
        return
    la = undeformed_length(phi[todo], l0, a, rho)
    scale = _step_scale(la, a)
    first = options.continuation_step / 4 * scale
    steps = np.array([first[i] if traces[u].step is None else traces[u].step for i, u in enumerate(todo)])
    starts = [(tr.r[-2:], tr.x[-2:], [np.atleast_1d(v) for v in tr.lam[-2:]]) for tr in (traces[u] for u in todo)]
    rs, xs, lams = trace(
        _single_cable(phi[todo], la, rho),
        len(todo),
        1,
        l0,
        a,
        options,
        starts=starts,
        r_to=np.full(len(todo), down_to),
        scale=scale,
        steps=steps,
        land=False,
    )
    zero, ended = [], []
    for i, u in enumerate(todo):
        tr, n_old = traces[u], len(starts[i][0])  # the trace returns its start points too
        tr.r += rs[i][n_old:]
        tr.x += xs[i][n_old:]
        tr.lam += [float(v[0]) for v in lams[i][n_old:]]
        tr.step = float(steps[i])
        if tr.r[-1] <= MIN_STEP:
            zero.append(i)
        elif tr.r[-1] > down_to:
            ended.append(i)
    if ended:
        _locate_ends([traces[todo[i]] for i in ended], phi[[todo[i] for i in ended]], la[ended], l0, a, options, rho)
    if zero:
        x, ok = zero_length_pose(phi[[todo[i] for i in zero]], np.array([xs[i][-1] for i in zero]), l0, a, options)
        if rho != 1.0:  # holes on circles of different radii: the branch is taken to its last traced point
            ok[:] = False
        for j, i in enumerate(zero):
            tr = traces[todo[i]]
            if ok[j]:  # the cable reaches zero length: the branch ends at r = 0, exactly solved
                r1, r2 = tr.r[-2], tr.r[-1]
                tr.lam.append(tr.lam[-1] + (tr.lam[-1] - tr.lam[-2]) * r2 / (r1 - r2))
                tr.r.append(0.0)
                tr.x.append(x[j])
                tr.end = 0.0
            else:
                tr.end = tr.r[-1]


#: The ends of the branches are located by bisection to this width in the ratio: times La,
#: 1e-15 La of pull (1e-9 mm for La up to 1e6 mm, the largest robot a routing file accepts).
_END_TOL = 1e-15


def _locate_ends(
    traces: list[_Trace], phi: np.ndarray, la: np.ndarray, l0: float, a: float, options: SolverOptions, rho: float
) -> None:
    """Set the end of branches whose trace stopped (its step fell below MIN_STEP).

    The end is the smallest ratio a continuation step from the trace's last point reaches
    (the trace's own test: Newton's method converges to a strict minimum within
    PREDICTOR_TOL of the secant predictor, with c3 >= MIN_C3), found by bisection between
    that point and the last step that failed, to _END_TOL. The point found is added to the
    trace, so a solve at any ratio down to the end starts from bracketing points. The end
    depends only on the trace, which depends only on (phi, l0, a, options): it is one value
    for a robot and routing, whichever pulls were solved before.
    """
    step_options = replace(options, max_iter=min(options.max_iter, STEP_MAX_ITER))
    r1 = np.array([tr.r[-1] for tr in traces])
    prev = [-2 if len(tr.r) > 1 else -1 for tr in traces]  # a one-point trace has no secant
    r0 = np.array([tr.r[j] if j == -2 else math.inf for tr, j in zip(traces, prev, strict=True)])
    x1, x0 = np.array([tr.x[-1] for tr in traces]), np.array([tr.x[j] for tr, j in zip(traces, prev, strict=True)])
    lam1 = np.array([tr.lam[-1] for tr in traces])
    lam0 = np.array([tr.lam[j] for tr, j in zip(traces, prev, strict=True)])
    # the trace's last (failed) try was twice its final step below its last point
    bad = np.maximum(r1 - 2 * np.array([tr.step for tr in traces]), 0.5 * r1)
    good, x_good, lam_good = r1.copy(), x1.copy(), lam1.copy()
    while (good - bad > _END_TOL).any():
        test = 0.5 * (good + bad)
        t = ((test - r1) / (r1 - r0))[:, None]
        start, start_lam = x1 + t * (x1 - x0), lam1 + t[:, 0] * (lam1 - lam0)
        sol = newton_cables(Cables.single(phi, la * test, rho), l0, a, start, start_lam[:, None], step_options)
        c3_sq = 1.0 - sol.x[:, 0] ** 2 - sol.x[:, 1] ** 2
        ok = sol.natural & (np.abs(sol.x - start).max(axis=1) <= PREDICTOR_TOL) & (c3_sq >= MIN_C3 * MIN_C3)
        live = good - bad > _END_TOL  # each branch bisected to its own tolerance, whatever the others need
        ok &= live
        test = np.where(live, test, bad)
        good = np.where(ok, test, good)
        x_good[ok], lam_good[ok] = sol.x[ok], sol.lam[ok, 0]
        bad = np.where(ok, bad, test)
    for i, tr in enumerate(traces):
        if good[i] < r1[i]:
            tr.r.append(float(good[i]))
            tr.x.append(x_good[i])
            tr.lam.append(float(lam_good[i]))
        tr.end = float(good[i])


#: Traces kept between calls: every distinct |phi| of two robots with the most holes a routing
#: file accepts (at most MAX_HOLES / 2 each). With fewer, a routing with more distinct angles
#: was traced again from r = 1 in every call, solve_pulls' two calls included (the same points,
#: many times the time). A trace to its end has about 50 points (about 200 bytes each).
_KEPT_TRACES = 2 * (MAX_HOLES // 2 + 1)


@lru_cache(maxsize=_KEPT_TRACES)
def _trace_of(phi: float, l0: float, a: float, options: SolverOptions, rho: float) -> _Trace:
    return _Trace()


def branches(
    phis, l0: float, a: float, options: SolverOptions, down_to: float = 0.0, rho: float = 1.0
) -> tuple[Branch, ...]:
    """The natural branches of segment problems, traced at least down to a ratio and kept for later calls.

    Parameters
    ----------
    phis : iterable of float
        Routing angles, rad (phi and -phi share one trace).
    l0, a : float
        Segment length and hole radius, mm.
    options : SolverOptions
        Tolerance, iteration limit and largest step.
    down_to : float, optional
        Smallest shortening ratio needed (default 0: to their ends).
    rho : float, optional
        Disk k's hole radius over disk k+1's, ``a`` (default 1; see Cables.single).

    Returns
    -------
    tuple of Branch
        One per angle, in the order given.
    """
    phis = [float(p) for p in phis]
    keys = sorted({abs(p) for p in phis})
    traces = [_trace_of(p, l0, a, options, rho) for p in keys]
    _extend(traces, np.array(keys), l0, a, options, down_to, rho)
    by_key = dict(zip(keys, traces, strict=True))
    return tuple(Branch(by_key[abs(p)], -1.0 if p < 0 else 1.0) for p in phis)


def natural_branches(
    phis: tuple[float, ...], l0: float, a: float, options: SolverOptions, rho: float = 1.0
) -> tuple[Branch, ...]:
    """The natural branches of the segment problems with angles ``phis``, traced to their ends.

    A branch ends at a fold (the constrained minimum stops being one), where the next disk
    turns over (the chord becomes perpendicular to the disk normal: the trace stops at
    c3 = MIN_C3) or where the cable length reaches zero (then its last point, r = 0, is solved
    exactly). The end is the smallest ratio a continuation step from the trace's last point
    reaches, located by bisection to _END_TOL and added to the trace (see _locate_ends), so
    every ratio from 1 down to it can be solved; near a turning-over disk that is a little
    before the exact end (for straight routing on the paper's robot, about 2e-4 mm of pull
    short of 2 n a). It does not depend on what was traced before.

    Parameters
    ----------
    phis : tuple of float
        Routing angles, rad.
    l0, a : float
        Segment length and hole radius, mm.
    options : SolverOptions
        Tolerance, iteration limit and largest step.
    rho : float, optional
        Disk k's hole radius over disk k+1's, ``a`` (default 1; see Cables.single).

    Returns
    -------
    tuple of Branch
        One per angle, each with ``end`` set.
    """
    return branches(phis, l0, a, options, 0.0, rho)


natural_branches.cache_clear = _trace_of.cache_clear  # type: ignore[attr-defined]


def solve_on_branch(phi, la, ratios, l0, a, options: SolverOptions, rho: float = 1.0):
    """Solve U distinct segment problems at P shortening ratios on their natural branches.

    The branches are traced down to the smallest ratio as needed; all U x P problems start from
    their traced branch, interpolated, and are solved in one batch.

    Parameters
    ----------
    phi : numpy.ndarray, shape (U,)
        Routing angles, rad.
    la : numpy.ndarray, shape (U,)
        Undeformed cable lengths, mm.
    ratios : array_like, shape (P,)
        Shortening ratios 1 - pull/La, each at most 1 and not below the branch ends (0: zero
        cable length, where a branch ends there).
    l0, a : float
        Segment length and hole radius, mm.
    options : SolverOptions
        Tolerance, iteration limit and largest step.
    rho : float, optional
        Disk k's hole radius over disk k+1's, ``a`` (default 1; see Cables.single).

    Returns
    -------
    x : numpy.ndarray, shape (U, P, 3)
        (c1, c2, psi), psi in rad.
    objective : numpy.ndarray, shape (U, P)
        f, rad^2.
    iterations : numpy.ndarray of int, shape (U, P)
        Newton iterations of the final solve.

    Raises
    ------
    SolverError
        A problem could not be solved on its natural branch.
    """
    phi = np.asarray(phi, dtype=float)
    keys, first, which = np.unique(np.abs(phi), return_index=True, return_inverse=True)
    if len(keys) == len(phi) and (phi >= 0).all():
        return _solve_on_branch(phi, la, ratios, l0, a, options, rho)[:3]
    # The problem of -phi is the mirror image of that of phi, and so is every step of its
    # solve, bit for bit (each operation is odd or even in c2, psi and sin phi): solve phi
    # once and mirror it (+ 0.0: the mirror of a zero is the +0.0 its own solve ends with).
    x, obj, iterations = _solve_on_branch(keys, np.asarray(la, dtype=float)[first], ratios, l0, a, options, rho)[:3]
    x = x[which]
    x[phi < 0] *= _MIRROR
    return x + 0.0, obj[which], iterations[which]


#: Newton steps past the tolerance in every solve on a branch: a sweep's points at rounding
#: level (within the tolerance alone, 1e-8 mm apart at the tip of the paper's robot), the same
#: whether a problem was started from the traced branch or between solved neighbours.
_EXTRA_STEPS = 1


def _newton_settled(phi, length, l0, a, x0, lam0, options: SolverOptions, rho: float):
    """``newton`` with one step past the tolerance (its solutions at rounding level); a problem
    that step leaves off the natural branch (at a branch's end, where the KKT determinant's sign
    is rounding) is solved again from the same start without it, as it was before."""
    sol = newton(phi, length, l0, a, x0, lam0, options, _EXTRA_STEPS, rho)
    off = np.flatnonzero(~sol.natural)
    if len(off):
        plain = newton(phi[off], length[off], l0, a, x0[off], lam0[off], options, 0, rho)
        for name in ("x", "lam", "objective", "residual", "iterations", "converged", "natural"):
            getattr(sol, name)[off] = getattr(plain, name)
    return sol


#: Distinct ratios in a batch from which it is solved in two passes: every _COARSE-th from the
#: traced branch (a few Newton steps each), the rest polished from between those (one step).
_POLISH_FROM = 64
_COARSE = 32


def _distinct(values: np.ndarray) -> np.ndarray:
    """The sorted distinct values (np.unique without return_inverse imports numpy.ma, 25 ms of a
    solve's start-up)."""
    ordered = np.sort(values)
    return ordered[np.r_[True, ordered[1:] != ordered[:-1]]] if len(ordered) else ordered


def _solve_on_branch(phi, la, ratios, l0, a, options: SolverOptions, rho: float):
    """solve_on_branch's x, objective and iterations, and the multipliers, (U, P)."""
    ratios = np.asarray(ratios, dtype=float)
    distinct = _distinct(ratios)
    if len(distinct) < _POLISH_FROM:
        return _solve_traced(phi, la, ratios, l0, a, options, rho)
    # A dense batch: its solutions at every _COARSE-th ratio, interpolated by parabolas through
    # the three nearest, start within about (spacing)^3 times the branch's third derivative,
    # far closer than the traced branch's points; one Newton step then lands at rounding level.
    n_u, n_p = len(phi), len(ratios)
    coarse = distinct[_distinct(np.r_[np.arange(0, len(distinct), _COARSE), len(distinct) - 1])]
    xc, _, _, lamc = _solve_traced(phi, la, coarse, l0, a, options, rho)
    j = np.clip(np.searchsorted(coarse, ratios) - 1, 0, len(coarse) - 3)
    t0, t1, t2 = coarse[j], coarse[j + 1], coarse[j + 2]
    weights = (
        (ratios - t1) * (ratios - t2) / ((t0 - t1) * (t0 - t2)),
        (ratios - t0) * (ratios - t2) / ((t1 - t0) * (t1 - t2)),
        (ratios - t0) * (ratios - t1) / ((t2 - t0) * (t2 - t1)),
    )
    x_mid = np.zeros((n_p, n_u, 3))
    lam_mid = np.zeros((n_p, n_u))
    for k, w in enumerate(weights):
        x_mid += w[:, None, None] * xc[:, j + k].transpose(1, 0, 2)
        lam_mid += w[:, None] * lamc[:, j + k].T
    x0, lam0 = x_mid.reshape(-1, 3), lam_mid.ravel()
    length = np.tile(la, n_p) * np.repeat(ratios, n_u)  # as _solve_traced's targets
    sol = _newton_settled(np.tile(phi, n_p), length, l0, a, x0, lam0, options, rho)
    good = sol.natural & (np.abs(sol.x - x0).max(axis=1) <= 2 * PREDICTOR_TOL)
    # near zero cable length, and any pull a problem of which is not solved: the traced solve
    good = good.reshape(n_p, n_u).all(axis=1) & (ratios * float(np.min(la)) > _ZERO_LENGTH_MM)
    x = sol.x.reshape(n_p, n_u, 3).transpose(1, 0, 2)
    obj, iterations, lam = (v.reshape(n_p, n_u).T for v in (sol.objective, sol.iterations, sol.lam))
    if not good.all():
        x, obj, iterations, lam = x.copy(), obj.copy(), iterations.copy(), lam.copy()
        again = np.flatnonzero(~good)
        x[:, again], obj[:, again], iterations[:, again], lam[:, again] = _solve_traced(
            phi, la, ratios[again], l0, a, options, rho
        )
    return x, obj, iterations, lam


def _solve_traced(phi, la, ratios, l0, a, options: SolverOptions, rho: float):
    """Every problem started from its traced branch, interpolated (see solve_on_branch)."""
    n_u, n_p = len(phi), len(ratios)
    found = branches(phi, l0, a, options, max(float(ratios.min()), 0.0), rho)
    starts = [b.at(ratios) for b in found]
    x0 = np.stack([s[0] for s in starts], axis=1).reshape(-1, 3)  # pull-major: (P * U, 3)
    lam0 = np.stack([s[1] for s in starts], axis=1).ravel()
    big_phi, big_la, big_r = np.tile(phi, n_p), np.tile(la, n_p), np.repeat(ratios, n_u)
    x = x0.copy()
    lam = lam0.copy()
    obj = np.zeros(len(x0))
    iterations = np.zeros(len(x0), dtype=int)
    residual = np.zeros(len(x0))
    good = np.ones(len(x0), dtype=bool)
    # at zero length (r = 0) the pose is the branch's exactly solved end, interpolated to it; so
    # within _ZERO_LENGTH_MM of zero cable length, where the problem degenerates (the last float
    # pulls below La) and the end's cable length is already within that of the target
    to_zero = np.tile([b.end == 0.0 for b in found], n_p)  # pull-major, as big_r
    at_end = (big_r <= 0.0) | (to_zero & (big_la * big_r <= _ZERO_LENGTH_MM))
    live = np.flatnonzero(~at_end)
    good[np.flatnonzero(at_end & ~to_zero)] = False
    obj[at_end] = objective(x0[at_end])
    if len(live):
        sol = _newton_settled(big_phi[live], big_la[live] * big_r[live], l0, a, x0[live], lam0[live], options, rho)
        x[live], obj[live], iterations[live], residual[live] = sol.x, sol.objective, sol.iterations, sol.residual
        lam[live] = sol.lam
        good[live] = sol.natural & (np.abs(sol.x - x0[live]).max(axis=1) <= 2 * PREDICTOR_TOL)
    if not good[live].all():  # near a branch end: follow the branch from the traced points above
        bad = live[~good[live]]
        starts = []
        for i in bad:
            b = found[i % n_u]
            j = max(int(np.searchsorted(-b.r, -big_r[i], side="left")) - 1, 0)  # last point with r >= target
            lo = max(j - 1, 0)
            starts.append((b.r[lo : j + 1].tolist(), list(b.x[lo : j + 1]), list(b.lam[lo : j + 1, None])))
        rs, xs, lams = trace(
            _single_cable(big_phi[bad], big_la[bad], rho),
            len(bad),
            1,
            l0,
            a,
            options,
            starts=starts,
            r_to=big_r[bad],
            scale=_step_scale(big_la[bad], a),
        )
        reached = np.array([r[-1] for r in rs]) <= big_r[bad] + 1e-15
        if reached.all():
            again = _newton_settled(
                big_phi[bad],
                big_la[bad] * big_r[bad],
                l0,
                a,
                np.array([x[-1] for x in xs]),
                np.array([lam[-1][0] for lam in lams]),
                options,
                rho,
            )
            x[bad], obj[bad], iterations[bad], residual[bad], lam[bad] = (
                again.x,
                again.objective,
                again.iterations,
                again.residual,
                again.lam,
            )
            good[bad] = again.natural
    if not good.all():
        i = int(np.flatnonzero(~good)[0])
        raise SolverError(
            f"the segment problem with phi = {math.degrees(big_phi[i]):g} deg at shortening ratio "
            f"{big_r[i]:.9f} could not be solved on its natural branch (KKT residual {residual[i]:.3g}); "
            "try a smaller pull, a larger max_iter or a smaller continuation_step"
        )
    return (
        x.reshape(n_p, n_u, 3).transpose(1, 0, 2),
        obj.reshape(n_p, n_u).T,
        iterations.reshape(n_p, n_u).T,
        lam.reshape(n_p, n_u).T,
    )


def distinct_angles(routing: Routing):
    """The distinct angles of a routing and which one each segment uses.

    Parameters
    ----------
    routing : Routing

    Returns
    -------
    angles : numpy.ndarray, shape (U,)
        rad, sorted.
    index : numpy.ndarray of int, shape (n,)
    """
    phi = routing.phi_rad.tolist()
    distinct = sorted(set(phi))
    where = {p: i for i, p in enumerate(distinct)}
    return np.array(distinct), np.array([where[p] for p in phi])


def segment_groups(robot: Robot, routing: Routing):
    """The segments of a per-disk robot grouped by the scalars their problems share.

    A segment problem takes its turn, l0_k, a_{k+1} and rho_k = a_k / a_{k+1} (docs/model.md,
    "Per-disk geometry"); the branch code takes the last three as scalars, so the segments are
    solved in groups that share them (one group for unequal spacing alone is not possible:
    each spacing is its own).

    Parameters
    ----------
    robot : Robot
    routing : Routing

    Returns
    -------
    geometry : SegmentGeometry
    groups : list of ((l0, a, rho), numpy.ndarray of int)
        The shared scalars and the segments of each group.
    """
    geo = segment_geometry(robot, routing)
    rho = geo.radius_from_mm / geo.radius_to_mm
    found: dict[tuple[float, float, float], list[int]] = {}
    for k, key in enumerate(zip(geo.length_mm.tolist(), geo.radius_to_mm.tolist(), rho.tolist(), strict=True)):
        found.setdefault(key, []).append(k)
    return geo, [(key, np.array(idx)) for key, idx in found.items()]


def _largest_pull(total: float, end: float) -> float:
    """The largest pull p (a float) whose ratio 1 - p / total, as the solver computes it, is
    not below ``end``: the boundary rule is exact in floating point, pulls up to it are
    solved and none above it."""
    p = total * (1.0 - end)
    while p > 0.0 and 1.0 - p / total < end:
        p = math.nextafter(p, 0.0)
    while 1.0 - math.nextafter(p, math.inf) / total >= end:
        p = math.nextafter(p, math.inf)
    return p


def max_pull(robot: Robot, routing: Routing, options: SolverOptions = DEFAULT_OPTIONS) -> float:
    """Largest reachable pull: where the natural branch ends, from zero pull up.

    Every segment shares the shortening ratio 1 - pull/La, so the answer is set by the
    segment whose branch ends first (a fold, a disk turning over, or the cable reaching zero
    length). It is the largest pull the solver follows the branch to: the end of the trace of
    the branches (natural_branches), located by bisection to 1e-15 La (1e-9 mm for any
    robot a routing file accepts), and one value for a robot and routing, whatever was solved
    before. The rule is exact: ``solve`` and ``solve_pulls`` solve every pull up to it and
    refuse every pull above it (UnreachablePullError). It lies within about 1e-6 La (1e-6 of
    4 n a for a long robot) below the exact end of the branch. Where every segment's cable can
    be pulled to zero length (a > about l0 / 2) the answer is La exactly.

    Parameters
    ----------
    robot : Robot
        The robot (lengths in mm).
    routing : Routing
        The cable's routing, checked against the robot.
    options : SolverOptions, optional
        Solver settings.

    Returns
    -------
    float
        The largest pull, mm.

    Raises
    ------
    InputError
        The routing does not fit the robot.
    """
    check_model(robot, routing)
    check_options(options)
    if not robot.uniform:
        geo, groups = segment_groups(robot, routing)
        ends = [
            b.end
            for (l0, a, rho), idx in groups
            for b in natural_branches(tuple(geo.turn_rad[idx].tolist()), l0, a, options, rho)
        ]
        return _largest_pull(float(geo.cable_mm.sum()), max(ends))  # type: ignore[type-var, arg-type]  # traced
    la = cable_segment_lengths(robot, routing)
    found = natural_branches(tuple(distinct_angles(routing)[0].tolist()), robot.l0, robot.hole_radius_mm, options)
    return _largest_pull(float(la.sum()), max(b.end for b in found))  # type: ignore[type-var, arg-type]  # traced
