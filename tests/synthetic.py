"""Synthetic measurements for the calibration tests: a robot solved at known parameters through
the one path, seen by a camera turned and moved, with seeded noise; written as a measured file
or built as a Measured object."""

from __future__ import annotations

import dataclasses
from types import SimpleNamespace

import numpy as np

#: The camera of the tests: turned 10 degrees about (1, 2, 3), moved (40, -25, 300) mm.
AXIS, ANGLE_DEG, SHIFT_MM = np.array([1.0, 2.0, 3.0]), 10.0, np.array([40.0, -25.0, 300.0])


def rotation(axis, angle_deg: float) -> np.ndarray:
    """The rotation by ``angle_deg`` about ``axis`` (Rodrigues, written here apart from the package's)."""
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.radians(angle_deg)
    return np.eye(3) + np.sin(t) * kx + (1 - np.cos(t)) * kx @ kx


CAMERA = rotation(AXIS, ANGLE_DEG)  # model = CAMERA @ camera + SHIFT_MM


def truth_spec(spec, E=None, a=None, mu=None):
    """The spec at the true values (None: the file's)."""
    robot = spec.robot
    if E is not None:
        robot = dataclasses.replace(robot, E=E)
    if a is not None:
        robot = dataclasses.replace(robot, a=a)
    cables = spec.cables if mu is None else tuple(dataclasses.replace(c, friction=mu) for c in spec.cables)
    return dataclasses.replace(spec, robot=robot, cables=cables)


def measure(true_spec, cable, pulls, *, scale=1.0, offset=0.0, noise=0.0, seed=0, holes=True, camera=True,
            model="kinematic", elements=None, disks=None):  # fmt: skip
    """Measured points of ``cable`` pulled to each of ``pulls`` (as the motor reads them: the
    robot is solved at max(0, scale * pull - offset) by hand), every disk 1..n.

    Returns
    -------
    SimpleNamespace
        ``measured`` (a Measured in the several-cables form), ``rows`` (the CSV rows of the
        one-cable form: pull_mm, disk, x, y, z, hole x, y, z) and the true model points.
    """
    effective = [max(0.0, scale * p - offset) for p in pulls]
    shapes = true_spec.sweep_steps([({cable: e}, {}) for e in effective], model, elements=elements)
    rng = np.random.default_rng(seed)
    n = true_spec.robot.n
    chosen = list(range(1, n + 1)) if disks is None else list(disks)
    config, disk, points, hole = [], [], [], []
    for i in range(len(pulls)):
        for d in chosen:
            config.append(i)
            disk.append(d)
            points.append(shapes.points[i, d])
            hole.append(shapes.holes[cable][i, d])
    points, hole = np.array(points), np.array(hole)

    def seen(xyz):
        out = (xyz - SHIFT_MM) @ CAMERA if camera else xyz.copy()
        return out + rng.normal(0.0, noise, xyz.shape) if noise else out

    xyz, hole_xyz = seen(points), seen(hole)
    configurations = tuple({"pulls_mm": {cable: float(p)}, "tensions_N": {}} for p in pulls)
    fields = dict(
        source="synthetic.csv",
        configuration=np.array(config),
        disks=np.array(disk),
        points=xyz,
        holes={cable: hole_xyz} if holes else {},
        lines=np.arange(len(config)) + 2,
    )
    measured = _measured(configurations, fields)
    rows = [[pulls[c], d, *p, *h] for c, d, p, h in zip(config, disk, xyz.tolist(), hole_xyz.tolist(), strict=True)]
    return SimpleNamespace(measured=measured, rows=rows, model_points=points, model_holes=hole)


def _measured(configurations, fields):
    from cablebot.measure.measured import Configuration, Measured

    return Measured(configurations=tuple(Configuration(**c) for c in configurations), **fields)


def csv_text(rows, holes=True) -> str:
    """The one-cable measured file of ``rows``."""
    header = "pull_mm,disk,x_mm,y_mm,z_mm" + (",cable_x_mm,cable_y_mm,cable_z_mm" if holes else "")
    lines = [header] + [
        ",".join(f"{v:.6f}" if i != 1 else str(v) for i, v in enumerate(r[: 8 if holes else 5])) for r in rows
    ]
    return "\n".join(lines) + "\n"
