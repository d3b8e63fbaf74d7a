"""Is a computed shape physically possible? The base plane and disks passing through each other.

The kinematic model (docs/model.md) knows nothing of the robot's solid parts: past some pull the
backbone dips below the base plane and far disks pass through each other, and it still
returns a shape. This module checks every shape against:

- **the base plane** z = 0 (the plane of disk 0): no backbone point (disk centre) and no point
  of disks 1..n may lie below it;
- **disks passing through each other**: no two disks may intersect.

A disk is a circle of radius ``disk_radius`` (default 1.25 a, as the plots draw it) about its
centre, in the plane of its normal, of thickness ``disk_thickness`` (default 0: thin).

What is exact and what is approximated:

- Base plane: exact for a cylinder of that radius and thickness (lowest point
  z - R sqrt(1 - w_z^2) - t/2 |w_z|, closed form).
- Neighbouring disks k, k+1 are mirror images of each other in the plane that bisects their
  normals (the chord bisects them, docs/model.md), so they meet exactly where disk k reaches that
  plane: half-gap l0/2 - t/2 cos(b) - R sin(b), b the tilt of the chord to the disk's normal.
  Exact for cylinders.
- Any other pair: the thin disks' intersection is decided exactly (closed form: the line where
  their planes meet, and the two chords the disks cut from it). With a thickness t, a disk is
  taken as every point within t/2 of its thin disk (a disk with a rounded rim: it contains the
  cylinder and exceeds it by at most t/2 beyond the rim), so two disks meet when their thin
  disks come closer than t. That distance is the smallest distance of a rim point of one disk
  to the other disk (exact for disjoint disks); it is found by sampling each rim at
  ``RIM_SAMPLES`` angles and refining the lowest local minima by golden-section search to
  about 1e-9 rad, and so to well below 1e-6 mm for the disks of any robot here. Only pairs
  whose centres are close enough to meet are tested, found through a grid of cells
  (cablebot.disk_pairs), so a long robot's check needs memory for its disks, not for its
  n^2 / 2 pairs (about 4 GB at 10,000 segments).

Numpy only: no files, no printing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .disk_pairs import near_pairs

#: Angles at which each rim is sampled before the lowest local minima are refined.
RIM_SAMPLES = 48
#: Local minima of the sampled rim distance refined per rim.
_REFINED_MINIMA = 3
#: Golden-section iterations: the bracket of two sample spacings shrinks to about 1e-9 rad.
_GOLDEN_ITERATIONS = 40
#: Far pairs that meet kept per shape for the warnings (all are counted).
KEPT_PAIRS = 8
#: Rounding, as a share of the robot's size (L0 + disk radius): a disk that touches the base
#: plane or another disk exactly (the largest physical pull) comes out a few 1e-15 mm past it,
#: which is no crossing. Depths below this are taken as touching, which is allowed.
ROUNDING = 1e-9


def _disk_radius(robot) -> float:
    """The disks' radius used by the checks and the plots: ``disk_radius``, else 1.25 a (mm); the
    largest of a robot with per-disk radii (a conservative check: no disk is wider)."""
    radii = robot.disk_radii_mm
    if radii is not None:
        return float(radii.max())
    return 1.25 * float(robot.hole_radii_mm.max())


def _disk_thickness(robot) -> float:
    """The disks' thickness used by the checks: ``disk_thickness``, else 0 (thin disks), mm."""
    return robot.disk_thickness if robot.disk_thickness is not None else 0.0


@dataclass(frozen=True)
class PhysicalCheck:
    """The physical checks of P shapes of a robot with n segments.

    backbone_z_mm: (P, n) z of backbone points 1..n; disk_low_mm: (P, n) lowest z of disks
    1..n; neighbour_gap_mm: (P, n) half the clearance between disks k and k+1 (negative: they
    overlap); far_count: (P,) how many pairs of non-neighbouring disks (i < j - 1) meet in each
    shape; far_pairs: (E, 3) rows (shape, i, j) of such pairs, the first ``keep`` of each shape
    in (i, j) order (all of them are counted, not all kept: a curled-up long robot can have
    millions). valid: (P,) True where none of it happens.
    """

    backbone_z_mm: np.ndarray
    disk_low_mm: np.ndarray
    neighbour_gap_mm: np.ndarray
    far_count: np.ndarray
    far_pairs: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """(P,) bool: the shape is physically possible."""
        return np.asarray(
            ~(
                (self.backbone_z_mm < 0).any(axis=1)
                | (self.disk_low_mm < 0).any(axis=1)
                | (self.neighbour_gap_mm < 0).any(axis=1)
                | (self.far_count > 0)
            )
        )

    def warnings(self, p: int = 0) -> tuple[str, ...]:
        """Human-readable warnings for one shape (empty when it is physically possible).

        Parameters
        ----------
        p : int, optional
            Which shape (default the first).

        Returns
        -------
        tuple of str
        """
        out = []
        below = np.flatnonzero(self.backbone_z_mm[p] < 0)
        if len(below):
            k = int(below[np.argmin(self.backbone_z_mm[p, below])])
            out.append(
                f"the backbone goes below the base plane at {len(below)} disk(s) "
                f"(lowest: disk {k + 1}, z = {self.backbone_z_mm[p, k]:.3f} mm)"
            )
        low = np.flatnonzero(self.disk_low_mm[p] < 0)
        if len(low):
            names = ", ".join(str(k + 1) for k in low[:8]) + (", ..." if len(low) > 8 else "")
            out.append(
                f"disk(s) {names} cross the base plane (lowest point z = {self.disk_low_mm[p, low].min():.3f} mm)"
            )
        touch = np.flatnonzero(self.neighbour_gap_mm[p] < 0)
        if len(touch) <= 3:
            out += [f"disks {k} and {k + 1} touch (overlap {-self.neighbour_gap_mm[p, k]:.3f} mm)" for k in touch]
        else:
            names = ", ".join(f"{k}-{k + 1}" for k in touch[:8]) + (", ..." if len(touch) > 8 else "")
            out.append(
                f"{len(touch)} pairs of neighbouring disks touch: {names} (overlap up to "
                f"{-self.neighbour_gap_mm[p, touch].min():.3f} mm)"
            )
        count = int(self.far_count[p])
        if count:
            hits = self.far_pairs[self.far_pairs[:, 0] == p, 1:]
            names = ", ".join(f"{i}-{j}" for i, j in hits[:8].tolist()) + (", ..." if count > 8 else "")
            out.append(f"{count} pair(s) of disks pass through each other: {names}")
        return tuple(out)


def _first_pairs(rows: np.ndarray, keep: int) -> np.ndarray:
    """The first ``keep`` rows (shape, i, j) of each shape, in (i, j) order, (E, 3)."""
    rows = rows[np.lexsort((rows[:, 2], rows[:, 1], rows[:, 0]))]
    starts = np.flatnonzero(np.r_[True, rows[1:, 0] != rows[:-1, 0]])
    rank = np.arange(len(rows)) - np.repeat(starts, np.diff(np.r_[starts, len(rows)]))
    return rows[rank < keep]


def check_shapes(robot, points, frames, every_pair: bool = True, keep: int = KEPT_PAIRS) -> PhysicalCheck:
    """Run the physical checks on P shapes.

    Far pairs are tested only where their centres are close enough for the disks to meet
    (found through a grid, cablebot.disk_pairs), so memory grows with the disks and the
    pairs that meet, not with all n^2 / 2 pairs.

    Parameters
    ----------
    robot : Robot (its l0, a, disk_radius, disk_thickness).
    points : (P, n+1, 3) or (n+1, 3) disk centres, mm, base frame (disk 0 at the origin).
    frames : (P, n+1, 3, 3) or (n+1, 3, 3) disk frames [u v w] (w the disk normal).
    every_pair : False tests far pairs only in the shapes that pass the base-plane and
        neighbour checks (enough for ``valid``, and far quicker past the physical limit).
    keep : far pairs that meet kept per shape for the warnings (default KEPT_PAIRS).

    Returns
    -------
    PhysicalCheck with a leading axis of P (1 for a single shape).
    """
    points = np.asarray(points, dtype=float)
    frames = np.asarray(frames, dtype=float)
    if points.ndim == 2:
        points, frames = points[None], frames[None]
    # worked disk-major, (n+1, P, ...): a Sweep's arrays are stored so, and a disk's values are
    # then contiguous (indexing disk pairs pull-major is about 20 times slower)
    pts, frm = np.moveaxis(points, 1, 0), np.moveaxis(frames, 1, 0)
    radius, thick = _disk_radius(robot), _disk_thickness(robot)
    tol = ROUNDING * (robot.L0 + radius)
    wz = np.clip(np.abs(frm[1:, :, 2, 2]), 0.0, 1.0)  # |w_z| of disks 1..n, (n, P)
    disk_low = pts[1:, :, 2] - radius * np.sqrt(1.0 - wz * wz) - thick / 2 * wz
    chord = pts[1:] - pts[:-1]
    c3 = np.abs(np.einsum("kpi,kpi->kp", chord, frm[:-1, :, :, 2])) / np.sqrt(np.einsum("kpi,kpi->kp", chord, chord))
    c3 = np.clip(c3, 0.0, 1.0)
    lengths = robot.l0 if robot.spacing_mm is None else robot.segment_lengths_mm[:, None]
    gap = lengths / 2 - thick / 2 * c3 - radius * np.sqrt(1.0 - c3 * c3)
    z = pts[1:, :, 2]
    z, disk_low, gap = (np.where((-tol <= v) & (v < 0), 0.0, v) for v in (z, disk_low, gap))  # touching
    count = np.zeros(points.shape[0], dtype=np.int64)
    kept = np.zeros((0, 3), dtype=np.int64)
    todo = np.arange(points.shape[0])
    if not every_pair:
        todo = np.flatnonzero(((disk_low >= 0) & (z >= 0) & (gap >= 0)).all(axis=0))
    # bounding spheres of the cylinders: centres 2 R' apart or more cannot meet
    for pp, i, j in near_pairs(pts, todo, 2.0 * math.sqrt(radius * radius + thick * thick / 4)):
        ca, fa = pts[i, pp], frm[i, pp]
        cb, fb = pts[j, pp], frm[j, pp]
        meet = thin_disks_intersect(ca, fa[..., 2], cb, fb[..., 2], radius, tol)
        if thick > 0:
            rest = ~meet
            meet[rest] = disk_distance(ca[rest], fa[rest], cb[rest], fb[rest], radius) < thick - tol
        if meet.any():
            count += np.bincount(pp[meet], minlength=len(count))
            kept = _first_pairs(np.concatenate([kept, np.stack([pp[meet], i[meet], j[meet]], axis=1)]), keep)
    return PhysicalCheck(
        backbone_z_mm=z.T, disk_low_mm=disk_low.T, neighbour_gap_mm=gap.T, far_count=count, far_pairs=kept
    )


def physical_flags(robot, points, frames) -> np.ndarray:
    """Where shapes are physically possible (far pairs tested only where the other checks pass).

    Parameters
    ----------
    robot : Robot
    points : numpy.ndarray, shape (P, n+1, 3)
        Disk centres, mm.
    frames : numpy.ndarray, shape (P, n+1, 3, 3)
        Disk frames (as in ``check_shapes``).

    Returns
    -------
    numpy.ndarray of bool, shape (P,)
    """
    return check_shapes(robot, points, frames, every_pair=False).valid


def physical_warnings(robot, points, frames) -> tuple[str, ...]:
    """Human-readable warnings for one shape: empty when it is physically possible.

    Parameters
    ----------
    robot : Robot
    points : numpy.ndarray, shape (n+1, 3)
        Disk centres, mm.
    frames : numpy.ndarray, shape (n+1, 3, 3)
        Disk frames.

    Returns
    -------
    tuple of str
    """
    return check_shapes(robot, points, frames).warnings(0)


def thin_disks_intersect(ca, na, cb, nb, radius: float, tol: float = 0.0) -> np.ndarray:
    """Whether two thin disks of ``radius`` meet, exactly (by more than ``tol``).

    The planes meet in a line; each disk cuts a chord from it (or misses it), and the disks
    meet iff the chords overlap. Parallel planes meet only when they coincide, and then the
    disks meet iff their centres are at most 2 radius apart. With ``tol``, the line must cut
    each disk deeper than ``tol`` and the chords overlap by more than it: disks that only touch
    (a rim on the other disk, up to rounding) do not meet.

    Parameters
    ----------
    ca, cb : numpy.ndarray, shape (K, 3)
        Centres, mm.
    na, nb : numpy.ndarray, shape (K, 3)
        Unit normals.
    radius : float
        Disk radius, mm.
    tol : float, optional
        Depth taken as touching, mm (default 0).

    Returns
    -------
    numpy.ndarray of bool, shape (K,)
    """
    rel = cb - ca
    d = np.cross(na, nb)
    dd = (d * d).sum(axis=1)
    h = (nb * rel).sum(axis=1)  # plane b is {x: nb . (x - ca) = h}
    parallel = dd < 1e-24
    safe = np.where(parallel, 1.0, dd)
    foot = h[:, None] * np.cross(d, na) / safe[:, None]  # closest point of the line to ca
    u = d / np.sqrt(safe)[:, None]
    dist_a2 = (foot * foot).sum(axis=1)
    off = rel - foot
    s_b = (off * u).sum(axis=1)  # where the foot from cb lies on the line
    dist_b2 = (off * off).sum(axis=1) - s_b * s_b
    r2, inner2 = radius * radius, max(radius - tol, 0.0) ** 2
    with np.errstate(invalid="ignore"):
        half = np.sqrt(r2 - dist_a2) + np.sqrt(r2 - dist_b2)
        meet = (dist_a2 <= inner2) & (dist_b2 <= inner2) & (np.abs(s_b) <= half - tol)
    coplanar = parallel & (np.abs((na * rel).sum(axis=1)) <= 1e-12 * (1.0 + radius))
    return np.where(parallel, coplanar & ((rel * rel).sum(axis=1) <= (2 * radius - tol) ** 2), meet)


def _point_disk_distance(q, c, n, radius):
    """Distance of points q (..., 3) from the thin disks (c, n) (..., 3), mm."""
    v = q - c
    h = (v * n).sum(axis=-1)
    rho = np.sqrt(np.maximum((v * v).sum(axis=-1) - h * h, 0.0))
    return np.hypot(h, np.maximum(rho - radius, 0.0))


def _rim_distance(c_rim, f_rim, c, n, radius):
    """Smallest distance of the rim of the disks (c_rim, f_rim) from the disks (c, n), (K,)."""
    step = 2 * math.pi / RIM_SAMPLES
    theta = np.arange(RIM_SAMPLES) * step

    def at(t):  # distance at angles t (K, S)
        rim = c_rim[:, None] + radius * (
            np.cos(t)[..., None] * f_rim[:, None, :, 0] + np.sin(t)[..., None] * f_rim[:, None, :, 1]
        )
        return _point_disk_distance(rim, c[:, None], n[:, None], radius)

    values = at(np.broadcast_to(theta, (len(c), RIM_SAMPLES)))
    local = (values <= np.roll(values, 1, axis=1)) & (values <= np.roll(values, -1, axis=1))
    ranked = np.where(local, values, np.inf)
    count = min(_REFINED_MINIMA, RIM_SAMPLES)
    best = np.argsort(ranked, axis=1)[:, :count]
    lo, hi = theta[best] - step, theta[best] + step
    golden = (math.sqrt(5) - 1) / 2
    x1, x2 = hi - golden * (hi - lo), lo + golden * (hi - lo)
    f1, f2 = at(x1), at(x2)
    for _ in range(_GOLDEN_ITERATIONS):
        left = f1 < f2  # the minimum lies in [lo, x2], else in [x1, hi]
        lo, hi = np.where(left, lo, x1), np.where(left, x2, hi)
        x_new = np.where(left, hi - golden * (hi - lo), lo + golden * (hi - lo))
        f_new = at(x_new)
        x1, f1, x2, f2 = (
            np.where(left, x_new, x2),
            np.where(left, f_new, f2),
            np.where(left, x1, x_new),
            np.where(left, f1, f_new),
        )
    return np.minimum(values.min(axis=1), np.minimum(f1, f2).min(axis=1))


def disk_distance(ca, fa, cb, fb, radius: float) -> np.ndarray:
    """Distance between two thin disks of ``radius``, 0 where they intersect.

    For disjoint disks the closest pair has a point on a rim, so the distance is the smaller of
    the two rims' distances to the other disk; each is minimised over the rim angle by sampling
    and golden-section refinement (see the module docstring for the accuracy).

    Parameters
    ----------
    ca, cb : array_like, shape (K, 3)
        Centres, mm.
    fa, fb : array_like, shape (K, 3, 3)
        Frames [u v w], w the normal.
    radius : float
        Disk radius, mm.

    Returns
    -------
    numpy.ndarray, shape (K,)
        mm.
    """
    ca, fa, cb, fb = (np.asarray(v, dtype=float) for v in (ca, fa, cb, fb))
    out = np.zeros(len(ca))
    apart = ~thin_disks_intersect(ca, fa[:, :, 2], cb, fb[:, :, 2], radius)
    if apart.any():
        a, b = (ca[apart], fa[apart]), (cb[apart], fb[apart])
        out[apart] = np.minimum(
            _rim_distance(a[0], a[1], b[0], b[1][:, :, 2], radius),
            _rim_distance(b[0], b[1], a[0], a[1][:, :, 2], radius),
        )
    return out
