"""reach: the pull whose shape comes closest to a target, found globally with a bound.

A target (``Target``) is a tip point, a tip point with a tip normal and a weight, or a whole
backbone profile; its error is a Euclidean distance in mm (see ``Target``). For one cable the
error is a function of the shortening ratio alone, and cablebot/certify.py finds its global
minimum over every pull from 0 to the largest reachable one, with the derivative of the shape
from the KKT system (cablebot/sensitivity.py). Numpy only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kinematic.branch import natural_branches
from ..kinematic.forward import DEFAULT_OPTIONS, Profile, max_pull, solve
from ..kinematic.segment import undeformed_length
from ..robot.model import Robot, Routing, cable_segment_lengths, check_uniform
from .certify import Minimum, first_grid, minimise
from .sensitivity import branch_sensitivity, compose, segment_transforms


def _finite_vector(value, size: int, field: str) -> np.ndarray:
    v = np.asarray(value, dtype=float)
    if v.shape != (size,):
        raise InputError(f"expected {size} numbers, got shape {v.shape}", field=field)
    if not np.isfinite(v).all():
        raise InputError(f"{v.tolist()} is not finite", field=field)
    return v


@dataclass(frozen=True)
class Target:
    """What a shape should match, with its error as one Euclidean distance in mm.

    tip_mm (3,): the tip point; error |tip - tip_mm|. With ``normal`` (3,, normalised here) and
    ``weight_mm`` W: error sqrt(|tip - tip_mm|^2 + W^2 |n - normal|^2), n the tip disk's normal
    (|n - normal| is 2 sin(angle / 2), about the angle in rad for small ones, so W is mm per
    rad). Or profile_mm (n+1, 3): error the RMS distance of the backbone points.
    """

    tip_mm: np.ndarray | None = None
    normal: np.ndarray | None = None
    weight_mm: float = 0.0
    profile_mm: np.ndarray | None = None

    def __post_init__(self) -> None:
        set_ = object.__setattr__
        if (self.tip_mm is None) == (self.profile_mm is None):
            raise InputError("give a target tip point or a target profile, not both", field="target")
        if self.profile_mm is not None:
            p = np.asarray(self.profile_mm, dtype=float)
            if p.ndim != 2 or p.shape[1] != 3 or not np.isfinite(p).all():
                raise InputError("expected finite (n+1, 3) backbone points, mm", field="target")
            if self.normal is not None:
                raise InputError("a tip normal goes with a tip point, not a profile", field="normal")
            set_(self, "profile_mm", p)
            return
        set_(self, "tip_mm", _finite_vector(self.tip_mm, 3, "tip_mm"))
        if not (math.isfinite(self.weight_mm) and self.weight_mm >= 0):
            raise InputError(f"{self.weight_mm} is not a weight in mm (>= 0)", field="weight_mm")
        if self.normal is not None:
            n = _finite_vector(self.normal, 3, "normal")
            if np.linalg.norm(n) < 1e-12:
                raise InputError("the tip normal is the zero vector", field="normal")
            set_(self, "normal", n / np.linalg.norm(n))

    def check(self, robot: Robot) -> None:
        """Check the target against a robot: a profile target must have the robot's n+1 disks.

        Parameters
        ----------
        robot : Robot

        Raises
        ------
        InputError
            A profile target with another count of disks (field ``target``).
        """
        if self.profile_mm is not None and len(self.profile_mm) != robot.n + 1:
            raise InputError(
                f"the target profile has {len(self.profile_mm)} disks, the robot has {robot.n + 1}", field="target"
            )

    @property
    def vector(self) -> np.ndarray:
        """The target as a feature vector (D,)."""
        if self.profile_mm is not None:
            return self.profile_mm.ravel() / math.sqrt(len(self.profile_mm))
        assert self.tip_mm is not None
        if self.normal is not None:
            return np.concatenate([self.tip_mm, self.weight_mm * self.normal])
        return self.tip_mm

    @property
    def tip_point(self) -> np.ndarray:
        """The tip the target asks for (3,) mm: the tip point, or a profile's last point."""
        if self.tip_mm is not None:
            return self.tip_mm
        assert self.profile_mm is not None
        return self.profile_mm[-1]

    def features(self, points: np.ndarray, frames: np.ndarray) -> np.ndarray:
        """Feature vectors of shapes (the target's ``vector`` is the same features of the target).

        Linear, so it also maps the derivatives of points and frames to the features' derivatives.

        Parameters
        ----------
        points : numpy.ndarray, shape (..., n+1, 3)
            Disk centres, mm.
        frames : numpy.ndarray, shape (..., n+1, 3, 3)
            Disk frames.

        Returns
        -------
        numpy.ndarray, shape (..., D)
            mm: the tip (D = 3), the tip and the weighted tip normal (D = 6), or the profile's points
            over sqrt(n+1) (D = 3 (n+1)).
        """
        if self.profile_mm is not None:
            return points.reshape(points.shape[:-2] + (-1,)) / math.sqrt(points.shape[-2])
        if self.normal is not None:
            return np.concatenate([points[..., -1, :], self.weight_mm * frames[..., -1, :, 2]], axis=-1)
        return points[..., -1, :]

    def error(self, points: np.ndarray, frames: np.ndarray) -> np.ndarray:
        """Error of shapes from the target.

        Parameters
        ----------
        points : numpy.ndarray, shape (..., n+1, 3)
            Disk centres, mm.
        frames : numpy.ndarray, shape (..., n+1, 3, 3)
            Disk frames.

        Returns
        -------
        numpy.ndarray, shape (...)
            The distance of the features from the target's, mm.
        """
        return np.linalg.norm(self.features(points, frames) - self.vector, axis=-1)

    def describe(self) -> str:
        """The target in words, for messages.

        Returns
        -------
        str
        """
        if self.profile_mm is not None:
            return "the target profile"
        assert self.tip_mm is not None
        text = "tip (" + ", ".join(f"{v:g}" for v in self.tip_mm) + ") mm"
        if self.normal is not None:
            text += " with normal (" + ", ".join(f"{v:.4g}" for v in self.normal) + f"), weight {self.weight_mm:g} mm"
        return text


class RoutingCurves:
    """The shapes of K routings of one robot (rows of indices into ``phis_deg``) as functions of
    the shortening ratio, with their derivatives in it. lo (K,): the lowest ratio each reaches
    (its branch end; the largest pull is La (1 - lo))."""

    def __init__(self, robot: Robot, phis_deg: np.ndarray, routings: np.ndarray, options=DEFAULT_OPTIONS) -> None:
        self.robot, self.options = robot, options
        self.phis_deg = np.asarray(phis_deg, dtype=float)
        self.phi = np.radians(self.phis_deg)
        self.la = undeformed_length(self.phi, robot.l0, robot.a)
        self.routings = np.asarray(routings, dtype=int).reshape(-1, robot.n)
        self.ends = np.array(
            [b.end for b in natural_branches(tuple(self.phi.tolist()), robot.l0, robot.hole_radius_mm, options)]
        )
        self.lo = np.maximum(self.ends[self.routings].max(axis=1), 1e-9)
        self.total = self.la[self.routings].sum(axis=1)

    def shapes(self, ids: np.ndarray, ratios: np.ndarray):
        """Shapes of routings at ratios and their derivatives in the ratio.

        Parameters
        ----------
        ids : numpy.ndarray of int, shape (K,)
            Routings, as rows of ``self.routings``.
        ratios : numpy.ndarray, shape (K,)
            Shortening ratios 1 - pull/La.

        Returns
        -------
        points : numpy.ndarray, shape (K, n+1, 3)
            Disk centres, mm.
        frames : numpy.ndarray, shape (K, n+1, 3, 3)
        dpoints : numpy.ndarray, shape (K, n+1, 3)
            d points / d ratio, mm.
        dframes : numpy.ndarray, shape (K, n+1, 3, 3)

        Raises
        ------
        SolverError
            A segment problem could not be solved on its natural branch.
        """
        rows = self.routings[ids]
        # every angle is solved once per distinct ratio at which some routing uses it, all together
        uniq, cols = np.unique(ratios, return_inverse=True)
        used = np.zeros((len(self.phi), len(uniq)), dtype=bool)
        used[rows, cols[:, None]] = True
        h_idx, r_idx = np.nonzero(used)
        xs, dxs = branch_sensitivity(
            self.phi[h_idx], self.la[h_idx], uniq[r_idx], self.robot.l0, self.robot.hole_radius_mm, self.options
        )
        x = np.zeros((len(self.phi), len(uniq), 3))
        dx = np.zeros((len(self.phi), len(uniq), 3))
        x[h_idx, r_idx], dx[h_idx, r_idx] = xs, dxs
        parts = [
            segment_transforms(
                x[rows[:, k], cols], dx[rows[:, k], cols][..., None], self.phi[rows[:, k]], self.robot.l0
            )
            for k in range(self.robot.n)
        ]
        rot, shift, drot, dshift = (np.stack(p) for p in zip(*parts, strict=True))
        points, frames, dpoints, dframes = compose(rot, shift, drot, dshift, np.eye(3))
        return (
            points.swapaxes(0, 1),
            frames.swapaxes(0, 1),
            dpoints[:, :, 0].swapaxes(0, 1),
            dframes[:, :, 0].swapaxes(0, 1),
        )

    def evaluator(self, target: Target):
        """The function ``certify.minimise`` evaluates: features of routings at ratios.

        Parameters
        ----------
        target : Target

        Returns
        -------
        callable
            ``evaluate(ids, ratios)`` -> features (K, D) and their derivatives in the ratio (K, D).
        """

        def evaluate(ids, ratios):
            points, frames, dpoints, dframes = self.shapes(ids, ratios)
            return target.features(points, frames), target.features(dpoints, dframes)

        return evaluate


@dataclass(frozen=True)
class Reach:
    """The best pull of one routing for a target.

    pull_mm; profile (the ordinary solve there); error_mm (the target's error, mm); tip_error_mm;
    lower_bound_mm: no pull has an error below it (given the curvature estimate, see
    cablebot/certify.py); certified: error_mm - lower_bound_mm <= 1e-6 mm (tol);
    speed_bound_mm_per_mm and curvature_bound_mm_per_mm2: the largest bounds on the feature's
    speed and second derivative along the pull used on a settled interval; evaluations: pulls solved.
    """

    pull_mm: float
    profile: Profile
    error_mm: float
    tip_error_mm: float
    lower_bound_mm: float
    certified: bool
    speed_bound_mm_per_mm: float
    curvature_bound_mm_per_mm2: float
    evaluations: int


def _as_target(tip=None, target: Target | None = None) -> Target:
    """A Target from a bare tip point (3,) or a Target."""
    if target is None:
        return Target(tip_mm=tip)
    if tip is not None:
        raise InputError("give a tip point or a Target, not both", field="target")
    return target


def reach(
    robot: Robot,
    routing: Routing,
    tip=None,
    *,
    target: Target | None = None,
    tol: float = 1e-6,
    max_pull_mm: float | None = None,
) -> Reach:
    """The pull in [0, max_pull] whose shape comes closest to the target, globally.

    Parameters
    ----------
    robot, routing : the robot and its one cable's routing.
    tip : (3,) target tip point, mm; or
    target : a Target (tip, tip pose or profile).
    tol : mm; the answer is within tol of the global optimum, given the curvature estimate
        of cablebot/certify.py (``certified`` says whether every pull interval was settled).
    max_pull_mm : search only up to this pull (for example physical.largest_physical_pull).

    Returns
    -------
    Reach: the pull (mm), the ordinary solve there, the errors, the lower bound and the
    bounds the search used.
    """
    check_uniform(robot, "reach")
    target = _as_target(tip, target)
    target.check(robot)
    routing.check(robot)
    phis, index = np.unique(np.asarray(routing.phi_deg), return_inverse=True)
    curves = RoutingCurves(robot, phis, index[None, :])
    lo = curves.lo[0]
    limit = None
    if max_pull_mm is not None:
        limit = min(max(float(max_pull_mm), 0.0), curves.total[0] * (1.0 - lo))
        lo = max(lo, 1.0 - limit / curves.total[0])
    grid = first_grid(lo, 1.0) if lo < 1.0 else np.array([1.0, 1.0])
    found = minimise(curves.evaluator(target), np.array([0]), [grid], target.vector, tol=tol)
    return _reach_result(robot, routing, curves.total[0], found, target, limit)


def _reach_result(
    robot: Robot, routing: Routing, total: float, found: Minimum, target: Target, limit: float | None = None
) -> Reach:
    limit = max_pull(robot, routing) if limit is None else limit
    pull = min(max(total * (1.0 - found.ratio), 0.0), limit)
    profile = solve(robot, routing, pull)
    error = float(target.error(profile.points, profile.frames))
    tip_ref = target.tip_point
    return Reach(
        pull_mm=pull,
        profile=profile,
        error_mm=error,
        tip_error_mm=float(np.linalg.norm(profile.tip - tip_ref)),
        lower_bound_mm=min(found.lower_bound, error),
        certified=found.certified,
        speed_bound_mm_per_mm=found.max_speed / total,
        curvature_bound_mm_per_mm2=found.max_curvature / total**2,
        evaluations=found.evaluations,
    )


#: The step below the largest pull, as a share of it, of the one-sided derivative there.
ONE_SIDED_STEP = 1e-5


def tip_jacobian(robot: Robot, routing: Routing, pull_mm: float) -> np.ndarray:
    """d tip / d pull of one cable, from the KKT system (cablebot/sensitivity.py).

    Parameters
    ----------
    robot : Robot
    routing : Routing
        Its one cable's routing.
    pull_mm : float
        The pull, mm, in [0, max_pull].

    Returns
    -------
    numpy.ndarray, shape (3,)
        The tip's derivative, mm per mm of pull. At the largest pull, where the KKT system can
        be singular (a cable pulled to its whole length, ratio 0: 0/0), the one-sided derivative
        from below; nan where that has no finite limit either.

    Raises
    ------
    InputError
        A pull outside [0, max_pull].
    """
    check_uniform(robot, "the tip Jacobian")
    limit = max_pull(robot, routing)
    if not 0.0 <= pull_mm <= limit:
        raise InputError(f"{pull_mm:g} mm is outside [0, {limit:.6f}] mm", field="pull")
    la = cable_segment_lengths(robot, routing)
    phis, index = np.unique(np.asarray(routing.phi_deg), return_inverse=True)
    curves = RoutingCurves(robot, phis, index[None, :])

    def derivative(pull: float) -> np.ndarray:
        with np.errstate(invalid="ignore", divide="ignore"):
            _, _, dpoints, _ = curves.shapes(np.array([0]), np.array([1.0 - pull / la.sum()]))
        return -dpoints[0, -1] / la.sum()

    d = derivative(pull_mm)
    if np.all(np.isfinite(d)) or pull_mm < limit * (1 - 1e-9):
        return d
    # The limit from below, by Richardson extrapolation of the derivative at two pulls just
    # short of the end (its error is second order in the step); kept only when two steps agree.
    step = ONE_SIDED_STEP * max(limit, 1.0)
    near = [derivative(limit - k * step) for k in (1, 2, 4)]
    coarse, fine = 2 * near[1] - near[2], 2 * near[0] - near[1]
    if not np.all(np.isfinite(fine)) or np.abs(fine - coarse).max() > 1e-6 * (1 + np.abs(fine).max()):
        return np.full(3, np.nan)
    return fine


def reach_lone_cable(spec, target: Target):
    """``reach`` for a robot with one cable fixed at the tip, from any start hole.

    The search runs in the frame of the cable's start hole (the robot turned about z), and the
    best shape is solved through the one path (``Spec.solve``).

    Parameters
    ----------
    spec : api.Spec
        One cable, fixed at the tip.
    target : Target
        A tip point (and normal).

    Returns
    -------
    found : Reach
        As ``reach``, in the start hole's frame; for a cable with a pull law, ``pull_mm`` is the
        given pull (the law inverted) and the bounds are per mm of it.
    shape : api.Shape
        The shape at the best pull.
    """
    from dataclasses import replace

    from ..kinematic.forward import rz

    cable = spec.cables[0]
    turn = rz(math.radians(cable.start_hole * spec.robot.hole_spacing_deg))
    local = replace(
        target,
        tip_mm=turn.T @ target.tip_mm,
        normal=None if target.normal is None else turn.T @ target.normal,
    )
    found = reach(spec.robot, cable.routing, target=local)  # searched in effective pulls
    if cable.has_pull_law:  # the given pull, and the bounds per mm of it (d effective = scale d given)
        from .reach_cables import given_pull

        s = cable.pull_scale
        found = replace(
            found,
            pull_mm=given_pull(cable, found.pull_mm),
            speed_bound_mm_per_mm=found.speed_bound_mm_per_mm * s,
            curvature_bound_mm_per_mm2=found.curvature_bound_mm_per_mm2 * s * s,
        )
    return found, spec.solve({cable.name: found.pull_mm})
