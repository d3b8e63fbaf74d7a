"""Meet-in-the-middle over routings at one shortening ratio, and how far shapes move between ratios.

At a ratio r every segment with angle phi_h has one transform (rotation T_h, shift s_h), so a
routing's shape is a product of n of them. The chain is cut after n1 = floor(n/2) segments:
the H^n1 first halves A and the H^(n - n1) second halves B are enumerated, and the target,
seen from the end of A (its frame), is compared with B's own features (tip; tip and normal;
every point) in a k-d tree (scipy). The nearest B of each A gives the best routing with that
first half exactly; ball queries give every routing within a radius.
"""

from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np

from ..errors import InputError
from ..kinematic.forward import DEFAULT_OPTIONS, rz
from ..kinematic.segment import chord_and_rotation, undeformed_length
from ..robot.model import Robot, check_uniform
from .sensitivity import solve_pairs

#: Memory the search may plan for (estimated from the number of half routings), bytes.
MEMORY_LIMIT = 2 * 2**30
#: First halves whose balls ``Halves.count`` looks at first, to see a ball much too full cheaply.
_COUNT_SUBSET = 16
#: Ratios sampled inside an interval to bound how far the segments move on it.
_SAMPLES = 9
#: Meet-in-the-middle passes kept (each some 20 MB on the paper's robot): the branch and bound
#: comes back to an interval's two ends.
_PASSES_KEPT = 8


def check_max_phi(max_phi_deg: float | None) -> None:
    """The rule for a design's largest angle: none, or in [0, 180) degrees.

    Parameters
    ----------
    max_phi_deg : float or None

    Raises
    ------
    InputError
        Outside [0, 180) or not a number (field ``max_phi_deg``).
    """
    if max_phi_deg is not None and not (0 <= max_phi_deg < 180):
        raise InputError(f"{max_phi_deg:g} is not an angle in [0, 180) degrees", field="max_phi_deg")


def allowed_angles(robot: Robot, max_phi_deg: float | None = None, phis_deg=None) -> np.ndarray:
    """The angles a design may use, ascending.

    Parameters
    ----------
    robot : Robot
    max_phi_deg : float, optional
        Keep only |phi| <= max_phi_deg, degrees.
    phis_deg : iterable of float, optional
        The angles to use, degrees, each checked to be on a hole; default every hole with
        |phi| < 180.

    Returns
    -------
    numpy.ndarray, shape (K,)
        Angles, degrees.

    Raises
    ------
    InputError
        No angle given or left, one off the holes or outside (-180, 180), or ``max_phi_deg``
        outside [0, 180).
    """
    check_max_phi(max_phi_deg)
    step = robot.hole_spacing_deg
    if phis_deg is None:
        k = np.arange(-(robot.holes // 2), robot.holes // 2 + 1)
        phis = k * step
        phis = phis[np.abs(phis) < 180 - 1e-9]
    else:
        phis = np.asarray(list(phis_deg), dtype=float)
        if phis.size == 0:
            raise InputError("no angles given", field="phis_deg")
        for p in phis:
            if not math.isfinite(p) or abs(p) >= 180:
                raise InputError(f"{p:g} is not within (-180, 180) degrees", field="phis_deg")
            turned = p / step
            if abs(turned - round(turned)) * step > 1e-9:
                raise InputError(
                    f"{p:g} is not on a hole (holes are every {step:g} degrees; nearest {round(turned) * step:g})",
                    field="phis_deg",
                )
        phis = np.round(phis / step) * step
    if max_phi_deg is not None:
        phis = phis[np.abs(phis) <= max_phi_deg + 1e-9]
        if phis.size == 0:
            raise InputError(f"no allowed angle has |phi| <= {max_phi_deg:g}", field="max_phi_deg")
    return np.unique(np.round(phis, 12))


def _split(n: int) -> tuple[int, int]:
    return n // 2, n - n // 2


def _memory_estimate(robot: Robot, n_phis: int, dims: int) -> int:
    """Bytes the search holds at once for one ratio: both halves' chains, the tree and the queries."""
    n1, n2 = _split(robot.n)
    first, second = float(n_phis) ** n1, float(n_phis) ** n2
    return int(8 * 3 * (second * (3 * n2 + 12 + 2 * dims) + first * (3 * n1 + 12 + dims + 2)))


#: The most segment solutions one search may tabulate (angles x ratios it looks at): about
#: 200 bytes and some microseconds each, so this bounds both memory and time (hostile F13:
#: 3,599 angles took over 5 minutes and 5.7 GB; 119 angles, 91,000 solutions, take about 14 s
#: and 160 MB under load).
MAX_SEGMENT_SOLUTIONS = 100_000


def check_size(robot: Robot, n_phis: int, target, ratios: int = 0, halves: bool = True) -> None:
    """Refuse, before allocating, a search whose halves would not fit in MEMORY_LIMIT, or whose
    segment tables (n_phis angles at about (_SAMPLES - 1) x ``ratios`` ratios) would pass
    MAX_SEGMENT_SOLUTIONS.

    Parameters
    ----------
    robot : Robot
    n_phis : int
        Number of allowed angles.
    target : reach.Target
        The target (its features set the size of the queries).
    ratios : int, optional
        The size of the first grid of ratios (0: the memory check only).
    halves : bool, optional
        Whether the search builds meet-in-the-middle halves (False: a profile target fitted
        disk by disk alone, which builds none, so only the segment tables are checked).

    Raises
    ------
    InputError
        The search would need more than MEMORY_LIMIT bytes or MAX_SEGMENT_SOLUTIONS segment
        solutions (field ``design``).
    """
    dims = len(target.vector) if target.profile_mm is None else 3 * _split(robot.n)[1]
    need = _memory_estimate(robot, n_phis, dims)
    n1, n2 = _split(robot.n)
    if halves and need > MEMORY_LIMIT:
        raise InputError(
            f"{n_phis} allowed angles and n = {robot.n} segments need about {need / 2**30:,.3g} GiB "
            f"({n_phis}^{n1} first halves against {n_phis}^{n2} second halves at every ratio; the limit is "
            f"{MEMORY_LIMIT / 2**30:.0f} GiB): allow fewer angles with phis_deg or max_phi_deg",
            field="design",
            mentions=("phis_deg", "max_phi_deg"),
        )
    tables = n_phis * (_SAMPLES - 1) * ratios
    if tables > MAX_SEGMENT_SOLUTIONS:
        most = MAX_SEGMENT_SOLUTIONS // ((_SAMPLES - 1) * ratios)
        raise InputError(
            f"{n_phis} allowed angles need about {tables:,} segment solutions ({(_SAMPLES - 1) * ratios} ratios "
            f"each; the limit is {MAX_SEGMENT_SOLUTIONS:,}, for time and memory): allow at most {most} angles "
            "with phis_deg or max_phi_deg",
            field="design",
            mentions=("phis_deg", "max_phi_deg"),
        )


class _Tables:
    """Segment solutions x (c1, c2, psi) of every allowed angle at the ratios asked, kept."""

    def __init__(self, robot: Robot, phis_deg: np.ndarray) -> None:
        check_uniform(robot, "design and reach (the inverse searches)")
        self.robot = robot
        self.phi = np.radians(phis_deg)
        self.la = undeformed_length(self.phi, robot.l0, robot.a)
        self.known: dict = {}

    def prefetch(self, pairs) -> None:
        """Solve (angle index, ratio) pairs not known yet, all in one batch."""
        missing = list(dict.fromkeys(p for p in pairs if p not in self.known))
        if missing:
            h_idx = np.array([m[0] for m in missing])
            r_val = np.array([m[1] for m in missing])
            x, _ = solve_pairs(
                self.phi[h_idx], self.la[h_idx], r_val, self.robot.l0, self.robot.hole_radius_mm, DEFAULT_OPTIONS
            )
            self.known.update(zip(missing, x, strict=True))

    def chords_rotations(self, valid: np.ndarray, ratios) -> tuple[np.ndarray, np.ndarray]:
        """Chord c (V, P, 3) and rotation Q (V, P, 3, 3) of angles ``valid`` at ``ratios`` (P,)."""
        ratios = [float(r) for r in np.atleast_1d(ratios)]
        self.prefetch([(h, r) for h in valid.tolist() for r in ratios])
        x = np.array([[self.known[(h, r)] for r in ratios] for h in valid.tolist()])
        return chord_and_rotation(x)


def _chains(rot: np.ndarray, shift: np.ndarray, length: int):
    """All H^length chains of segment transforms (H, 3, 3), (H, 3): end rotations (C, 3, 3) and
    the points after every segment (C, length, 3); chain c's j-th segment is digit j of c in
    base H, the first segment the most significant."""
    n_h = len(rot)
    r = [[rot[:, i, k] for k in range(3)] for i in range(3)]  # (H,)
    s = [shift[:, i] for i in range(3)]
    frame = [[np.full(1, float(i == k)) for k in range(3)] for i in range(3)]  # (C,)
    last = [np.zeros(1) for _ in range(3)]
    points: list[np.ndarray] = []  # (C, 3) after each segment
    for _ in range(length):
        frame, last = _chain_step(frame, last, r, s)
        points = [np.repeat(p, n_h, axis=0) for p in points] + [np.stack(last, axis=-1)]
    ends = np.stack([np.stack(row, axis=-1) for row in frame], axis=-2)
    return ends, np.stack(points, axis=1) if points else np.zeros((1, 0, 3))


def _chain_step(frame: list, point: list, r: list, s: list) -> tuple[list, list]:
    """Every chain (..., C) followed by every segment (..., H): the frames' and end points'
    components (3 x 3 and 3 lists of arrays) of the C H longer chains (..., C H), segment h of
    chain c at c H + h. Component by component: numpy's products of many 3 x 3 matrices are
    slower."""
    f = [[v[..., :, None] for v in row] for row in frame]
    rr = [[v[..., None, :] for v in row] for row in r]
    ss = [v[..., None, :] for v in s]
    shape = frame[0][0].shape[:-1] + (-1,)
    point = [
        (point[i][..., :, None] + f[i][0] * ss[0] + f[i][1] * ss[1] + f[i][2] * ss[2]).reshape(shape) for i in range(3)
    ]
    frame = [
        [(f[i][0] * rr[0][k] + f[i][1] * rr[1][k] + f[i][2] * rr[2][k]).reshape(shape) for k in range(3)]
        for i in range(3)
    ]
    return frame, point


def digits(index: np.ndarray, base: int, length: int) -> np.ndarray:
    """The base-``base`` digits of integers, most significant first.

    Parameters
    ----------
    index : numpy.ndarray of int, shape (K,)
    base : int
    length : int
        Digits per number.

    Returns
    -------
    numpy.ndarray of int, shape (K, length)
    """
    out = np.empty((len(index), length), dtype=int)
    for j in range(length - 1, -1, -1):
        out[:, j] = index % base
        index = index // base
    return out


class _Pass:
    """The two halves at one ratio: the tree of second halves and every first half's query."""

    def __init__(self, robot, phis_deg, tables, valid, r, target) -> None:
        from scipy.spatial import cKDTree

        c, q = tables.chords_rotations(valid, [r])
        turn = rz(np.radians(phis_deg[valid]))
        rot = turn @ q[:, 0]
        shift = robot.l0 * np.einsum("hij,hj->hi", turn, c[:, 0])
        n1, n2 = _split(robot.n)
        self.valid, self.n1, self.n2, self.n_h = valid, n1, n2, len(valid)
        rot_a, pts_a = _chains(rot, shift, n1)
        end_a = pts_a[:, -1] if n1 else np.zeros((1, 3))
        rot_b, pts_b = _chains(rot, shift, n2)
        self.scale = 1.0
        self.base = np.zeros(len(rot_a))
        if target.profile_mm is not None:
            prof = target.profile_mm
            self.query = np.einsum("cji,ckj->cki", rot_a, prof[None, n1 + 1 :] - end_a[:, None]).reshape(len(rot_a), -1)
            self.base = np.sum(prof[0] ** 2) + np.sum((pts_a - prof[None, 1 : n1 + 1]) ** 2, axis=(1, 2))
            data = pts_b.reshape(len(pts_b), -1)
            self.scale = 1.0 / math.sqrt(robot.n + 1)
        else:
            self.query = np.einsum("cji,cj->ci", rot_a, target.tip_mm - end_a)
            data = pts_b[:, -1]
            if target.normal is not None:
                self.query = np.hstack([self.query, target.weight_mm * np.einsum("cji,j->ci", rot_a, target.normal)])
                data = np.hstack([data, target.weight_mm * rot_b[:, :, 2]])
        # where every second half has the same features (at ratio 1 every segment is straight) the
        # tree holds one point for all of them: a tree of equal points cannot split, and each query
        # would scan them all
        self.copies = len(data) if len(data) > 1 and bool(np.all(data == data[0])) else 1
        # median splits and shrunk cells make the build and the queries about twice as slow here
        self.tree = cKDTree(data[:1] if self.copies > 1 else data, balanced_tree=False, compact_nodes=False)
        self.nearest = None
        #: second halves' levers (B, n2 - 1): from the end of each segment but the last to the tip
        #: (``Halves.spread``; tip targets only)
        self.levers = None
        if target.profile_mm is None:
            self.levers = np.linalg.norm(pts_b[:, -1:] - pts_b[:, :-1], axis=-1)

    def routings(self, a_idx, b_idx) -> np.ndarray:
        """Routings (K, n) as indices into the allowed angles, from first and second half indices."""
        picked = np.hstack([digits(np.asarray(a_idx), self.n_h, self.n1), digits(np.asarray(b_idx), self.n_h, self.n2)])
        return np.asarray(self.valid)[picked]

    def radii(self, radius: float) -> np.ndarray:
        """Per first half, the tree distance that gives an error of ``radius``."""
        return np.sqrt(np.maximum((radius / self.scale) ** 2 - self.base, 0.0))


class Halves:
    """Meet-in-the-middle passes for a robot, its allowed angles and a target (a few kept)."""

    def __init__(self, robot: Robot, phis_deg: np.ndarray, target) -> None:
        self.robot, self.phis_deg, self.target = robot, np.asarray(phis_deg, dtype=float), target
        self.tables = _Tables(robot, self.phis_deg)
        self._cache: OrderedDict = OrderedDict()
        self.families: dict = {}
        self._digits: dict = {}

    def _pass(self, r: float, valid: np.ndarray) -> _Pass:
        key = (r, tuple(valid.tolist()))
        if key not in self._cache:
            self._cache[key] = _Pass(self.robot, self.phis_deg, self.tables, valid, r, self.target)
            while len(self._cache) > _PASSES_KEPT:
                self._cache.popitem(last=False)
        self._cache.move_to_end(key)
        return self._cache[key]

    def family_value(self, r: float, valid: np.ndarray) -> float:
        """The smallest tip error at ratio r that the first halves and the second halves' reach by
        direction allow (``family_bound`` at one sample, before the step between samples); kept.

        Parameters
        ----------
        r : float
            Shortening ratio 1 - pull/La.
        valid : numpy.ndarray of int, shape (H,)
            Indices of the allowed angles to use.

        Returns
        -------
        float
            mm.
        """
        key = (r, tuple(valid.tolist()))
        if key not in self.families:
            self.families[key] = _family_value(self, valid, r)
        return self.families[key]

    def best(self, r: float, valid: np.ndarray, keep: int = 1, neighbours: int = 1):
        """The best error over every routing of ``valid`` angles at ratio r, and the best few routings.

        Parameters
        ----------
        r : float
            Shortening ratio 1 - pull/La.
        valid : numpy.ndarray of int, shape (H,)
            Indices of the allowed angles to use.
        keep : int, optional
            How many (error, routing) pairs to keep.
        neighbours : int, optional
            Nearest second halves looked at for each first half.

        Returns
        -------
        object with ``error`` (float, mm) and ``pairs``
            The best error, and the ``keep`` best (error, routing) pairs, each routing a tuple of
            indices into the allowed angles.
        """
        p = self._pass(r, valid)
        k = min(neighbours, p.tree.n)
        dist, idx = p.tree.query(p.query, k=k)
        dist, idx = dist.reshape(len(p.query), k), idx.reshape(len(p.query), k)
        p.nearest = dist[:, 0]
        total = (np.sqrt(dist**2 + p.base[:, None]) * p.scale).ravel()
        count = min(keep, len(total))
        top = np.argpartition(total, count - 1)[:count]
        top = top[np.argsort(total[top])]
        routings = p.routings(top // k, idx.ravel()[top])
        return Best(
            float(total[top[0]]),
            [(float(total[i]), tuple(row.tolist())) for i, row in zip(top, routings, strict=True)],
            np.sqrt(dist[:, 0] ** 2 + p.base) * p.scale,
        )

    def count(self, r: float, valid: np.ndarray, radius: float, cap: int) -> int:
        """How many routings come within ``radius`` of the target at ratio r.

        Parameters
        ----------
        r : float
            Shortening ratio 1 - pull/La.
        valid : numpy.ndarray of int, shape (H,)
            Indices of the allowed angles to use.
        radius : float
            Error radius, mm.
        cap : int
            Past it, any number above it is returned (the first halves whose nearest second half is
            that close already count, which saves the ball query), or, when the balls of every
            (len / _COUNT_SUBSET)-th first half hold more than 2 cap in proportion, that estimate
            (an interval is then split rather than searched one by one: it costs time, never a
            routing).

        Returns
        -------
        int
        """
        if radius <= 0:
            return 0
        p = self._pass(r, valid)
        radii = p.radii(radius)
        if p.nearest is None:
            p.nearest = p.tree.query(p.query, k=1)[0]
        first = int(np.count_nonzero(p.nearest <= radii)) * p.copies
        if first > cap:
            return first
        estimate = _too_full(p, radii, cap)
        if estimate is not None:
            return estimate
        return int(p.tree.query_ball_point(p.query, r=radii, return_length=True).sum()) * p.copies

    def within(self, r: float, valid: np.ndarray, radius: float) -> np.ndarray:
        """Every routing within ``radius`` of the target at ratio r.

        Parameters
        ----------
        r : float
            Shortening ratio 1 - pull/La.
        valid : numpy.ndarray of int, shape (H,)
            Indices of the allowed angles to use.
        radius : float
            Error radius, mm.

        Returns
        -------
        numpy.ndarray of int, shape (K, n)
            The routings, as indices into the allowed angles.
        """
        p = self._pass(r, valid)
        _, pairs = self.pairs_within(r, valid, p.radii(radius), cap=math.inf)
        assert pairs is not None
        return p.routings(*pairs)

    def digits(self, base: int, length: int) -> np.ndarray:
        """``digits`` of every half routing of ``length`` segments of ``base`` angles (kept).

        Parameters
        ----------
        base : int
            Number of angles.
        length : int
            Segments of the half.

        Returns
        -------
        numpy.ndarray of int, shape (base**length, length)
        """
        key = (base, length)
        if key not in self._digits:
            self._digits[key] = digits(np.arange(base**length), base, length)
        return self._digits[key]

    def spread(self, end: float, other: float, valid: np.ndarray) -> Spread:
        """How far the halves move on the half interval from ratio ``end`` to ``other`` (a tip target).

        Parameters
        ----------
        end : float
            The ratio of a meet-in-the-middle pass (an end of an interval).
        other : float
            The other end of the half interval (the interval's middle).
        valid : numpy.ndarray of int, shape (H,)
            Indices of the allowed angles to use.

        Returns
        -------
        Spread
        """
        return Spread(self, self._pass(end, valid), end, other)

    def pairs_within(self, r: float, valid: np.ndarray, radii: np.ndarray, cap: float):
        """Every (first half, second half) pair within its first half's radius at ratio r.

        Parameters
        ----------
        r : float
            Shortening ratio 1 - pull/La.
        valid : numpy.ndarray of int, shape (H,)
            Indices of the allowed angles to use.
        radii : numpy.ndarray, shape (A,)
            Per first half, the tree distance (for a tip target, mm of its error).
        cap : float
            Past this many pairs, None (the caller splits the interval instead).

        Returns
        -------
        count : int
            How many pairs.
        pairs : (numpy.ndarray, numpy.ndarray) or None
            First and second half indices (K,) each; None past ``cap``.
        """
        p = self._pass(r, valid)
        radii = np.maximum(radii, 0.0)
        estimate = _too_full(p, radii, cap)
        if estimate is not None:
            return estimate, None
        lists = p.tree.query_ball_point(p.query, r=radii)
        sizes = [len(x) for x in lists]
        count = sum(sizes) * p.copies
        if count > cap:
            return count, None
        if p.copies > 1:  # the one point stands for every second half
            lists = [list(range(p.copies)) if len(x) else [] for x in lists]
            sizes = [len(x) for x in lists]
        a_idx = np.repeat(np.arange(len(lists)), sizes)
        b_idx = np.concatenate([np.asarray(x, dtype=int) for x in lists]) if len(a_idx) else np.zeros(0, dtype=int)
        return count, (a_idx, b_idx)

    def routings(self, r: float, valid: np.ndarray, a_idx, b_idx) -> np.ndarray:
        """Routings as indices into the allowed angles, from first and second half indices.

        Parameters
        ----------
        r : float
            The ratio of the pass the indices come from.
        valid : numpy.ndarray of int, shape (H,)
            Indices of the allowed angles used.
        a_idx, b_idx : numpy.ndarray of int, shape (K,)
            First and second half indices.

        Returns
        -------
        numpy.ndarray of int, shape (K, n)
        """
        return self._pass(r, valid).routings(a_idx, b_idx)


def _too_full(p: _Pass, radii: np.ndarray, cap: float) -> int | None:
    """The pairs a ball would hold, estimated from every (len / _COUNT_SUBSET)-th first half,
    when that is more than 2 ``cap``; None otherwise (and without a query for an infinite cap)."""
    stride = len(p.query) // _COUNT_SUBSET
    if stride <= 1 or math.isinf(cap):
        return None
    part = p.tree.query_ball_point(p.query[::stride], r=radii[::stride], return_length=True)
    estimate = int(part.sum()) * p.copies * stride
    return estimate if estimate > 2 * cap else None


class Spread:
    """How far every routing of a tip target moves on a half interval, by its two halves.

    A routing's error at ratio r is |q_a(r) - y_b(r)|: q_a the target seen from the end of its
    first half a, y_b the tip features of its second half b in that frame. Over the half
    interval from ``end`` (a meet-in-the-middle pass) to ``other``, q_a moves by at most
    ``first[a]`` (taken at _SAMPLES ratios, each sample step's path at most twice its chord: the
    estimate of ``displacement_bound``) and every y_b by at most ``second`` (a telescoping sum
    over its segments with each segment's own chord and rotation change and its real lever,
    the distance from the segment's end to the tip plus how far that moves), so no routing with
    first half a does better there than its error at ``end`` less first[a] + second.
    """

    def __init__(self, halves: Halves, p: _Pass, end: float, other: float) -> None:
        robot, target = halves.robot, halves.target
        self.halves, self.p, self.end, self.other = halves, p, end, other
        self.ratios = np.linspace(end, other, _SAMPLES)
        valid = p.valid
        c, qq = halves.tables.chords_rotations(valid, self.ratios)
        rot, shift = _turned(halves, valid, c, qq)  # (H, P, 3, 3), (H, P, 3)
        self.rot, self.shift = rot, shift
        self.q = _first_queries(rot, shift, p.n1, target)  # (P, A, D)
        #: every second half's suffix (all but its first segment) features, made when first needed
        self.suffixes: np.ndarray | None = None
        self.first, self.first_steps = _spread(self.q)
        # per angle: the chord's and the rotation's change from ``end`` (as displacement_bound)
        move_c = robot.l0 * _spread(c.transpose(1, 0, 2))[0]  # (H,)
        dq = np.linalg.norm(qq - qq[:, :1], axis=(-2, -1)) / math.sqrt(2)
        step_q = np.linalg.norm(np.diff(qq, axis=1), axis=(-2, -1)) / math.sqrt(2)
        move_q = np.minimum((np.maximum(dq[:, :-1], dq[:, 1:]) + step_q).max(axis=1), 2.0)
        b_digits = halves.digits(p.n_h, p.n2)
        assert p.levers is not None  # a tip target's pass
        moved = np.zeros(len(b_digits))
        turned = np.zeros(len(b_digits))
        for j in range(p.n2 - 1, -1, -1):  # from the tip end: segment j moves its end and turns the rest
            h = b_digits[:, j]
            lever = p.levers[:, j] + moved if j < p.n2 - 1 else 0.0
            moved = moved + move_c[h] + move_q[h] * lever
            turned = turned + move_q[h]
        if target.normal is not None:
            moved = np.hypot(moved, target.weight_mm * turned)
        self.second = float(moved.max()) if len(moved) else 0.0

    def bound(self, nearest: np.ndarray) -> float:
        """No routing does better on the half interval than this.

        Parameters
        ----------
        nearest : numpy.ndarray, shape (A,)
            Each first half's best error at ``end`` (``Best.nearest``), mm.

        Returns
        -------
        float
            mm (may be below 0).
        """
        return float(np.min(nearest - self.first)) - self.second

    def radii(self, radius: float) -> np.ndarray:
        """Per first half, the error at ``end`` within which a routing could come within
        ``radius`` on the half interval.

        Parameters
        ----------
        radius : float
            mm.

        Returns
        -------
        numpy.ndarray, shape (A,)
            mm.
        """
        return radius + self.first + self.second

    def close(self, a_idx: np.ndarray, b_idx: np.ndarray, radius: float) -> np.ndarray:
        """Which pairs could come within ``radius`` on the half interval.

        Between samples i and i + 1 a pair's error is at least the mean of its errors there less
        the chords of q_a and y_b (their paths at most twice their chords, the estimate above).

        Parameters
        ----------
        a_idx, b_idx : numpy.ndarray of int, shape (K,)
            First and second half indices.
        radius : float
            mm.

        Returns
        -------
        numpy.ndarray of bool, shape (K,)
        """
        if len(a_idx) == 0:
            return np.zeros(0, dtype=bool)
        used, inverse = np.unique(b_idx, return_inverse=True)
        y = self._second_halves(used)
        steps_b = np.linalg.norm(np.diff(y, axis=0), axis=-1)  # (P - 1, U)
        err = np.linalg.norm(self.q[:, a_idx] - y[:, inverse], axis=-1)  # (P, K)
        lower = 0.5 * (err[:-1] + err[1:]) - self.first_steps[:, a_idx] - steps_b[:, inverse]
        return lower.min(axis=0) < radius

    def _second_halves(self, used: np.ndarray) -> np.ndarray:
        """Tip features (P, U, D) of second halves ``used`` (ascending): each one's first segment
        applied to its suffix's features, the suffixes' made once for all (the halves of one first
        segment are contiguous, so each block is one product)."""
        n_h, n2, target = self.p.n_h, self.p.n2, self.halves.target
        if n2 == 1:
            return _second_features(self.rot, self.shift, digits(used, n_h, 1), target)
        if self.suffixes is None:
            self.suffixes = _second_features(self.rot, self.shift, self.halves.digits(n_h, n2 - 1), target)
        first, rest = np.divmod(used, n_h ** (n2 - 1))
        out = np.empty((len(self.ratios), len(used), self.suffixes.shape[-1]))
        bounds = np.searchsorted(first, np.arange(n_h + 1))
        for h in range(n_h):
            block = slice(bounds[h], bounds[h + 1])
            if block.start == block.stop:
                continue
            turn = self.rot[h].transpose(0, 2, 1)  # (P, 3, 3), applied to row vectors
            part = self.suffixes[:, rest[block]]
            out[:, block, :3] = self.shift[h][:, None, :] + part[..., :3] @ turn
            if out.shape[-1] > 3:  # the weighted normal turns with the rest
                out[:, block, 3:] = part[..., 3:] @ turn
        return out


def _spread(f: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """How far features (P, K, D) at ascending samples move from the first (K,) at most, each
    sample step's path at most twice its chord, and the chords (P - 1, K)."""
    steps = np.linalg.norm(np.diff(f, axis=0), axis=-1)
    dist = np.linalg.norm(f - f[:1], axis=-1)
    return (np.maximum(dist[:-1], dist[1:]) + steps).max(axis=0), steps


def _first_queries(rot: np.ndarray, shift: np.ndarray, n1: int, target) -> np.ndarray:
    """The target's features seen from the end of every first half (P, A, D), at every sample
    of segment transforms (H, P, 3, 3), (H, P, 3); first halves in the order of ``_chains``."""
    n_p = rot.shape[1]
    r = [[rot[:, :, i, k].T for k in range(3)] for i in range(3)]  # (P, H)
    s = [shift[:, :, i].T for i in range(3)]
    frame = [[np.full((n_p, 1), float(i == k)) for k in range(3)] for i in range(3)]  # (P, C)
    point = [np.zeros((n_p, 1)) for _ in range(3)]
    for _ in range(n1):
        frame, point = _chain_step(frame, point, r, s)
    d = [target.tip_mm[i] - point[i] for i in range(3)]
    q = [frame[0][i] * d[0] + frame[1][i] * d[1] + frame[2][i] * d[2] for i in range(3)]  # frame transposed
    if target.normal is not None:
        n = target.normal
        q += [target.weight_mm * (frame[0][i] * n[0] + frame[1][i] * n[1] + frame[2][i] * n[2]) for i in range(3)]
    return np.stack(q, axis=-1)


def _second_features(rot: np.ndarray, shift: np.ndarray, picked: np.ndarray, target) -> np.ndarray:
    """Tip features (P, U, D) of second halves with segment angles ``picked`` (U, n2), in the
    first segment's base frame, at every sample of segment transforms (H, P, 3, 3), (H, P, 3)."""
    # component by component (P, U) arrays: numpy's products of many 3 x 3 matrices are slower
    r, s = rot.transpose(2, 3, 1, 0), shift.transpose(2, 1, 0)  # (3, 3, P, H), (3, P, H)
    h = picked[:, -1]
    y = [s[i][:, h] for i in range(3)]
    z = [r[i, 2][:, h] for i in range(3)]
    for j in range(picked.shape[1] - 2, -1, -1):
        h = picked[:, j]
        m = [[r[i, k][:, h] for k in range(3)] for i in range(3)]
        y = [s[i][:, h] + m[i][0] * y[0] + m[i][1] * y[1] + m[i][2] * y[2] for i in range(3)]
        z = [m[i][0] * z[0] + m[i][1] * z[1] + m[i][2] * z[2] for i in range(3)]
    if target.normal is not None:
        y = y + [target.weight_mm * v for v in z]
    return np.stack(y, axis=-1)


class Best:
    """A pass's best error, mm, its kept (error, routing) pairs, best first, and each first half's
    best error (A,), mm (``Spread.bound``)."""

    def __init__(self, error: float, pairs: list, nearest: np.ndarray | None = None) -> None:
        self.error, self.pairs, self.nearest = error, pairs, nearest


def samples(lo: float, hi: float) -> np.ndarray:
    """The ratios of [lo, hi] at which ``displacement_bound`` looks at the segments.

    Parameters
    ----------
    lo, hi : float
        The interval of shortening ratios.

    Returns
    -------
    numpy.ndarray, shape (_SAMPLES,)
    """
    return np.linspace(lo, hi, _SAMPLES)


def displacement_bound(halves: Halves, lo: float, hi: float, valid: np.ndarray) -> tuple[float, float]:
    """How far any routing of ``valid`` angles can move on [lo, hi] from its shape at lo and at hi.

    Changing one segment's transform at a time (a telescoping sum), segment j moves the point
    after it by l0 |c(r) - c(end)| and turns the rest of the chain, at most (n - 1 - j) l0 long,
    by |Q(r) - Q(end)| (operator norm, 2 sin of half the angle). These are taken at
    _SAMPLES ratios of the interval, plus the largest change between neighbouring samples (the
    estimate: within a sample step a segment's path is at most twice as long as its chord).

    Parameters
    ----------
    halves : Halves
        The search (robot, allowed angles, target).
    lo, hi : float
        The interval of shortening ratios.
    valid : numpy.ndarray of int, shape (H,)
        Indices of the allowed angles to use.

    Returns
    -------
    from_lo, from_hi : float
        The bounds, mm of the target's error.
    """
    c, q = halves.tables.chords_rotations(valid, samples(lo, hi))  # (H, S, 3), (H, S, 3, 3)
    return sampled_displacement(halves.robot, halves.target, c, q)


def sampled_displacement(robot: Robot, target, c: np.ndarray, q: np.ndarray) -> tuple[float, float]:
    """``displacement_bound`` from the segments' chords and rotations at the samples of an interval.

    Parameters
    ----------
    robot : Robot
    target : reach.Target
    c : numpy.ndarray, shape (H, S, 3)
        Chords of the allowed angles at S >= 2 ascending ratios, the interval's ends first and last.
    q : numpy.ndarray, shape (H, S, 3, 3)
        Their rotations.

    Returns
    -------
    from_lo, from_hi : float
        How far any routing can move on the interval from its shape at either end, mm of the
        target's error (the estimate of ``displacement_bound``).
    """
    step_c = np.linalg.norm(np.diff(c, axis=1), axis=-1).max(axis=1)
    step_q = np.linalg.norm(np.diff(q, axis=1), axis=(-2, -1)).max(axis=1) / math.sqrt(2)
    out = []
    n, l0 = robot.n, robot.l0
    for e in (0, c.shape[1] - 1):
        dc = np.linalg.norm(c - c[:, e : e + 1], axis=-1).max(axis=1) + step_c  # (H,)
        dq = np.linalg.norm(q - q[:, e : e + 1], axis=(-2, -1)).max(axis=1) / math.sqrt(2) + step_q
        dq = np.minimum(dq, 2.0)
        if target.profile_mm is not None:
            # point k moves by at most sum_{j<k} max_h (l0 dc + (k - 1 - j) l0 dq)
            moves = [sum(float(np.max(l0 * dc + (k - 1 - j) * l0 * dq)) for j in range(k)) for k in range(n + 1)]
            out.append(math.sqrt(sum(m * m for m in moves) / (n + 1)))
            continue
        tip = sum(float(np.max(l0 * dc + (n - 1 - j) * l0 * dq)) for j in range(n))
        if target.normal is not None:
            tip = math.hypot(tip, target.weight_mm * n * float(dq.max()))
        out.append(tip)
    return out[0], out[1]


#: Angle bins of the second halves' reach by direction (``family_bound``), over [0, pi].
_BINS = 90


def reach_radius_bound(robot: Robot, target) -> float:
    """A lower bound on any routing's error at any pull from the length of the chain alone.

    Every backbone chord is l0 long (docs/model.md), so the tip is within n l0 of the base and
    disk k within k l0: proved, with no estimate.

    Parameters
    ----------
    robot : Robot
    target : reach.Target

    Returns
    -------
    float
        mm (0 when the target is within reach).
    """
    if target.profile_mm is not None:
        reach = robot.l0 * np.arange(robot.n + 1)
        short = np.maximum(np.linalg.norm(target.profile_mm, axis=1) - reach, 0.0)
        return float(math.sqrt(np.sum(short**2) / (robot.n + 1)))
    return max(0.0, float(np.linalg.norm(target.tip_mm)) - robot.n * robot.l0)


def _transforms(halves: Halves, valid: np.ndarray, ratios) -> tuple[np.ndarray, np.ndarray]:
    """Segment rotations (V, P, 3, 3) and shifts (V, P, 3) of angles ``valid`` at ``ratios`` (P,)."""
    return _turned(halves, valid, *halves.tables.chords_rotations(valid, ratios))


def _turned(halves: Halves, valid: np.ndarray, c: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``_transforms`` from the chords (V, P, 3) and rotations (V, P, 3, 3) in a segment's own frame."""
    turn = rz(np.radians(halves.phis_deg[valid]))[:, None]
    return turn @ q, halves.robot.l0 * np.einsum("hpij,hpj->hpi", turn, c)


def family_bound(
    halves: Halves, lo: float, hi: float, valid: np.ndarray, needed: float | None = None, from_end: bool = False
) -> float:
    """A lower bound on the tip error of every routing of ``valid`` angles on [lo, hi] at once.

    Each routing is a first half of n1 = floor(n/2) segments and a second half; the second half's
    tip y lies, in the first half's end frame, within the second halves' reach by direction:
    rho(bin) = the largest |y| of a second half whose direction makes an angle in that bin with
    the frame's axis, over the ``samples`` of the interval. From the target seen in a first
    half's end frame (q, at angle psi from the axis) no such y is nearer than the law of cosines
    at the smallest angle between psi and the bin, so the smallest over bins and first halves
    (at every sample) bounds every routing at the samples. Between samples the shape moves by at
    most the displacement bound of one sample step (the same estimate as
    ``displacement_bound``), which is subtracted. The bound rests on that estimate; the rest is
    proved. A tip and normal target's error is at least its tip error, so this bounds it too;
    a profile target gets ``reach_radius_bound`` alone.

    Parameters
    ----------
    halves : Halves
        The search (robot, allowed angles, target).
    lo, hi : float
        The interval of shortening ratios.
    valid : numpy.ndarray of int, shape (H,)
        Indices of the allowed angles to use.
    needed : float, optional
        The bound a caller needs: as soon as one sample (the middle one first) shows the bound
        stays below it (the bound is never above a sample's value less the step),
        ``reach_radius_bound`` is returned, without the other samples' work.
    from_end : bool, optional
        Whether lo is the end of a branch of one of the angles: there a segment moves like the
        square root of the distance to the end, so more samples are taken towards lo, each step
        half the last (the step subtracted is the largest between neighbouring samples).

    Returns
    -------
    float
        mm of the target's error (>= 0).
    """
    robot, target = halves.robot, halves.target
    floor = reach_radius_bound(robot, target)
    if target.profile_mm is not None:
        return floor
    n, l0 = robot.n, robot.l0
    ratios = samples(lo, hi)
    if from_end:
        ratios = np.unique(np.concatenate([ratios, lo + (hi - lo) * 2.0 ** -np.arange(4.0, 11.0)]))
    c, q = halves.tables.chords_rotations(valid, ratios)
    step_c = np.linalg.norm(np.diff(c, axis=1), axis=-1).max(axis=1)
    step_q = np.minimum(np.linalg.norm(np.diff(q, axis=1), axis=(-2, -1)).max(axis=1) / math.sqrt(2), 2.0)
    step = sum(float(np.max(l0 * step_c + (n - 1 - j) * l0 * step_q)) for j in range(n))
    if needed is not None:  # the middle sample first, then the rest, each until one falls short
        order = [len(ratios) // 2] + [i for i in range(len(ratios)) if i != len(ratios) // 2]
        for i in order:
            if halves.family_value(float(ratios[i]), valid) - step < needed:
                return floor
    return max(floor, min(halves.family_value(float(r), valid) for r in ratios) - step, 0.0)


def _family_value(halves: Halves, valid: np.ndarray, r: float) -> float:
    """``Halves.family_value``, computed. The prefix is the longer half (n - n1 segments, its end
    point and frame exact at r) and the reach by direction is the shorter half's: the reach
    relaxes the shorter part of the chain."""
    n = halves.robot.n
    m = n // 2  # the reach's half
    rot, shift = _transforms(halves, valid, [r])
    r_s, t_s = rot[:, 0], shift[:, 0]
    rho = np.full(_BINS, -np.inf)  # the second halves' reach by direction
    near = np.full(4 * _BINS, np.inf)  # the nearest target seen from a first half, by direction
    edges, fine = np.linspace(0.0, math.pi, _BINS + 1), np.linspace(0.0, math.pi, 4 * _BINS + 1)
    y = t_s
    for _ in range(m - 1):  # second halves' tips, built from the tip end
        y = (t_s[:, None, :] + np.matmul(y[None], r_s.transpose(0, 2, 1))).reshape(-1, 3)
    size, angle = _polar(y)
    np.maximum.at(rho, np.minimum((angle * (_BINS / math.pi)).astype(int), _BINS - 1), size)
    frame, point = np.eye(3)[None], np.zeros((1, 3))
    for _ in range(n - m):
        point = (point[:, None, :] + np.matmul(frame, t_s.T).transpose(0, 2, 1)).reshape(-1, 3)
        frame = (frame[:, None] @ r_s[None]).reshape(-1, 3, 3)
    size, angle = _polar(np.matmul(frame.transpose(0, 2, 1), (halves.target.tip_mm - point)[..., None])[..., 0])
    np.minimum.at(near, np.minimum((angle * (4 * _BINS / math.pi)).astype(int), 4 * _BINS - 1), size)
    # the error grows with the target's distance and with the angle between the directions, so
    # each cell of directions counts at its nearest target and its smallest angle to each bin
    seen, used = np.flatnonzero(np.isfinite(near)), np.flatnonzero(np.isfinite(rho))
    sq = near[seen, None]
    below, above = edges[None, used] - fine[seen + 1, None], fine[seen, None] - edges[None, used + 1]
    cos = np.cos(np.maximum(0.0, np.maximum(below, above)))
    y = np.clip(sq * cos, 0.0, rho[None, used])
    return float(np.sqrt(np.maximum(sq * sq + y * y - 2.0 * sq * y * cos, 0.0)).min())


def _polar(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lengths (K,) and angles from the z axis (K,), rad, of vectors (K, 3)."""
    size = np.linalg.norm(v, axis=1)
    return size, np.arccos(np.clip(v[:, 2] / np.maximum(size, 1e-300), -1.0, 1.0))
