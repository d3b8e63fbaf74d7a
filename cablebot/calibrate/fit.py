"""Calibration by weighted nonlinear least squares, with confidence intervals.

The unknowns are the model parameters and, with ``register``, the camera pose (a rotation vector
about the points' centroid and a translation). The residuals are model point minus registered
measured point, over every point of every fitted configuration, each coordinate weighted alike
(one measurement noise). At the optimum the covariance is s^2 (J^T J)^-1, s^2 the residual
variance on (residuals - unknowns) degrees of freedom, and the 95% interval is value +- t sd with
t the Student quantile on those degrees of freedom. An unknown the data do not fix (a singular
value of the scaled Jacobian below ``SINGULAR`` of the largest, or an interval wider than its
own scale) is named, held at its initial value (a camera rotation: at the angle nearest no
rotation) and the rest fitted again without it.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import CablebotError, InputError
from .parameters import Parameter
from .problem import Points, Pose, Problem

__all__ = ["Calibration", "CameraFit", "Errors", "SINGULAR", "calibrate", "choose_holdout"]

#: A singular value of the scaled Jacobian below this share of the largest: a direction the data
#: do not determine.
SINGULAR = 1e-8
#: The scale of a camera rotation (rad, 5 degrees) and translation (mm): an interval wider says
#: the data do not fix it.
ROTATION_SCALE_RAD, TRANSLATION_SCALE_MM = math.radians(5.0), 1.0
#: A parameter takes part in a direction the data do not determine when its share of it is above this.
_NULL_SHARE = 0.1
#: Finite-difference step, as a share of each parameter's scale.
_STEP = 1e-6
#: The residual (mm) given to least squares where the model cannot be solved: a step there is refused.
_PENALTY_MM = 1e6
#: least_squares' tolerances: a relative change of the cost of 1e-8 moves a parameter by about
#: 1e-3 of its sd on data like the tests' (the cost changes by s^2 / 2 per sd).
_XTOL, _FTOL, _GTOL = 1e-8, 1e-8, 1e-8
#: Fits at most: the first, then again for each set of undetermined unknowns found.
_PASSES = 4


@dataclass(frozen=True)
class Errors:
    """Distances from the model to the registered measured points, mm: rms and max, over ``points``."""

    rms_error_mm: float
    max_error_mm: float
    points: int

    @classmethod
    def of(cls, residuals: np.ndarray) -> Errors:
        """The errors of residual vectors.

        Parameters
        ----------
        residuals : numpy.ndarray, shape (K, 3)

        Returns
        -------
        Errors
        """
        d = np.linalg.norm(residuals, axis=1)
        if not len(d):
            return cls(0.0, 0.0, 0)
        return cls(float(np.sqrt(np.mean(d**2))), float(d.max()), len(d))

    def to_dict(self) -> dict:
        """``{"rms_error_mm", "max_error_mm", "points"}``.

        Returns
        -------
        dict
        """
        return {"rms_error_mm": self.rms_error_mm, "max_error_mm": self.max_error_mm, "points": self.points}


@dataclass(frozen=True)
class CameraFit:
    """The fitted camera pose: model = rotation @ measured + translation_mm.

    rotation_sd_deg: (3,) sd of a small rotation about the base frame's x, y, z through the
    points' centroid; translation_sd_mm: (3,) of translation_mm; fixed_axes: unit axes (base
    frame) about which the data do not determine the rotation, held at the angle nearest none.
    """

    rotation: np.ndarray
    translation_mm: np.ndarray
    rotation_sd_deg: np.ndarray
    translation_sd_mm: np.ndarray
    fixed_axes: tuple[tuple[float, ...], ...]

    @property
    def observable(self) -> bool:
        """Whether every rotation is determined by the data."""
        return not self.fixed_axes

    @property
    def angle_deg(self) -> float:
        """The rotation's angle, degrees."""
        cos = max(-1.0, min(1.0, (float(np.trace(self.rotation)) - 1) / 2))
        sin = np.linalg.norm([self.rotation[2, 1] - self.rotation[1, 2], self.rotation[0, 2] - self.rotation[2, 0],
                              self.rotation[1, 0] - self.rotation[0, 1]]) / 2  # fmt: skip
        return math.degrees(math.atan2(float(sin), cos))

    def to_dict(self) -> dict:
        """The pose, JSON-ready.

        Returns
        -------
        dict
        """
        return {
            "rotation": self.rotation.tolist(),
            "angle_deg": self.angle_deg,
            "rotation_sd_deg": self.rotation_sd_deg.tolist(),
            "translation_mm": self.translation_mm.tolist(),
            "translation_sd_mm": self.translation_sd_mm.tolist(),
            "observable": self.observable,
            "fixed_axes": [list(a) for a in self.fixed_axes],
        }


@dataclass(frozen=True)
class Calibration:
    """A calibration's result.

    parameters: as given; values: (p,) fitted, or the initial value of one the data do not
    determine; sd, lower, upper: (p,) the sd and 95% interval (NaN where not determined);
    identifiable: (p,) bool; correlation: (p, p) (NaN where not determined); quantile: the t
    quantile of the intervals, on ``dof`` degrees of freedom; camera: with ``register``;
    nominal, fitted: errors on the fitted configurations before and after; holdout: on the
    held-out ones ({} without), with ``configurations``; rows: the fitted points' indices;
    model_before, model_after, registered_before, registered_after: (K, 3) every point's model
    point and registered measurement, before and after; bootstrap: {"samples", "sd", "lower",
    "upper", "failed", "seed"} with ``bootstrap``; warnings: what the data did not determine.
    """

    parameters: tuple[Parameter, ...]
    values: np.ndarray
    sd: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    identifiable: np.ndarray
    correlation: np.ndarray
    quantile: float
    dof: int
    camera: CameraFit | None
    nominal: Errors
    fitted: Errors
    holdout: dict
    rows: np.ndarray
    points: Points
    model_before: np.ndarray
    model_after: np.ndarray
    registered_before: np.ndarray
    registered_after: np.ndarray
    solves: int
    bootstrap: dict = field(default_factory=dict)
    warnings: tuple[str, ...] = ()


def choose_holdout(count: int, fraction: float, seed: int) -> np.ndarray:
    """The configurations held out of the fit.

    Parameters
    ----------
    count : int
        Configurations.
    fraction : float
        Share held out, 0 <= fraction < 1 (0: none).
    seed : int

    Returns
    -------
    numpy.ndarray of int
        Sorted indices; at least one when fraction > 0, never all.

    Raises
    ------
    InputError
        A fraction outside [0, 1), or one that leaves no configuration to fit.
    """
    if not 0 <= fraction < 1:
        raise InputError(f"{fraction:g} is not a share of the configurations (0 <= f < 1)", field="holdout")
    if fraction == 0:
        return np.zeros(0, dtype=int)
    held = max(1, round(fraction * count))
    if held >= count:
        raise InputError(
            f"holding out {held} of {count} configuration{'s' if count > 1 else ''} leaves none to fit",
            field="holdout",
        )
    return np.sort(np.random.default_rng(seed).permutation(count)[:held])


class _Fit:
    """One least-squares problem: unknowns z = (parameters, w, t) about a reference, free
    directions ``basis`` (z = z_ref + basis @ u), over the measured rows ``rows``."""

    def __init__(self, problem: Problem, register: bool, pose: Pose | None, rows: np.ndarray) -> None:
        self.problem, self.register, self.pose, self.rows = problem, register, pose, rows
        self.np = len(problem.parameters)
        self.nz = self.np + (6 if register else 0)
        scales = [p.scale for p in problem.parameters] + [ROTATION_SCALE_RAD] * 3 + [TRANSLATION_SCALE_MM] * 3
        self.scales = np.asarray(scales[: self.nz])
        self.xyz = problem.points.xyz[rows]
        self.failed: CablebotError | None = None

    def split(self, z):
        return z[: self.np], z[self.np : self.np + 3], z[self.np + 3 :]

    def model(self, values):
        return self.problem.model_xyz(values, self.rows)

    def registered(self, z) -> np.ndarray:
        if not self.register:
            return self.xyz
        _, w, t = self.split(z)
        assert self.pose is not None
        return self.pose.apply(self.xyz, w, t)

    def residuals(self, z) -> np.ndarray:
        return (self.model(self.split(z)[0]) - self.registered(z)).ravel()

    def profiled(self, z_ref: np.ndarray, basis: np.ndarray, lower, upper) -> np.ndarray:
        """The parameters' optimum with the camera at its best pose for each (closed form,
        Kabsch): the pose then no longer holds back the parameters' steps, and the joint fit
        that follows starts next to its optimum."""
        from ..measure.registration import rigid_transform

        assert self.pose is not None
        centre = self.pose.centre
        params = basis[: self.np]
        keep = np.flatnonzero(np.abs(params).sum(axis=0) > 0)
        if not len(keep):
            return z_ref
        inner = _Fit(self.problem, False, None, self.rows)

        def residuals(z):
            model = self.model(z[: self.np])
            rotation, shift = rigid_transform(self.xyz, model)
            return (model - self.xyz @ rotation.T - shift).ravel()

        inner.residuals = residuals  # type: ignore[method-assign]
        inner.jacobian = lambda z: _differences(residuals, z, self.problem.parameters)  # type: ignore[method-assign]
        found = inner.solve(z_ref[: self.np], params[:, keep], lower[keep], upper[keep])
        rotation, shift = rigid_transform(self.xyz, self.model(found))
        self.pose = Pose(rotation, shift, centre)
        return np.concatenate([found, np.zeros(self.nz - self.np)])

    def jacobian(self, z) -> np.ndarray:
        """d residuals / d z, (3K, nz): the parameters by forward differences through the model,
        the pose by differences of the (cheap) transform alone."""
        base = self.model(self.split(z)[0]).ravel()
        columns = []
        for j, p in enumerate(self.problem.parameters):
            h = _STEP * p.scale
            if z[j] + h > p.upper:
                h = -h
            shifted = z.copy()
            shifted[j] += h
            columns.append((self.model(self.split(shifted)[0]).ravel() - base) / h)
        if self.register:
            reg = self.registered(z).ravel()
            for j in range(self.np, self.nz):
                h = 1e-7 * (1.0 if j < self.np + 3 else 10.0)
                shifted = z.copy()
                shifted[j] += h
                columns.append(-(self.registered(shifted).ravel() - reg) / h)
        return np.column_stack(columns) if columns else np.zeros((len(base), 0))

    def solve(self, z_ref: np.ndarray, basis: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
        """The optimum z over the free directions, from z_ref."""
        from scipy.optimize import least_squares

        if basis.shape[1] == 0:
            return z_ref
        size = 3 * len(self.rows)

        def residuals(u):
            try:
                return self.residuals(z_ref + basis @ u)
            except CablebotError as e:
                self.failed = e
                return np.full(size, _PENALTY_MM)

        def jacobian(u):
            try:
                return self.jacobian(z_ref + basis @ u) @ basis
            except CablebotError:
                return np.zeros((size, basis.shape[1]))

        x_scale = np.abs(basis.T) @ self.scales
        result = least_squares(
            residuals,
            np.zeros(basis.shape[1]),
            jac=jacobian,
            bounds=(lower, upper),
            x_scale=x_scale,
            xtol=_XTOL,
            ftol=_FTOL,
            gtol=_GTOL,
            max_nfev=200,
        )
        return z_ref + basis @ result.x


def _differences(residuals, z, parameters) -> np.ndarray:
    """d residuals / d parameters by forward differences."""
    base = residuals(z)
    columns = []
    for j, p in enumerate(parameters):
        h = _STEP * p.scale
        if z[j] + h > p.upper:
            h = -h
        shifted = z.copy()
        shifted[j] += h
        columns.append((residuals(shifted) - base) / h)
    return np.column_stack(columns)


def _nearest_no_turn(pose: Pose, axis: np.ndarray) -> Pose:
    """The pose turned about ``axis`` (through its centre) to the angle nearest no rotation:
    the data do not see that turn, so it is held where a camera that is not turned would be."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    a, b = float(np.trace(k @ pose.rotation)), float(np.trace(k @ k @ pose.rotation))
    best = max((math.atan2(a, -b) + s * math.pi for s in (0, 1)), key=lambda th: a * math.sin(th) - b * math.cos(th))
    return pose.moved(best * axis, np.zeros(3))


def _covariance(jac: np.ndarray, scales: np.ndarray, s2: float):
    """Covariance of the free unknowns and the directions (scaled) the data do not determine."""
    js = jac * scales
    _, sv, vt = np.linalg.svd(js, full_matrices=False)
    null = sv < SINGULAR * sv[0] if len(sv) and sv[0] > 0 else np.ones(len(sv), bool)
    keep = ~null
    inv = (vt[keep].T / sv[keep] ** 2) @ vt[keep]
    return s2 * inv * np.outer(scales, scales), vt[null]


def calibrate(
    problem: Problem,
    *,
    register: bool = False,
    holdout: np.ndarray | None = None,
    bootstrap: int = 0,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
) -> Calibration:
    """Fit the problem's parameters (and the camera pose) to its measured points.

    Parameters
    ----------
    problem : problem.Problem
    register : bool, optional
        Fit the camera pose too (else the points are taken as in the model's base frame).
    holdout : numpy.ndarray of int, optional
        Configurations left out of the fit; their errors are reported.
    bootstrap : int, optional
        Fits on this many resamplings of the fitted configurations (with replacement).
    seed : int, optional
        The bootstrap's seed.
    progress : callable, optional
        ``progress(text)`` as fits are done.

    Returns
    -------
    Calibration

    Raises
    ------
    InputError
        Fewer residuals than unknowns, or no point to register.
    CablebotError
        The model cannot be solved at the initial values (its own error).
    """
    from scipy.special import stdtrit  # the t quantile (scipy.stats costs seconds to import)

    points = problem.points
    held = np.zeros(0, dtype=int) if holdout is None else np.asarray(holdout, dtype=int)
    in_fit = ~np.isin(points.configuration, held)
    rows, out_rows = np.flatnonzero(in_fit), np.flatnonzero(~in_fit)
    parameters = problem.parameters
    initial = np.array([p.initial for p in parameters], dtype=float)
    model_before = problem.model_xyz(initial, np.arange(len(points)))
    pose = None
    if register:
        from ..measure.registration import rigid_transform

        if len(rows) < 3:
            raise InputError("registration needs at least three measured points", field="register")
        rotation, shift = rigid_transform(points.xyz[rows], model_before[rows])
        centre = (points.xyz[rows] @ rotation.T + shift).mean(axis=0)
        pose = Pose(rotation, shift, centre)
    registered_before = pose.apply(points.xyz) if pose is not None else points.xyz
    fit = _Fit(problem, register, pose, rows)
    nz, n_p = fit.nz, fit.np
    free = np.ones(nz, bool)
    rotations = np.eye(3)  # the rotation directions still fitted (rows: axes)
    fixed_axes: list[np.ndarray] = []
    z = np.concatenate([[p.start for p in parameters], np.zeros(nz - n_p)])
    lower_z = np.array([p.lower for p in parameters] + [-np.inf] * (nz - n_p))
    upper_z = np.array([p.upper for p in parameters] + [np.inf] * (nz - n_p))
    warnings: list[str] = []
    identifiable = np.ones(n_p, bool)
    dof = 0
    profiled = register and n_p > 0  # the pose at its best for every parameter set: the joint optimum
    if profiled:
        basis = _basis(nz, n_p, free, rotations)
        z = fit.profiled(z, basis, *_bounds(basis, z, lower_z, upper_z, n_p))
    for _ in range(_PASSES):
        basis = _basis(nz, n_p, free, rotations if register else None)
        if not profiled:
            z = fit.solve(z, basis, *_bounds(basis, z, lower_z, upper_z, n_p))
        profiled = False
        if register:  # the pose becomes the reference: the rotation's vector is small again
            _, w, t = fit.split(z)
            fit.pose = fit.pose.moved(w, t)  # type: ignore[union-attr]
            z[n_p:] = 0.0
        r = fit.residuals(z)
        dof = len(r) - basis.shape[1]
        if dof <= 0:
            raise InputError(f"{len(r)} residuals for {basis.shape[1]} unknowns: measure more points", field="fit")
        s2 = float(r @ r) / dof
        quantile = float(stdtrit(dof, 0.975))
        jac = fit.jacobian(z) @ basis
        cov_u, null = _covariance(jac, np.abs(basis.T) @ fit.scales, s2)
        cov = basis @ cov_u @ basis.T
        new = _undetermined(parameters, basis, null, cov, quantile, free, n_p)
        axes = _unseen_rotations(basis, null, cov, quantile, n_p) if register else []
        if not new and not axes:
            break
        for j in new:
            free[j], z[j], identifiable[j] = False, parameters[j].initial, False
        for axis in axes:
            fit.pose = _nearest_no_turn(fit.pose, axis)  # type: ignore[arg-type]
            fixed_axes.append(axis)
            rotations = _complement(rotations, axis)
    for j in np.flatnonzero(~identifiable).tolist():
        p = parameters[j]
        unit = f" {p.unit}" if p.unit else ""
        warnings.append(f"{p.name}: the measurements do not determine it (kept at the file's {p.initial:g}{unit})")
    for j in np.flatnonzero(identifiable).tolist():
        p = parameters[j]
        if min(z[j] - p.lower, p.upper - z[j]) <= 1e-9 * p.scale:
            warnings.append(f"{p.name}: at its bound {z[j]:g}; its interval assumes it is not")
    for axis in fixed_axes:
        warnings.append(
            "registration: the measurements do not determine the camera's rotation about "
            f"({axis[0]:.3f}, {axis[1]:.3f}, {axis[2]:.3f}) (all points on one line?): held at 0"
        )
    sd_z = np.sqrt(np.maximum(np.diag(cov), 0.0))
    values = z[:n_p].copy()
    sd = np.where(identifiable, sd_z[:n_p], np.nan)
    lower_ci, upper_ci = values - quantile * sd, values + quantile * sd
    correlation = np.full((n_p, n_p), np.nan)
    ok = np.flatnonzero(identifiable & (sd_z[:n_p] > 0))
    if len(ok):
        correlation[np.ix_(ok, ok)] = np.clip(cov[np.ix_(ok, ok)] / np.outer(sd_z[ok], sd_z[ok]), -1.0, 1.0)
        correlation[ok, ok] = 1.0
    camera = None
    registered_after = points.xyz
    if register:
        assert fit.pose is not None
        camera = _camera(fit.pose, cov[n_p:, n_p:], fixed_axes)
        registered_after = fit.pose.apply(points.xyz)
    model_after = problem.model_xyz(values, np.arange(len(points)))
    before, after = model_before - registered_before, model_after - registered_after
    result = Calibration(
        parameters=parameters,
        values=values,
        sd=sd,
        lower=lower_ci,
        upper=upper_ci,
        identifiable=identifiable,
        correlation=correlation,
        quantile=quantile,
        dof=dof,
        camera=camera,
        nominal=Errors.of(before[rows]),
        fitted=Errors.of(after[rows]),
        holdout={}
        if not len(held)
        else {
            "configurations": held.tolist(),
            "nominal": Errors.of(before[out_rows]),
            "fitted": Errors.of(after[out_rows]),
        },
        rows=rows,
        points=points,
        model_before=model_before,
        model_after=model_after,
        registered_before=registered_before,
        registered_after=registered_after,
        solves=0,
        warnings=tuple(warnings),
    )
    if progress is not None:
        progress("fitted")
    if bootstrap:
        result = _with_bootstrap(result, fit, z, free, rotations, lower_z, upper_z, bootstrap, seed, progress)
    return replace(result, solves=problem.solves)


def _basis(nz: int, n_p: int, free: np.ndarray, rotations: np.ndarray | None) -> np.ndarray:
    """The free directions of z: free parameters, the rotation axes still fitted, the translation."""
    columns = [np.eye(nz)[j] for j in range(n_p) if free[j]]
    if rotations is not None:
        for axis in rotations:
            column = np.zeros(nz)
            column[n_p : n_p + 3] = axis
            columns.append(column)
        columns += [np.eye(nz)[j] for j in range(n_p + 3, nz)]
    return np.column_stack(columns) if columns else np.zeros((nz, 0))


def _bounds(basis, z, lower_z, upper_z, n_p) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on the free directions: a parameter's own about z (0 kept inside), the pose none."""
    lower, upper = np.full(basis.shape[1], -np.inf), np.full(basis.shape[1], np.inf)
    for i, column in enumerate(basis.T):
        j = int(np.argmax(np.abs(column)))
        if j < n_p:
            lower[i], upper[i] = min(lower_z[j] - z[j], 0.0), max(upper_z[j] - z[j], 0.0)
    return lower, upper


def _complement(rotations: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """An orthonormal basis of the rotations still fitted, without ``axis``."""
    kept = rotations - np.outer(rotations @ axis, axis)
    u, sv, _ = np.linalg.svd(kept.T, full_matrices=False)
    return u[:, sv > 1e-9].T


def _undetermined(parameters, basis, null, cov, quantile, free, n_p) -> list[int]:
    """Free parameters the data do not determine: in a singular direction, or an interval wider
    than their scale."""
    found = set()
    for v in null:
        share = np.abs(basis[:n_p] @ v)
        found |= {int(j) for j in np.flatnonzero(share > _NULL_SHARE)}
    for j, p in enumerate(parameters):
        if free[j] and 2 * quantile * math.sqrt(max(cov[j, j], 0.0)) > p.scale:
            found.add(j)
    return sorted(j for j in found if free[j])


def _unseen_rotations(basis, null, cov, quantile, n_p) -> list[np.ndarray]:
    """Rotation axes (base frame, unit) the data do not determine."""
    axes = []
    for v in null:
        axis = basis[n_p : n_p + 3] @ v
        if np.linalg.norm(axis) > _NULL_SHARE:
            axes.append(axis / np.linalg.norm(axis))
    if axes:
        return axes[:1]  # one at a time: the next pass sees what is left
    values, vectors = np.linalg.eigh(cov[n_p : n_p + 3, n_p : n_p + 3])
    wide = 2 * quantile * np.sqrt(np.maximum(values, 0.0)) > ROTATION_SCALE_RAD
    return [vectors[:, int(np.argmax(values))]] if wide.any() else []


def _camera(pose: Pose, cov: np.ndarray, fixed_axes) -> CameraFit:
    """The pose with its sds: translation_mm = R(w)(t0 - c) + c + t at w = t = 0."""
    lever = pose.translation_mm - pose.centre
    cross = np.array([[0.0, -lever[2], lever[1]], [lever[2], 0.0, -lever[0]], [-lever[1], lever[0], 0.0]])
    g = np.hstack([-cross, np.eye(3)])
    cov_t = g @ cov @ g.T
    return CameraFit(
        rotation=pose.rotation,
        translation_mm=pose.translation_mm,
        rotation_sd_deg=np.degrees(np.sqrt(np.maximum(np.diag(cov[:3, :3]), 0.0))),
        translation_sd_mm=np.sqrt(np.maximum(np.diag(cov_t), 0.0)),
        fixed_axes=tuple(tuple(float(v) for v in a) for a in fixed_axes),
    )


def _with_bootstrap(result, fit, z, free, rotations, lower_z, upper_z, samples, seed, progress):
    """The result with bootstrap sds and percentile intervals of its parameters: each sample
    fits, from the optimum, the configurations drawn with replacement."""

    rng = np.random.default_rng(seed)
    configs = np.unique(result.points.configuration[result.rows])
    by_config = {c: result.rows[result.points.configuration[result.rows] == c] for c in configs.tolist()}
    n_p = fit.np
    basis = _basis(fit.nz, n_p, free, rotations if fit.register else None)
    lower, upper = _bounds(basis, z, lower_z, upper_z, n_p)
    found, failed = [], 0
    for b in range(samples):
        drawn = rng.choice(configs, size=len(configs), replace=True)
        sample = _Fit(fit.problem, fit.register, fit.pose, np.concatenate([by_config[c] for c in drawn.tolist()]))
        # solve() steps round a failed model with a penalty, so a sample counts as failed when
        # the model cannot be solved at the optimum it returns.
        try:
            z_b = sample.solve(z.copy(), basis, lower, upper)
            sample.residuals(z_b)
        except CablebotError:
            failed += 1
        else:
            found.append(z_b[:n_p])
        if progress is not None:
            progress(f"bootstrap {b + 1}/{samples}")
    values = np.array(found).reshape(-1, n_p)
    ok = result.identifiable
    if len(values) >= 2:
        sd = np.where(ok, values.std(axis=0, ddof=1), np.nan)
        low, high = np.percentile(values, [2.5, 97.5], axis=0)
    else:
        sd = low = high = np.full(n_p, np.nan)
    return replace(
        result,
        bootstrap={
            "samples": len(values),
            "failed": failed,
            "seed": seed,
            "sd": sd,
            "lower": np.where(ok, low, np.nan),
            "upper": np.where(ok, high, np.nan),
        },
    )
