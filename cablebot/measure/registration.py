"""Rigid registration of measured (camera) coordinates onto the model's base frame: the
least-squares rotation and translation (Kabsch), fixed on the zero-pull points when they can."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class Registration:
    """The rigid transform taking measured coordinates into the model's base frame:
    model = rotation @ measured + translation_mm. ``basis`` says which points fixed it."""

    rotation: np.ndarray
    translation_mm: np.ndarray
    basis: str

    @property
    def angle_deg(self) -> float:
        """The rotation's angle, degrees."""
        return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(self.rotation) - 1) / 2))))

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


def fit_registration(xyz, pulls, model_xyz, source: str) -> Registration:
    """The rigid transform of the measured points onto the model's: on the zero-pull points
    when they fix it (not all on one line), else on all points.

    Parameters
    ----------
    xyz : numpy.ndarray, shape (K, 3)
        Measured points, mm, camera coordinates.
    pulls : numpy.ndarray, shape (K,)
        Each point's pull, mm.
    model_xyz : numpy.ndarray, shape (K, 3)
        The model's matching points, mm.
    source : str
        The measurement file, for the error.

    Returns
    -------
    Registration

    Raises
    ------
    InputError
        Fewer than three points.
    """
    zero = pulls == 0
    spread = np.linalg.svd(xyz[zero] - xyz[zero].mean(axis=0), compute_uv=False) if zero.sum() >= 3 else [0]
    use, basis = (
        (zero, "zero-pull points")
        if len(spread) >= 2 and spread[1] > 1e-6 * max(spread[0], 1)
        else (np.ones(len(xyz), bool), "all points")
    )
    if use.sum() < 3:
        raise InputError("registration needs at least three measured points", source=source)
    rotation, shift = rigid_transform(xyz[use], model_xyz[use])
    return Registration(rotation=rotation, translation_mm=shift, basis=basis)
