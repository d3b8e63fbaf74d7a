"""The natural branch: continuation of the segment problems from zero pull (MODEL.md).

A segment problem depends only on its phi and the shortening ratio r = 1 - pull/La (and on
l0 and a), so its natural branch is traced once, in r, from r = 1 (the undeformed pose,
x = 0) down to where it ends, and kept. Every solve then starts from the traced branch,
interpolated at its ratio, and Newton's method finishes the job. Numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache

import numpy as np

from .errors import SolverError
from .segment import Cables, SolverOptions, newton, newton_cables, undeformed_length

#: Step control of the trace: a step is accepted only if Newton lands within _PREDICTOR_TOL
#: (max-norm over c1, c2, psi) of the secant predictor, so the trace cannot jump to another
#: branch and its points are close enough to interpolate; the step grows after an easy step.
_PREDICTOR_TOL = 0.02
#: Smallest step in r: a branch that cannot be followed with it has ended.
_MIN_STEP = 1e-6
#: Newton iterations per continuation step (a good step converges in 2 to 4).
_STEP_MAX_ITER = 6


@dataclass(frozen=True)
class Branch:
    """The traced natural branch of one segment problem.

    r: (M,) shortening ratios, decreasing from 1; x: (M, 3) and lam: (M,) the solutions
    there; end: the smallest ratio the branch reaches (r[-1], or 0 where the cable reaches zero length).
    """

    r: np.ndarray
    x: np.ndarray
    lam: np.ndarray
    end: float

    def at(self, ratios: np.ndarray):
        """Linear interpolation of (x, lam) at ratios (P,) -> (P, 3), (P,)."""
        rr = self.r[::-1]
        x = np.stack([np.interp(ratios, rr, self.x[::-1, i]) for i in range(3)], axis=1)
        return x, np.interp(ratios, rr, self.lam[::-1])


def single_cable(phi, la):
    """The problems of ``trace`` for one cable: U segments with angles phi, lengths la."""
    def at(idx, r):
        return Cables.single(phi[idx], la[idx] * r)
    return at


def trace(problems, n_u: int, m: int, l0, a, options: SolverOptions, starts=None, r_to=None,
          zero_length_end: bool = True):
    """Follow U branches down in a parameter r together, each with its own step; return their points.

    problems(idx, r) gives the Cables of problems idx (K,) at parameters r (K,). The branches
    start at r = 1 from the undeformed pose, or from ``starts``: for every branch lists
    (r, x, lam) of one or two points, the last being the start. r_to: (U,) where to stop
    (default 0). A branch also stops where its step falls below _MIN_STEP: there it has
    ended. With ``zero_length_end`` (r scales the cable length) r approaches 0 geometrically
    and a branch that gets within _MIN_STEP of it has reached zero length. Returns the lists
    of r, x and lam of every branch.
    """
    step_options = replace(options, max_iter=min(options.max_iter, _STEP_MAX_ITER))
    if starts is None:
        starts = [([1.0], [np.zeros(3)], [np.zeros(m)]) for _ in range(n_u)]
    rs, xs, lams = ([list(s[i]) for s in starts] for i in range(3))
    r_to = np.zeros(n_u) if r_to is None else np.asarray(r_to, dtype=float)
    step = np.full(n_u, options.continuation_step / 4)
    active = np.array([rs[u][-1] > r_to[u] for u in range(n_u)])
    while active.any():
        idx = np.flatnonzero(active)
        r_ok = np.array([rs[u][-1] for u in idx])
        x_ok = np.array([xs[u][-1] for u in idx])
        lam_ok = np.array([lams[u][-1] for u in idx])
        r_try = np.maximum(r_ok - step[idx], r_to[idx])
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
        good = sol.natural & (miss <= _PREDICTOR_TOL)
        for i, u in enumerate(idx):
            if good[i]:
                rs[u].append(float(r_try[i]))
                xs[u].append(sol.x[i])
                lams[u].append(sol.lam[i])
                if miss[i] < _PREDICTOR_TOL / 4:
                    step[u] = min(2 * step[u], options.continuation_step)
            else:
                step[u] /= 2
        last = np.array([rs[u][-1] for u in range(n_u)])
        active = (step > _MIN_STEP) & (last > r_to)
        if zero_length_end:
            active &= last > _MIN_STEP
    return rs, xs, lams


def _finish(r, x, lam) -> Branch:
    """The branch with its end: the last point reached, or zero when the cable length reaches zero."""
    end = float(r[-1])
    return Branch(r=r, x=x, lam=lam, end=0.0 if end <= _MIN_STEP else end)


@lru_cache(maxsize=256)
def natural_branches(phis: tuple[float, ...], l0: float, a: float, options: SolverOptions) -> tuple[Branch, ...]:
    """The natural branches of the segment problems with angles ``phis`` (rad), traced and kept.

    A branch ends at a fold (the constrained minimum stops being one), where the next disk
    turns over (the chord becomes perpendicular to the disk normal, c3 -> 0) or where the
    cable length reaches zero. The end is the last point the trace reached, so every ratio
    above it can be solved; near a turning-over disk Newton's method stops a little before
    the exact end (for straight routing on the paper's robot, about 2e-4 mm of pull short of 2 n a).
    """
    phi = np.array(phis)
    rs, xs, lams = trace(single_cable(phi, undeformed_length(phi, l0, a)), len(phi), 1, l0, a, options)
    return tuple(_finish(np.array(r), np.array(x), np.array(lam)[:, 0])
                 for r, x, lam in zip(rs, xs, lams, strict=True))


def solve_on_branch(phi, la, ratios, l0, a, options: SolverOptions):
    """Solve U distinct segment problems at P shortening ratios on their natural branches.

    phi, la: (U,) angles (rad) and undeformed cable lengths (mm); ratios: (P,) values of
    1 - pull/La, each at most 1 and not below the branch ends. All U x P problems start from
    their traced branch, interpolated, and are solved in one batch. Returns x (U, P, 3),
    objective (U, P) and iterations (U, P).
    """
    n_u, n_p = len(phi), len(ratios)
    branches = natural_branches(tuple(phi.tolist()), l0, a, options)
    starts = [b.at(ratios) for b in branches]
    x0 = np.stack([s[0] for s in starts], axis=1).reshape(-1, 3)  # pull-major: (P * U, 3)
    lam0 = np.stack([s[1] for s in starts], axis=1).ravel()
    big_phi, big_la, big_r = np.tile(phi, n_p), np.tile(la, n_p), np.repeat(ratios, n_u)
    sol = newton(big_phi, big_la * big_r, l0, a, x0, lam0, options)
    good = sol.natural & (np.abs(sol.x - x0).max(axis=1) <= 2 * _PREDICTOR_TOL)
    if not good.all():  # near a branch end: follow the branch from the traced points above
        bad = np.flatnonzero(~good)
        starts = []
        for i in bad:
            b = branches[i % n_u]
            j = max(int(np.searchsorted(-b.r, -big_r[i], side="left")) - 1, 0)  # last point with r >= target
            lo = max(j - 1, 0)
            starts.append((b.r[lo:j + 1].tolist(), list(b.x[lo:j + 1]), list(b.lam[lo:j + 1, None])))
        rs, xs, lams = trace(single_cable(big_phi[bad], big_la[bad]), len(bad), 1, l0, a, options, starts=starts,
                             r_to=big_r[bad])
        reached = np.array([r[-1] for r in rs]) <= big_r[bad] + 1e-15
        if reached.all():
            again = newton(big_phi[bad], big_la[bad] * big_r[bad], l0, a, np.array([x[-1] for x in xs]),
                           np.array([lam[-1][0] for lam in lams]), options)
            sol.x[bad], sol.objective[bad], sol.iterations[bad] = again.x, again.objective, again.iterations
            good[bad] = again.natural
    if not good.all():
        i = int(np.flatnonzero(~good)[0])
        raise SolverError(
            f"the segment problem with phi = {math.degrees(big_phi[i]):g} deg at shortening ratio "
            f"{big_r[i]:.9f} could not be solved on its natural branch (KKT residual {sol.residual[i]:.3g}); "
            "try a smaller pull, a larger max_iter or a smaller continuation_step")
    return (sol.x.reshape(n_p, n_u, 3).transpose(1, 0, 2), sol.objective.reshape(n_p, n_u).T,
            sol.iterations.reshape(n_p, n_u).T)
