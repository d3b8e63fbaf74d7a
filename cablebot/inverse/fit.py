"""A first pass of design for a target profile: fit each segment's angle from the target's disks.

A target profile gives every disk's centre, and at one shortening ratio r disk k+1's centre
follows from disk k's pose and segment k's angle alone (docs/model.md): p_{k+1} = p_k +
l0 R_k Rz(phi_k) c(phi_k, r). So the routing can be fitted disk by disk, base to tip, keeping
at every disk the ``beam`` partial routings nearest the target's first disks (a beam search),
at every ratio of a grid and then on finer grids about the best ratios. A profile made by a
routing of the search space is matched at its own ratio, so that routing is among the seeds
when the grid comes near that ratio; the seeds are then searched over their whole pull range
by the certified one-dimensional search of design.py. A heuristic that finds, not a bound:
it never says that a better routing does not exist. Numpy only.
"""

from __future__ import annotations

import numpy as np

#: Partial routings kept at every disk, per ratio.
BEAM = 64
#: Ratios of the first grid, of each finer grid, and how many best ratios are refined, twice.
_FIRST, _FINER, _REFINED, _ROUNDS = 96, 16, 4, 2


def profile_seeds(robot, halves, ends: np.ndarray, profile: np.ndarray, count: int = 64) -> np.ndarray:
    """The routings whose shapes come nearest a target profile at some ratio, best first.

    Parameters
    ----------
    robot : Robot
        The robot.
    halves : halves.Halves
        Its segment tables (the allowed angles and their solutions, kept between calls).
    ends : numpy.ndarray, shape (H,)
        The branch end (smallest ratio) of every allowed angle.
    profile : numpy.ndarray, shape (n+1, 3)
        The target's disk centres, mm.
    count : int, optional
        How many distinct routings to return.

    Returns
    -------
    numpy.ndarray of int, shape (K, n)
        Routings as indices into the allowed angles, K <= count, by their fitted error.
    """
    r_min = max(float(ends.min()), 1e-9)
    grid = np.linspace(r_min, 1.0, _FIRST + 1)[:-1]  # at r = 1 every routing is the straight robot
    found: dict[tuple, float] = {}
    for _ in range(_ROUNDS + 1):
        routings, costs = _beam(robot, halves, ends, profile, grid)
        for rows, cost in zip(routings, costs, strict=True):
            for row, c in zip(rows.tolist(), cost.tolist(), strict=True):
                if np.isfinite(c):  # (inf: a routing with an angle past its branch end)
                    found[tuple(row)] = min(found.get(tuple(row), np.inf), c)
        best = np.argsort(costs[:, 0])[:_REFINED]
        spacing = (grid.max() - grid.min()) / max(len(grid) - 1, 1)
        grid = np.unique(
            np.concatenate(
                [np.linspace(max(grid[j] - spacing, r_min), min(grid[j] + spacing, 1.0), _FINER) for j in best]
            )
        )
    order = sorted(found, key=lambda k: found[k])[:count]
    return np.array(order, dtype=int).reshape(-1, robot.n)


def _beam(robot, halves, ends, profile, ratios):
    """At each ratio (M,), the ``BEAM`` routings (M, B, n) nearest the profile, disk by disk, and
    their summed squared distances (M, B), mm^2, best first."""
    from ..kinematic.forward import rz

    n_h, n_m = len(ends), len(ratios)
    valid = ends[:, None] <= ratios[None, :] + 1e-15  # (H, M)
    c = np.full((n_h, n_m, 3), np.nan)
    q = np.full((n_h, n_m, 3, 3), np.nan)
    for h in range(n_h):
        ok = np.flatnonzero(valid[h])
        if len(ok):
            c[h, ok], q[h, ok] = (v[0] for v in halves.tables.chords_rotations(np.array([h]), ratios[ok]))
    turn = rz(np.radians(halves.phis_deg))[:, None]  # (H, 1, 3, 3)
    rot = turn @ q  # (H, M, 3, 3)
    shift = robot.l0 * np.einsum("hmij,hmj->hmi", turn, c)  # (H, M, 3)
    points = np.zeros((n_m, 1, 3))
    frames = np.broadcast_to(np.eye(3), (n_m, 1, 3, 3))
    cost = np.full((n_m, 1), float(np.sum(profile[0] ** 2)))
    chosen = np.zeros((n_m, 1, 0), dtype=int)
    rows = np.arange(n_m)[:, None]
    for k in range(robot.n):
        new = points[:, :, None] + np.einsum("mbij,hmj->mbhi", frames, shift)  # (M, B, H, 3)
        total = cost[:, :, None] + ((new - profile[k + 1]) ** 2).sum(axis=-1)
        total = np.where(valid.T[:, None, :], total, np.inf).reshape(n_m, -1)
        keep = min(BEAM, total.shape[1])
        pick = np.argpartition(total, keep - 1, axis=1)[:, :keep]
        b, h = np.divmod(pick, n_h)
        points = new[rows, b, h]
        frames = frames[rows, b] @ np.moveaxis(rot, 0, 1)[rows, h]
        cost = total[rows, pick]
        chosen = np.concatenate([chosen[rows, b], h[..., None]], axis=2)
    order = np.argsort(cost, axis=1)
    return chosen[rows, order], cost[rows, order]
