"""Which far disks of a shape are near each other, without listing every pair of disks.

A robot of n + 1 disks has about n^2 / 2 pairs of disks: 5e7 for the 10,000 segments a routing
file accepts, gigabytes as index arrays. The centres of two disks closer than h lie in the same
or in neighbouring cells of a grid of cubes of side h, so only disks in neighbouring cells are
compared: the work and memory grow with the number of disks and of near pairs, not with the
number of all pairs, and the near pairs are handed out in chunks of bounded size. A small robot
(a few thousand pairs) compares every pair at once, which is quicker there. Numpy only.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator

import numpy as np

#: Robots with at most this many pairs of far disks compare every pair (the paper's robot: 36).
DENSE_PAIRS = 4096
#: Disks (over all shapes of a group) sorted into the grid at once, and near pairs handed out at
#: once: each bounds the temporaries (about 100 bytes per disk in the grid; the exact disk test
#: of a pair takes about 400 bytes, so a chunk of pairs about 20 MB).
POINT_CHUNK = 100_000
PAIR_CHUNK = 50_000
#: The neighbouring cells, half of them: a pair of cells one apart is visited from one side only.
_HALF = np.array([o for o in itertools.product((-1, 0, 1), repeat=3) if o > (0, 0, 0)])


def near_pairs(points: np.ndarray, rows: np.ndarray, reach: float) -> Iterator[tuple[np.ndarray, ...]]:
    """The pairs of disks i < j - 1 whose centres are closer than ``reach``, in chunks.

    Parameters
    ----------
    points : numpy.ndarray, shape (n+1, P, 3)
        Disk centres of P shapes, disk-major, mm.
    rows : numpy.ndarray of int, shape (S,)
        The shapes to look at.
    reach : float
        Distance, mm (> 0).

    Yields
    ------
    p, i, j : numpy.ndarray of int, shape (K,)
        Shape, first disk and second disk (i < j - 1) of K near pairs; every near pair of the
        shapes ``rows`` comes exactly once, in chunks of at most about PAIR_CHUNK pairs.
    """
    n1 = len(points)
    reach2 = reach * reach
    if (n1 - 1) * (n1 - 2) // 2 <= DENSE_PAIRS:
        if n1 < 3:
            return
        # the pairs d disks apart, d = 2 .. n, as differences of shifted slices (no gathers of
        # pairs), coordinate by coordinate: at most (n1 - 2) x step pairs a chunk
        step = max(1, PAIR_CHUNK // (n1 - 2))
        # consecutive shapes (all of a sweep, or its first ones) are sliced, not gathered
        run = len(rows) > 0 and rows[-1] - rows[0] == len(rows) - 1 and bool((np.diff(rows) == 1).all())
        for first in range(0, len(rows), step):
            part = rows[first : first + step]
            some = slice(int(part[0]), int(part[-1]) + 1) if run else part
            x, y, z = (points[:, some, k] for k in range(3))  # (n+1, s) each
            for d in range(2, n1):
                dx, dy, dz = x[d:] - x[:-d], y[d:] - y[:-d], z[d:] - z[:-d]
                ii, pp = np.nonzero(dx * dx + dy * dy + dz * dz < reach2)
                if len(ii):
                    yield part[pp], ii, ii + d
        return
    per = max(1, POINT_CHUNK // n1)
    for first in range(0, len(rows), per):
        part = rows[first : first + per]
        for m_a, m_b in _grid_pairs(points[:, part].swapaxes(0, 1).reshape(-1, 3), n1, reach):
            yield part[m_a // n1], np.minimum(m_a, m_b) % n1, np.maximum(m_a, m_b) % n1


def _grid_pairs(x: np.ndarray, n1: int, reach: float) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """Pairs (a, b) of points x (M, 3), point m being disk m % n1 of shape m // n1, of one shape,
    at least two disks apart and closer than ``reach``: each pair once, in chunks."""
    # a cell a hair larger than the reach, so that rounding in x / side cannot put two points
    # closer than the reach two cells apart
    side = reach * (1.0 + 1e-9)
    cell = np.floor(x / side).astype(np.int64)
    cell -= cell.min(axis=0) - 1  # every cell and its neighbours >= 0
    width = (cell.max(axis=0) + 2).astype(np.uint64)
    shape = np.arange(len(x)) // n1
    # one integer per (shape, cell): exact while it fits in 64 bits; past that two cells may share
    # a key (unsigned arithmetic wraps), which only adds candidates the exact cell test drops
    key = (
        (shape.astype(np.uint64) * width[0] + cell[:, 0].astype(np.uint64)) * width[1] + cell[:, 1].astype(np.uint64)
    ) * width[2] + cell[:, 2].astype(np.uint64)
    order = np.argsort(key, kind="stable")
    ordered = key[order]
    reach2 = reach * reach
    for offset in np.concatenate([np.zeros((1, 3), dtype=np.int64), _HALF]):
        shift = int((offset[0] * int(width[1]) + offset[1]) * int(width[2]) + offset[2]) % 2**64
        target = key + np.uint64(shift)
        lo = np.searchsorted(ordered, target, side="left")
        count = np.searchsorted(ordered, target, side="right") - lo
        ends = np.cumsum(count)
        start = 0
        while start < len(x) and ends[-1] > (ends[start - 1] if start else 0):
            base = int(ends[start - 1]) if start else 0
            stop = max(int(np.searchsorted(ends, base + PAIR_CHUNK, side="right")), start + 1)
            many = count[start:stop]
            a = np.repeat(np.arange(start, stop), many)
            b = order[np.repeat(lo[start:stop] - (ends[start:stop] - many - base), many) + np.arange(len(a))]
            ok = (cell[b] - cell[a] == offset).all(axis=1) & (shape[a] == shape[b]) & (np.abs(a - b) >= 2)
            if not offset.any():  # the same cell: each pair is met from both sides
                ok &= a < b
            a, b = a[ok], b[ok]
            d = x[b] - x[a]
            close = np.einsum("ij,ij->i", d, d) < reach2
            if close.any():
                yield a[close], b[close]
            start = stop
