"""The calibration problem: measured points, the configurations they were measured at, and the
model's matching points at any parameter values (every solve through ``Spec.sweep_steps``), and
the camera pose that takes measured coordinates into the model's base frame. Numpy only."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..api.spec import Spec
from .parameters import Parameter, apply_parameters

__all__ = ["Points", "Pose", "Problem", "configuration_steps", "measured_points", "rotation_matrix"]


@dataclass(frozen=True)
class Points:
    """Every measured point a calibration fits: the backbone rows, then each cable's hole rows.

    configuration: (K,) int index into the configurations; disks: (K,) int; cables: (K,) str,
    "" for a backbone point, else the cable whose hole it is; xyz: (K, 3) mm, camera frame as
    read; lines: (K,) the file line of each.
    """

    configuration: np.ndarray
    disks: np.ndarray
    cables: np.ndarray
    xyz: np.ndarray
    lines: np.ndarray

    def __len__(self) -> int:
        return len(self.disks)


def measured_points(measured) -> Points:
    """The points of a measured file (measure.measured.Measured): backbone and every hole given.

    Parameters
    ----------
    measured : measure.measured.Measured

    Returns
    -------
    Points
        Rows whose coordinates are not all finite (a hole not seen) are left out.
    """
    parts = [("", measured.points)] + list(measured.holes.items())
    keep = [np.isfinite(xyz).all(axis=1) for _, xyz in parts]
    return Points(
        configuration=np.concatenate([measured.configuration[k] for k in keep]).astype(int),
        disks=np.concatenate([measured.disks[k] for k in keep]).astype(int),
        cables=np.concatenate(
            [np.full(int(k.sum()), name, dtype=object) for (name, _), k in zip(parts, keep, strict=True)]
        ),
        xyz=np.concatenate([xyz[k] for (_, xyz), k in zip(parts, keep, strict=True)]),
        lines=np.concatenate([measured.lines[k] for k in keep]).astype(int),
    )


def configuration_steps(measured, held: dict, tensions: dict) -> list[tuple[dict, dict]]:
    """Each configuration's (pulls_mm, tensions_N), with the cables held by ``-d``/``-t`` for all.

    Parameters
    ----------
    measured : measure.measured.Measured
    held : dict of str to float
        Pulls, mm, given on the command line for every configuration.
    tensions : dict of str to float
        Tensions, N, likewise.

    Returns
    -------
    list of (dict, dict)

    Raises
    ------
    InputError
        A cable the file gives an input for that is also given on the command line.
    """
    return [(dict(c.pulls_mm), dict(c.tensions_N)) for c in measured.with_held(held, tensions)]


def rotation_matrix(w) -> np.ndarray:
    """The rotation by the rotation vector ``w`` (Rodrigues).

    Parameters
    ----------
    w : array_like, shape (3,)
        Axis times angle, rad.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    w = np.asarray(w, dtype=float)
    angle = float(np.linalg.norm(w))
    k = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if angle < 1e-12:
        return np.eye(3) + k
    return np.eye(3) + np.sin(angle) / angle * k + (1 - np.cos(angle)) / angle**2 * (k @ k)


@dataclass(frozen=True)
class Pose:
    """A camera pose about a reference: registered = R(w) (R0 m + t0 - centre) + centre + t,
    with ``w`` (rad) and ``t`` (mm) the six fitted numbers; turning about ``centre`` (the points'
    centroid) keeps rotation and translation nearly uncorrelated."""

    rotation: np.ndarray
    translation_mm: np.ndarray
    centre: np.ndarray

    def apply(self, xyz: np.ndarray, w=(0.0, 0.0, 0.0), t=(0.0, 0.0, 0.0)) -> np.ndarray:
        """Measured points in the model's base frame.

        Parameters
        ----------
        xyz : numpy.ndarray, shape (K, 3)
            Camera coordinates, mm.
        w, t : array_like, shape (3,), optional
            The change of pose: a rotation vector (rad) about ``centre``, a translation (mm).

        Returns
        -------
        numpy.ndarray, shape (K, 3)
        """
        moved = xyz @ self.rotation.T + self.translation_mm - self.centre
        return moved @ rotation_matrix(w).T + self.centre + np.asarray(t)

    def moved(self, w, t) -> Pose:
        """The pose after the change (w, t), as a new reference.

        Parameters
        ----------
        w, t : array_like, shape (3,)

        Returns
        -------
        Pose
        """
        r = rotation_matrix(w)
        return Pose(
            r @ self.rotation, r @ (self.translation_mm - self.centre) + self.centre + np.asarray(t), self.centre
        )


class Problem:
    """The model's point for every measured one at given parameter values.

    Parameters
    ----------
    spec : api.Spec
        The robot as its file gives it.
    parameters : tuple of Parameter
    steps : list of (dict, dict)
        Each configuration's pulls and tensions (``configuration_steps``).
    points : Points
    model : str
        "kinematic" or "mechanics".
    elements : int, optional
        The rod's elements per segment.
    unloading : bool, optional
        The releasing branch (with friction).
    settings : rod.RodSettings, optional
    """

    #: Solves kept (the finite differences of one Jacobian come back to the same points).
    CACHED = 64

    def __init__(self, spec: Spec, parameters: tuple[Parameter, ...], steps, points: Points, model: str,
                 elements=None, unloading=False, settings=None) -> None:  # fmt: skip
        self.spec, self.parameters, self.steps, self.points = spec, parameters, steps, points
        self.model, self.elements, self.unloading, self.settings = model, elements, unloading, settings
        self.solves = 0
        self._cache: dict = {}

    def _shapes(self, values: tuple, configurations: tuple):
        key = (values, configurations)
        if key not in self._cache:
            spec = apply_parameters(self.spec, self.parameters, values)
            steps = [self.steps[i] for i in configurations]
            branch = "unloading" if self.unloading else "loading"
            shapes = spec.sweep_steps(
                steps,
                self.model,
                None,
                [branch] * len(steps),
                self.elements if self.model != "kinematic" else None,
                settings=self.settings,
            )
            self.solves += 1
            if len(self._cache) >= self.CACHED:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = (shapes.points, shapes.holes)
        return self._cache[key]

    def model_xyz(self, values, rows: np.ndarray) -> np.ndarray:
        """The model's points matching ``rows`` of the measured points.

        Parameters
        ----------
        values : array_like, shape (len(parameters),)
        rows : numpy.ndarray of int, shape (k,)
            Indices into ``points`` (repeats allowed).

        Returns
        -------
        numpy.ndarray, shape (k, 3)
            mm, base frame.
        """
        configs = self.points.configuration[rows]
        chosen = tuple(np.unique(configs).tolist())
        points, holes = self._shapes(tuple(float(v) for v in np.asarray(values, dtype=float)), chosen)
        at = np.searchsorted(np.asarray(chosen), configs)
        disks, cables = self.points.disks[rows], self.points.cables[rows]
        out = points[at, disks].copy()
        for name in set(cables.tolist()) - {""}:
            mine = cables == name
            out[mine] = holes[name][at[mine], disks[mine]]
        return out
