"""The discretised rod (docs/mechanics.md, "Discretisation and solution"): shape, equilibrium residual and its
analytic Jacobian. Numpy only.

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

import numpy as np

_SERIES = 0.1  # below this rotation angle (rad), series for the exp-map coefficients


def hat(v):
    """Skew matrices [v]x of vectors (..., 3) -> (..., 3, 3)."""
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def _coefficients(theta):
    """sin t/t, (1 - cos t)/t^2, (t - sin t)/t^3 and the last two's derivatives over t."""
    small = theta < _SERIES
    t = np.where(small, 1.0, theta)
    q = theta * theta
    a = np.where(small, 1 - q / 6 * (1 - q / 20 * (1 - q / 42)), np.sin(t) / t)
    b = np.where(small, 0.5 - q / 24 * (1 - q / 30 * (1 - q / 56)), (1 - np.cos(t)) / t**2)
    c = np.where(small, 1 / 6 - q / 120 * (1 - q / 42 * (1 - q / 72)), (t - np.sin(t)) / t**3)
    db = np.where(small, -1 / 12 + q / 180 - q * q / 6720, (t * np.sin(t) - 2 * (1 - np.cos(t))) / t**4)
    dc = np.where(small, -1 / 60 + q / 1260 - q * q / 60480, (t * (1 - np.cos(t)) - 3 * (t - np.sin(t))) / t**5)
    return a, b, c, db, dc


def _cross(a, b):
    """Cross product of (..., 3) arrays (faster than np.cross for small arrays)."""
    return np.stack([a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1], a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]], axis=-1)


class Shape:
    """The rod's shape at curvatures u (N, 3): frames R (N+1, 3, 3), tangents t (N+1, 3),
    link directions c (N, 3) with |s| = |t_j + t_{j+1}|, nodes p (N+1, 3), Omega (N, 3, 3), and
    the exp-map data for the Jacobian."""

    def __init__(self, grid: Grid, u: np.ndarray) -> None:
        self.u = u
        phi = grid.h * u
        theta = np.sqrt((phi * phi).sum(-1))
        a, b, c, self.db, self.dc = _coefficients(theta)
        k = hat(phi)
        k2 = k @ k
        q = np.eye(3) + a[:, None, None] * k + b[:, None, None] * k2
        frames = q.copy()  # prefix products R_{j+1} = Q_0 ... Q_j by doubling: log2(N) steps
        shift = 1
        while shift < len(frames):
            frames[shift:] = frames[:-shift] @ frames[shift:]
            shift *= 2
        self.frames = np.concatenate([np.eye(3)[None], frames])
        self.t = self.frames[:, :, 2]
        s = self.t[:-1] + self.t[1:]
        self.s_norm = np.sqrt((s * s).sum(-1))
        self.c = s / self.s_norm[:, None]
        self.p = np.concatenate([np.zeros((1, 3)), np.cumsum(grid.h * self.c, axis=0)])
        self.phi, self.b, self.cc = phi, b, c
        jr = np.eye(3) - b[:, None, None] * k + c[:, None, None] * k2
        self.omega = grid.h * (frames @ jr)
        holes = grid.disk_nodes
        self.holes = self.p[holes][None] + np.einsum("kij,ckj->cki", self.frames[holes], grid.mu)  # (C, n+1, 3)
        d = np.diff(self.holes, axis=1)
        self.chord = np.sqrt((d * d).sum(-1))  # (C, n)
        self.e = d / self.chord[..., None]

    def lengths(self, grid: Grid) -> np.ndarray:
        """Each cable's length inside the robot (sum of its chords up to its end disk), (C,) mm."""
        return (self.chord * grid.passes).sum(axis=1)


class Grid:
    """One robot's rod with C cables: hole angles (C, n+1) rad in the disk frames, each cable's
    end disk, m elements per segment; stiffness in units of EI."""

    def __init__(self, robot, angles: np.ndarray, last_disks, m: int) -> None:
        self.robot, self.m, self.n = robot, m, robot.n
        self.count = robot.n * m
        self.h = robot.L0 / self.count
        self.stiffness = np.array([1.0, 1.0, 1.0 / (1.0 + robot.nu)])
        self.k_diag = np.tile(self.h * self.stiffness, self.count)
        angles = np.atleast_2d(angles)
        self.mu = robot.a * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=-1)
        self.last = np.asarray(last_disks, dtype=int)
        self.disk_nodes = np.arange(self.n + 1) * m
        self.passes = np.arange(self.n)[None] < self.last[:, None]  # (C, n): cable passes segment k
        inner = np.arange(m)
        self._in_lower = np.kron(inner[:, None] > inner[None], np.ones((3, 3), dtype=bool))[None]
        self.straight = Shape(self, np.zeros((self.count, 3)))
        self.rest_lengths = self.straight.lengths(self)

    def cable_point_forces(self, shape: Shape, tensions: np.ndarray) -> np.ndarray:
        """The gradient of sum T L over each cable's holes, (C, n+1, 3), from the tension of every
        chord (C, n): a chord of tension tau pulls its ends together, phi = tau e at its distal
        hole and -tau e at its proximal one. Segment tensions that differ along a cable (friction)
        enter here; the Jacobian below assumes them constant along each cable."""
        f = (tensions * self.passes)[..., None] * shape.e
        zero = np.zeros_like(f[:, :1])
        return np.concatenate([zero, f], axis=1) - np.concatenate([f, zero], axis=1)

    def moments(self, shape: Shape, hole_phi: np.ndarray, node_phi: np.ndarray):
        """For S load sets: phi at the holes (S, C, n+1, 3) and at the nodes (S, N+1, 3) (at p)
        -> w (S, N, 3), the sum of phi beyond each element (S, N, 3), and the suffix sums of
        X x phi and of phi per node (for the Jacobian)."""
        nodes = self.disk_nodes
        xf = _cross(shape.holes, hole_phi).sum(axis=1)  # (S, n+1, 3)
        f = hole_phi.sum(axis=1)
        big_xf = _cross(shape.p, node_phi)
        big_f = node_phi.copy()
        big_xf[:, nodes] += xf
        big_f[:, nodes] += f
        suffix_xf = np.cumsum(big_xf[:, ::-1], axis=1)[:, ::-1][:, 1:]  # beyond element j: nodes >= j+1
        suffix_f = np.cumsum(big_f[:, ::-1], axis=1)[:, ::-1][:, 1:]
        q = shape.p[1:]
        proj = suffix_f - shape.c * (shape.c * suffix_f).sum(-1, keepdims=True)
        w = suffix_xf - _cross(q, suffix_f) + _cross(shape.t[1:], (self.h / shape.s_norm)[:, None] * proj)
        return w, suffix_f

    def project(self, shape: Shape, w):
        """Omega_j^T w_j for (S, N, 3) -> (S, N, 3)."""
        return np.einsum("nji,snj->sni", shape.omega, w)

    def jacobian(self, shape: Shape, hole_phi, node_phi, moment, tensions):
        """d r / d u, (3N, 3N), for the total loads: phi at the holes (C, n+1, 3) and nodes
        (N+1, 3), the dead tip moment (3,) and every chord's tension (C, n) (one per cable)."""
        h, n_el, m = self.h, self.count, self.m
        w, big_f = self.moments(shape, hole_phi[None], node_phi[None])
        w, big_f = w[0] - moment, big_f[0]
        q = shape.p[1:]
        nodes = self.disk_nodes
        # S_j = sum beyond j of [X][phi] = phi X^T - (X . phi) I
        outer = np.einsum("cki,ckj->kji", shape.holes, hole_phi)
        dots = (shape.holes * hole_phi).sum(-1).sum(0)
        node_outer = np.einsum("ni,nj->nji", shape.p, node_phi)
        node_dots = (shape.p * node_phi).sum(-1)
        node_outer[nodes] += outer
        node_dots[nodes] += dots
        eye = np.eye(3)
        big_s = node_outer - node_dots[:, None, None] * eye
        # chord stiffness of the proximal part: T |d| [e]^T [e] = T |d| (I - e e^T), at its proximal node
        tau = tensions * self.passes
        y = (tau * shape.chord)[..., None, None] * (eye - np.einsum("cki,ckj->ckij", shape.e, shape.e))
        big_y = np.zeros((n_el + 1, 3, 3))
        big_y[nodes[:-1]] += y.sum(axis=0)
        big_s = np.cumsum(big_s[::-1], axis=0)[::-1][1:]
        big_y = np.cumsum(big_y[::-1], axis=0)[::-1][1:]
        hat_f, hat_q, hat_t = hat(big_f), hat(q), hat(shape.t[1:])
        scale = (h / shape.s_norm)[:, None, None]
        proj = eye - np.einsum("ni,nj->nij", shape.c, shape.c)
        b_hat = scale * hat_t @ proj
        c_mat = scale * proj @ hat_t
        f_q = hat_f @ hat_q
        lower = -hat(np.asarray(moment))[None] + big_s - hat_q @ hat_f + b_hat @ hat_f + big_y
        upper = np.swapaxes(big_s, 1, 2) - f_q + hat_f @ c_mat + big_y
        # the diagonal: t_{j+1} turns under u_j while t_j stays (Delta), and J_r changes
        pf = np.einsum("nij,nj->ni", proj, big_f)
        cf = (shape.c * big_f).sum(-1)
        tpf = _cross(shape.t[1:], pf)
        inner = cf[:, None, None] * eye + np.einsum("ni,nj->nij", shape.c, big_f)
        delta = scale * (np.einsum("ni,nj->nij", tpf, shape.c) @ hat_t / shape.s_norm[:, None, None]
                         + hat(pf) @ hat_t + hat_t @ inner @ proj @ hat_t / shape.s_norm[:, None, None])
        diag = hat(w) + np.swapaxes(big_s, 1, 2) - f_q + delta + big_y
        om = shape.omega
        om_t = np.swapaxes(om, 1, 2)
        # a chord's stiffness across its segment and the elements before it (V), and inside it (W)
        seg = np.arange(n_el) // m
        x_a = shape.holes[:, seg + 1]  # (C, N, 3): each element's segment's distal hole
        lever = hat(x_a - q[None]) + c_mat[None]  # (C, N, 3, 3)
        tau_el = tau[:, seg]
        e_el = shape.e[:, seg]
        v = -np.einsum("cn,cnij,cnjk->nik", tau_el, hat(e_el), lever)
        proj_e = np.eye(3) - np.einsum("cni,cnj->cnij", e_el, e_el)
        wmat = (np.sqrt(np.abs(tau_el) / shape.chord[:, seg]))[..., None, None] * proj_e @ lever @ om[None]
        wseg = wmat.reshape(len(tau), self.n, m, 3, 3)
        signed = np.sign(tau_el).reshape(len(tau), self.n, m)[..., None, None] * wseg  # a tension may be < 0 mid-Newton
        blocks = np.einsum("csaji,csbjk->saibk", signed, wseg).reshape(self.n, 3 * m, 3 * m)
        # inside each segment: the semi-separable parts without V, and the diagonal blocks
        rows_in = (om_t @ lower).reshape(self.n, 3 * m, 3)
        cols_in = (upper @ om).reshape(self.n, m, 3, 3).transpose(0, 2, 1, 3).reshape(self.n, 3, 3 * m)
        om_cols = om.reshape(self.n, m, 3, 3).transpose(0, 2, 1, 3).reshape(self.n, 3, 3 * m)
        om_rows = om_t.reshape(self.n, 3 * m, 3)
        mask = self._in_lower
        blocks += np.where(mask, rows_in @ om_cols, 0.0) + np.where(mask[0].T, om_rows @ cols_in, 0.0)
        body = np.einsum("nji,nj->ni", shape.frames[1:], w)
        dblocks = om_t @ diag @ om + h * h * self._jr_derivative(shape, body)
        idx = np.arange(m)
        view = blocks.reshape(self.n, m, 3, m, 3)
        view[:, idx, :, idx, :] += dblocks.reshape(self.n, m, 3, 3).transpose(1, 0, 2, 3)
        blocks += np.diag(self.k_diag[:3 * m])[None]
        # between segments: row j, column k < j: Omega_j^T (E_j + V_j^T) Omega_k; k > j: Omega_j^T (F_k + V_k) Omega_k
        rows = om_t @ (lower + np.swapaxes(v, 1, 2))
        cols = (upper + v) @ om
        return Jacobian(blocks, rows, om, om_t, cols)

    @staticmethod
    def _jr_derivative(shape: Shape, body):
        """d (J_r(phi)^T b) / d phi at fixed b, (N, 3, 3)."""
        phi, b, c = shape.phi, shape.b[:, None, None], shape.cc[:, None, None]
        pxb = _cross(phi, body)
        ppb = _cross(phi, pxb)
        pb = (phi * body).sum(-1)[:, None, None]
        eye = np.eye(3)
        return (shape.db[:, None, None] * np.einsum("ni,nj->nij", pxb, phi) - b * hat(body)
                + shape.dc[:, None, None] * np.einsum("ni,nj->nij", ppb, phi)
                + c * (pb * eye + np.einsum("ni,nj->nij", phi, body) - 2 * np.einsum("ni,nj->nij", body, phi)))


class Jacobian:
    """d r / d u with its structure: ``blocks`` (n, 3m, 3m), the dense Jacobian inside each
    segment; between segments, row block j, column block k of another segment is
    rows[j] @ omega[k] when k < j and omega_t[j] @ cols[k] when k > j (all (N, 3, 3)). So
    J = blockdiag(blocks) + U V^T with U of rank 6 per segment (block diagonal) and V of rank
    6 per segment: solved by the Woodbury identity with one small dense system of 6 n."""

    def __init__(self, blocks, rows, omega, omega_t, cols) -> None:
        self.blocks, self.rows, self.omega, self.omega_t, self.cols = blocks, rows, omega, omega_t, cols
        n, mm = blocks.shape[:2]
        self.n, self.size = n, n * mm
        m = mm // 3
        self._u = np.concatenate([rows.reshape(n, mm, 3), omega_t.reshape(n, mm, 3)], axis=2)  # (n, 3m, 6)
        # V^T x: a_s = sum over segments before s of omega x, c_s = sum over segments after s of cols x
        self._om = omega.reshape(n, m, 3, 3).transpose(0, 2, 1, 3).reshape(n, 3, mm)
        self._cl = cols.reshape(n, m, 3, 3).transpose(0, 2, 1, 3).reshape(n, 3, mm)

    def _vt(self, y):
        """V^T y for y (n, 3m, r) -> (n, 6, r): the sums of the segments before and after."""
        a = np.einsum("sik,skr->sir", self._om, y)
        c = np.einsum("sik,skr->sir", self._cl, y)
        before = np.cumsum(a, axis=0) - a
        after = np.cumsum(c[::-1], axis=0)[::-1] - c
        return np.concatenate([before, after], axis=1)

    def solve(self, rhs, sign: bool = False):
        """J^{-1} rhs for rhs (3N, r) -> (3N, r); with ``sign``, also sets self.sign, the sign
        of det J (det of the blocks times det of the capacitance)."""
        n, mm = self.n, self.blocks.shape[1]
        r = rhs.shape[1]
        both = np.linalg.solve(self.blocks, np.concatenate([rhs.reshape(n, mm, r), self._u], axis=2))
        z, bu = both[..., :r], both[..., r:]  # B^-1 rhs, B^-1 U
        # capacitance I + V^T B^-1 U: column blocks of U are per segment
        cap = np.zeros((n, 6, n, 6))
        a = np.einsum("sik,skr->sir", self._om, bu)  # (n, 3, 6): segment t's contribution to later "before"
        c = np.einsum("sik,skr->sir", self._cl, bu)
        s_idx = np.arange(n)
        later = s_idx[:, None] > s_idx[None]  # row segment s, column segment t < s
        cap[:, :3] = np.where(later[:, None, :, None], a.transpose(1, 0, 2)[None], 0.0)
        cap[:, 3:] = np.where(later.T[:, None, :, None], c.transpose(1, 0, 2)[None], 0.0)
        cap = cap.reshape(6 * n, 6 * n) + np.eye(6 * n)
        vz = self._vt(z).reshape(6 * n, r)
        x = z - np.einsum("skq,sqr->skr", bu, np.linalg.solve(cap, vz).reshape(n, 6, r))
        if sign:
            self.sign = float(np.prod(np.linalg.slogdet(self.blocks)[0]) * np.linalg.slogdet(cap)[0])
        return x.reshape(n * mm, r)

    def dense(self):
        """The whole Jacobian (3N, 3N) (for checks and the stability test)."""
        n, mm = self.n, self.blocks.shape[1]
        count = n * mm // 3
        seg = np.repeat(np.arange(n), mm)
        rows = self.rows.reshape(3 * count, 3)
        om_cols = self.omega.transpose(1, 0, 2).reshape(3, 3 * count)
        om_rows = self.omega_t.reshape(3 * count, 3)
        cols = self.cols.transpose(1, 0, 2).reshape(3, 3 * count)
        out = np.where(seg[:, None] > seg[None], rows @ om_cols, 0.0)
        out += np.where(seg[:, None] < seg[None], om_rows @ cols, 0.0)
        for s in range(n):
            out[s * mm:(s + 1) * mm, s * mm:(s + 1) * mm] = self.blocks[s]
        return out
