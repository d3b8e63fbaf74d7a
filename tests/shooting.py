"""An independent solver for the rod with cables and loads (docs/mechanics.md, "The shooting check for real robots"),
for the tests only: it shares nothing with cablebot.rod but the robot's numbers.

The Kirchhoff rod is integrated from the clamped base with the internal force n and moment m
(base frame) as unknowns: p' = R e3, R' = R [u], u = K^-1 R^T m, n' = -w (the backbone's
weight per length), m' = -p' x n. At disk k the jumps are n(s_k+) = n(s_k-) - F_k and m(s_k+) =
m(s_k-) - sum (x - p_k) x f over the forces f at points x of disk k: every cable passing k adds
T_{i,k} e_{i,k} - T_{i,k-1} e_{i,k-1} at its hole (only -T_{i,K-1} e_{i,K-1} at its end disk
K), plus the disk's weight and point forces at its centre, and the tip disk the tip force and
moment; past the tip n = m = 0. A cable's chords e_{i,k} join holes of consecutive disks, so
the force at disk k depends on disk k+1: the disk poses are unknowns too (multiple shooting),
each matched to the pose the integration reaches. The tension of every chord comes from a
``law(e, motor)`` (constant along a cable, or the capstan law of friction), so friction reuses
this solver. Held cables add their motor tension as an unknown and their length as an equation.
Newton's method with a finite-difference Jacobian (all columns integrated as one batch, RK4
with fixed steps), continued from the straight robot.
"""

from __future__ import annotations

import math

import numpy as np

STEPS = 32  # RK4 steps per segment: the tip moves by < 1e-7 mm from 32 to 96 on the test cases


def _hat(v):
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def _cross(a, b):
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def _rotation(v):
    """Rodrigues: rotation matrices of rotation vectors (..., 3)."""
    angle = np.sqrt((v * v).sum(-1))[..., None, None]
    k = _hat(v)
    small = angle < 1e-4
    a = np.where(small, 1 - angle**2 / 6, np.sin(angle) / np.where(small, 1, angle))
    b = np.where(small, 0.5 - angle**2 / 24, (1 - np.cos(angle)) / np.where(small, 1, angle) ** 2)
    return np.eye(3) + a * k + b * (k @ k)


def constant_law(e, motor):
    """Frictionless: every chord of cable i at its motor tension. e (B, C, n, 3), motor (B, C)."""
    return np.repeat(motor[..., None], e.shape[2], axis=-1)


def capstan_law(mu, sign):
    """Capstan losses at the intermediate holes: T_k = T_{k-1} exp(sign mu theta_k), theta_k the
    angle between chords k-1 and k; sign -1 pulling, +1 releasing; mu (C,)."""
    mu = np.asarray(mu, dtype=float)

    def law(e, motor):
        cos = np.clip((e[..., 1:, :] * e[..., :-1, :]).sum(-1), -1.0, 1.0)
        sin = np.sqrt((_cross(e[..., 1:, :], e[..., :-1, :]) ** 2).sum(-1))
        theta = np.arctan2(sin, cos)  # (B, C, n-1): the turn at disks 1..n-1
        total = np.concatenate([np.zeros(theta.shape[:-1] + (1,)), np.cumsum(theta, axis=-1)], axis=-1)
        return motor[..., None] * np.exp(sign * mu[:, None] * total)

    return law


class Rod:
    """The robot's rod with its cables for the shooting solver.

    robot: a cablebot Robot (L0, n, a, holes, nu, E, backbone_diameter: only its numbers are
    used); cables: list of (start_hole, phi_deg per segment (n,), end_disk); loads: a cablebot
    Loads (its fields are read here); elsewhere everything in N and mm.
    """

    def __init__(self, robot, cables, loads=None) -> None:
        self.n, self.L0, self.a = robot.n, robot.L0, robot.a
        self.l = robot.L0 / robot.n
        d = robot.backbone_diameter
        self.ei = robot.E * math.pi * d**4 / 64
        self.stiff = np.array([self.ei, self.ei, self.ei / (1 + robot.nu)])
        step = 2 * math.pi / robot.holes
        angles = np.array(
            [start * step + np.concatenate([[0.0], np.cumsum(np.radians(phi))]) for start, phi, _ in cables]
        )  # (C, n+1)
        self.mu = self.a * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=-1)
        self.last = np.array([end for _, _, end in cables])
        self.passes = np.arange(self.n)[None] < self.last[:, None]  # (C, n)
        straight = self.mu + (np.arange(self.n + 1) * self.l)[None, :, None] * np.array([0, 0, 1.0])
        self.rest = (np.linalg.norm(np.diff(straight, axis=1), axis=-1) * self.passes).sum(1)
        self.tip_force = np.zeros(3)
        self.tip_moment = np.zeros(3)
        self.disk_force = np.zeros((self.n + 1, 3))
        self.w = np.zeros(3)  # backbone weight per length, N/mm
        if loads is not None:
            if loads.tip_force_N is not None:
                self.tip_force = np.array(loads.tip_force_N)
            if loads.tip_moment_Nmm is not None:
                self.tip_moment = np.array(loads.tip_moment_Nmm)
            for item in loads.disk_forces:
                self.disk_force[item.disk] += item.force_N
            if loads.gravity_m_s2 is not None:
                g = np.array(loads.gravity_m_s2) * 1e-3  # N per g
                self.disk_force[1:] += g * loads.disk_mass_g
                self.w = g * loads.backbone_mass_g / self.L0

    # -- the residual, for a batch of unknown vectors x (B, 3 + 9 n + held) -------------------
    # x: the force just past the base n0 (3), the moment at the start of every segment (3 n),
    # the pose of disks 1..n (position, rotation vector: 6 n), the held cables' motor tensions.

    def _unpack(self, x):
        b, n = len(x), self.n
        n0, m_start = x[:, :3], x[:, 3 : 3 + 3 * n].reshape(b, n, 3)
        poses = x[:, 3 + 3 * n : 3 + 9 * n].reshape(b, n, 6)
        p = np.concatenate([np.zeros((b, 1, 3)), poses[..., :3]], axis=1)  # (B, n+1, 3)
        r = np.concatenate([np.broadcast_to(np.eye(3), (b, 1, 3, 3)), _rotation(poses[..., 3:])], axis=1)
        return n0, m_start, p, r, x[:, 3 + 9 * n :]

    def chords(self, p, r):
        """Holes (B, C, n+1, 3), chord unit vectors and lengths (B, C, n(, 3)) of disk poses."""
        holes = p[:, None] + np.einsum("bkij,ckj->bcki", r, self.mu)
        d = np.diff(holes, axis=2)
        length = np.sqrt((d * d).sum(-1))
        return holes, d / length[..., None], length

    def residual(self, x, law, motor, held, targets, fraction=1.0):
        """Pose mismatches (6 n), moment jumps (3 n), the force past the tip (3), the held
        cables' length gaps; ``motor`` (C,) tensions of the cables not held (0: free), ``held``
        (C,) bool, ``targets`` (C,) their lengths."""
        n0, m_start, p, r, t_held = self._unpack(x)
        b, n = len(x), self.n
        mot = np.broadcast_to(np.asarray(motor, dtype=float), (b, len(self.last))).copy()
        mot[:, held] = t_held
        holes, e, length = self.chords(p, r)
        tau = law(e, mot) * self.passes  # (B, C, n)
        # cable forces at each hole: T_k e_k - T_{k-1} e_{k-1} (the end disk: only the second)
        f = np.zeros_like(holes)
        f[:, :, :-1] += tau[..., None] * e
        f[:, :, 1:] -= tau[..., None] * e
        force = f.sum(1) + fraction * self.disk_force  # (B, n+1, 3)
        moment = _cross(holes - p[:, None], f).sum(1)
        force[:, -1] += fraction * self.tip_force
        moment[:, -1] += fraction * self.tip_moment
        w = fraction * self.w
        # the force at the start of each segment: n0 less the disk forces and weight before it
        n_start = (
            n0[:, None]
            - np.concatenate([np.zeros((b, 1, 3)), np.cumsum(force[:, 1:n], axis=1)], axis=1)
            - w * self.l * np.arange(n)[:, None]
        )
        pos, rot, m_end = self._segments(p[:, :-1], r[:, :-1], m_start, n_start, w)
        rel = np.swapaxes(r[:, 1:], -1, -2) @ rot
        turn = 0.5 * np.stack(
            [rel[..., 2, 1] - rel[..., 1, 2], rel[..., 0, 2] - rel[..., 2, 0], rel[..., 1, 0] - rel[..., 0, 1]], axis=-1
        )
        after = m_end - moment[:, 1:]  # the moment past each disk: the next segment's, 0 past the tip
        jump = after - np.concatenate([m_start[:, 1:], np.zeros((b, 1, 3))], axis=1)
        tip = n_start[:, -1] - w * self.l - force[:, -1]
        lengths = (length * self.passes).sum(-1)
        return np.concatenate(
            [
                (pos - p[:, 1:]).reshape(b, -1),
                turn.reshape(b, -1),
                jump.reshape(b, -1),
                tip,
                (lengths - targets)[:, held],
            ],
            axis=1,
        )

    def _segments(self, pos, rot, m, n_start, w):
        """RK4 along every segment at once: (p, R, m) (B, n, ...) with n(s) = n_start - w s."""
        h = self.l / STEPS

        def rhs(s, rot_, m_):
            t = rot_[..., 2]
            u = (rot_ * m_[..., :, None]).sum(-2) / self.stiff  # R^T m
            return t, rot_ @ _hat(u), -_cross(t, n_start - w * s)

        s = 0.0
        for _ in range(STEPS):
            k1 = rhs(s, rot, m)
            k2 = rhs(s + h / 2, rot + h / 2 * k1[1], m + h / 2 * k1[2])
            k3 = rhs(s + h / 2, rot + h / 2 * k2[1], m + h / 2 * k2[2])
            k4 = rhs(s + h, rot + h * k3[1], m + h * k3[2])
            pos = pos + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            rot = rot + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            m = m + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2])
            s += h
        return pos, rot, m

    # -- Newton and continuation -------------------------------------------------------------

    def straight(self, held):
        x = np.zeros(3 + 9 * self.n + int(np.sum(held)))
        x[3 + 3 * self.n : 3 + 9 * self.n].reshape(self.n, 6)[:, 2] = np.arange(1, self.n + 1) * self.l
        return x

    def newton(self, x, *args, tol=1e-10, iterations=40):
        for _ in range(iterations):
            f = self.residual(x[None], *args)[0]
            if np.abs(f).max() < tol:
                return x
            eps = 1e-7 * np.maximum(1.0, np.abs(x))
            jac = ((self.residual(x[None] + np.diag(eps), *args) - f) / eps[:, None]).T
            dx = np.linalg.solve(jac, -f)
            size = 1.0
            while size > 1e-3:  # halve the step until the residual falls
                if np.abs(self.residual((x + size * dx)[None], *args)[0]).max() < np.abs(f).max():
                    break
                size /= 2
            x = x + size * dx
        raise RuntimeError(f"shooting did not converge: residual {np.abs(f).max():.3g}")

    def solve(self, pulls=None, tensions=None, law=constant_law, steps=4, laws=None):
        """The equilibrium with the cables in ``pulls`` ({index: mm}) held (taut, or slack when
        their tension would be negative), those in ``tensions`` ({index: N}) pulled, under the
        loads; pulls, tensions, loads (and, with ``laws(fraction)``, the tension law) ramped
        from the straight robot in ``steps``. Returns a dict: points (n+1, 3), frames
        (n+1, 3, 3), holes (C, n+1, 3), tau (C, n) chord tensions, motor (C,) tensions, taut
        (C,) bool, lengths (C,) paths and rest (C,) the straight robot's paths, mm."""
        pulls, tensions = pulls or {}, tensions or {}
        c = len(self.last)
        held = np.zeros(c, dtype=bool)
        held[list(pulls)] = True
        delta, motor = np.zeros(c), np.zeros(c)
        for i, v in pulls.items():
            delta[i] = v
        for i, v in tensions.items():
            motor[i] = v
        taut = held & (delta > 0)
        body = 3 + 9 * self.n
        x = self.straight(taut)
        previous = None
        for j in range(1, steps + 1):
            s = j / steps
            for _ in range(2 * c + 1):  # complementarity: a held cable is taut with T >= 0, or slack
                guess = x if previous is None else 2 * x - previous  # secant predictor
                args = (law if laws is None else laws(s), s * motor, taut, self.rest - s * delta, s)
                new = self.newton(guess, *args)
                _, _, p, r, _ = self._unpack(new[None])
                lengths = (self.chords(p, r)[2][0] * self.passes).sum(-1)
                stretched = held & ~taut & (lengths > self.rest - s * delta + 1e-9)
                full = np.zeros(c)
                full[taut] = new[body:]
                if (full >= 0).all() and not stretched.any():
                    break
                if (full < 0).any():
                    taut[np.argmin(full)] = False  # the most negative goes slack
                else:
                    taut[np.argmax(np.where(stretched, lengths, -np.inf))] = True
                x, previous = np.concatenate([new[:body], full[taut]]), None
            else:
                raise RuntimeError("shooting: no consistent set of taut cables")
            previous, x = x, new
        _, _, p, r, t_held = self._unpack(x[None])
        mot = motor.copy()
        mot[taut] = t_held[0]
        holes, e, length = self.chords(p, r)
        final = law if laws is None else laws(1.0)
        return {
            "points": p[0],
            "frames": r[0],
            "holes": holes[0],
            "tau": (final(e, mot[None]) * self.passes)[0],
            "motor": mot,
            "taut": taut,
            "lengths": (length[0] * self.passes).sum(-1),
            "rest": self.rest,
        }
