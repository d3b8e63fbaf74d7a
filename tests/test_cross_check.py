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


def slsqp_profile(robot, phi_deg, pull, steps=4):
    """docs/model.md solved literally: per segment, in the frame of disk k+1's undeformed pose."""
    phi = np.radians(phi_deg)
    la = np.sqrt(robot.l0**2 + (2 * robot.a * np.sin(phi / 2)) ** 2)
    total = la.sum()
    frame, point = np.eye(3), np.zeros(3)
    points = [point]
    for k in range(robot.n):
        hole_k = robot.a * np.array([math.cos(phi[k]), -math.sin(phi[k]), 0.0])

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

            def length(w, target=target, hole_k=hole_k):
                q, chord = pose(w)
                return np.linalg.norm(robot.l0 * chord + robot.a * q[:, 0] - hole_k) - target

            w = minimize(
                objective,
                w,
                jac=lambda v: central_gradient(objective, v),
                method="SLSQP",
                constraints=[{"type": "eq", "fun": length, "jac": lambda v, f=length: central_gradient(f, v)}],
                options={"ftol": 1e-16, "maxiter": 500},
            ).x
        q, chord = pose(w)
        turned = frame @ np.array(
            [[math.cos(phi[k]), -math.sin(phi[k]), 0], [math.sin(phi[k]), math.cos(phi[k]), 0], [0, 0, 1]]
        )
        point = point + robot.l0 * turned @ chord
        frame = turned @ q
        points.append(point)
    return np.array(points)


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
