"""The discretised rod (docs/mechanics.md, "Discretisation and solution"): its loads, equilibrium
residual and analytic Jacobian (the shape itself is in shape.py). Numpy only.

N = n m elements of length h, each with a constant body curvature u_j, so frame j+1 is
R_j exp(h [u_j]); link j is a straight piece of length h along c_j, the mean of the tangents
t_j and t_{j+1} (the midpoint rule). Disk k is node k m.

Every load acts at a point X attached to a node (a hole, a disk centre, a backbone node) and
is given as phi_X, the gradient of its potential (-f for a dead force f; for a cable the
tension of each chord times its unit vectors, see ``cable_point_forces``). Moving element j
rotates everything beyond node j+1 by omega = Omega_j du_j (Omega_j = h R_{j+1} J_r(h u_j)),
about p_{j+1}, and moves p_{j+1} itself through c_j. So the residual of element j is

    r_j = K h u_j + Omega_j^T (w_j - M),
    w_j = sum_{X beyond j} (X - p_{j+1}) x phi_X + (h/|s_j|) t_{j+1} x (P_j Phi_j),

with Phi_j the sum of phi beyond, P_j = I - c_j c_j^T and M the dead tip moment, which enters
by virtual work (M . omega), not as an energy. The Jacobian of r is assembled analytically:
with the phi frozen it has the form Omega_j^T E_j Omega_k below the block diagonal and
Omega_j^T F_k Omega_k above it (three columns per element: semi-separable), and the cables'
chord stiffness T/|d| (I - e e^T) adds the same forms plus dense blocks inside each segment
(a chord couples only the elements of its own segment with each other): a band of segment
blocks on the diagonal. The tip moment makes the Jacobian unsymmetric.
"""

from __future__ import annotations

from functools import cached_property

import numpy as np

from .linear import Jacobian
from .shape import Shape, exp_map_coefficients
from .vectors import EYE, cross, dot, hat, outer, per_element


class Grid:
    """One robot's rod with C cables: hole angles (C, n+1) rad in the disk frames, each cable's
    end disk, m elements per segment; stiffness in units of EI."""

    def __init__(self, robot, angles: np.ndarray, last_disks, m: int) -> None:
        self.robot, self.m, self.n = robot, m, robot.n
        self.count = robot.n * m
        # one element length, or (unequal spacing) each segment's l0_k / m for its m elements
        self.h = robot.L0 / self.count if robot.spacing_mm is None else np.repeat(robot.segment_lengths_mm / m, m)
        self.stiffness = np.array([1.0, 1.0, 1.0 / (1.0 + robot.nu)])
        if robot.spacing_mm is None:
            self.k_diag = np.tile(self.h * self.stiffness, self.count)
        else:
            self.k_diag = (per_element(self.h, 2) * self.stiffness).ravel()
        angles = np.atleast_2d(angles)
        radii = robot.a if isinstance(robot.a, float) else robot.hole_radii_mm[None, :, None]
        self.mu = radii * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=-1)
        self.last = np.asarray(last_disks, dtype=int)
        self.disk_nodes = np.arange(self.n + 1) * m
        self.passes = np.arange(self.n)[None] < self.last[:, None]  # (C, n): cable passes segment k
        inner = np.arange(m)
        self._seg = np.arange(self.count) // m
        self._in_lower = np.kron(inner[:, None] > inner[None], np.ones((3, 3), dtype=bool))[None]
        self.between = np.setdiff1d(np.arange(self.count + 1), self.disk_nodes)  # the nodes that are not disks
        self._asked: tuple[np.ndarray, bool] | None = None  # at_disks's last array and answer
        self.straight = Shape(self, np.zeros((self.count, 3)))
        self.rest_lengths = self.straight.lengths(self)

    def at_disks(self, node_phi: np.ndarray) -> bool:
        """Whether the dead loads ``node_phi`` (N+1, 3) act at the disks only; the answer for the
        last array asked about is kept (a model's loads are asked about at every residual).

        Parameters
        ----------
        node_phi : numpy.ndarray, shape (N+1, 3)

        Returns
        -------
        bool
        """
        if self._asked is None or self._asked[0] is not node_phi or node_phi.flags.writeable:
            self._asked = (node_phi, not node_phi[self.between].any())
        return self._asked[1]

    @cached_property
    def unloaded(self) -> Jacobian:
        """The unloaded rod's Jacobian K (diagonal), built once: every solve from the straight robot starts on it."""
        return Jacobian.diagonal(self.k_diag, self.n)

    def cable_point_forces(self, shape: Shape, tensions: np.ndarray) -> np.ndarray:
        """The gradient of sum T L over each cable's holes, from the tension of every chord.

        A chord of tension tau puts +tau e at its distal hole and -tau e at its proximal one.
        Segment tensions that differ along a cable (friction) enter here; the Jacobian below assumes
        them constant along each cable.

        Parameters
        ----------
        shape : Shape
        tensions : numpy.ndarray, shape (C, n)
            Each chord's tension (units of EI, or 1 for unit loads).

        Returns
        -------
        numpy.ndarray, shape (C, n+1, 3)
        """
        f = (tensions * self.passes)[..., None] * shape.e
        out = np.zeros((len(f), self.n + 1, 3))
        out[:, 1:] = f
        out[:, :-1] -= f
        return out

    def moments(self, shape: Shape, hole_phi: np.ndarray, node_phi: np.ndarray):
        """w and Phi of S load sets: phi at the holes and at the nodes.

        Parameters
        ----------
        shape : Shape
        hole_phi : numpy.ndarray, shape (S, C, n+1, 3)
        node_phi : numpy.ndarray, shape (S, N+1, 3)
            At the nodes p.

        Returns
        -------
        w : numpy.ndarray, shape (S, N, 3)
        Phi : numpy.ndarray, shape (S, N, 3)
            The sum of phi beyond each element.
        """
        big_xf = cross(shape.p, node_phi)
        big_f = node_phi.copy()
        big_xf[:, self.disk_nodes] += cross(shape.holes, hole_phi).sum(axis=1)
        big_f[:, self.disk_nodes] += hole_phi.sum(axis=1)
        return self.beyond(shape, big_xf, big_f)

    def beyond(self, shape: Shape, big_xf: np.ndarray, big_f: np.ndarray):
        """w and Phi from each node's X x phi and phi, summed over the points beyond each element.

        Parameters
        ----------
        shape : Shape
        big_xf, big_f : numpy.ndarray, shape (S, N+1, 3)

        Returns
        -------
        w, Phi : numpy.ndarray, shape (S, N, 3)
        """
        suffix_xf = np.cumsum(big_xf[:, ::-1], axis=1)[:, ::-1][:, 1:]  # beyond element j: nodes >= j+1
        suffix_f = np.cumsum(big_f[:, ::-1], axis=1)[:, ::-1][:, 1:]
        return self._w(shape, suffix_xf, suffix_f)

    def unit_loads(self, shape: Shape) -> np.ndarray:
        """Each cable's length gradient on ``shape``: the generalised forces of its unit tension,
        kept on the shape (the straight one serves every solve).

        The hole loads of a unit tension from disk i on sum to the chord entering disk i, e_{i-1}
        at hole i (the others cancel in pairs, and each chord's own moment d x e is zero); loads
        at the disks only, so the ones beyond element j are those from disk seg(j) + 1 on.

        Parameters
        ----------
        shape : Shape

        Returns
        -------
        numpy.ndarray, shape (C, N, 3)
            Omega^T w.
        """
        # one cable: its one force set through Shape.generalised (products with constant bases, no
        # (N, 6, 3) force map); several: one product per segment with the elements' force maps, whose
        # cost hardly grows with the cables
        if shape.unit is None and len(self.passes) == 1:
            entering = (self.passes[..., None] * shape.e).repeat(self.m, axis=1)  # (C, N, 3): element j's is seg(j)'s
            arm = shape.holes[:, 1:, None] - shape.p[1:].reshape(self.n, self.m, 3)  # hole seg(j) + 1 about p_{j+1}
            shape.unit = shape.generalised(arm.reshape(-1, 3), entering[0])[None]
        elif shape.unit is None:  # each cable's (6,) sums beyond a segment times its elements' (6, 3m) maps
            suffix = self.unit_suffix(shape)[:, 1:]
            g = suffix.transpose(1, 0, 2) @ self.segment_maps(shape)
            shape.unit = g.transpose(1, 0, 2).reshape(len(suffix), self.count, 3)
        return shape.unit

    def segment_maps(self, shape: Shape) -> np.ndarray:
        """The elements' force maps (``Shape.force_map``) by segment, kept on the shape: loads at the
        disks beyond a segment act on all its elements through one (6,) sum.

        Parameters
        ----------
        shape : Shape

        Returns
        -------
        numpy.ndarray, shape (n, 6, 3m)
        """
        if shape.maps is None:  # written in place by element: (n, 6, m, 3) seen as (n, m, 6, 3)
            n, m = self.n, self.m
            maps = np.empty((n, 6, m, 3))
            by_element = maps.transpose(0, 2, 1, 3)
            omega = shape.omega.reshape(n, m, 3, 3)
            by_element[:, :, :3] = omega
            by_element[:, :, 3:] = np.swapaxes(shape.moment_map, 1, 2).reshape(n, m, 3, 3) @ omega
            shape.maps = maps.reshape(n, 6, 3 * m)
        return shape.maps

    def disk_loads(self, shape: Shape, phi: np.ndarray, moment: np.ndarray) -> np.ndarray:
        """The generalised forces Omega^T (w - M) of loads at the disks and a tip moment.

        Parameters
        ----------
        shape : Shape
        phi : numpy.ndarray, shape (n+1, 3)
            phi at each disk's centre.
        moment : numpy.ndarray, shape (3,)
            The tip moment (virtual work).

        Returns
        -------
        numpy.ndarray, shape (N, 3)
        """
        beyond = self._dead_beyond(shape, phi, moment)
        return (beyond[:, None] @ self.segment_maps(shape))[:, 0].reshape(self.count, 3)

    def _dead_beyond(self, shape: Shape, phi: np.ndarray, moment: np.ndarray) -> np.ndarray:
        """(n, 6): for segment s, the sums of X x phi and phi over its disks s+1 on, less the
        tip moment from the first three."""
        sums = np.empty((self.n + 1, 6))
        sums[:, :3] = cross(shape.p[self.disk_nodes], phi)
        sums[:, 3:] = phi
        beyond = np.cumsum(sums[:0:-1], axis=0)[::-1]
        beyond[:, :3] -= moment
        return beyond

    def unit_suffix(self, shape: Shape) -> np.ndarray:
        """The sums over the disks from each on of X x phi and phi of each cable's hole loads at
        unit tension (see ``unit_loads``), kept on the shape (several cables' residual and the
        Jacobian there both need them).

        Parameters
        ----------
        shape : Shape

        Returns
        -------
        numpy.ndarray, shape (C, n+1, 6)
        """
        if shape.suffix is None:
            entering = self.passes[..., None] * shape.e
            suffix = np.zeros(self.passes.shape[:1] + (self.n + 1, 6))
            suffix[:, 1:, :3] = cross(shape.holes[:, 1:], entering)
            suffix[:, 1:, 3:] = entering
            shape.suffix = suffix
        return shape.suffix

    def loads_at_disks(self, shape: Shape, phi: np.ndarray, moment: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``unit_loads`` and ``disk_loads`` together: the cables' and the dead loads' sums beyond
        each segment through its force maps in one product (a residual of several cables needs both).

        Parameters
        ----------
        shape : Shape
        phi : numpy.ndarray, shape (n+1, 3)
            phi at each disk's centre.
        moment : numpy.ndarray, shape (3,)
            The tip moment (virtual work).

        Returns
        -------
        unit : numpy.ndarray, shape (C, N, 3)
            As ``unit_loads`` (kept on the shape).
        dead : numpy.ndarray, shape (N, 3)
            As ``disk_loads``.
        """
        if shape.unit is not None or len(self.passes) == 1:
            return self.unit_loads(shape), self.disk_loads(shape, phi, moment)
        c = len(self.passes)
        stacked = np.empty((self.n, c + 1, 6))  # by segment: each cable's sums, then the dead loads'
        stacked[:, :c] = self.unit_suffix(shape)[:, 1:].transpose(1, 0, 2)
        stacked[:, c] = self._dead_beyond(shape, phi, moment)
        g = stacked @ self.segment_maps(shape)  # (n, C+1, 3m)
        shape.unit = g[:, :c].transpose(1, 0, 2).reshape(c, self.count, 3)
        return shape.unit, g[:, c].reshape(self.count, 3)

    def disk_moments(self, shape: Shape, suffix: np.ndarray):
        """w and Phi of loads at the disks from their suffix sums (``unit_loads``).

        Parameters
        ----------
        shape : Shape
        suffix : numpy.ndarray, shape (n+1, 6)

        Returns
        -------
        w, Phi : numpy.ndarray, shape (N, 3)
        """
        at = suffix[self._seg + 1]
        return at[:, :3] + (shape.moment_map @ at[:, 3:, None])[..., 0], at[:, 3:]

    @staticmethod
    def _w(shape: Shape, suffix_xf, suffix_f):
        """w_j (S, N, 3) from the suffix sums of X x phi and phi beyond each element; and Phi:
        w_j = suffix_xf_j - p_{j+1} x Phi_j + (h/|s_j|) t_{j+1} x (P_j Phi_j)."""
        w = suffix_xf + np.matmul(suffix_f.transpose(1, 0, 2), np.swapaxes(shape.moment_map, 1, 2)).transpose(1, 0, 2)
        return w, suffix_f

    def project(self, shape: Shape, w):
        """Omega_j^T w_j for every element.

        Parameters
        ----------
        shape : Shape
        w : numpy.ndarray, shape (S, N, 3)

        Returns
        -------
        numpy.ndarray, shape (S, N, 3)
        """
        return np.matmul(w.transpose(1, 0, 2), shape.omega).transpose(1, 0, 2)

    def jacobian(self, shape: Shape, hole_phi, node_phi, moment, tensions, totals=None):
        """d r / d u for the total loads.

        Parameters
        ----------
        shape : Shape
        hole_phi : numpy.ndarray, shape (C, n+1, 3)
            phi at the holes.
        node_phi : numpy.ndarray, shape (N+1, 3)
            phi at the nodes.
        moment : numpy.ndarray, shape (3,)
            The dead tip moment.
        tensions : numpy.ndarray, shape (C, n)
            Every chord's tension (one per cable), units of EI.
        totals : tuple of two numpy.ndarray, shape (N, 3), optional
            (w - M, Phi) of these loads when the caller has them (the residual's ``moments``), else
            computed here.

        Returns
        -------
        linear.Jacobian
            (3N, 3N), in block form.
        """
        h, n, m = self.h, self.n, self.m
        if not (np.any(hole_phi) or np.any(node_phi) or np.any(moment) or np.any(tensions)):
            return self.unloaded  # the straight start: J = K exactly
        if totals is None:
            w, big_f = self.moments(shape, hole_phi[None], node_phi[None])
            w, big_f = w[0] - moment, big_f[0]
        else:
            w, big_f = totals
        q, t1, c, om = shape.p[1:], shape.t[1:], shape.c, shape.omega
        tau = tensions * self.passes
        # Z_j = S_j + Y_j, summed over the nodes beyond element j: S of the loads,
        # [X][phi] = phi X^T - (X . phi) I, and Y of the chords' stiffness of the proximal part,
        # T |d| [e]^T [e] = T |d| (I - e e^T), at its proximal node; Y is symmetric, so Z^T = S^T + Y
        te = (tau * shape.chord)[..., None] * shape.e  # (C, n, 3)
        pad = np.zeros_like(te[:, :1])
        left = np.concatenate([hole_phi, -np.concatenate([te, pad], axis=1)])
        right = np.concatenate([shape.holes, np.concatenate([shape.e, pad], axis=1)])
        disk = left.transpose(1, 2, 0) @ right.transpose(1, 0, 2)  # sum over the cables of left right^T
        dots = -dot(shape.holes, hole_phi).sum(0)
        dots[:-1] += (tau * shape.chord).sum(0)
        disk.reshape(-1, 9)[:, ::4] += dots[:, None]
        if node_phi.any():
            big_z = outer(node_phi, shape.p)
            big_z.reshape(-1, 9)[:, ::4] -= dot(shape.p, node_phi)[:, None]
            big_z[self.disk_nodes] += disk
            big_z = np.cumsum(big_z[::-1], axis=0)[::-1][1:]
        else:  # loads at the disks only: the sums beyond element j are those from disk seg(j) + 1 on
            big_z = np.cumsum(disk[::-1], axis=0)[::-1][self._seg + 1]
        hat_f, hat_q = hat(big_f), hat(q)
        scale = (h / shape.s_norm)[:, None, None]
        txc = shape.txc
        b_hat = shape.b_hat  # scale [t] P, P = I - c c^T
        f_q = hat_f @ hat_q
        bf = b_hat @ hat_f
        upper = np.swapaxes(big_z, 1, 2) - f_q + np.swapaxes(bf, 1, 2)  # Z^T - [F][q] + scale [F] P [t]
        lower = np.swapaxes(upper, 1, 2) - hat(np.asarray(moment))[None]
        # the diagonal: t_{j+1} turns under u_j while t_j stays (Delta), and J_r changes; it is
        # [w] + Z^T - [F][q] + Delta, less ``upper`` (added to the diagonal blocks with the upper part)
        cf = dot(c, big_f)
        pf = big_f - cf[:, None] * c
        tpf = cross(t1, pf)
        inv_s = 1.0 / shape.s_norm[:, None]
        tt = dot(t1, t1)
        ratio = cf[:, None] * inv_s
        a_vec = np.empty((len(c), 3, 3))  # columns: delta = sum_i a_i b_i^T
        a_vec[..., 0], a_vec[..., 1], a_vec[..., 2] = ratio * txc - tpf * inv_s, -txc * inv_s, t1
        b_vec = np.empty((len(c), 3, 3))
        b_vec[:, 0], b_vec[:, 1], b_vec[:, 2] = txc, tpf, pf + ratio * t1
        delta = a_vec @ b_vec
        delta.reshape(-1, 9)[:, ::4] -= (dot(pf, t1) + cf * tt * inv_s[:, 0])[:, None]
        delta *= scale
        body = (w[:, None] @ shape.frames[1:])[:, 0]  # R_{j+1}^T w_j
        dblocks = np.swapaxes(om, 1, 2) @ (hat(w) + delta - np.swapaxes(bf, 1, 2)) @ om + per_element(
            h * h, 3
        ) * self._jr_derivative(shape, body)
        dblocks.reshape(-1, 9)[:, ::4] += self.k_diag.reshape(-1, 3)
        # a chord's stiffness across its segment and the elements before it (V), and inside it
        # (W), through the lever of its distal hole x_cs about p_{j+1} as link j turns:
        # [x_cs] - Q_j, Q_j = [p_{j+1}] + b_hat_j^T. Cables without tension add nothing.
        om_t = np.swapaxes(om, 1, 2)
        seg = self._seg
        live = np.flatnonzero(tau.any(axis=1))
        tau_l, e_l, hat_x = tau[live], shape.e[live], hat(shape.holes[live, 1:])  # (L, n), (L, n, 3), (L, n, 3, 3)
        q_map = hat_q + np.swapaxes(b_hat, 1, 2)
        te = tau_l[..., None] * e_l
        v = hat(te.sum(axis=0))[seg] @ q_map - (hat(te) @ hat_x).sum(axis=0)[seg]
        # W_{c,a} = g_cs P_cs ([x_cs] Omega_a - Q_a Omega_a) for the elements a of segment s; its
        # rows (cable, j) and columns (a, k) make x (n, 3L, 3m)
        om_cols = om.reshape(n, m, 3, 3).transpose(0, 2, 1, 3).reshape(n, 3, 3 * m)
        qo_cols = (q_map @ om).reshape(n, m, 3, 3).transpose(0, 2, 1, 3).reshape(n, 3, 3 * m)
        gain = np.sqrt(np.abs(tau_l) / shape.chord[live])[..., None, None]
        x = (gain * (EYE - outer(e_l, e_l))) @ (hat_x @ om_cols[None] - qo_cols[None])
        x = x.transpose(1, 0, 2, 3).reshape(n, 3 * len(live), 3 * m)
        signed = x * np.repeat(np.sign(tau_l).T, 3, axis=1)[..., None]  # a tension may be < 0 mid-Newton
        # inside each segment: the semi-separable parts without V (the upper part also on the
        # diagonal blocks, where dblocks has it subtracted), the chords' part, and the diagonal
        # blocks; written in place (fresh arrays of this size cost page faults)
        rows_in = (om_t @ lower).reshape(n, 3 * m, 3)
        cols_in = (upper @ om).reshape(n, m, 3, 3).transpose(0, 2, 1, 3).reshape(n, 3, 3 * m)
        blocks = om_t.reshape(n, 3 * m, 3) @ cols_in
        part = rows_in @ om_cols
        np.copyto(blocks, part, where=self._in_lower)
        blocks += np.matmul(np.swapaxes(signed, 1, 2), x, out=part)
        view = blocks.reshape(n, m, 3, m, 3)
        idx = np.arange(m)
        view[:, idx, :, idx, :] += dblocks.reshape(n, m, 3, 3).transpose(1, 0, 2, 3)
        # between segments: row j, column k < j: Omega_j^T (E_j + V_j^T) Omega_k; k > j: Omega_j^T (F_k + V_k) Omega_k
        rows = om_t @ (lower + np.swapaxes(v, 1, 2))
        cols = (upper + v) @ om
        return Jacobian(blocks, rows, om, om_t, cols)

    @staticmethod
    def _jr_derivative(shape: Shape, body):
        """d (J_r(phi)^T b) / d phi at fixed b, (N, 3, 3).

        With J_r(phi)^T b = b + beta phi x b + gamma phi x (phi x b) (beta, gamma of theta = |phi|):
        the coefficients' derivatives along phi, and -beta [b] + gamma ((phi . b) I + phi b^T)
        - 2 gamma b phi^T from the cross products; phi x (phi x b) = (phi . b) phi - theta^2 b.
        """
        phi, b, c = shape.phi, shape.b, shape.cc
        db, dc = exp_map_coefficients(shape.theta, slice(3, 5))
        pb = dot(phi, body)
        pxb = cross(phi, body)
        ppb = pb[:, None] * phi - (shape.theta * shape.theta)[:, None] * body
        left = np.empty((len(phi), 3, 2))
        left[..., 0] = db[:, None] * pxb + dc[:, None] * ppb - 2 * c[:, None] * body
        left[..., 1] = c[:, None] * phi
        right = np.empty((len(phi), 2, 3))
        right[:, 0], right[:, 1] = phi, body
        out = left @ right - b[:, None, None] * hat(body)
        out.reshape(-1, 9)[:, ::4] += (c * pb)[:, None]
        return out
