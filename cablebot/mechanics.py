"""The elastic-rod model beside the kinematic one (MECHANICS.md).

A Kirchhoff rod (no shear, no stretch) of length L0, clamped at the base, carries the disks at
s_k = k L0 / n. Its strain energy is U = 1/2 int EI (u1^2 + u2^2) + GJ u3^2 ds with
GJ = EI / (1 + nu). The cable is inextensible and frictionless, straight between holes, fixed
at the tip disk: a pull delta fixes only its total length inside the robot,
sum_k |h_{k+1} - h_k| = La - delta. The shape makes U stationary under that constraint (on
the natural branch, by continuation in the pull); the multiplier is the cable tension T.

Discretisation: m elements per segment, each with constant curvature u_i (body frame), so
disk frames are products of exp(h [u_i]); each element is a straight link of length h along
the mean of its two end tangents (the midpoint rule). With m = 1 and straight routing this is
exactly MODEL.md's arc.

Solver: Newton's method on the KKT system in the 3 n m curvatures and the multiplier. The
energy's gradient and Hessian and the cable length's gradient are analytic (the gradient
with respect to element i is the moment, about the element's end, of the cable's unit
forces on the holes beyond it); the cable length's Hessian is the central difference of its
analytic gradient, all directions at once. Newton's method then converges fast to the
tolerance on the exact residual. Energies and tensions are in units of EI (tension in
1/mm^2, energy in 1/mm) unless the robot gives E and backbone_diameter (then N and N mm).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import InputError, SolverError
from .kinematics import Shape, check_pulls
from .model import Robot, Routing, cable_segment_lengths

#: Elements per segment by default: the tip is converged to 0.01 mm on the paper's routings
#: (bench/bench_mechanics.py shows the study).
DEFAULT_ELEMENTS = 20
#: Newton's method: KKT residual accepted (mm for the cable length; stationarity relative to
#: the energy gradient), iterations per continuation step, and the largest pull step, mm.
_TOL = 1e-10
_MAX_ITER = 60
#: The quasi-Newton iteration hands over to full Newton when an iteration shrinks the error
#: by less than this factor.
_SLOW_CONTRACTION = 0.5
_PULL_STEP = 10.0
_FD_STEP = 1e-7


@dataclass(frozen=True)
class RodProfile(Shape):
    """The rod's shape at one pull: fields as Profile (disks 0..n) plus the cable tension and
    the elastic energy (``tension_unit``, ``energy_unit`` say in what) and the total cable
    length residual, mm."""

    robot: Robot
    routing: Routing
    pull_mm: float
    points: np.ndarray
    holes: np.ndarray
    frames: np.ndarray
    tension: float
    energy: float
    tension_unit: str
    energy_unit: str
    length_residual_mm: float
    elements_per_segment: int
    iterations: int
    curvatures: np.ndarray

    @property
    def max_residual_mm(self) -> float:
        """The cable-length residual (the rod constrains only the total length), mm."""
        return abs(self.length_residual_mm)



def _hat(v):
    """Skew matrices [v]x of vectors (..., 3) -> (..., 3, 3)."""
    z = np.zeros(v.shape[:-1])
    return np.stack([np.stack([z, -v[..., 2], v[..., 1]], -1), np.stack([v[..., 2], z, -v[..., 0]], -1),
                     np.stack([-v[..., 1], v[..., 0], z], -1)], -2)


def _so3_coefficients(theta):
    """sin t / t, (1 - cos t) / t^2, (t - sin t) / t^3, with series near zero."""
    small = theta < 1e-4
    t = np.where(small, 1.0, theta)
    t2 = theta * theta
    a = np.where(small, 1 - t2 / 6 + t2 * t2 / 120, np.sin(t) / t)
    b = np.where(small, 0.5 - t2 / 24 + t2 * t2 / 720, (1 - np.cos(t)) / t**2)
    c = np.where(small, 1 / 6 - t2 / 120 + t2 * t2 / 5040, (t - np.sin(t)) / t**3)
    return a, b, c


class _Rod:
    """The discretised rod of one robot and routing: geometry and the cable length's gradient."""

    def __init__(self, robot: Robot, routing: Routing, m: int) -> None:
        self.robot, self.m = robot, m
        self.count = robot.n * m
        self.h = robot.L0 / self.count
        alpha = np.concatenate([[0.0], np.cumsum(routing.phi_rad)])
        self.mu = np.stack([np.cos(alpha), np.sin(alpha), np.zeros_like(alpha)], axis=1)  # (n+1, 3)
        self.stiffness = np.array([1.0, 1.0, 1.0 / (1.0 + robot.nu)])  # EI = 1
        self.k_diag = np.tile(self.h * self.stiffness, self.count)  # the energy's Hessian, (3N,)
        # element i's end is node i+1; the first disk at or beyond it
        self.first_disk = -(-(np.arange(self.count) + 1) // m)

    def shape(self, u):
        """Frames (B, N+1, 3, 3), nodes (B, N+1, 3), chord sums s (B, N, 3) from curvatures (B, N, 3)."""
        batch = u.shape[0]
        phi = self.h * u
        theta = np.sqrt((phi * phi).sum(-1))
        a, b, _ = _so3_coefficients(theta)
        k = _hat(phi)
        q = np.eye(3) + a[..., None, None] * k + b[..., None, None] * (k @ k)  # (B, N, 3, 3)
        frames = np.empty((batch, self.count + 1, 3, 3))
        frames[:, 0] = np.eye(3)
        for i in range(self.count):
            frames[:, i + 1] = frames[:, i] @ q[:, i]
        t = frames[..., 2]
        s = t[:, :-1] + t[:, 1:]
        c = s / np.linalg.norm(s, axis=-1, keepdims=True)
        nodes = np.concatenate([np.zeros((batch, 1, 3)), np.cumsum(self.h * c, axis=1)], axis=1)
        return frames, nodes, s, c

    def holes(self, frames, nodes):
        disks = np.arange(self.robot.n + 1) * self.m
        return nodes[:, disks] + self.robot.a * np.einsum("bkij,kj->bki", frames[:, disks], self.mu)

    def length_and_gradient(self, u):
        """Cable length (B,) and its gradient (B, N, 3) with respect to the curvatures."""
        frames, nodes, s, c = self.shape(u)
        holes = self.holes(frames, nodes)
        d = np.diff(holes, axis=1)
        dn = np.linalg.norm(d, axis=-1)
        e = d / dn[..., None]
        zero = np.zeros_like(e[:, :1])
        g = np.concatenate([zero, e], axis=1) - np.concatenate([e, zero], axis=1)  # dC/dH_k, (B, n+1, 3)
        s0 = np.cumsum(g[:, ::-1], axis=1)[:, ::-1]  # sums over disks k and beyond
        s1 = np.cumsum(np.cross(holes, g)[:, ::-1], axis=1)[:, ::-1]
        big_g, big_s1 = s0[:, self.first_disk], s1[:, self.first_disk]  # (B, N, 3)
        end = nodes[:, 1:]
        moment = big_s1 - np.cross(end, big_g)
        proj = big_g - c * (c * big_g).sum(-1, keepdims=True)
        w = moment + np.cross(frames[:, 1:, :, 2], self.h / np.linalg.norm(s, axis=-1, keepdims=True) * proj)
        phi = self.h * u
        theta = np.sqrt((phi * phi).sum(-1))
        _, b, cc = _so3_coefficients(theta)
        k = _hat(phi)
        jr = np.eye(3) - b[..., None, None] * k + cc[..., None, None] * (k @ k)
        body = np.einsum("bnji,bnj->bni", frames[:, 1:], w)  # R_{i+1}^T W_i
        grad = self.h * np.einsum("bnji,bnj->bni", jr, body)  # h J_r^T R^T W
        return dn.sum(axis=1), grad

    def residual(self, u, lam, target):
        """KKT residual (3N+1,), its error measure, and the cable length's gradient (3N,)."""
        length, grad = self.length_and_gradient(u[None])
        g0 = grad[0].ravel()
        grad_u = self.k_diag * u.ravel()
        residual = np.concatenate([grad_u + lam * g0, [length[0] - target]])
        n3 = 3 * self.count
        error = max(np.abs(residual[:n3]).max() / (1e-12 + np.abs(grad_u).max() + abs(lam) * np.abs(g0).max()),
                    abs(residual[n3]))
        return residual, error, g0

    def jacobian(self, u, lam, g0):
        """KKT Jacobian: the energy's Hessian, lam times the forward difference of the cable
        length's analytic gradient (all 3N directions in one batch), and the gradient itself."""
        n3 = 3 * self.count
        shifted = u[None] + _FD_STEP * np.eye(n3).reshape(n3, self.count, 3)
        _, grad = self.length_and_gradient(shifted)
        hess_c = (grad.reshape(n3, n3) - g0[None]) / _FD_STEP
        jac = np.zeros((n3 + 1, n3 + 1))
        jac[:n3, :n3] = np.diag(self.k_diag) + lam * 0.5 * (hess_c + hess_c.T)
        jac[:n3, n3] = jac[n3, :n3] = g0
        return jac


def solve_rod(robot: Robot, routing: Routing, pull_mm: float, elements_per_segment: int = DEFAULT_ELEMENTS,
              start: tuple | None = None) -> RodProfile:
    """The rod's shape at one pull (mm); see the module doc. ``start`` = (pull, curvatures,
    multiplier) of a solved state to continue from (a sweep's previous pull)."""
    return solve_rod_pulls(robot, routing, [pull_mm], elements_per_segment, start)[0]


def solve_rod_pulls(robot: Robot, routing: Routing, pulls_mm, elements_per_segment: int = DEFAULT_ELEMENTS,
                    start: tuple | None = None) -> list[RodProfile]:
    """Rod shapes at ascending pulls (mm), each continued from the one before (warm starts)."""
    routing.check(robot)
    pulls = check_pulls(pulls_mm)
    if np.any(np.diff(pulls) < 0):
        raise InputError("pulls for the mechanics model must be in ascending order", field="pull")
    if elements_per_segment < 1:
        raise InputError(f"{elements_per_segment} is not a number of elements (>= 1)", field="elements")
    rod = _Rod(robot, routing, elements_per_segment)
    total = float(cable_segment_lengths(robot, routing).sum())
    pull, u, lam = (0.0, np.zeros((rod.count, 3)), 0.0) if start is None else start
    history = [(pull, u, lam)]
    results = []
    for target_pull in pulls:
        steps = max(1, math.ceil((target_pull - pull) / _PULL_STEP - 1e-12))
        iterations = 0
        for p in np.linspace(pull, target_pull, steps + 1)[1:]:
            u0, lam0 = u, lam
            if len(history) >= 2 and history[-1][0] != history[-2][0]:  # secant predictor
                (p1, u1, l1), (p2, u2, l2) = history[-2], history[-1]
                t = (p - p2) / (p2 - p1)
                u0, lam0 = u2 + t * (u2 - u1), l2 + t * (l2 - l1)
            u, lam, its = _newton(rod, u0, lam0, total - p, p)
            iterations += its
            history = [history[-1], (p, u, lam)]  # the secant needs the last two
        pull = target_pull
        results.append(_profile(rod, robot, routing, target_pull, u, lam, total, iterations))
    return results


def _newton(rod: _Rod, u, lam, target, pull):
    """Solve the KKT system at one pull from (u, lam). First a quasi-Newton iteration whose
    Hessian is the energy's (diagonal, so every step costs one gradient): the cable length's
    curvature times the tension is small against the rod's stiffness, so it contracts fast.
    Where it contracts slowly, Newton's method with the full Hessian finishes the job."""
    k_diag = rod.k_diag
    previous = math.inf
    for it in range(_MAX_ITER + 1):
        residual, error, g0 = rod.residual(u, lam, target)
        if error <= _TOL:
            return u, lam, it
        if error > _SLOW_CONTRACTION * previous:
            break
        previous = error
        r_u, r_c = residual[:-1], residual[-1]
        hg = g0 / k_diag
        d_lam = (r_c - hg @ r_u) / (hg @ g0)
        u = u - ((r_u + g0 * d_lam) / k_diag).reshape(u.shape)
        lam = lam + d_lam
    for it2 in range(_MAX_ITER + 1):
        residual, error, g0 = rod.residual(u, lam, target)
        if error <= _TOL:
            return u, lam, it + it2
        step = np.linalg.solve(rod.jacobian(u, lam, g0), -residual)
        u = u + step[:-1].reshape(u.shape)
        lam = lam + step[-1]
    raise SolverError(f"the rod did not converge at a pull of {pull:g} mm (KKT residual {error:.3g}); "
                      "try a smaller pull or more elements per segment")


def _profile(rod, robot, routing, pull, u, lam, total, iterations) -> RodProfile:
    frames, nodes, _, _ = rod.shape(u[None])
    holes = rod.holes(frames, nodes)[0]
    disks = np.arange(robot.n + 1) * rod.m
    length = float(np.linalg.norm(np.diff(holes, axis=0), axis=1).sum())
    energy = float(0.5 * rod.h * (rod.stiffness * u * u).sum())
    ei = robot.bending_stiffness
    scale, t_unit, e_unit = (1.0, "EI/mm^2", "EI/mm") if ei is None else (ei, "N", "N mm")
    return RodProfile(robot=robot, routing=routing, pull_mm=float(pull), points=nodes[0, disks], holes=holes,
                      frames=frames[0, disks], tension=float(lam) * scale, energy=energy * scale,
                      tension_unit=t_unit, energy_unit=e_unit, length_residual_mm=length - (total - pull),
                      elements_per_segment=rod.m, iterations=iterations, curvatures=u)


def contrast(robot: Robot, routing: Routing, pulls_mm, elements_per_segment: int = DEFAULT_ELEMENTS):
    """The kinematic model against the elastic rod at every pull (mm): the kinematic profiles,
    the rod profiles, and per pull the largest distance between their backbone points and
    between their cable holes, the tip distance, each as mm and as % of the kinematic tip
    deflection, and the rod's cable tension."""
    from .kinematics import solve_pulls

    pulls = np.sort(check_pulls(pulls_mm))
    kin = solve_pulls(robot, routing, pulls)
    rods = solve_rod_pulls(robot, routing, pulls, elements_per_segment)
    rows = []
    for i, (pull, rod) in enumerate(zip(pulls, rods, strict=True)):
        deflection = float(kin.deflection_mm[i])
        backbone = float(np.linalg.norm(rod.points - kin.points[i], axis=1).max())
        holes = float(np.linalg.norm(rod.holes - kin.holes[i], axis=1).max())
        tip = float(np.linalg.norm(rod.tip - kin.tip[i]))

        def pct(value, deflection=deflection):
            return 100.0 * value / deflection if deflection > 1e-9 else None

        rows.append({"pull_mm": float(pull), "max_distance_mm": backbone, "max_hole_distance_mm": holes,
                     "tip_distance_mm": tip, "kinematic_deflection_mm": deflection,
                     "pct_of_deflection": pct(backbone), "hole_pct_of_deflection": pct(holes),
                     "tip_pct_of_deflection": pct(tip), "tension": rod.tension, "tension_unit": rod.tension_unit})
    return [kin.profile(i) for i in range(len(kin))], rods, rows
