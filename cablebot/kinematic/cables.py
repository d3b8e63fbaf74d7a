"""Several cables, each with its own routing (the model of docs/model.md, extended; see the README).

- The disk frames and the objective follow the first cable listed: for one cable this is
  exactly docs/model.md.
- Every pulled cable j adds, in every segment, |h^j_{k+1} - h^j_k| = la^j_k (1 - delta_j / La^j).
- A cable not pulled is free: it adds no constraint, and its slack is reported. A cable given a
  pull, even 0, is held to it (like a motor holding its cable).
- The shape at a set of pulls is the one reached continuously from zero pull along the ray
  t (delta_1, ..., delta_m), t from 0 to 1: the natural branch, as for one cable.

Cables themselves (what a cable is, its holes, the checks) are in cablebot/cabling.py; this
module is the solver.
"""

from __future__ import annotations

__all__ = [
    "MAX_PULLED",
    "Cable",
    "CablesProfile",
    "ConflictingPullsError",
    "check_cables",
    "hole_angles",
    "shared_hole",
    "solve_cables",
    "solve_cables_many",
    "sweep_cable",
]

from dataclasses import dataclass

import numpy as np

from ..errors import CablebotError, InputError
from ..robot.cabling import Cable, check_cables, hole_angles, shared_hole
from ..robot.model import Robot, cable_segment_lengths
from .continuation import trace
from .forward import DEFAULT_OPTIONS, Shape, check_pulls, place_disks, rz
from .segment import Cables, SolverOptions, chord_and_rotation, newton_cables

#: A disk has three degrees of freedom: more pulled cables leave no freedom at all.
MAX_PULLED = 3


class ConflictingPullsError(CablebotError):
    """No shape satisfies the pulls together (opposite cables, or too many pulled cables)."""

    exit_code = 3


@dataclass(frozen=True)
class CablesProfile(Shape):
    """The robot's shape with several cables at one set of pulls.

    points: (n+1, 3) backbone points, mm; frames: (n+1, 3, 3) disk frames [u v w] (u towards the
    first cable's hole); holes: {name: (n+1, 3)} every cable's hole in every disk, mm;
    residuals: {name: (n,)} length minus target per segment for the pulled (held) cables, mm;
    slack_mm: {name: La - path length} for the free cables (negative: it would have to stretch);
    objective, iterations: (n,) per segment.
    """

    robot: Robot
    cables: tuple[Cable, ...]
    pulls_mm: dict
    points: np.ndarray
    frames: np.ndarray
    holes: dict
    residuals: dict
    slack_mm: dict
    objective: np.ndarray
    iterations: np.ndarray

    @property
    def max_residual_mm(self) -> float:
        """Largest cable-length residual over the pulled cables and segments, mm."""
        return max((float(np.abs(r).max()) for r in self.residuals.values()), default=0.0)


def _check_names(cables, pulls_mm: dict) -> dict:
    if not isinstance(pulls_mm, dict):
        raise InputError(f"expected {{cable name: pull in mm}}, got {type(pulls_mm).__name__}", field="pull")
    names = [c.name for c in cables]
    for name in pulls_mm:
        if name not in names:
            raise InputError(f"no cable named {name!r} (cables: {', '.join(names)})", field="pull")
    return {name: float(check_pulls([value])[0]) for name, value in pulls_mm.items()}


def solve_cables(
    robot: Robot, cables: tuple[Cable, ...], pulls_mm: dict, options: SolverOptions = DEFAULT_OPTIONS
) -> CablesProfile:
    """The shape of a robot with several cables, the ones given pulled and the others free.

    Parameters
    ----------
    robot : Robot
        The robot (lengths in mm).
    cables : tuple of Cable
        The cables; the disk frames follow the first one's hole.
    pulls_mm : dict of str to float
        ``{name: pull in mm}`` for every pulled cable (held at that pull, even 0); a cable not
        named is free and its slack is reported.
    options : SolverOptions, optional
        Solver settings.

    Returns
    -------
    CablesProfile
        ``points`` (n+1, 3) mm, ``frames`` (n+1, 3, 3), ``holes`` {name: (n+1, 3) mm},
        ``slack_mm`` {free cable: mm}.

    Raises
    ------
    InputError
        An unknown cable name, or a negative pull.
    ConflictingPullsError
        No shape satisfies the pulls (the message names the cables).
    """
    return solve_cables_many(robot, cables, [pulls_mm], options)[0]


def solve_cables_many(
    robot: Robot,
    cables: tuple[Cable, ...],
    pulls: list[dict],
    options: SolverOptions = DEFAULT_OPTIONS,
    explain: bool = True,
) -> list[CablesProfile]:
    """Shapes at several sets of pulls, all segments of all sets traced together.

    Parameters
    ----------
    robot : Robot
        The robot (lengths in mm).
    cables : tuple of Cable
        The cables.
    pulls : list of dict of str to float, length P
        One ``{name: mm}`` per shape; every set names the same cables (a sweep).
    options : SolverOptions, optional
        Solver settings.
    explain : bool, optional
        On a conflict, find which cables conflict (slower).

    Returns
    -------
    list of CablesProfile, length P
        One shape per set, as ``solve_cables``.

    Raises
    ------
    InputError
        The sets name different cables, an unknown cable, or a negative pull.
    ConflictingPullsError
        No shape satisfies a set.
    """
    check_cables(robot, cables)
    pulls = [_check_names(cables, p) for p in pulls]
    pulled = [j for j, c in enumerate(cables) if c.name in pulls[0]]
    if any(set(p) != set(pulls[0]) for p in pulls):
        raise InputError("every set of pulls must name the same cables", field="pull")
    if len(pulled) > MAX_PULLED:
        names = ", ".join(cables[j].name for j in pulled)
        raise ConflictingPullsError(
            f"{len(pulled)} cables pulled ({names}): a disk has three degrees of freedom, "
            f"so at most {MAX_PULLED} cables can be pulled together"
        )
    n, n_s = robot.n, len(pulls)
    alpha = np.array([hole_angles(robot, c) for c in cables])  # (C, n+1)
    ends = [c.last_disk(robot) for c in cables]
    # each cable's length in every segment, zero past its end disk (it does not run there)
    la = np.array(
        [cable_segment_lengths(robot, c.routing) * (np.arange(n) < e) for c, e in zip(cables, ends, strict=True)]
    )
    x = np.zeros((n_s, n, 3))  # a segment that no pulled cable passes stays straight
    objective = np.zeros((n_s, n))
    iterations = np.zeros((n_s, n), dtype=int)
    # a segment's problem holds the pulled cables that pass through it; segments with the
    # same cables are solved together
    # same cables are solved together (and, with per-disk geometry, the same l0_k and a_{k+1})
    passing = [tuple(j for j in pulled if k < ends[j]) for k in range(n)]
    shared = [(0.0, 0.0)] * n
    if not robot.uniform:
        lengths, radii = robot.segment_lengths_mm.tolist(), robot.hole_radii_mm.tolist()
        shared = [(lengths[k], radii[k + 1]) for k in range(n)]
    keys = [(p, shared[k]) for k, p in enumerate(passing) if p]
    for key in sorted(set(keys)):
        segs = np.array([k for k in range(n) if passing[k] and (passing[k], shared[k]) == key])
        group = list(key[0])
        x_g, obj_g, it_g = _solve_group(robot, cables, pulls, group, segs, alpha, la, options, explain)
        x[:, segs], objective[:, segs], iterations[:, segs] = x_g, obj_g, it_g
    return [_compose(robot, cables, pulls[s], x[s], objective[s], iterations[s], alpha, la, pulled) for s in range(n_s)]


def _first_turns(robot, cables, alpha) -> np.ndarray:
    """The first cable's turn in every segment (the frame F of docs/model.md): its phi_k, plus the
    change of the disks' hole offsets with per-disk geometry."""
    if isinstance(robot.hole_offset_deg, float):
        return cables[0].routing.phi_rad
    return np.diff(alpha[0])


def _solve_group(robot, cables, pulls, group, segs, alpha, la, options, explain):
    """The segments ``segs`` (G,) that the pulled cables ``group`` (indices, m) pass, at every set
    of pulls: traced together along the ray from zero pull. Returns x (S, G, 3), objective and
    iterations (S, G); raises ConflictingPullsError where a trace cannot reach the full pulls.
    With per-disk geometry the segments share l0_k and a_{k+1}; disk k's holes, at a_k, are the
    points rho_k a_{k+1} (cos eta, sin eta, 0), rho_k = a_k / a_{k+1} (see Cables.single)."""
    n_s, n_g = len(pulls), len(segs)
    beta = alpha - alpha[0]  # hole angles in the disk frames (from u, the first cable's hole)
    phi1 = _first_turns(robot, cables, alpha)[segs]
    eta = beta[group][:, segs].T - phi1[:, None]  # (G, m): hole in disk k, frame F
    gamma = beta[group][:, segs + 1].T  # (G, m): hole on disk k+1
    share = np.array([[p[cables[j].name] / la[j].sum() for j in group] for p in pulls])  # (S, m)
    # problem index i = s * G + g
    cos_eta, sin_eta = np.tile(np.cos(eta), (n_s, 1)), np.tile(np.sin(eta), (n_s, 1))
    if robot.uniform:
        l0, a = robot.l0, robot.a
    else:
        radii = robot.hole_radii_mm
        l0, a = float(robot.segment_lengths_mm[segs[0]]), float(radii[segs[0] + 1])
        rho = np.tile(radii[segs] / a, n_s)[:, None]
        cos_eta, sin_eta = rho * cos_eta, rho * sin_eta
    big_gamma, big_la = np.tile(gamma, (n_s, 1)), np.tile(la[group][:, segs].T, (n_s, 1))
    big_share = np.repeat(share, n_g, axis=0)

    def problems(idx, r):  # r runs from 1 (no pull) to 0 (the full pulls)
        t = (1.0 - r)[:, None]
        return Cables(cos_eta[idx], sin_eta[idx], big_gamma[idx], big_la[idx] * (1.0 - t * big_share[idx]))

    m = len(group)
    # steps in units of the part of the ray over which a shape changes (a cable shortens a
    # segment by at most about 2 a), as for one cable (branch._step_scale)
    reach = (big_share * big_la).max(axis=1)
    scale = np.minimum(1.0, 4.0 * a / np.maximum(reach, 1e-300))
    rs, xs, lams = trace(problems, n_s * n_g, m, l0, a, options, zero_length_end=False, scale=scale)
    stuck = [i for i, r in enumerate(rs) if r[-1] > 0.0]
    if stuck:
        if not explain:
            raise ConflictingPullsError("no shape satisfies these pulls together")
        pulled = [j for j, c in enumerate(cables) if c.name in pulls[0]]
        raise _conflict(robot, cables, pulls[stuck[0] // n_g], pulled, options)
    x = np.array([xi[-1] for xi in xs])
    final = newton_cables(
        problems(np.arange(n_s * n_g), np.zeros(n_s * n_g)),
        l0,
        a,
        x,
        np.array([lam[-1] for lam in lams]),
        options,
    )
    return (x.reshape(n_s, n_g, 3), final.objective.reshape(n_s, n_g), final.iterations.reshape(n_s, n_g))


def sweep_cable(
    robot: Robot, cables: tuple[Cable, ...], cable: str, held: dict, pulls, options: SolverOptions = DEFAULT_OPTIONS
) -> tuple[list[CablesProfile], ConflictingPullsError | None]:
    """Shapes with ``cable`` at each ascending pull and the ``held`` cables at theirs.

    Parameters
    ----------
    robot : Robot
    cables : tuple of Cable
    cable : str
        Name of the swept cable.
    held : dict of str to float
        Pulls of the other pulled cables, mm.
    pulls : sequence of float
        The swept cable's pulls, mm, ascending.
    options : SolverOptions, optional

    Returns
    -------
    profiles : list of CablesProfile
        One per pull, or past the first pull no shape satisfies, the longest solvable start.
    stopped : ConflictingPullsError or None
        What stopped the sweep short.

    Raises
    ------
    ConflictingPullsError
        Not even the first pull can be solved.
    """

    def run(count):
        return solve_cables_many(robot, cables, [held | {cable: float(p)} for p in pulls[:count]], options)

    try:
        return run(len(pulls)), None
    except ConflictingPullsError as e:
        good, bad = 0, len(pulls)
        while bad - good > 1:
            mid = (good + bad) // 2
            try:
                run(mid)
                good = mid
            except ConflictingPullsError:
                bad = mid
        if good == 0:
            raise
        return run(good), ConflictingPullsError(f"stopped at {cable} = {pulls[good - 1]:g} mm: {e}")


def _conflict(robot, cables, pulls, pulled, options) -> ConflictingPullsError:
    """Name the cables whose pulls no shape satisfies together: a single cable pulled beyond its
    own reach, else the first pair that fails together, else all of them."""
    names = [cables[j].name for j in pulled]
    for j in pulled:
        alone = {cables[j].name: pulls[cables[j].name]}
        try:
            solve_cables_many(robot, cables, [alone], options, explain=False)
        except ConflictingPullsError:
            return ConflictingPullsError(
                f"cable {cables[j].name!r} cannot be pulled {pulls[cables[j].name]:g} mm "
                "even alone (beyond its largest reachable pull)"
            )
    for a_i, j in enumerate(pulled):
        for k in pulled[a_i + 1 :]:
            pair = {cables[j].name: pulls[cables[j].name], cables[k].name: pulls[cables[k].name]}
            try:
                solve_cables_many(robot, cables, [pair], options, explain=False)
            except ConflictingPullsError:
                return ConflictingPullsError(
                    f"cables {cables[j].name!r} and {cables[k].name!r} conflict: no shape pulls them "
                    f"{pulls[cables[j].name]:g} and {pulls[cables[k].name]:g} mm together"
                )
    return ConflictingPullsError(f"no shape satisfies the pulls of {', '.join(names)} together")


def _compose(robot, cables, pulls, x, objective, iterations, alpha, la, pulled) -> CablesProfile:
    n = robot.n
    beta = alpha - alpha[0]
    chords, q = chord_and_rotation(x)  # (n, 3), (n, 3, 3)
    # u of disk 0 points towards the first cable's hole
    lengths = robot.l0 if robot.spacing_mm is None else robot.segment_lengths_mm
    frames, points = place_disks(lengths, _first_turns(robot, cables, alpha), chords, q, rz(alpha[0, :1])[0])
    radii = robot.a if isinstance(robot.a, float) else robot.hole_radii_mm[:, None]
    holes, residuals, slack = {}, {}, {}
    for j, cable in enumerate(cables):
        local = np.stack([np.cos(beta[j]), np.sin(beta[j]), np.zeros(n + 1)], axis=1)
        holes[cable.name] = points + radii * np.einsum("kij,kj->ki", frames, local)
        end = cable.last_disk(robot)  # residuals and slack over the segments it passes
        lengths = np.linalg.norm(np.diff(holes[cable.name][: end + 1], axis=0), axis=1)
        if j in pulled:
            residuals[cable.name] = lengths - la[j, :end] * (1.0 - pulls[cable.name] / la[j].sum())
        else:
            slack[cable.name] = float(la[j].sum() - lengths.sum())
    return CablesProfile(
        robot=robot,
        cables=cables,
        pulls_mm=pulls,
        points=points,
        frames=frames,
        holes=holes,
        residuals=residuals,
        slack_mm=slack,
        objective=objective,
        iterations=iterations,
    )
