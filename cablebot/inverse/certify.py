"""The smallest distance from a target to a family of curves in the shortening ratio, with a bound.

Every routing's shape is a smooth curve in the ratio r = 1 - pull/La (docs/model.md). What the
target compares is a feature vector f(r) (the tip; the tip and the weighted tip normal; or
every backbone point), and the error is the Euclidean distance |f(r) - t|. This module finds
the smallest error over a batch of curves and ratio intervals by branch and bound: an interval
is split until its lower bound shows it cannot beat the best error found by more than ``tol``.

The lower bound on [a, b] (h = b - a), from the values f(a), f(b) and the derivatives f'(a),
f'(b) (exact, from the KKT system: cablebot/sensitivity.py), given M >= max |f''| on [a, b]:

- chord bound: |f(s) - l(s)| <= M (s - a)(b - s) / 2 <= M h^2 / 8 for the chord l between f(a)
  and f(b) (apply the scalar interpolation bound to u . (f - l), u the error's direction), so
  the error on [a, b] is at least dist(t, chord) - M h^2 / 8;
- speed bound: |f'(s)| <= min(|f'(a)| + M (s - a), |f'(b)| + M (b - s)) <= S = (|f'(a)| + |f'(b)|
  + M h) / 2, so the error is at least (e(a) + e(b) - S h) / 2;
- and at least 0. Both bounds are proved given M.

M is estimated, not proved: the second derivative of the cubic Hermite interpolant of the
interval's values and derivatives at both ends (and the mean |f'(b) - f'(a)| / h), times
CURVATURE_SAFETY. It converges to the true value as intervals shrink on a smooth curve; it can
be wrong on an interval long enough for f'' to vary by more than that factor inside it (near a
branch end, where the speed grows without bound, intervals start geometrically fine to keep
this in hand). Intervals that reach the floating-point floor of the ratio without being
settled are reported: the answer is then not certified, and the report says by how much it
could be beaten.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

#: The estimated bound on |f''| over an interval is this factor times the largest curvature seen.
CURVATURE_SAFETY = 2.0
#: Intervals shorter than this (in the ratio) are not split further.
_MIN_WIDTH = 1e-13
#: Points of the first grid of every curve: uniform, plus a geometric run towards the low end.
_UNIFORM = 17
_GEOMETRIC = 24


@dataclass(frozen=True)
class Minimum:
    """The best errors found over a batch of curves, and how sure they are.

    error: the smallest error found (mm); curve and ratio: where; lower_bound: a lower bound on
    the smallest error over all the curves and intervals searched (mm; a true bound if the
    curvature estimates hold); certified: nothing searched can beat min(error, the incumbent
    given) by more than tol; errors, ratios (C,): each curve's best (per curve searches settle
    each curve to tol of its own best; otherwise curves that cannot beat the best overall are
    left early, and their entries are only what was seen); max_speed / max_curvature: the
    largest speed bound S and curvature bound M used on a settled interval (mm per unit ratio,
    and per unit ratio squared); evaluations: points solved; unresolved: intervals left at the
    floating-point floor or when the rounds ran out.
    """

    error: float
    curve: int
    ratio: float
    lower_bound: float
    certified: bool
    errors: np.ndarray
    ratios: np.ndarray
    max_speed: float
    max_curvature: float
    evaluations: int
    unresolved: int


def first_grid(lo: float, hi: float) -> np.ndarray:
    """Ascending ratios covering [lo, hi]: uniform, refined geometrically towards lo.

    lo is the branch end, where the shape changes fastest.

    Parameters
    ----------
    lo, hi : float
        The interval of shortening ratios.

    Returns
    -------
    numpy.ndarray, shape (G,)
    """
    span = hi - lo
    geometric = lo + span * 2.0 ** -np.arange(5, 5 + _GEOMETRIC)
    return np.unique(np.concatenate([np.linspace(lo, hi, _UNIFORM), geometric]))


def _chord_distance(fa, fb, target):
    d = fb - fa
    t = np.clip(np.einsum("ki,ki->k", target - fa, d) / np.maximum(np.einsum("ki,ki->k", d, d), 1e-300), 0.0, 1.0)
    return np.linalg.norm(fa + t[:, None] * d - target, axis=1)


def bounds(a, b, fa, fb, da, db, target):
    """Lower bounds of the error |f(r) - target| on intervals [a, b] from values and derivatives at the ends.

    Parameters
    ----------
    a, b : numpy.ndarray, shape (K,)
        The intervals' ends.
    fa, fb : numpy.ndarray, shape (K, D)
        Features at a and b.
    da, db : numpy.ndarray, shape (K, D)
        Their derivatives in r.
    target : numpy.ndarray, shape (D,)
        The target's features.

    Returns
    -------
    lower : numpy.ndarray, shape (K,)
        Lower bound of the error on each interval (>= 0), in the features' units.
    speed : numpy.ndarray, shape (K,)
        Bound S on |f'| on each interval.
    curvature : numpy.ndarray, shape (K,)
        Bound M on |f''| used (the cubic estimate times CURVATURE_SAFETY).
    """
    h = b - a
    slope = (fb - fa) / h[:, None]
    c_a = np.linalg.norm(6 * slope - 4 * da - 2 * db, axis=1) / h
    c_b = np.linalg.norm(-6 * slope + 2 * da + 4 * db, axis=1) / h
    mean = np.linalg.norm(db - da, axis=1) / h
    m2 = CURVATURE_SAFETY * np.maximum(np.maximum(c_a, c_b), mean)
    speed = 0.5 * (np.linalg.norm(da, axis=1) + np.linalg.norm(db, axis=1) + m2 * h)
    ea, eb = np.linalg.norm(fa - target, axis=1), np.linalg.norm(fb - target, axis=1)
    lower = np.maximum(_chord_distance(fa, fb, target) - m2 * h * h / 8, 0.5 * (ea + eb - speed * h))
    return np.maximum(lower, 0.0), speed, m2


Evaluate = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]


def minimise(
    evaluate: Evaluate,
    curves: np.ndarray,
    grids: list[np.ndarray],
    target: np.ndarray,
    tol: float = 1e-6,
    incumbent: float = np.inf,
    max_rounds: int = 200,
    per_curve: bool = False,
    progress: Callable[[float], None] | None = None,
    keep: int = 1,
) -> Minimum:
    """Branch and bound for the smallest |f(r) - target| over curves and their ratio grids.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(curves (K,), ratios (K,))`` gives the features (K, D) and their derivatives in
        the ratio (K, D).
    curves : numpy.ndarray of int, shape (C,)
        Distinct curve ids.
    grids : list of C numpy.ndarray
        The first ascending ratios of each curve (their span is the domain searched).
    target : numpy.ndarray, shape (D,)
        The target's features.
    tol : float, optional
        Intervals that cannot beat the best error by tol are settled.
    incumbent : float, optional
        An error already known elsewhere (intervals that cannot beat it by tol are dropped).
    max_rounds : int, optional
        Rounds of splitting before the rest counts as unresolved.
    per_curve : bool, optional
        Settle every curve to tol of its own best instead.
    progress : callable, optional
        ``progress(fraction)`` is told the share of the first grids' ratio span settled so far.
    keep : int, optional
        Settle every curve that could be among the ``keep`` best (with ``incumbent`` the
        ``keep``-th best error known elsewhere) to tol of its own best, and drop the rest: the
        errors of the ``keep`` best curves are then each their own to tol (1: the best alone).

    Returns
    -------
    Minimum
        The best error, its curve and ratio, the certified lower bound and whether it is
        certified, every curve's best error and ratio, and the bounds and counts used.
    """
    curves = np.asarray(curves)
    slot = {int(c): i for i, c in enumerate(curves)}
    ids = np.concatenate([np.full(len(g), c) for c, g in zip(curves, grids, strict=True)])
    owner = np.array([slot[int(c)] for c in ids])
    r = np.concatenate(grids)
    f, df = evaluate(ids, r)
    evaluations = len(r)
    best_err = np.full(len(curves), np.inf)
    best_r = np.full(len(curves), np.nan)
    _record(best_err, best_r, owner, np.linalg.norm(f - target, axis=1), r)
    same = owner[1:] == owner[:-1]
    left = np.flatnonzero(same)
    iv = {
        "slot": owner[left],
        "a": r[left],
        "b": r[left + 1],
        "fa": f[left],
        "fb": f[left + 1],
        "da": df[left],
        "db": df[left + 1],
    }
    total_span = float(np.sum(iv["b"] - iv["a"])) or 1.0
    settled_span, lowest, max_speed, max_curv, unresolved = 0.0, np.inf, 0.0, 0.0, 0
    for _ in range(max_rounds):
        if per_curve:
            threshold = best_err[iv["slot"]]
        else:  # an interval must beat the keep-th best curve to matter, and its own curve's best
            kth = np.partition(best_err, keep - 1)[keep - 1] if len(best_err) >= keep else np.inf
            threshold = np.minimum(best_err[iv["slot"]], min(kth, incumbent))
        lower, speed, curv = bounds(iv["a"], iv["b"], iv["fa"], iv["fb"], iv["da"], iv["db"], target)
        done = lower >= threshold - tol
        floor = ~done & (iv["b"] - iv["a"] < _MIN_WIDTH * np.maximum(1.0, np.abs(iv["a"])))
        if floor.any():
            unresolved += int(floor.sum())
            lowest = min(lowest, float(lower[floor].min()))
        settle = done | floor
        if settle.any():
            max_speed = max(max_speed, float(speed[settle].max()))
            max_curv = max(max_curv, float(curv[settle].max()))
            settled_span += float(np.sum(iv["b"][settle] - iv["a"][settle]))
        iv = {k: v[~settle] for k, v in iv.items()}
        if progress is not None:
            progress(min(settled_span / total_span, 1.0))
        if len(iv["a"]) == 0:
            break
        iv, new_err, new_r, new_slot = _split(iv, lambda s_, r_: evaluate(curves[s_], r_), target)
        evaluations += len(new_r)
        _record(best_err, best_r, new_slot, new_err, new_r)
    else:
        lower, _, _ = bounds(iv["a"], iv["b"], iv["fa"], iv["fb"], iv["da"], iv["db"], target)
        unresolved += len(lower)
        lowest = min(lowest, float(lower.min()))
    i = int(np.argmin(best_err))
    overall = min(float(best_err[i]), incumbent)
    return Minimum(
        error=float(best_err[i]),
        curve=int(curves[i]),
        ratio=float(best_r[i]),
        lower_bound=max(0.0, min(overall - tol, lowest)),
        certified=lowest >= overall - tol,
        errors=best_err,
        ratios=best_r,
        max_speed=max_speed,
        max_curvature=max_curv,
        evaluations=evaluations,
        unresolved=unresolved,
    )


def _record(best_err, best_r, slots, errors, ratios) -> None:
    """Keep each curve's best error and its ratio."""
    order = np.lexsort((errors, slots))
    first = np.ones(len(order), dtype=bool)
    first[1:] = slots[order][1:] != slots[order][:-1]
    pick = order[first]
    better = errors[pick] < best_err[slots[pick]]
    best_err[slots[pick][better]] = errors[pick][better]
    best_r[slots[pick][better]] = ratios[pick][better]


def _split(iv, evaluate, target):
    """Split every interval at its midpoint and, where it falls inside, at the Gauss-Newton
    estimate of the error's minimum from its better end (fast convergence near the optimum)."""
    a, b = iv["a"], iv["b"]
    h = b - a
    ea = np.linalg.norm(iv["fa"] - target, axis=1)
    eb = np.linalg.norm(iv["fb"] - target, axis=1)
    use_a = ea <= eb
    f0 = np.where(use_a[:, None], iv["fa"], iv["fb"])
    d0 = np.where(use_a[:, None], iv["da"], iv["db"])
    r0 = np.where(use_a, a, b)
    step = -np.einsum("ki,ki->k", f0 - target, d0) / np.maximum(np.einsum("ki,ki->k", d0, d0), 1e-300)
    gn = r0 + step
    inside = (gn > a + 0.02 * h) & (gn < b - 0.02 * h) & (np.abs(gn - 0.5 * (a + b)) > 0.02 * h)
    mid = 0.5 * (a + b)
    cuts_id = np.concatenate([iv["slot"], iv["slot"][inside]])
    cuts_r = np.concatenate([mid, gn[inside]])
    owner = np.concatenate([np.arange(len(a)), np.flatnonzero(inside)])
    f, df = evaluate(cuts_id, cuts_r)
    # rebuild: for every interval, the sorted points a < cuts < b
    pts_r = np.concatenate([a, b, cuts_r])
    pts_owner = np.concatenate([np.arange(len(a)), np.arange(len(a)), owner])
    pts_f = np.concatenate([iv["fa"], iv["fb"], f])
    pts_d = np.concatenate([iv["da"], iv["db"], df])
    order = np.lexsort((pts_r, pts_owner))
    pts_r, pts_owner, pts_f, pts_d = pts_r[order], pts_owner[order], pts_f[order], pts_d[order]
    left = np.flatnonzero(pts_owner[1:] == pts_owner[:-1])
    new = {
        "slot": iv["slot"][pts_owner[left]],
        "a": pts_r[left],
        "b": pts_r[left + 1],
        "fa": pts_f[left],
        "fb": pts_f[left + 1],
        "da": pts_d[left],
        "db": pts_d[left + 1],
    }
    return new, np.linalg.norm(f - target, axis=1), cuts_r, cuts_id
