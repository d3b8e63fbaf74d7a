"""Continuation: many constrained segment problems followed down a parameter r together.

The one tool under the natural branch of one cable (cablebot/branch.py, r the shortening
ratio) and of several cables (cablebot/cables.py, r along the ray of pulls): each problem is
followed from its start with its own step, predicted by the secant through its last two points
and accepted only when Newton's method lands near the prediction on a strict minimum. Numpy only.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .segment import SolverOptions, newton_cables

#: Step control of the trace: a step is accepted only if Newton lands within PREDICTOR_TOL
#: (max-norm over c1, c2, psi) of the secant predictor, so the trace cannot jump to another
#: branch and its points are close enough to interpolate; the step grows after an easy step.
PREDICTOR_TOL = 0.02
#: Smallest step, in units of the branch's scale (see _step_scale): a branch that cannot be
#: followed with it has ended.
MIN_STEP = 1e-6
#: Newton iterations per continuation step (a good step converges in 2 to 4).
STEP_MAX_ITER = 6
#: The trace keeps the chord at least this far from perpendicular to the disk normal (c3, the
#: cosine of their angle; 1e-3 is 0.06 degrees): closer, where the next disk turns over, the
#: multiplier grows as 1/c3 and Newton's method loses as many digits.
MIN_C3 = 1e-3


def trace(
    problems,
    n_u: int,
    m: int,
    l0,
    a,
    options: SolverOptions,
    starts=None,
    r_to=None,
    zero_length_end: bool = True,
    scale=None,
    steps=None,
    land: bool = True,
):
    """Follow U branches down in a parameter r together, each with its own step.

    A branch stops at ``r_to`` (with ``land``, its last step lands there; without, it is the
    first point at or below it, so that the points do not depend on where a trace was stopped
    and resumed), or where its step falls below MIN_STEP (there it has ended).
    With ``zero_length_end`` (r scales the cable length) r approaches 0 geometrically and a
    branch stops at r <= MIN_STEP: the caller finishes it at zero length.

    Parameters
    ----------
    problems : callable
        ``problems(idx, r)`` gives the Cables of problems idx (K,) at parameters r (K,).
    n_u : int
        Number of branches U.
    m : int
        Cables per problem.
    l0, a : float
        Segment length and hole radius, mm.
    options : SolverOptions
        Tolerance, iteration limit and largest step.
    starts : list of U tuples (r, x, lam), optional
        For each branch one or two points (lists), the last being the start; default r = 1 and
        the undeformed pose.
    r_to : array_like, shape (U,), optional
        Where to stop (default 0).
    zero_length_end : bool, optional
        r scales the cable length (default True).
    scale : array_like, shape (U,), optional
        The share of r over which each branch changes (default 1): steps are in its units.
    steps : numpy.ndarray, shape (U,), optional
        Each branch's first step (default a quarter of the largest); updated in place to the
        step each branch would go on with.
    land : bool, optional
        The last step lands on ``r_to`` (default True).

    Returns
    -------
    rs, xs, lams : list of U lists
        Each branch's points: ratios r, solutions x (3,) and multipliers lam (m,), rad^2 / mm.
    """
    step_options = replace(options, max_iter=min(options.max_iter, STEP_MAX_ITER))
    if starts is None:
        starts = [([1.0], [np.zeros(3)], [np.zeros(m)]) for _ in range(n_u)]
    rs, xs, lams = ([list(s[i]) for s in starts] for i in range(3))
    r_to = np.zeros(n_u) if r_to is None else np.asarray(r_to, dtype=float)
    scale = np.ones(n_u) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), (n_u,))
    step = options.continuation_step / 4 * scale if steps is None else steps
    min_step = MIN_STEP * scale
    last = np.array([r[-1] for r in rs])
    active = last > r_to
    while active.any():
        idx = np.flatnonzero(active)
        r_ok = last[idx]
        x_ok = np.array([xs[u][-1] for u in idx])
        lam_ok = np.array([lams[u][-1] for u in idx])
        r_try = np.maximum(r_ok - step[idx], r_to[idx]) if land else r_ok - step[idx]
        if zero_length_end:  # towards zero cable length, approach geometrically
            r_try = np.maximum(r_try, 0.5 * r_ok)
        x0, lam0 = x_ok.copy(), lam_ok.copy()
        for i, u in enumerate(idx):  # secant predictor from the last two points
            if len(rs[u]) >= 2:
                t = (r_try[i] - r_ok[i]) / (r_ok[i] - rs[u][-2])
                x0[i] += t * (x_ok[i] - xs[u][-2])
                lam0[i] += t * (lam_ok[i] - lams[u][-2])
        sol = newton_cables(problems(idx, r_try), l0, a, x0, lam0, step_options)
        miss = np.abs(sol.x - x0).max(axis=1)
        c3_sq = 1.0 - sol.x[:, 0] ** 2 - sol.x[:, 1] ** 2
        good = sol.natural & (miss <= PREDICTOR_TOL) & (c3_sq >= MIN_C3 * MIN_C3)
        for i, u in enumerate(idx):
            if good[i]:
                rs[u].append(float(r_try[i]))
                xs[u].append(sol.x[i])
                lams[u].append(sol.lam[i])
                last[u] = r_try[i]
                if miss[i] < PREDICTOR_TOL / 4:
                    step[u] = min(2 * step[u], options.continuation_step * scale[u])
            else:
                step[u] /= 2
        active = (step > min_step) & (last > r_to)
        if zero_length_end:
            active &= last > MIN_STEP
    return rs, xs, lams
