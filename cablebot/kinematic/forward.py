"""Forward kinematics: segment solutions on the natural branch, composed base to tip.

The public calls are ``solve`` (one pull), ``solve_pulls`` (many pulls in one batch),
``max_pull`` (from branch.py) and ``largest_physical_pull``. Numpy only: no files, no printing.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..errors import InputError, UnreachablePullError
from ..robot.model import (
    BYTES_PER_DISK,
    Robot,
    Routing,
    cable_segment_lengths,
    check_model,
    memory_text,
)
from .branch import branches, distinct_angles, max_pull, segment_groups, solve_on_branch
from .physical import physical_flags
from .segment import DEFAULT_OPTIONS, SolverOptions, check_options, chord_and_rotation
from .shapes import Profile, Shape, Sweep

__all__ = [
    "DEFAULT_OPTIONS",
    "Profile",
    "Shape",
    "Sweep",
    "check_pulls",
    "largest_physical_pull",
    "max_pull",
    "pull_grid",
    "rz",
    "solve",
    "solve_pulls",
]


def rz(phi) -> np.ndarray:
    """Rotations about z.

    Parameters
    ----------
    phi : float or array_like, shape (...)
        Angles, rad.

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
        The rotation matrices.
    """
    phi = np.asarray(phi, dtype=float)
    co, si = np.cos(phi), np.sin(phi)
    out = np.zeros(phi.shape + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1], out[..., 2, 2] = co, -si, si, co, 1.0
    return out


def check_pulls(pulls_mm) -> np.ndarray:
    """Validate pulls: numbers, finite and not negative.

    Parameters
    ----------
    pulls_mm : float or array_like, shape (P,)
        Pulls, mm.

    Returns
    -------
    numpy.ndarray, shape (P,)
        The pulls as floats, mm.

    Raises
    ------
    InputError
        No pull, or one that is not a number, negative or not finite.
    """
    try:
        given = np.asarray(pulls_mm)
    except (TypeError, ValueError):  # ragged nesting
        given = np.array(None)
    if given.dtype.kind not in "iuf":
        raise InputError(f"{str(pulls_mm)[:40]!s} is not a number of mm (or a list of them)", field="pull")
    pulls = np.atleast_1d(given.astype(float))
    if pulls.ndim != 1 or len(pulls) == 0:
        raise InputError(f"expected one or more pulls, got shape {pulls.shape}", field="pull")
    bad = np.flatnonzero(~np.isfinite(pulls) | (pulls < 0))
    if len(bad):
        p = float(pulls[bad[0]])
        if not math.isfinite(p):
            raise InputError(f"{p} is not a finite number of mm", field="pull")
        raise InputError(f"{p:g} mm is negative: a cable can pull, not push", field="pull")
    return pulls


#: Pulls in the scan of largest_physical_pull before the bisection.
SCAN_PULLS = 64


def largest_physical_pull(robot, routing, options=None, tol_mm: float = 1e-6, scan: int = SCAN_PULLS) -> float:
    """The largest pull below which every shape of the one-cable model is physically possible.

    The pulls from 0 to ``max_pull`` are scanned at ``scan + 1`` even steps; from the first
    impossible shape, the last possible one is found by bisection on the pull to ``tol_mm``.
    Approximate: a range of impossible shapes narrower than the scan step (max_pull / scan)
    between two possible ones could be missed.

    Parameters
    ----------
    robot : Robot
    routing : Routing
    options : SolverOptions, optional
    tol_mm : float, optional
        Bisection tolerance, mm.
    scan : int, optional
        Steps of the scan.

    Returns
    -------
    float
        mm: within ``tol_mm`` below the first change found, or max_pull when every scanned shape
        is possible.

    Raises
    ------
    InputError
        A robot or routing that does not fit (see ``max_pull``).
    """
    options = DEFAULT_OPTIONS if options is None else options
    limit = max_pull(robot, routing, options)

    def valid(pulls):
        sweep = solve_pulls(robot, routing, pulls, options)
        return physical_flags(robot, sweep.points, sweep.frames)

    pulls = np.linspace(0.0, limit, scan + 1)
    ok = valid(pulls)
    if ok.all():
        return float(limit)
    first = int(np.argmin(ok))
    if first == 0:
        return 0.0
    good, bad = float(pulls[first - 1]), float(pulls[first])
    while bad - good > tol_mm:
        mid = 0.5 * (good + bad)
        if valid([mid])[0]:
            good = mid
        else:
            bad = mid
    return good


#: The most memory one solve_pulls call's results may take, bytes (the machine has 24 GB, shared).
MAX_SWEEP_BYTES = 4e9
#: Pulls solved together in one batch: bounds memory (about 3 KiB a pull) and paces progress.
CHUNK = 25_000
#: Segment problems (distinct angles times pulls) solved together: a problem takes about 0.8 KB
#: in the batch, so a routing with many distinct angles gets fewer pulls a batch (1,800 angles,
#: 10,000 pulls: 14 GB in one batch). At most 9 angles, as the paper's robot, keep CHUNK pulls.
PROBLEM_CHUNK = 9 * CHUNK


def solve_pulls(
    robot: Robot,
    routing: Routing,
    pulls_mm,
    options: SolverOptions = DEFAULT_OPTIONS,
    progress: Callable[[int, int], None] | None = None,
) -> Sweep:
    """Profiles at many pulls, solved in one batch on the natural branch.

    Every segment problem of every pull is solved together: the problems depend only on the
    segment's phi and the shortening ratio 1 - pull/La (docs/model.md), so each distinct phi
    is solved once per pull.

    Parameters
    ----------
    robot : Robot
        The robot (lengths in mm).
    routing : Routing
        The cable's routing, n angles.
    pulls_mm : array_like, shape (P,)
        Cable pulls, mm, each >= 0 and at most ``max_pull``; any order.
    options : SolverOptions, optional
        Solver settings.
    progress : callable, optional
        ``progress(done, total)`` is called as chunks of pulls finish.

    Returns
    -------
    Sweep
        The P profiles stacked: ``points`` and ``holes`` (P, n+1, 3) mm, ``frames``
        (P, n+1, 3, 3), ``residuals`` (P, n) mm, ``pulls_mm`` (P,) mm.

    Raises
    ------
    InputError
        A pull is negative or not finite, or the routing does not fit the robot.
    UnreachablePullError
        A pull is beyond the largest reachable one.
    SolverError
        A segment problem did not converge.
    """
    check_model(robot, routing)
    check_options(options)
    pulls = check_pulls(pulls_mm)
    need = len(pulls) * (robot.n + 1) * BYTES_PER_DISK
    if need > MAX_SWEEP_BYTES:
        raise InputError(
            f"{len(pulls)} pulls of a robot with {robot.n + 1} disks would need about "
            f"{memory_text(need)} in memory (about {BYTES_PER_DISK} bytes per disk and pull); at most "
            f"{memory_text(MAX_SWEEP_BYTES)} are solved at once: solve fewer pulls, or in parts",
            field="pull",
        )
    if not robot.uniform:
        return _solve_pulls_per_disk(robot, routing, pulls, options, progress)
    la = cable_segment_lengths(robot, routing)
    total = la.sum()
    phi_u, index = distinct_angles(routing)
    first = np.array([int(np.argmax(index == u)) for u in range(len(phi_u))])
    # trace the branches as far as the largest pull needs; a branch that ends before sets the limit
    # (the same ratio as the solve below and as max_pull's rule: a pull is reachable iff its
    # ratio is not below every branch's end; a branch traced past it need not be traced on)
    lowest = 1.0 - float(pulls.max()) / total
    found = branches(phi_u, robot.l0, robot.hole_radius_mm, options, max(lowest, 0.0))
    if any(b.end is not None and lowest < b.end for b in found):
        raise UnreachablePullError(float(pulls.max()), max_pull(robot, routing, options))
    parts = []
    per = max(1, min(CHUNK, PROBLEM_CHUNK // len(phi_u)))
    for start in range(0, len(pulls), per):
        chunk = pulls[start : start + per]
        x, objective, iterations = solve_on_branch(phi_u, la[first], 1.0 - chunk / total, robot.l0, robot.a, options)
        parts.append((x, objective, iterations))
        if progress is not None:
            progress(start + len(chunk), len(pulls))
    x, objective, iterations = (np.concatenate(p, axis=1) for p in zip(*parts, strict=True))
    return _compose(robot, routing, pulls, x, index, objective, iterations, la, total, options)


def _solve_pulls_per_disk(robot, routing, pulls, options, progress) -> Sweep:
    """``solve_pulls`` for per-disk geometry: each group of segments (segment_groups) on its own
    natural branches at the shared ratio 1 - pull/La, composed base to tip with each segment's
    own length, from disk 0 turned by its hole offset."""
    geo, groups = segment_groups(robot, routing)
    la = geo.cable_mm
    total = float(la.sum())
    lowest = 1.0 - float(pulls.max()) / total
    for (l0, a, rho), idx in groups:
        found = branches(geo.turn_rad[idx], l0, a, options, max(lowest, 0.0), rho)
        if any(b.end is not None and lowest < b.end for b in found):
            raise UnreachablePullError(float(pulls.max()), max_pull(robot, routing, options))
    n, n_p = robot.n, len(pulls)
    x = np.empty((n, n_p, 3))
    objective = np.empty((n, n_p))
    iterations = np.empty((n, n_p), dtype=int)
    per = max(1, min(CHUNK, PROBLEM_CHUNK // n))
    for start in range(0, n_p, per):
        chunk = slice(start, start + per)
        ratios = 1.0 - pulls[chunk] / total
        for (l0, a, rho), idx in groups:
            xg, og, ig = solve_on_branch(geo.turn_rad[idx], la[idx], ratios, l0, a, options, rho)
            x[idx, chunk], objective[idx, chunk], iterations[idx, chunk] = xg, og, ig
        if progress is not None:
            progress(min(start + per, n_p), n_p)
    chords, q = chord_and_rotation(x)  # (n, P, 3), (n, P, 3, 3)
    frames, points = place_disks(
        geo.length_mm,
        geo.turn_rad,
        list(chords),
        list(q),
        np.broadcast_to(rz(math.radians(robot.hole_offsets_deg[0])), (n_p, 3, 3)),
    )
    holes = points + robot.hole_radii_mm[:, None, None] * frames[..., 0]
    target = la[:, None] * (1.0 - pulls / total)[None, :]
    residuals = np.sqrt((np.diff(holes, axis=0) ** 2).sum(axis=-1)) - target  # (n, P)
    gap = None
    radii = robot.disk_radii_mm
    if radii is not None and robot.disk_thickness is not None:
        c3 = chords[..., 2]  # (n, P)
        rim = np.maximum(radii[:-1], radii[1:])[:, None]  # the wider of the two disks
        gap = (
            geo.length_mm[:, None] / 2 - robot.disk_thickness / 2 * c3 - rim * np.sqrt(np.maximum(0.0, 1 - c3 * c3))
        ).T
    return Sweep(
        robot=robot,
        routing=routing,
        pulls_mm=pulls,
        points=points.swapaxes(0, 1),
        holes=holes.swapaxes(0, 1),
        frames=frames.swapaxes(0, 1),
        residuals=residuals.T,
        objective=objective.T,
        iterations=iterations.T,
        disk_gap_mm=gap,
        options=options,
    )


def pull_grid(start: float, stop: float, step: float | None = None, num: int | None = None) -> np.ndarray:
    """Ascending pulls from ``start`` to ``stop``, every ``step`` or ``num`` evenly spaced.

    Parameters
    ----------
    start, stop : float
        First and last pull, mm; ``stop`` is included when it lies on the grid.
    step : float, optional
        Pull step, mm (> 0). Exactly one of ``step`` and ``num``.
    num : int, optional
        Number of pulls (>= 1).

    Returns
    -------
    numpy.ndarray, shape (P,)
        The pulls, mm.

    Raises
    ------
    InputError
        Neither or both of step and num, a non-finite bound, stop below start, or a step or
        count that is not positive.
    """
    if (step is None) == (num is None):
        raise InputError("give exactly one of step and num", field="pulls", mentions=("step", "num"))
    for value, name in ((start, "start"), (stop, "stop")):
        if not math.isfinite(value):
            raise InputError(f"{value} is not a finite number of mm", field=name)
    if stop < start:
        raise InputError(
            f"stop {stop:g} is below start {start:g} (pulls ascend)", field="stop", mentions=("stop", "start")
        )
    if num is not None:
        if num < 1:
            raise InputError(f"{num} is not a positive number of pulls", field="num")
        return np.linspace(start, stop, num)
    assert step is not None  # exactly one of step and num
    if not (math.isfinite(step) and step > 0):
        raise InputError(f"{step:g} is not a positive step in mm", field="step")
    count = math.floor((stop - start) / step * (1 + 1e-12) + 1e-9) + 1
    return start + step * np.arange(count)


def solve(robot: Robot, routing: Routing, pull_mm: float, options: SolverOptions = DEFAULT_OPTIONS) -> Profile:
    """The profile at one pull.

    Parameters
    ----------
    robot : Robot
        The robot (lengths in mm).
    routing : Routing
        The cable's routing, n angles.
    pull_mm : float
        The cable pull, mm (>= 0, at most ``max_pull``).
    options : SolverOptions, optional
        Solver settings.

    Returns
    -------
    Profile
        ``points`` (n+1, 3) backbone points and ``holes`` (n+1, 3) the cable's holes, mm, base
        to tip; ``frames`` (n+1, 3, 3) the disk frames [u v w]; ``residuals`` (n,) the cable
        length minus its target per segment, mm.

    Raises
    ------
    InputError, UnreachablePullError, SolverError
        As ``solve_pulls``.
    """
    if isinstance(pull_mm, bool) or not isinstance(pull_mm, (int, float, np.integer, np.floating)):
        raise InputError(f"{str(pull_mm)[:40]} is not a number of mm", field="pull")
    return solve_pulls(robot, routing, [pull_mm], options).profile(0)


def place_disks(l0, phi_rad: np.ndarray, chords, rotations, start: np.ndarray):
    """Disk frames and centres, base to tip, from the segment solutions.

    Disk k+1's frame is disk k's times Rz(phi_k) Q_k, and its centre lies l0 along the chord,
    in disk k's frame turned by phi_k.

    Parameters
    ----------
    l0 : float or numpy.ndarray, shape (n,)
        Backbone length of one segment (or of each), mm.
    phi_rad : numpy.ndarray, shape (n,)
        Each segment's routing angle, rad.
    chords : sequence of n numpy.ndarray, each shape (..., 3)
        Segment k's unit chord, in disk k's frame turned by phi_k.
    rotations : sequence of n numpy.ndarray, each shape (..., 3, 3)
        Segment k's rotation Q, in the same turned frame.
    start : numpy.ndarray, shape (..., 3, 3)
        Disk 0's frame.

    Returns
    -------
    frames : numpy.ndarray, shape (n+1, ..., 3, 3)
        Disk frames (columns: the disk's x, y and normal axes).
    points : numpy.ndarray, shape (n+1, ..., 3)
        Disk centres, mm, disk 0 at the origin.
    """
    n = len(phi_rad)
    lengths = [float(v) for v in l0] if np.ndim(l0) else [l0] * n
    shape = np.broadcast_shapes(start.shape[:-2], *(c.shape[:-1] for c in chords), *(q.shape[:-2] for q in rotations))
    # entry by entry on whole arrays of pulls (9 + 3 arrays a disk, each contiguous) rather than
    # 3 x 3 products per pull: a few dozen array operations a disk, however many pulls
    frames = np.empty((n + 1, 3, 3) + shape)
    points = np.zeros((n + 1, 3) + shape)
    frames[0] = np.moveaxis(np.broadcast_to(start, shape + (3, 3)), (-2, -1), (0, 1))
    f = [[frames[0, i, j] for j in range(3)] for i in range(3)]
    for k in range(n):
        co, si = math.cos(phi_rad[k]), math.sin(phi_rad[k])
        if si != 0.0 or co != 1.0:  # turned = F Rz(phi_k)
            f = [[row[0] * co + row[1] * si, row[1] * co - row[0] * si, row[2]] for row in f]
        c, q = chords[k], rotations[k]
        c1, c2, c3 = c[..., 0], c[..., 1], c[..., 2]
        for i, row in enumerate(f):
            points[k + 1, i] = points[k, i] + lengths[k] * (row[0] * c1 + row[1] * c2 + row[2] * c3)
        qs = [[q[..., m, j] for j in range(3)] for m in range(3)]
        f = [[row[0] * qs[0][j] + row[1] * qs[1][j] + row[2] * qs[2][j] for j in range(3)] for row in f]
        for i in range(3):
            for j in range(3):
                frames[k + 1, i, j] = f[i][j]
    return np.moveaxis(frames, (1, 2), (-2, -1)), np.moveaxis(points, 1, -1)


def _compose(robot, routing, pulls, x_u, index, objective, iterations, la, total, options) -> Sweep:
    """Place disk k+1 from disk k, base to tip.

    x_u: (U, P, 3) solutions of the distinct segment problems; index: (n,) which one each
    segment uses. Arrays are built disk-major, (n+1, P, ...), and handed out as (P, n+1, ...).
    """
    chords_u, q_u = chord_and_rotation(x_u)  # (U, P, 3), (U, P, 3, 3)
    frames, points = place_disks(
        robot.l0,
        routing.phi_rad,
        [chords_u[i] for i in index],
        [q_u[i] for i in index],
        np.broadcast_to(np.eye(3), (len(pulls), 3, 3)),
    )
    holes = points + robot.a * frames[..., 0]
    target = la[:, None] * (1.0 - pulls / total)[None, :]
    residuals = np.sqrt((np.diff(holes, axis=0) ** 2).sum(axis=-1)) - target  # (n, P)
    gap = None
    if robot.disk_radius is not None and robot.disk_thickness is not None:
        c3 = chords_u[index, :, 2]  # cos of the tilt between chord and disk normal, (n, P)
        gap = (
            robot.l0 / 2 - robot.disk_thickness / 2 * c3 - robot.disk_radius * np.sqrt(np.maximum(0.0, 1 - c3 * c3))
        ).T
    return Sweep(
        robot=robot,
        routing=routing,
        pulls_mm=pulls,
        points=points.swapaxes(0, 1),
        holes=holes.swapaxes(0, 1),
        frames=frames.swapaxes(0, 1),
        residuals=residuals.T,
        objective=objective[index].T,
        iterations=iterations[index].T,
        disk_gap_mm=gap,
        options=options,
    )
