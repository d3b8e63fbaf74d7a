"""design: the routing and pull whose shape best matches a target, searched over every routing.

The search uses the model's structure (docs/model.md): a segment's shape depends only on its phi and
the shortening ratio r = 1 - pull/La, so at one ratio there are H distinct segment transforms
(H allowed angles), and the best of all H^n routings at that ratio is found exactly by
meet-in-the-middle (cablebot/halves.py): the first halves of the chain are enumerated, the
second halves put in a k-d tree, and each first half asks for its nearest second half.

Between ratios, branch and bound over r: on a ratio interval [r1, r0] no routing's shape moves
further from its shape at an end than a displacement bound A (from the segments' own motion,
sampled; see halves.displacement_bound), so no routing can do better on the interval than
best(end) - A at either end. Intervals that could still beat the best design found are either
split, or, when few routings could beat it (a ball query of radius best + A at an end), those
routings are searched one by one over the interval with the certified one-dimensional search
of cablebot/certify.py. The search is certified (``Design.certified``) when every interval is
settled: then no routing and pull beats the first design by more than ``tol`` (given the
estimates these bounds rest on, which cablebot/certify.py and halves.py state). When the work
budget runs out first, ``Design.gap_mm`` says by how much the first design could be beaten.
A target met to within tol is certified at once: no error is below zero.

Whole families are bounded at once too (halves.family_bound, halves.reach_radius_bound): an
interval whose best at both ends is above the list's threshold may be settled by the reach of
the chain's shorter half, without splitting; and when the budget runs out, the lowest intervals
left are given those bounds, so that the lower bound reported says what they show.

The K best (``top``): the bound prunes against the K-th best distinct routing found so far, not
the best, so an interval is settled only when no routing on it could enter the list; each
candidate then says whether its rank is certified and by how much a routing left out could beat
it (``Candidate.gap_mm``).
"""

from __future__ import annotations

import bisect
import heapq
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import InputError
from ..kinematic.forward import Profile, largest_physical_pull
from ..parallel import split
from ..robot.model import Robot, Routing, check_uniform
from .certify import minimise
from .fit import profile_seeds
from .halves import (
    Best,
    Halves,
    allowed_angles,
    check_size,
    digits,
    displacement_bound,
    family_bound,
    reach_radius_bound,
    sampled_displacement,
    samples,
)
from .reach import Reach, RoutingCurves, Target, reach

__all__ = ["Candidate", "Design", "allowed_angles", "design", "grid_chunk"]


@dataclass(frozen=True)
class Candidate:
    """A routing with its best pull (the ordinary solver there), and the target's errors, mm."""

    routing: Routing
    pull_mm: float
    error_mm: float
    tip_error_mm: float
    profile_rms_mm: float | None
    profile: Profile
    reach: Reach
    #: whether no routing left out of the list beats this one by more than tol (given the bounds)
    certified: bool = False
    #: by how much a routing left out could beat this one at most, mm (0 when certified)
    gap_mm: float = float("inf")


@dataclass(frozen=True)
class Design:
    """The result of a design search.

    candidates: the best distinct routings, best first; routings_searched: H^n; ratios: ratios
    searched exactly by meet-in-the-middle; survivors: routings searched one by one on an
    interval; lower_bound_mm: no routing and pull has an error below it; gap_mm: how much the
    first design could be beaten by at most (its ``Candidate.gap_mm``: its error less the
    smallest error a routing left out of the list could have; 0 when certified);
    certified: gap within tol; tol_mm; phis_deg: the allowed angles; certified_ranks: how
    many of the first candidates are certified as the best ones, in order (each candidate says
    its own).
    """

    candidates: list[Candidate]
    routings_searched: int
    ratios: int
    survivors: int
    lower_bound_mm: float
    gap_mm: float
    certified: bool
    tol_mm: float
    phis_deg: tuple[float, ...] = field(default=())
    certified_ranks: int = 0
    #: what ended the search before every interval was settled: None (nothing), "work" (the
    #: chain budget, the same on any machine), "seconds" (the wall-clock cap: machine-dependent)
    #: or "resolution" (a routing's pulls next to a point where its shape moves without bound,
    #: such as its largest pull, could not be settled at the finest step; more work does not help)
    stopped_by: str | None = None
    #: units of work used (``max_passes``): meet-in-the-middle passes, family bounds, ball queries
    #: (with ``physical``, the sum over its searches, each within the budget)
    work: int = 0


@dataclass(order=True)
class _Interval:
    lower: float
    lo: float
    hi: float
    valid: tuple = field(compare=False)
    #: whether halves.family_bound was tried on it
    family: bool = field(default=False, compare=False)
    #: routings the ball query of ``_survivors`` is expected to hold: its count on the parent
    #: interval, over _BALL_SHRINK (a ball much too full is not counted again)
    full: float = field(default=0.0, compare=False)
    #: whether a family value at its parent's middle sample was under half what the bound needed
    #: (a target inside the families' reach): its parts try no family bound
    hopeless: bool = field(default=False, compare=False)


#: Work budget of one search, in half-routing chains enumerated (about 10 s on the paper's robot).
CHAIN_BUDGET = 30 * (11**4 + 11**5)
#: Meet-in-the-middle passes of the first grid per chunk of parallel work (a constant of the work,
#: never of the worker count, so the chunks and their results are the same for any --workers).
GRID_CHUNK = 8
#: Robots with at most this many routings search them all on an interval where too many could win.
_ALL_ROUTINGS = 20_000
#: Routings a ball query may give an interval for ``prune`` (past it, the interval is split).
_BALL_CAP = 40_000
#: How much fewer routings a ball query is expected to hold on half an interval (its radius grows
#: with the displacement bound, about linear in the width, and the count like a volume): it only
#: chooses when to count again, never what is settled.
_BALL_SHRINK = 8.0
#: Pairs a tip target's ball may hold on half an interval (``_point_survivors``: each costs a few
#: feature differences at the Spread's samples); past it, the interval is split.
_POINT_BALL_CAP = 400_000
#: Pairs filtered at once between the Spread's samples (memory: about 500 bytes each).
_CLOSE_BLOCK = 100_000
#: Times ``prune`` halves an interval's cells (2^levels + 1 shared sample ratios).
_PRUNE_LEVELS = 6
#: Pairs kept from every meet-in-the-middle pass, from each first half's nearest second halves.
_KEEP, _NEIGHBOURS = 400, 2
#: Routings of the first grid's best that are searched over their whole pull range.
_POLISH = 64
#: Memory for the polyline estimate of the pooled routings at once, bytes.
_POLYLINE_BYTES = 2e8
#: A profile target's features have 3 (n+1) dimensions, where a k-d tree is no faster than a
#: scan (one pass took 24 s on the paper's robot): beyond this many routings, a profile is
#: searched by fit.profile_seeds alone (not certified unless the target is met).
PROFILE_EXACT_ROUTINGS = 10**7
#: Unsettled intervals (the lowest bounds first) given a family bound when the budget has run out,
#: so that the lower bound reported says what the families do.
_FINAL_FAMILIES = 96


def design(
    robot: Robot,
    tip=None,
    *,
    target: Target | None = None,
    target_profile=None,
    top: int = 5,
    phis_deg=None,
    max_phi_deg: float | None = None,
    tol: float = 1e-6,
    ratios: int | None = None,
    max_passes: int | None = None,
    survivor_cap: int = 2000,
    survivor_budget: int = 40_000,
    physical: bool = False,
    progress=None,
    workers: int = 1,
    scheduler: str | None = None,
    budget_s: float | None = None,
    on_gap=None,
) -> Design:
    """Search every routing the robot allows, with the pull, for the best match (module doc).

    Parameters
    ----------
    robot : Robot
        The robot (its n, holes and sizes).
    tip : array_like, shape (3,), optional
        Target tip point, mm.
    target : reach.Target, optional
        Or a target (tip, tip pose or profile).
    target_profile : array_like, shape (n+1, 3), optional
        Or target backbone points, mm.
    top : int, optional
        How many distinct routings to return, best first: the ``top`` best of all (each
        candidate says whether its rank is certified).
    phis_deg : iterable of float, optional
        The allowed angles, degrees (default every hole with |phi| < 180).
    max_phi_deg : float, optional
        And only |phi| <= it, degrees.
    tol : float, optional
        mm; the first design is certified when, given the estimated bounds, nothing beats it by more than tol.
    ratios : int, optional
        Size of the first grid of shortening ratios (default from CHAIN_BUDGET).
    max_passes : int, optional
        The work budget: meet-in-the-middle passes (one ratio each), family bounds and ball
        queries, one unit each (default from CHAIN_BUDGET; the first grid's size does not grow
        with it, so more work goes to the branch and bound). The same on any machine.
    survivor_cap, survivor_budget : int, optional
        Routings searched one by one per interval, and in all.
    physical : bool, optional
        Keep only shapes that pass cablebot/physical.py's checks (each design's pull is searched
        up to its routing's largest physical pull): the routings are tried in the order of their
        error without the checks (the search's list of the 3 ``top`` best, made twice as long
        while it runs out, each search within the work budget) until no routing left could
        beat the list, or until a search's budget or its bound on the routings outside its list
        ends it (each design then says its gap); ``lower_bound_mm`` stays that of the search
        without the checks, and ``work`` is the sum over the searches.
    progress : callable, optional
        ``progress(done, total)``, called as the work advances.
    workers : int, optional
        Local processes for the first grid's passes (cablebot/parallel); the result is the same
        for any number.
    scheduler : str, optional
        Or a Dask scheduler's address to run them on.
    budget_s : float, optional
        Wall-clock cap, s, on the branch and bound. When it stops the search before the chain
        budget does, the result depends on the machine's speed (``Design.stopped_by``).
    on_gap : callable, optional
        ``on_gap(gap_mm)`` as the branch and bound advances: by how much the best design found
        so far could still be beaten (a progress bar shows it closing); last with the result's gap.

    Returns
    -------
    Design
        The candidates, whether the first is certified, the lower bound and the gap (mm).

    Raises
    ------
    InputError
        No target or more than one, a target that does not fit the robot, bad angles, or a
        search too big for memory.
    """
    check_uniform(robot, "design")
    target = _target(tip, target, target_profile)
    target.check(robot)
    phis = allowed_angles(robot, max_phi_deg, phis_deg)
    # a list as long as every routing: with more ranks than routings the K-th best never exists,
    # so nothing could be pruned and every interval would be searched one by one
    top = min(top, len(phis) ** robot.n)
    fit_only = target.profile_mm is not None and len(phis) ** robot.n > PROFILE_EXACT_ROUTINGS
    check_size(robot, len(phis), target, halves=not fit_only)  # a fit alone builds no halves
    n1 = robot.n // 2
    chains = len(phis) ** n1 + len(phis) ** (robot.n - n1)
    default_passes = int(min(max(CHAIN_BUDGET // chains, 30), 400))
    if max_passes is None:
        max_passes = default_passes
    if ratios is None:  # from the robot's size, not the budget: more work goes to the branch and bound
        ratios = max(min(int(0.8 * default_passes), 96), 8)
    check_size(robot, len(phis), target, ratios, halves=not fit_only)  # the segment tables too
    if physical and not fit_only:
        deadline = None if budget_s is None else time.monotonic() + budget_s

        def search(m: int) -> Design:  # the m best without the checks, in the time left
            left = None if deadline is None else max(deadline - time.monotonic(), 1e-3)
            return design(
                robot,
                target=target,
                top=m,
                phis_deg=phis,
                tol=tol,
                ratios=ratios,
                max_passes=max_passes,
                survivor_cap=survivor_cap,
                survivor_budget=survivor_budget,
                progress=progress,
                workers=workers,
                scheduler=scheduler,
                budget_s=left,
                on_gap=on_gap,
            )

        return _physical_design(search, robot, target, top, tol, len(phis) ** robot.n)
    half_tol = tol / 2  # the search and the final re-solve each take half
    curves_all = RoutingCurves(robot, phis, np.zeros((1, robot.n), dtype=int))
    ends = curves_all.ends
    r_min = max(float(ends.min()), 1e-9)
    grid = np.unique(np.concatenate([np.linspace(r_min, 1.0, ratios), ends[ends >= r_min]]))
    halves = Halves(robot, phis, target)
    seeds = np.zeros((0, robot.n), dtype=int)
    if target.profile_mm is not None:
        seeds = profile_seeds(robot, halves, ends, target.profile_mm)
        if fit_only:
            return seeded_design(robot, phis, seeds, target, top, tol, physical, progress)
    began = time.monotonic()
    tracker = _Progress(progress, len(grid) + 1, max_passes)
    passes = {}

    def best_at(r, valid):
        key = (float(r), valid)
        if key not in passes:
            passes[key] = halves.best(float(r), np.array(valid), keep=_KEEP, neighbours=_NEIGHBOURS)
            tracker.step()
        return passes[key]

    intervals: list[_Interval] = []
    pool: dict[tuple, float] = {}
    for lo, hi in zip(grid[:-1], grid[1:], strict=True):
        valid = tuple(np.flatnonzero(ends <= lo + 1e-15).tolist())
        if valid:
            intervals.append(_Interval(0.0, float(lo), float(hi), valid))
    halves.tables.prefetch([(h, float(r)) for item in intervals for h in item.valid for r in samples(item.lo, item.hi)])
    # the first grid's passes, in fixed chunks (here or on workers): the same bytes for any count
    keys = list(dict.fromkeys((float(r), item.valid) for item in intervals for r in (item.lo, item.hi)))
    tasks = [(robot, phis, target, keys[c.start : c.stop]) for c in split(len(keys), GRID_CHUNK)]
    if tasks:
        from ..parallel import run_chunks

        for chunk in run_chunks(
            grid_chunk, tasks, workers, scheduler, lambda done, total: tracker.step_to(done, total, len(keys))
        ):
            for key, (error, pairs, nearest) in chunk:
                passes[key] = Best(error, pairs, nearest)
    for item in intervals:
        for r in (item.lo, item.hi):
            _pool(pool, best_at(r, item.valid))
    # the incumbent: the grid's best routings, each searched over its whole pull range
    pooled = np.array(list(pool))
    estimate = _polyline(robot, halves, pooled, grid, ends, target)
    ranked = pooled[np.argsort(estimate)[: max(_POLISH, 2 * top)]]
    if len(seeds):  # a profile's fitted routings too
        ranked = np.unique(np.concatenate([seeds[: _POLISH // 2], ranked]), axis=0)
    polished = _search(robot, phis, ranked, target, half_tol)
    tracker.step()
    scores = dict(zip(map(tuple, ranked.tolist()), polished.errors.tolist(), strict=True))
    best_err = polished.error
    best_routing = tuple(ranked[int(np.argmin(polished.errors))].tolist())
    heap = [_Interval(_lower(halves, best_at, it), it.lo, it.hi, it.valid) for it in intervals]
    threshold = _kth_best(scores, top)  # a routing must beat it to enter the list
    # the branch and bound, in rounds of independent chunks (here or on workers): each open
    # interval of the first grid is a chunk, searched with the scores known at the round's start
    # and an equal share of the work left; a chunk the share stops goes on in the next round
    chunks = [[item] for item in sorted(heap) if item.lower < threshold - half_tol]
    survivors, floor = 0, np.inf  # floor: the lowest bound of intervals left unsettled
    made, used = 0, 0  # passes the chunks made, and their work (passes, family bounds, ball queries)
    stopped_by, unresolved = None, False  # unresolved: a 1-D search left a piece at its finest step
    deadline = None if budget_s is None else time.time() + budget_s - (time.monotonic() - began)
    grid_passes = len(passes)
    while chunks:
        work = max_passes - grid_passes - used
        if work <= 0 or survivors >= survivor_budget or (deadline is not None and time.time() > deadline):
            stopped_by = stopped_by or ("seconds" if deadline is not None and time.time() > deadline else "work")
            break
        # an equal share of the work left each (a chunk that needs less gives the rest back to the
        # next round), and the routings to search one by one left (rarely the limit)
        share, survivor_share = max(1, work // len(chunks)), survivor_budget - survivors
        # with less work left than chunks, a share of one unit each would spend a unit per chunk
        # whatever the budget: the first ``work`` chunks run, the others wait for work left over
        waiting, chunks = chunks[work:], chunks[:work]
        chunk_tasks = [
            _ChunkTask(
                robot,
                phis,
                target,
                ends,
                items,
                {k: passes[k] for k in {(float(r), it.valid) for it in items for r in (it.lo, it.hi)}},
                dict(scores),
                top,
                half_tol,
                share,
                survivor_share,
                survivor_cap,
                deadline,
            )
            for items in chunks
        ]
        if on_gap is not None:  # the lowest bound still open
            on_gap(max(0.0, best_err - min(floor, min(it.lower for items in chunks for it in items))))
        chunks = waiting
        for index, outcome in enumerate(_settled(chunk_tasks, workers, scheduler)):
            for row, e in outcome.scores.items():
                scores[row] = min(scores.get(row, np.inf), e)
            for row, e in outcome.pool.items():
                pool[row] = min(pool.get(row, np.inf), e)
            if outcome.best_error < best_err:
                best_err, best_routing = outcome.best_error, outcome.best_routing
            floor = min(floor, outcome.floor)
            survivors += outcome.survivors
            made += outcome.passes
            used += outcome.work
            passes.update(outcome.bests)
            if outcome.stopped_by == "resolution":
                unresolved = True
            else:
                stopped_by = stopped_by or outcome.stopped_by
            if outcome.left:
                chunks.append(outcome.left)
            for _ in range(outcome.passes):
                tracker.step()
            if on_gap is not None:
                pending = [task.items for task in chunk_tasks[index + 1 :]] + chunks
                open_lower = min((it.lower for items in pending for it in items), default=np.inf)
                on_gap(max(0.0, best_err - min(floor, open_lower)))
        threshold = _kth_best(scores, top)
        chunks = [[it for it in items if it.lower < threshold - half_tol] for items in chunks]
        chunks = [items for items in chunks if items]
    left = [it for items in chunks for it in items]  # intervals the budget left unsettled
    floor = min(floor, _final_floor(halves, best_at, left, target, ends))
    tracker.finish()
    # a physical search came here only as _physical_design's search without the checks
    candidates = _candidates(robot, phis, scores, pool, target, top, half_tol, False, best_routing)
    lower = max(0.0, min(best_err - half_tol, floor))
    # a routing left out of the list is unsettled (error >= floor) or was settled against the
    # list's last score (it could not beat it, or it was scored and ranked below the list)
    candidates = _ranked(candidates, max(0.0, min(floor, _kth_best(scores, top) - half_tol)), tol)
    gap = candidates[0].gap_mm if candidates else np.inf
    if on_gap is not None:
        on_gap(gap)
    return Design(
        candidates=candidates,
        routings_searched=len(phis) ** robot.n,
        ratios=grid_passes + made,
        survivors=survivors,
        lower_bound_mm=lower,
        gap_mm=gap,
        certified=gap <= tol,
        tol_mm=tol,
        phis_deg=tuple(phis.tolist()),
        certified_ranks=_leading_certified(candidates),
        stopped_by=None if gap <= tol else stopped_by or ("resolution" if unresolved else "work"),
        work=grid_passes + used,
    )


def _settled(tasks, workers, scheduler):
    """The chunks' outcomes in order: one by one here (so that the gap is told as each ends), or
    from run_chunks on workers."""
    from ..parallel import run_chunks

    if workers <= 1 and scheduler is None:
        for task in tasks:
            yield settle_chunk(task)
    else:
        yield from run_chunks(settle_chunk, tasks, workers, scheduler)


@dataclass(frozen=True)
class _ChunkTask:
    """A chunk of the branch and bound: its intervals, the passes at their ends, the scores known
    (the list's threshold), and its shares of the work and of the routings searched one by one."""

    robot: Robot
    phis: np.ndarray
    target: Target
    ends: np.ndarray
    items: list
    bests: dict
    scores: dict
    top: int
    half_tol: float
    work: int
    survivor_work: int
    survivor_cap: int
    deadline: float | None


@dataclass
class _ChunkOutcome:
    """What a chunk found: scores and pooled routings, its best, the lowest bound of what it could
    not settle, the intervals its share left (with the passes at their ends), and its counts."""

    scores: dict
    pool: dict
    best_error: float
    best_routing: tuple | None
    floor: float
    left: list
    bests: dict
    survivors: int
    passes: int
    work: int
    stopped_by: str | None


def settle_chunk(task: _ChunkTask) -> _ChunkOutcome:
    """Branch and bound on a chunk's intervals, best bound first, with its own segment tables.

    Module-level and pure (cablebot/parallel sends it to other processes): its result depends on
    its task alone. Each popped interval that could still beat the K-th best is settled by a
    family bound, or its routings that could win are searched one by one (``_survivors``), or it
    is split at a new meet-in-the-middle pass; family bounds and ball queries cost one unit of
    work each, as a pass does.

    Parameters
    ----------
    task : _ChunkTask

    Returns
    -------
    _ChunkOutcome
    """
    robot, phis, target, top, half_tol = task.robot, task.phis, task.target, task.top, task.half_tol
    halves = Halves(robot, phis, target)
    known = dict(task.bests)
    made = [0]

    def best_at(r, valid):
        key = (float(r), valid)
        if key not in known:
            known[key] = halves.best(float(r), np.array(valid), keep=_KEEP, neighbours=_NEIGHBOURS)
            made[0] += 1
        return known[key]

    scores, pool = dict(task.scores), dict[tuple, float]()
    heap = list(task.items)
    heapq.heapify(heap)
    best_err, best_routing = np.inf, None
    survivors, floor, counted = 0, np.inf, 0
    left: list[_Interval] = []
    threshold = _kth_best(scores, top)
    stopped_by = None
    settle, ball_cap = (_survivors, _BALL_CAP) if target.profile_mm is not None else (_point_survivors, _POINT_BALL_CAP)
    while heap:
        item = heapq.heappop(heap)
        if item.lower >= threshold - half_tol:
            break
        if task.deadline is not None and time.time() > task.deadline:
            heapq.heappush(heap, item)
            left += [it for it in heap if it.lower < threshold - half_tol]
            stopped_by = "seconds"
            break
        if _family_pays(item, target, best_at, threshold - half_tol) and made[0] + counted < task.work:
            item.family = True
            valid = np.array(item.valid)
            bound = family_bound(halves, item.lo, item.hi, valid, threshold - half_tol, _at_end(task.ends, item))
            counted += 1
            if bound >= threshold - half_tol:  # the whole interval at once
                continue
            ratios = samples(item.lo, item.hi)
            middle = ratios[len(ratios) // 2]
            item.hopeless = halves.family_value(float(middle), valid) < 0.5 * (threshold - half_tol)
        found = None
        if survivors < task.survivor_work and made[0] + counted < task.work and item.full <= ball_cap:
            found = settle(
                robot,
                phis,
                halves,
                best_at,
                item,
                threshold - half_tol,
                task.survivor_cap,
                target,
                half_tol,
                threshold,
                top,
            )
            counted += 1
        if found is not None:
            routings, result = found
            survivors += len(routings)
            if result is not None:
                for row, e in zip(routings.tolist(), result.errors.tolist(), strict=True):
                    scores[tuple(row)] = min(scores.get(tuple(row), np.inf), e)
                threshold = _kth_best(scores, top)
                if result.error < best_err:
                    best_err, best_routing = result.error, tuple(routings[int(np.argmin(result.errors))].tolist())
                if not result.certified:
                    floor = min(floor, result.lower_bound)
                    stopped_by = stopped_by or "resolution"
            continue
        if made[0] + counted >= task.work or survivors >= task.survivor_work or item.hi - item.lo < 1e-12:
            left.append(item)
            stopped_by = stopped_by or ("resolution" if item.hi - item.lo < 1e-12 else None)
            continue
        mid = 0.5 * (item.lo + item.hi)
        _pool(pool, best_at(mid, item.valid))
        for lo, hi in ((item.lo, mid), (mid, item.hi)):
            part = _Interval(0.0, lo, hi, item.valid, full=item.full / _BALL_SHRINK, hopeless=item.hopeless)
            part.lower = _lower(halves, best_at, part)
            heapq.heappush(heap, part)
    ends = {(float(r), it.valid) for it in left for r in (it.lo, it.hi)}
    return _ChunkOutcome(
        scores={k: v for k, v in scores.items() if task.scores.get(k) != v},
        pool=pool,
        best_error=best_err,
        best_routing=best_routing,
        floor=floor,
        left=left,
        bests={k: known[k] for k in ends},
        survivors=survivors,
        passes=made[0],
        work=made[0] + counted,
        stopped_by=stopped_by,
    )


def grid_chunk(task) -> list:
    """One chunk of the first grid's meet-in-the-middle passes, with its own segment tables.

    Module-level and pure (cablebot/parallel sends it to other processes): its result depends on
    its task alone, so a chunk gives the same numbers in any worker.

    Parameters
    ----------
    task : tuple
        ``(robot, phis, target, keys)``: the robot, the allowed angles (degrees), the target and
        the passes as ``(ratio, valid angle indices)`` pairs.

    Returns
    -------
    list of ((float, tuple), (float, list, numpy.ndarray))
        Each pass's key with its best error, kept (error, routing) pairs and each first half's
        best error.
    """
    robot, phis, target, keys = task
    halves = Halves(robot, phis, target)
    halves.tables.prefetch([(h, r) for r, valid in keys for h in valid])
    out = []
    for r, valid in keys:
        best = halves.best(r, np.array(valid), keep=_KEEP, neighbours=_NEIGHBOURS)
        out.append(((r, valid), (best.error, best.pairs, best.nearest)))
    return out


def _kth_best(scores: dict, k: int) -> float:
    """The k-th smallest score (inf with fewer): the error a routing must beat to enter the list."""
    if len(scores) < k:
        return np.inf
    return float(heapq.nsmallest(k, scores.values())[-1])


def _ranked(candidates: list[Candidate], outside: float, tol: float) -> list[Candidate]:
    """The candidates, each with its gap: no routing left out of the list has an error below
    ``outside``, so one could beat a candidate by at most its error - outside."""
    out = []
    for c in candidates:
        gap = max(0.0, c.error_mm - outside)
        out.append(replace(c, gap_mm=gap, certified=gap <= tol))
    return out


def _leading_certified(candidates: list[Candidate]) -> int:
    """How many of the first candidates are certified, counting from the first."""
    count = 0
    for c in candidates:
        if not c.certified:
            break
        count += 1
    return count


def seeded_design(robot, phis, seeds, target, top, tol, physical, progress):
    """A profile target on a robot too big for the exact search (PROFILE_EXACT_ROUTINGS):
    the fitted routings only, each searched over its whole pull range (_search).

    The lower bound is 0 (nothing is bounded), so the result is certified only when it meets
    the target to within tol; ``ratios`` is 0 (no meet-in-the-middle pass) and ``survivors``
    the routings searched.

    Parameters
    ----------
    robot : Robot
    phis : numpy.ndarray, shape (H,)
        The allowed angles, degrees.
    seeds : numpy.ndarray of int, shape (K, n)
        Routings from ``fit.profile_seeds``.
    target : Target
    top : int
        Designs to return.
    tol : float
        mm.
    physical : bool
        Only physically possible shapes (see ``design``).
    progress : callable or None
        ``progress(done, total)``.

    Returns
    -------
    Design
    """
    polished = _search(robot, phis, seeds[:_POLISH], target, tol / 2)
    scores = dict(zip(map(tuple, seeds[:_POLISH].tolist()), polished.errors.tolist(), strict=True))
    best = min(scores, key=scores.get)
    candidates = _ranked(_candidates(robot, phis, scores, {}, target, top, tol / 2, physical, best), 0.0, tol)
    if progress is not None:
        progress(1, 1)
    first = candidates[0].error_mm if candidates else np.inf
    return Design(
        candidates=candidates,
        routings_searched=len(phis) ** robot.n,
        ratios=0,
        survivors=len(scores),
        lower_bound_mm=0.0,
        gap_mm=first,
        certified=first <= tol,
        tol_mm=tol,
        phis_deg=tuple(phis.tolist()),
        certified_ranks=_leading_certified(candidates),
    )


def _polyline(robot, halves, routings, grid, ends, target) -> np.ndarray:
    """A cheap estimate of every pooled routing's best error (K,): the distance from the target to
    its features at the grid ratios joined by straight lines (an estimate only: it ranks the
    routings that the certified search then takes)."""
    from ..kinematic.forward import rz

    n_k, n_m = len(routings), len(grid)
    all_h = np.arange(len(halves.phis_deg))
    valid = ends[:, None] <= grid[None, :] + 1e-15  # (H, M)
    halves.tables.prefetch([(int(h), float(r)) for h in all_h for j, r in enumerate(grid) if valid[h, j]])
    c = np.full((len(all_h), n_m, 3), np.nan)
    q = np.full((len(all_h), n_m, 3, 3), np.nan)
    for h in all_h:
        ok = np.flatnonzero(valid[h])
        c[h, ok], q[h, ok] = (v[0] for v in halves.tables.chords_rotations(np.array([h]), grid[ok]))
    turn = rz(np.radians(halves.phis_deg))[:, None]
    rot = turn @ q
    shift = robot.l0 * np.einsum("hmij,hmj->hmi", turn, c)
    # in blocks of routings: every disk's point and frame at every ratio, about 300 bytes a disk
    # and ratio, held for a block at a time (all at once took GBs with tens of thousands pooled)
    block = max(1, int(_POLYLINE_BYTES // (300 * n_m * (robot.n + 1))))
    if n_k > block:
        return np.concatenate(
            [_polyline(robot, halves, routings[i : i + block], grid, ends, target) for i in range(0, n_k, block)]
        )
    frame = np.broadcast_to(np.eye(3), (n_k, n_m, 3, 3)).copy()
    point = np.zeros((n_k, n_m, 3))
    points, frames = [point], [frame]
    for k in range(robot.n):
        h = routings[:, k]
        point = point + np.einsum("kmij,kmj->kmi", frame, shift[h])
        frame = frame @ rot[h]
        points.append(point)
        frames.append(frame)
    feat = target.features(np.stack(points, axis=2), np.stack(frames, axis=2)) - target.vector  # (K, M, D)
    a, d = feat[:, :-1], np.diff(feat, axis=1)
    t = np.clip(-np.einsum("kmi,kmi->km", a, d) / np.maximum(np.einsum("kmi,kmi->km", d, d), 1e-300), 0, 1)
    dist = np.linalg.norm(a + t[..., None] * d, axis=-1)
    return np.nanmin(np.where(np.isnan(dist), np.inf, dist), axis=1)


def _pool(pool: dict, best) -> None:
    for err, routing in best.pairs:
        pool[routing] = min(pool.get(routing, np.inf), err)


def _target(tip, target, target_profile) -> Target:
    given = sum(v is not None for v in (tip, target, target_profile))
    if given != 1:
        raise InputError("give a target tip point or a target profile, not both", field="target")
    if target is not None:
        return target
    if tip is not None:
        return Target(tip_mm=tip)
    return Target(profile_mm=target_profile)


def _lower(halves, best_at, item) -> float:
    """No routing does better on the interval than its best at an end less the displacement bound,
    nor than the chain's length allows (halves.reach_radius_bound)."""
    reach_lo, reach_hi = displacement_bound(halves, item.lo, item.hi, np.array(item.valid))
    return max(
        reach_radius_bound(halves.robot, halves.target),
        best_at(item.lo, item.valid).error - reach_lo,
        best_at(item.hi, item.valid).error - reach_hi,
    )


def _family_pays(item, target, best_at, needed) -> bool:
    """Whether to try halves.family_bound on an interval: a tip target, not tried on it yet, and
    the best at both ends above what it must show (the family bound is never above the best at a
    sample of the interval)."""
    if item.family or item.hopeless or target.profile_mm is not None:
        return False
    return min(best_at(item.lo, item.valid).error, best_at(item.hi, item.valid).error) > needed


def _at_end(ends, item) -> bool:
    """Whether the interval starts at the end of one of its angles' branches."""
    return bool(np.any(np.abs(ends[list(item.valid)] - item.lo) <= 1e-12))


def _final_floor(halves, best_at, left, target, ends) -> float:
    """The lowest bound of the intervals left unsettled, raised where family bounds can: the
    lowest interval is given its family bound, or, when it has one, split in two (each half
    given its own; no meet-in-the-middle pass), until the lowest cannot be raised (its samples'
    family values, which no finer family bound exceeds, are not above what it has) or
    _FINAL_FAMILIES bounds are spent. The lower bound the search reports."""
    if not left:
        return np.inf
    heap = [replace(item, family=False) for item in left]  # a try inside the loop may have stopped early
    heapq.heapify(heap)
    spent = 0
    while spent < _FINAL_FAMILIES and target.profile_mm is None:
        item = heapq.heappop(heap)
        mid = 0.5 * (item.lo + item.hi)
        parts = [replace(item, hi=mid), replace(item, lo=mid)] if item.family else [item]
        values = []
        for part in parts:
            part.family = True
            valid = np.array(part.valid)
            part.lower = max(item.lower, family_bound(halves, part.lo, part.hi, valid, from_end=_at_end(ends, part)))
            values.append(min(halves.family_value(float(r), valid) for r in samples(part.lo, part.hi)))
            spent += 1
        for part in parts:
            heapq.heappush(heap, part)
        if max(values) <= item.lower or item.hi - item.lo < 1e-9:  # refining cannot raise it
            break
    return float(heap[0].lower)


def _survivors(robot, phis, halves, best_at, item, radius, cap, target, tol, incumbent, top):
    """The routings that could beat ``radius + tol`` on the interval, searched one by one (each
    that could be among the ``top`` best to its own best), after ``prune``; None when the ball
    holds more than _BALL_CAP or more than ``cap`` are left after pruning (the interval is split
    instead; a robot with at most _ALL_ROUTINGS routings searches all that are left)."""
    if radius < 0:
        return np.zeros((0, robot.n), dtype=int), None
    valid = np.array(item.valid)
    reach_lo, reach_hi = displacement_bound(halves, item.lo, item.hi, valid)
    ends = [(item.lo, radius + reach_lo), (item.hi, radius + reach_hi)]
    # the end whose ball is likelier to be small first (the nearer best); the other only if needed
    order = sorted((0, 1), key=lambda e: ends[e][1] - best_at(ends[e][0], item.valid).error)
    k, count = order[0], halves.count(ends[order[0]][0], valid, ends[order[0]][1], _BALL_CAP)
    if count > _BALL_CAP:
        k, count = order[1], halves.count(ends[order[1]][0], valid, ends[order[1]][1], _BALL_CAP)
    item.full = count
    everything = False
    if count <= _BALL_CAP:
        routings = halves.within(ends[k][0], valid, ends[k][1])
    elif len(valid) ** robot.n <= _ALL_ROUTINGS:  # few routings in all: search every one
        routings = valid[digits(np.arange(len(valid) ** robot.n), len(valid), robot.n)]
        everything = True
    else:
        return None
    if target.profile_mm is None:
        routings = prune(halves, routings, item.lo, item.hi, radius)
    else:
        curves = RoutingCurves(robot, phis, routings)
        other_r, other_rad = ends[1 - k]
        points, frames, _, _ = curves.shapes(np.arange(len(routings)), np.full(len(routings), other_r))
        routings = routings[target.error(points, frames) <= other_rad]
    if len(routings) > cap and not everything:  # too many to search one by one: split instead
        return None
    grids = [np.linspace(item.lo, item.hi, 3)] * len(routings)
    return _one_by_one(robot, phis, routings, grids, target, tol, incumbent, top)


def _point_survivors(robot, phis, halves, best_at, item, radius, cap, target, tol, incumbent, top):
    """``_survivors`` for a tip target, by halves of the interval: on the half next to each end,
    the routings that could beat ``radius + tol`` are found from that end's pass (halves.Spread:
    each first half's own motion, the second halves' at most), filtered between the Spread's
    samples and by ``prune``, and searched one by one. None when a ball holds more than
    _POINT_BALL_CAP pairs or more than ``cap`` routings are left (the interval is split
    instead; ``item.full`` then says how many the ball held)."""
    if radius < 0:
        return np.zeros((0, robot.n), dtype=int), None
    valid = np.array(item.valid)
    mid = 0.5 * (item.lo + item.hi)
    rows, grids = [], []
    for end in (item.lo, item.hi):
        spread = halves.spread(end, mid, valid)
        if spread.bound(best_at(end, item.valid).nearest) >= radius:  # the half at once
            continue
        count, pairs = halves.pairs_within(end, valid, spread.radii(radius), _POINT_BALL_CAP)
        if pairs is None:
            item.full = count
            return None
        a_idx, b_idx = pairs
        blocks = range(0, len(a_idx), _CLOSE_BLOCK)
        keep = np.zeros(len(a_idx), dtype=bool)
        for i in blocks:
            keep[i : i + _CLOSE_BLOCK] = spread.close(a_idx[i : i + _CLOSE_BLOCK], b_idx[i : i + _CLOSE_BLOCK], radius)
        lo, hi = min(end, mid), max(end, mid)
        routings = prune(halves, halves.routings(end, valid, a_idx[keep], b_idx[keep]), lo, hi, radius)
        rows.append(routings)
        grids += [np.linspace(lo, hi, 3)] * len(routings)
    routings = np.concatenate(rows) if rows else np.zeros((0, robot.n), dtype=int)
    if len(routings) > cap:
        return None
    return _one_by_one(robot, phis, routings, grids, target, tol, incumbent, top)


def _one_by_one(robot, phis, routings, grids, target, tol, incumbent, top):
    """Each routing searched over its ratio grid (each that could be among the ``top`` best to
    its own best): the routings and ``minimise``'s result (None when there are none)."""
    if len(routings) == 0:
        return routings, None
    curves = RoutingCurves(robot, phis, routings)
    result = minimise(
        curves.evaluator(target), np.arange(len(routings)), grids, target.vector, tol=tol, incumbent=incumbent, keep=top
    )
    return routings, result


def prune(halves: Halves, routings: np.ndarray, lo: float, hi: float, radius: float) -> np.ndarray:
    """The routings that could come within ``radius`` of a tip target somewhere on [lo, hi].

    Every routing's error is taken at shared sample ratios (one table of segment transforms for
    all of them), and each cell between samples gets the displacement bound of its own samples
    and of the angles the routings use (``halves.sampled_displacement``: the estimate of
    ``displacement_bound``, on a finer cell); the interval's cells are halved level by level and
    a routing is kept while one of its cells' bounds is below ``radius``. It costs a few chain
    products per routing where a one-by-one search costs dozens of segment solutions.

    Parameters
    ----------
    halves : Halves
        The search (robot, allowed angles, tip target).
    routings : numpy.ndarray of int, shape (K, n)
        Rows of indices into the allowed angles.
    lo, hi : float
        The interval of shortening ratios (every routing's angles valid on it).
    radius : float
        The error a routing must beat, mm.

    Returns
    -------
    numpy.ndarray of int, shape (K', n)
        The routings kept, in their order.
    """
    from ..kinematic.forward import rz

    robot, target = halves.robot, halves.target
    if len(routings) == 0:
        return routings
    levels = _PRUNE_LEVELS
    ratios = np.linspace(lo, hi, 2**levels + 1)
    used = np.unique(routings)
    pos = np.searchsorted(used, routings)
    c, q = halves.tables.chords_rotations(used, ratios)  # (U, S, 3), (U, S, 3, 3)
    turn = rz(np.radians(halves.phis_deg[used]))[:, None]
    rot, shift = turn @ q, robot.l0 * np.einsum("hsij,hsj->hsi", turn, c)
    moves = []  # per level, each cell's bounds from its low and its high end
    for level in range(levels + 1):
        w = 2 ** (levels - level)
        moves.append(
            np.array(
                [
                    sampled_displacement(robot, target, c[:, a : a + w + 1], q[:, a : a + w + 1])
                    for a in range(0, 2**levels, w)
                ]
            )
        )
    err = np.full((len(routings), len(ratios)), np.nan)

    def fill(kk, ss):
        missing = np.isnan(err[kk, ss])
        kk, ss = kk[missing], ss[missing]
        frame, point = np.broadcast_to(np.eye(3), (len(kk), 3, 3)), np.zeros((len(kk), 3))
        for j in range(robot.n):
            h = pos[kk, j]
            point = point + np.einsum("kij,kj->ki", frame, shift[h, ss])
            frame = frame @ rot[h, ss]
        err[kk, ss] = target.error(point[:, None], frame[:, None])

    kk, cell = np.arange(len(routings)), np.zeros(len(routings), dtype=int)
    for level in range(levels + 1):
        w = 2 ** (levels - level)
        a, b = cell * w, cell * w + w
        fill(kk, a)
        fill(kk, b)
        bound = np.maximum(err[kk, a] - moves[level][cell, 0], err[kk, b] - moves[level][cell, 1])
        kk, cell = kk[bound < radius], cell[bound < radius]
        if level < levels:
            kk, cell = np.repeat(kk, 2), np.stack([2 * cell, 2 * cell + 1], axis=1).ravel()
    return routings[np.unique(kk)]


def _search(robot, phis, routings, target, tol):
    """The best of a few routings over their whole pull ranges (certify.minimise on them together)."""
    from .certify import first_grid

    curves = RoutingCurves(robot, phis, routings)
    return minimise(
        curves.evaluator(target),
        np.arange(len(routings)),
        [first_grid(lo, 1.0) for lo in curves.lo],
        target.vector,
        tol=tol,
        per_curve=True,
    )


def _candidates(robot, phis, scores, pool, target, top, tol, physical, best_routing) -> list[Candidate]:
    """The best ``top`` distinct routings, each with its own global best pull: those searched
    continuously first (by their best error), then the grid's. With ``physical``, each pull
    only up to the routing's largest physical pull, and the best ones found that way."""
    order = [best_routing] + sorted(scores, key=scores.get) + sorted(pool, key=pool.get)
    out, seen = [], set()
    for routing_idx in order:
        if routing_idx in seen:
            continue
        seen.add(routing_idx)
        routing = robot.routing([float(phis[i]) for i in routing_idx])
        out.append(_candidate(robot, routing, target, tol, physical))
        if len(out) >= (3 * top if physical else top):
            break
    out.sort(key=lambda c: c.error_mm)
    return out[:top]


def _candidate(robot, routing, target, tol, physical) -> Candidate:
    """A routing with its global best pull (``reach``); with ``physical``, pulls only up to the
    routing's largest physical pull."""
    limit = largest_physical_pull(robot, routing) if physical else None
    found = reach(robot, routing, target=target, tol=tol, max_pull_mm=limit)
    rms = float(found.error_mm) if target.profile_mm is not None else None
    return Candidate(
        routing=routing,
        pull_mm=found.pull_mm,
        error_mm=found.error_mm,
        tip_error_mm=found.tip_error_mm,
        profile_rms_mm=rms,
        profile=found.profile,
        reach=found,
    )


def _physical_design(search, robot, target, top, tol, count) -> Design:
    """The ``top`` best physical shapes: the routings in the order of their best error without
    the checks (``search(m)``, the m best, each listed with its gap), each searched with them,
    until the top-th found is no worse than every routing not tried (a routing's error with the
    checks is at least its error without); the list is made twice as long each time it runs out,
    unless the budget ended its search or it already went past the top-th found (then the bound
    on the routings outside it is what falls short). A rank is certified when no routing left
    untried could beat it by more than tol."""
    tried: dict[tuple, Candidate] = {}
    errors: list[float] = []  # the tried ones' errors, ascending
    m, work = min(3 * top, count), 0
    while True:
        free = search(m)
        work += free.work
        listed = free.candidates
        # no routing outside the list has an error below this, with the checks or without
        untried = listed[-1].error_mm - listed[-1].gap_mm if len(listed) < count else np.inf
        past = False  # whether the list reached routings no better than the top-th found
        for c in listed:
            if len(errors) >= top and errors[top - 1] <= c.error_mm:
                untried, past = min(untried, c.error_mm), True  # the rest of the list is no better
                break
            if c.routing.phi_deg not in tried:
                tried[c.routing.phi_deg] = _candidate(robot, c.routing, target, tol / 2, True)
                bisect.insort(errors, tried[c.routing.phi_deg].error_mm)
        candidates = _ranked(sorted(tried.values(), key=lambda c: c.error_mm)[:top], max(0.0, untried), tol)
        done = _leading_certified(candidates) == len(candidates)
        # a longer list only costs more when the budget ended the search, or when the list went
        # past the top-th and the bound of the routings outside it is what falls short
        if done or m >= count or past or free.stopped_by in ("work", "seconds"):
            break
        # twice as long: a longer jump lists routings that would never be tried, and a list of
        # about a thousand costs more work than the default budget (n = 4, 8 holes)
        m = min(2 * m, count)
    gap = candidates[0].gap_mm if candidates else np.inf
    return replace(
        free,
        candidates=candidates,
        gap_mm=gap,
        certified=gap <= tol,
        certified_ranks=_leading_certified(candidates),
        stopped_by=None if gap <= tol else free.stopped_by or "work",
        work=work,
    )


class _Progress:
    """Progress in meet-in-the-middle passes (each a similar amount of work): the first grid's,
    then the branch and bound's, whose number is not known in advance (at most max_passes)."""

    def __init__(self, callback, first: int, most: int) -> None:
        self.callback, self.done, self.total = callback, 0, max(first, 1)
        self.most = max(most, first)

    def step(self) -> None:
        self.done += 1
        if self.done >= self.total:  # beyond the first grid: aim at the budget
            self.total = min(self.done + max(1, (self.most - self.done) // 2), self.most + 1)
        self._tell()

    def step_to(self, chunks: int, total: int, passes: int) -> None:
        """The first grid's chunks done so far: ``chunks`` of ``total`` (``passes`` in all)."""
        done = passes * chunks // max(total, 1)
        while self.done < done:
            self.step()

    def finish(self) -> None:
        self.done = self.total
        self._tell()

    def _tell(self) -> None:
        if self.callback is not None:
            self.callback(self.done, self.total)
