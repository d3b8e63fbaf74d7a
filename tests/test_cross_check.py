"""An independent, deliberately simple solver of the same model (scipy SLSQP), written apart from
cablebot's: rotation-vector unknowns, numerical derivatives, its own composition. It must agree
with cablebot's Newton solver to 1e-6 mm on random routings."""

import math

import numpy as np
import pytest
from scipy.optimize import minimize
from scipy.spatial.transform import Rotation

from cablebot import Robot, solve

E1, E2, E3 = np.eye(3)


def angle(p, q):
    return math.atan2(np.linalg.norm(np.cross(p, q)), p @ q)


def central_gradient(fun, w, h=1e-7):
    return np.array([(fun(w + h * e) - fun(w - h * e)) / (2 * h) for e in np.eye(3)])


def rot_z(t):
    return np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])


def slsqp_profile(robot, phi_deg, pull, steps=4, holes=False):
    """docs/model.md solved literally: per segment, in the frame of disk k+1's undeformed pose.

    Per-disk geometry as docs/model.md gives it: segment k of length l0_k from disk k's hole at
    radius a_k to disk k+1's at a_{k+1}, disk k's holes turned by its offset o_k; the cable
    lengths la_k are measured between the undeformed holes, placed here from their angles.
    """
    phi = np.radians(phi_deg)
    lengths, radii = robot.segment_lengths_mm, robot.hole_radii_mm
    offsets = np.radians(robot.hole_offsets_deg)
    theta = offsets + np.concatenate([[0.0], np.cumsum(phi)])  # the cable's hole in every disk
    z = np.concatenate([[0.0], np.cumsum(lengths)])
    rest = np.stack([radii * np.cos(theta), radii * np.sin(theta), z], axis=1)
    la = np.linalg.norm(np.diff(rest, axis=0), axis=1)
    total = la.sum()
    frame, point = rot_z(offsets[0]), np.zeros(3)
    points, cable = [point], [point + radii[0] * frame[:, 0]]
    for k in range(robot.n):
        turn = theta[k + 1] - theta[k]  # the hole's turn from disk k to disk k+1
        hole_k = radii[k] * np.array([math.cos(turn), -math.sin(turn), 0.0])

        def pose(w):
            q = Rotation.from_rotvec(w).as_matrix()
            chord = (E3 + q[:, 2]) / np.linalg.norm(E3 + q[:, 2])
            return q, chord

        def objective(w):  # scaled: SLSQP's ftol is absolute, and this sharpens the optimum
            q, _ = pose(w)
            return 1e4 * (angle(E1, q[:, 0]) ** 2 + angle(E2, q[:, 1]) ** 2)

        w = np.zeros(3)
        for s in np.linspace(0, 1, steps + 1)[1:]:  # continuation from zero pull
            target = la[k] * (1 - s * pull / total)

            def length(w, target=target, hole_k=hole_k, k=k):
                q, chord = pose(w)
                return np.linalg.norm(lengths[k] * chord + radii[k + 1] * q[:, 0] - hole_k) - target

            w = minimize(
                objective,
                w,
                jac=lambda v: central_gradient(objective, v),
                method="SLSQP",
                constraints=[{"type": "eq", "fun": length, "jac": lambda v, f=length: central_gradient(f, v)}],
                options={"ftol": 1e-16, "maxiter": 500},
            ).x
        q, chord = pose(w)
        turned = frame @ rot_z(turn)
        point = point + lengths[k] * turned @ chord
        frame = turned @ q
        points.append(point)
        cable.append(point + radii[k + 1] * frame[:, 0])
    return (np.array(points), np.array(cable)) if holes else np.array(points)


CASES = [  # (robot, routing, pull): random routings, fixed seeds so failures reproduce
    (Robot(180, 9, 8, 12), None, 12.0),
    (Robot(120, 5, 6, 8), None, 9.0),
    (Robot(60, 4, 10, 6), None, 7.0),
]


#: SLSQP takes seconds a case (the third's about 10 s: the wide holes converge slowly): the first
#: case in the fast set, the others in the slow one.
@pytest.mark.parametrize("case", [0, pytest.param(1, marks=pytest.mark.slow), pytest.param(2, marks=pytest.mark.slow)])
def test_newton_agrees_with_an_independent_slsqp_solution(case):
    robot, _, pull = CASES[case]
    rng = np.random.default_rng(100 + case)
    max_k = (robot.holes - 1) // 2
    phi = [int(k) * 360 / robot.holes for k in rng.integers(-max_k, max_k + 1, robot.n)]
    reference = slsqp_profile(robot, phi, pull)
    profile = solve(robot, robot.routing(phi), pull)
    assert np.abs(profile.points - reference).max() < 1e-6
    assert np.abs(profile.points[-1] - np.array([0, 0, robot.L0])).max() > 1.0  # a real deformation
