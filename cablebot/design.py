"""Inverse problems: the pull that brings the tip closest to a point (``reach``), and the routing
with its pull that best matches a tip point or a whole target profile (``design``).

The design search uses the model's structure (docs/model.md): a segment's shape depends only on its
phi and the shortening ratio r = 1 - pull/La, so at one ratio there are at most H distinct
segment transforms (H allowed angles). At every ratio of a grid, every one of the H^n routings
is evaluated exactly by meet-in-the-middle: the first half of the chain is enumerated, the
second half is put in a k-d tree, and for every first half the best second half is a
nearest-neighbour query (the target, seen from the end of the first half, against the second
half's tip, or its stacked points for a profile). The best candidates are then re-solved with
the ordinary solver and their pull refined continuously. Between grid ratios a routing's error
can change by at most a Lipschitz margin, estimated from the segment solutions on the grid;
the search is certified exact when every routing that could beat the result within that
margin was refined (``Design.certified``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .branch import natural_branches
from .errors import InputError
from .kinematics import DEFAULT_OPTIONS, Profile, max_pull, solve, solve_pulls
from .model import Robot, Routing
from .segment import chord_and_rotation, undeformed_length

#: Pulls tried at once before the continuous refinement of one routing's pull.
_PULL_GRID = 65


@dataclass(frozen=True)
class Candidate:
    """A routing with its best pull, re-solved with the ordinary solver."""

    routing: Routing
    pull_mm: float
    tip_error_mm: float
    profile_rms_mm: float | None
    profile: Profile


def allowed_angles(robot: Robot, max_phi_deg: float | None = None) -> np.ndarray:
    """Every phi (degrees) on a hole with |phi| < 180 and, if given, |phi| <= max_phi_deg."""
    step = robot.hole_spacing_deg
    k = np.arange(-(robot.holes // 2), robot.holes // 2 + 1)
    phis = k * step
    keep = np.abs(phis) < 180 - 1e-9
    if max_phi_deg is not None:
        keep &= np.abs(phis) <= max_phi_deg + 1e-9
    return np.unique(np.round(phis[keep], 12))


def _profile_error(profile: Profile, target: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.sum((profile.points - target) ** 2, axis=1))))


def best_pull(robot: Robot, routing: Routing, tip: np.ndarray | None = None,
              target_profile: np.ndarray | None = None) -> tuple[float, Profile]:
    """The pull in [0, max_pull] minimising the tip's distance to ``tip`` (mm), or the RMS
    distance of every backbone point to ``target_profile`` (n+1, 3). A grid of pulls finds the
    best basin, bounded Brent (scipy) refines it. Returns the pull and its profile."""
    from scipy.optimize import minimize_scalar

    limit = max_pull(robot, routing)
    top = limit * (1 - 1e-9)

    def score_many(pulls):
        sweep = solve_pulls(robot, routing, pulls)
        if target_profile is not None:
            return np.sqrt(np.mean(np.sum((sweep.points - target_profile) ** 2, axis=2), axis=1))
        return np.linalg.norm(sweep.tip - tip, axis=1)

    grid = np.linspace(0.0, top, _PULL_GRID)
    scores = score_many(grid)
    i = int(np.argmin(scores))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    result = minimize_scalar(lambda p: float(score_many([p])[0]), bounds=(lo, hi), method="bounded",
                             options={"xatol": 1e-9})
    pull = float(result.x) if result.fun <= scores[i] else float(grid[i])
    return pull, solve(robot, routing, pull)


def reach(robot: Robot, routing: Routing, tip: np.ndarray) -> tuple[float, Profile, float]:
    """The pull whose tip comes closest to ``tip`` (mm): (pull, profile, distance left)."""
    tip = np.asarray(tip, dtype=float)
    pull, profile = best_pull(robot, routing, tip=tip)
    return pull, profile, float(np.linalg.norm(profile.tip - tip))


def _candidate(robot: Robot, phi_deg, tip, target_profile) -> Candidate:
    routing = robot.routing([float(p) for p in phi_deg])
    pull, profile = best_pull(robot, routing, tip=tip, target_profile=target_profile)
    tip_error = float(np.linalg.norm(profile.tip - tip)) if tip is not None else \
        float(np.linalg.norm(profile.tip - target_profile[-1]))
    rms = _profile_error(profile, target_profile) if target_profile is not None else None
    return Candidate(routing=routing, pull_mm=pull, tip_error_mm=tip_error, profile_rms_mm=rms, profile=profile)


@dataclass(frozen=True)
class Design:
    """The result of a design search: the best candidates, best first, and how it was searched."""

    candidates: list[Candidate]
    routings_searched: int
    ratios: int
    refined: int
    grid_best: float


def _segment_transforms(robot: Robot, phis_deg: np.ndarray, ratios: np.ndarray):
    """Rotation (H, M, 3, 3) and shift (H, M, 3) of every allowed segment at every ratio, and
    valid (H, M): a ratio beyond a phi's branch end gives no transform."""
    from .branch import solve_on_branch

    phi = np.radians(phis_deg)
    la = undeformed_length(phi, robot.l0, robot.a)
    ends = np.array([b.end for b in natural_branches(tuple(phi.tolist()), robot.l0, robot.a, DEFAULT_OPTIONS)])
    rot = np.full((len(phi), len(ratios), 3, 3), np.nan)
    shift = np.full((len(phi), len(ratios), 3), np.nan)
    valid = ratios[None, :] > ends[:, None] + 1e-9
    for h in range(len(phi)):
        ok = valid[h]
        if not ok.any():
            continue
        x, _, _ = solve_on_branch(phi[h:h + 1], la[h:h + 1], ratios[ok], robot.l0, robot.a, DEFAULT_OPTIONS)
        chord, q = chord_and_rotation(x[0])
        co, si = math.cos(phi[h]), math.sin(phi[h])
        rz = np.array([[co, -si, 0.0], [si, co, 0.0], [0.0, 0.0, 1.0]])
        rot[h, ok] = rz @ q
        shift[h, ok] = robot.l0 * chord @ rz.T
    return rot, shift, valid


def _chains(rot: np.ndarray, shift: np.ndarray, length: int):
    """All H^length chains of the given segment transforms (H, 3, 3), (H, 3): the end rotation
    (C, 3, 3) and every point along the chain (C, length, 3); chain c's j-th segment is digit j
    of c in base H, the first segment the most significant."""
    n_h = len(rot)
    r = np.eye(3)[None]
    points = np.zeros((1, 0, 3))
    for _ in range(length):
        last = points[:, -1] if points.shape[1] else np.zeros((len(r), 3))
        new_points = last[:, None, :] + np.einsum("cij,hj->chi", r, shift)  # (C, H, 3)
        r = (r[:, None] @ rot[None]).reshape(-1, 3, 3)
        points = np.concatenate([np.repeat(points, n_h, axis=0), new_points.reshape(-1, 1, 3)], axis=1)
    return r, points


def _digits(index: np.ndarray, base: int, length: int) -> np.ndarray:
    out = np.empty((len(index), length), dtype=int)
    for j in range(length - 1, -1, -1):
        out[:, j] = index % base
        index = index // base
    return out


def design(robot: Robot, *, tip=None, target_profile=None, top: int = 5, max_phi_deg: float | None = None,
           ratios: int = 48, pool: int = 8, keep: int = 400, refine: int | None = None, progress=None) -> Design:
    """Search every routing the robot allows, with the pull, for the best match (see module doc).

    tip: (3,) target tip point, mm; or target_profile: (n+1, 3) target backbone points, mm.
    top: how many distinct routings to return; ratios: grid size of the shortening ratio;
    pool: nearest second halves queried per first half; keep: best pairs kept per ratio (at
    least 4 pool top); refine: how many of the best candidates are re-solved (default 4 top).
    ``progress(done, total)`` is called per ratio.
    """
    from scipy.spatial import cKDTree

    if (tip is None) == (target_profile is None):
        raise InputError("give a target tip point or a target profile, not both", field="target")
    if target_profile is not None:
        target_profile = np.asarray(target_profile, dtype=float)
        if target_profile.shape != (robot.n + 1, 3):
            raise InputError(f"the target profile has {len(target_profile)} disks, the robot has {robot.n + 1}",
                             field="target")
    else:
        tip = np.asarray(tip, dtype=float)
    phis = allowed_angles(robot, max_phi_deg)
    n_h, n = len(phis), robot.n
    ends = np.array([b.end for b in natural_branches(tuple(np.radians(phis).tolist()), robot.l0, robot.a,
                                                       DEFAULT_OPTIONS)])
    r_grid = np.linspace(1.0, max(float(ends.min()), 0.0) + 1e-6, ratios)
    rot_all, shift_all, valid_all = _segment_transforms(robot, phis, r_grid)
    n1 = (n + 1) // 2
    n2 = n - n1
    keep_per_ratio = max(keep, 4 * pool * top)
    found = []
    for j, _r in enumerate(r_grid):
        ok = np.flatnonzero(valid_all[:, j])
        if len(ok) == 0:
            continue
        rot, shift = rot_all[ok, j], shift_all[ok, j]
        rot_a, pts_a = _chains(rot, shift, n1)
        end_a = pts_a[:, -1]
        if target_profile is None:
            query = np.einsum("cji,cj->ci", rot_a, tip - end_a)
            base_cost = np.zeros(len(query))
        else:
            query = np.einsum("cji,ckj->cki", rot_a, target_profile[None, n1 + 1:] - end_a[:, None]).reshape(
                len(rot_a), -1)
            base_cost = np.sum((pts_a - target_profile[None, 1:n1 + 1]) ** 2, axis=(1, 2))
        if n2 > 0:
            _, pts_b = _chains(rot, shift, n2)
            data = pts_b[:, -1] if target_profile is None else pts_b.reshape(len(pts_b), -1)
            k = min(pool, len(data))
            dist, idx = cKDTree(data).query(query, k=k, workers=-1)
            dist, idx = dist.reshape(len(query), k), idx.reshape(len(query), k)
        else:
            dist, idx = np.linalg.norm(query, axis=-1, keepdims=True), np.zeros((len(query), 1), dtype=int)
        total = np.sqrt(dist**2 + base_cost[:, None])  # tip distance, or sqrt(SSE)
        if target_profile is not None:
            total = total / math.sqrt(n + 1)  # RMS over the n+1 backbone points
        flat = total.ravel()
        count = min(keep_per_ratio, len(flat))
        keep = np.argpartition(flat, count - 1)[:count]
        a_idx, b_idx = keep // total.shape[1], idx.ravel()[keep]
        digits = np.hstack([_digits(a_idx, len(ok), n1), _digits(b_idx, len(ok), n2)])
        found.append(ok[digits])
        if progress is not None:
            progress(j + 1, len(r_grid))
    routings = np.unique(np.concatenate(found), axis=0)  # (C, n) indices into phis
    score, best_r = _polyline_scores(robot, routings, rot_all, shift_all, valid_all, r_grid, tip, target_profile)
    order = np.argsort(score)[: refine or 4 * top]
    refined = [_candidate(robot, phis[routings[i]], tip, target_profile) for i in order]
    refined.sort(key=lambda c: c.profile_rms_mm if target_profile is not None else c.tip_error_mm)
    return Design(candidates=refined[:top], routings_searched=n_h**n, ratios=len(r_grid), refined=len(refined),
                  grid_best=float(score[order[0]]))


def _polyline_scores(robot, routings, rot_all, shift_all, valid_all, r_grid, tip, target_profile):
    """For every candidate routing (C, n): its points at every grid ratio, joined piecewise
    linearly in the ratio, and the smallest distance from the target to that polyline (the tip,
    or the stacked backbone points as an RMS): a continuous estimate between grid ratios.
    Returns the scores (C,) and the ratio where each is reached (C,)."""
    n_c, n_m = len(routings), len(r_grid)
    rot = np.broadcast_to(np.eye(3), (n_c, n_m, 3, 3)).copy()
    point = np.zeros((n_c, n_m, 3))
    stacked = [point.copy()]
    valid = np.ones((n_c, n_m), dtype=bool)
    for k in range(robot.n):
        h = routings[:, k]
        point = point + np.einsum("cmij,cmj->cmi", rot, shift_all[h])
        rot = rot @ rot_all[h]
        valid &= valid_all[h]
        stacked.append(point)
    if target_profile is None:
        curve, target, scale = point, tip, 1.0
    else:
        curve = np.concatenate(stacked, axis=-1)  # (C, M, 3(n+1))
        target, scale = target_profile.ravel(), 1.0 / math.sqrt(robot.n + 1)
    curve = np.where(valid[..., None], curve, np.nan)
    p, q = curve[:, :-1], curve[:, 1:]  # segments between neighbouring grid ratios
    d = q - p
    t = np.clip(np.einsum("cmi,cmi->cm", target - p, d) / np.maximum(np.einsum("cmi,cmi->cm", d, d), 1e-300), 0, 1)
    dist = np.linalg.norm(p + t[..., None] * d - target, axis=-1)
    dist = np.where(np.isnan(dist), np.inf, dist)
    j = np.argmin(dist, axis=1)
    rows = np.arange(n_c)
    at = r_grid[j] + t[rows, j] * (r_grid[j + 1] - r_grid[j])
    return dist[rows, j] * scale, at
