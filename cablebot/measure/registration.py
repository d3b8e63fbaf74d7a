"""Rigid registration of measured (camera) coordinates onto the model's base frame: the
least-squares rotation and translation over every measured point (Kabsch), with the standard
deviations of its angles and shifts, and the rotation the points cannot fix said, not fitted.

The angles are the rotation vector of ``rotation`` (axis times angle, degrees) in the model's
base frame: ``rx``, ``ry``, ``rz`` turn about its x, y and z axes (z along the unbent backbone).
Points all on one line (straight shapes, no holes) fix no rotation about that line: it is set to
0 (the smallest rotation that lays the measured line on the model's) and any angle whose value
depends on it is reported as not observable."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError

#: The angles' names, about the model's x, y and z axes.
AXES = ("rx", "ry", "rz")
#: A point cloud is taken for a line when its second singular value (centred) is below this
#: share of its first: a straight rod's points computed in doubles lie within some 1e-13 of
#: one, a bend of 1 micrometre over 100 mm is 1e-5.
LINE_SHARE = 1e-8
#: An angle is free of the line's rotation when the line is within this of perpendicular to
#: its axis (cosine): the model's straight backbone lies along z to about 1e-15.
PERPENDICULAR = 1e-6


@dataclass(frozen=True)
class Registration:
    """The rigid transform taking measured coordinates into the model's base frame:
    model = rotation @ measured + translation_mm.

    angles_deg: (3,) the rotation vector (rx, ry, rz), degrees, NaN where not observable;
    angles_sd_deg, translation_sd_mm: (3,) standard deviations (NaN where not observable),
    from the Jacobian of the residuals scaled by their variance; observable: axis name -> whether
    the points fix that angle; warnings: what the caller should say; basis: the points used;
    rms_mm: RMS residual after the transform.
    """

    rotation: np.ndarray
    translation_mm: np.ndarray
    basis: str
    angles_deg: np.ndarray
    angles_sd_deg: np.ndarray
    translation_sd_mm: np.ndarray
    observable: dict[str, bool]
    warnings: tuple[str, ...] = ()
    rms_mm: float = 0.0

    @property
    def angle_deg(self) -> float:
        """The rotation's angle, degrees (of the transform applied: an unobservable part at 0)."""
        return math.degrees(float(np.linalg.norm(_rotation_vector(self.rotation))))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Measured coordinates in the model's base frame.

        Parameters
        ----------
        points : numpy.ndarray, shape (K, 3)
            Measured points, mm.

        Returns
        -------
        numpy.ndarray, shape (K, 3)
            rotation @ point + translation_mm, mm.
        """
        return points @ self.rotation.T + self.translation_mm

    def to_dict(self) -> dict:
        """The registration, JSON-ready: what is not observable is null.

        Returns
        -------
        dict
            ``rotation`` (3x3, as applied), ``angle_deg``, ``angles_deg`` and ``angles_sd_deg``
            ({rx, ry, rz}), ``translation_mm``, ``translation_sd_mm``, ``observable``,
            ``rms_mm``, ``basis``.
        """

        def named(values) -> dict:
            return {a: (None if not self.observable[a] else float(v)) for a, v in zip(AXES, values, strict=True)}

        return {
            "rotation": self.rotation.tolist(),
            "angle_deg": self.angle_deg,
            "angles_deg": named(self.angles_deg),
            "angles_sd_deg": named(self.angles_sd_deg),
            "translation_mm": self.translation_mm.tolist(),
            "translation_sd_mm": self.translation_sd_mm.tolist(),
            "observable": dict(self.observable),
            "rms_mm": self.rms_mm,
            "basis": self.basis,
        }


def rigid_transform(source: np.ndarray, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rotation R and translation t minimising sum |R s + t - target|^2 (Kabsch).

    Parameters
    ----------
    source, target : numpy.ndarray, shape (K, 3)
        Matching points, mm.

    Returns
    -------
    rotation : numpy.ndarray, shape (3, 3)
        A proper rotation (det +1).
    translation : numpy.ndarray, shape (3,)
        mm.
    """
    cs, ct = source.mean(axis=0), target.mean(axis=0)
    u, _, vt = np.linalg.svd((source - cs).T @ (target - ct))
    d = np.sign(np.linalg.det(vt.T @ u.T)) or 1.0
    rotation = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return rotation, ct - rotation @ cs


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _rotation_vector(rotation: np.ndarray) -> np.ndarray:
    """Axis times angle (radians) of a rotation; the angle by atan2, exact near 0 and near pi."""
    w = np.array([rotation[2, 1] - rotation[1, 2], rotation[0, 2] - rotation[2, 0], rotation[1, 0] - rotation[0, 1]])
    s, c = np.linalg.norm(w) / 2, (np.trace(rotation) - 1) / 2
    angle = math.atan2(s, c)
    if s > 1e-6:
        return w / (2 * s) * angle
    if c > 0:  # near the identity: w / 2 is the vector to second order
        return w / 2
    # near pi: the axis is the column of R + I of largest norm
    b = rotation + np.eye(3)
    axis = b[:, int(np.argmax(np.linalg.norm(b, axis=0)))]
    axis = axis / np.linalg.norm(axis)
    return axis * angle


def _left_jacobian(theta: np.ndarray) -> np.ndarray:
    """The rotation vector's left Jacobian: exp(theta + e) = exp(J e) exp(theta) to first order."""
    angle = float(np.linalg.norm(theta))
    k = _skew(theta)
    if angle < 1e-8:
        return np.eye(3) + k / 2
    return np.eye(3) + (1 - math.cos(angle)) / angle**2 * k + (angle - math.sin(angle)) / angle**3 * k @ k


def _aligning(u: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The smallest rotation taking the unit vector u onto the unit vector d."""
    axis = np.cross(u, d)
    s, c = float(np.linalg.norm(axis)), float(np.dot(u, d))
    if s < 1e-15:
        if c > 0:
            return np.eye(3)
        across = np.cross(u, np.eye(3)[int(np.argmin(np.abs(u)))])  # opposite: half a turn about any normal
        across /= np.linalg.norm(across)
        return 2 * np.outer(across, across) - np.eye(3)
    k = _skew(axis / s)
    angle = math.atan2(s, c)
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def _line(points: np.ndarray) -> np.ndarray | None:
    """The direction of the line the centred points lie on, or None when they do not."""
    # the singular values of the 3x3 R of points = QR are the points' own, to the digit (the
    # 3x3 scatter matrix would square them, and lose the 1e-8 sought); no K x 3 factor made
    _, sv, vt = np.linalg.svd(np.linalg.qr(points, mode="r"))
    return vt[0] if sv[1] <= LINE_SHARE * sv[0] else None


def _transform(measured_xyz: np.ndarray, model_xyz: np.ndarray, source: str):
    """The least-squares rotation and translation, and the model-frame direction no rotation is
    fixed about (None when the points fix every rotation); see fit_registration."""
    if len(measured_xyz) < 3:
        raise InputError("registration needs at least three measured points", source=source)
    cs, cm = measured_xyz.mean(axis=0), model_xyz.mean(axis=0)
    s, m = measured_xyz - cs, model_xyz - cm
    if not (np.abs(s).max() > 0 and np.abs(m).max() > 0):
        raise InputError("registration needs measured points at more than one place", source=source)
    model_line, measured_line = _line(m), _line(s)
    free = None  # the model-frame direction no rotation is fixed about
    if model_line is None and measured_line is None:
        rotation, _ = rigid_transform(measured_xyz, model_xyz)
    else:
        # sum |R s_i - m_i|^2 falls as d . R v grows, d the line of one cloud and v the other's
        # points summed along it, and depends on R through nothing else: every R taking v onto
        # d is as good, the smallest is the one chosen
        if model_line is not None:
            d, v = model_line, s.T @ (m @ model_line)
        else:
            v, d = measured_line, m.T @ (s @ measured_line)
        if not (np.linalg.norm(v) > 0 and np.linalg.norm(d) > 0):
            raise InputError("registration: the measured points do not follow the model's at all", source=source)
        v, d = v / np.linalg.norm(v), d / np.linalg.norm(d)
        rotation, free = _aligning(v, d), d
    translation = cm - rotation @ cs
    return rotation, translation, free


def fit_registration(measured_xyz: np.ndarray, model_xyz: np.ndarray, source: str) -> Registration:
    """The rigid transform of the measured points onto the model's, by least squares over all.

    Kabsch on every point (backbone and holes, every configuration), then the standard deviations
    of the three angles and translations from the Jacobian of the residuals at the optimum,
    scaled by the residual variance (3K - 6 degrees of freedom). When either cloud lies on one
    line, the rotation about it is fixed at 0 (the smallest rotation that lays the measured line
    on the model's), a warning says so and ``observable`` marks every angle it enters.

    Parameters
    ----------
    measured_xyz : numpy.ndarray, shape (K, 3)
        Measured points, mm, camera coordinates.
    model_xyz : numpy.ndarray, shape (K, 3)
        The model's matching points, mm.
    source : str
        The measurement file, for the error and the warning.

    Returns
    -------
    Registration

    Raises
    ------
    InputError
        Fewer than three points, or all of them at one place.
    """
    measured_xyz, model_xyz = np.asarray(measured_xyz, float), np.asarray(model_xyz, float)
    count = len(measured_xyz)
    rotation, translation, free = _transform(measured_xyz, model_xyz, source)
    residuals = measured_xyz @ rotation.T + translation - model_xyz
    theta = _rotation_vector(rotation)
    # d residual_i / d theta = -[R s_i]x J(theta); d residual_i / d t = I
    turned = measured_xyz @ rotation.T
    left = _left_jacobian(theta)
    # -[p]x J: column j is -p x J[:, j]
    jac_rotation = -np.cross(turned[:, None, :], left.T[None, :, :]).transpose(0, 2, 1)
    basis_vectors = np.eye(3)
    if free is not None:  # angles restricted to the plane across the free direction
        basis_vectors = np.linalg.svd(np.eye(3) - np.outer(free, free))[0][:, :2]
    jac = np.concatenate([jac_rotation @ basis_vectors, np.broadcast_to(np.eye(3), (count, 3, 3))], axis=2)
    jac = jac.reshape(3 * count, -1)
    dof = 3 * count - jac.shape[1]
    variance = float(np.sum(residuals**2)) / dof if dof > 0 else math.nan
    cov = variance * np.linalg.pinv(jac.T @ jac)
    q = jac.shape[1] - 3
    angle_cov = basis_vectors @ cov[:q, :q] @ basis_vectors.T
    sd_angles = np.degrees(np.sqrt(np.maximum(np.diag(angle_cov), 0.0)))
    sd_shift = np.sqrt(np.maximum(np.diag(cov[q:, q:]), 0.0))
    observable = {a: True for a in AXES}
    warnings: tuple[str, ...] = ()
    angles = np.degrees(theta)
    if free is not None:
        observable = {a: bool(abs(free[k]) < PERPENDICULAR) for k, a in enumerate(AXES)}
        lost = [a for a in AXES if not observable[a]]
        angles = np.where([observable[a] for a in AXES], angles, np.nan)
        sd_angles = np.where([observable[a] for a in AXES], sd_angles, np.nan)
        about = ", ".join(f"{x:.3g}" for x in free.tolist())
        warnings = (
            f"{source}: registration: the measured points lie on one line (straight shapes, no holes), "
            f"so the camera's rotation about it (direction {about} in the model frame) is not "
            f"determined: fixed at 0, and {', '.join(lost)} not reported (measure a bent shape or "
            "the cable holes to fix it)",
        )
    return Registration(
        rotation=rotation,
        translation_mm=translation,
        basis=f"all {count:,} points",
        angles_deg=angles,
        angles_sd_deg=sd_angles,
        translation_sd_mm=sd_shift,
        observable=observable,
        warnings=warnings,
        rms_mm=float(np.sqrt(np.mean(np.sum(residuals**2, axis=1)))),
    )
