"""The discretised rod's shape (docs/mechanics.md, "Discretisation and solution"): frames, nodes
and holes from the curvatures, and the exp-map coefficients the Jacobian needs. Numpy only.

N = n m elements of length h, each with a constant body curvature u_j, so frame j+1 is
R_j exp(h [u_j]); link j is a straight piece of length h along c_j, the mean of the tangents
t_j and t_{j+1} (the midpoint rule). Disk k is node k m.
"""

from __future__ import annotations

from functools import cached_property
from typing import Protocol

import numpy as np

from .vectors import EYE, cross, dot, hat, outer, per_element

_SERIES = 0.1  # below this rotation angle (rad), series for the exp-map coefficients


#: Taylor coefficients in t^2 of sin t/t, (1 - cos t)/t^2, (t - sin t)/t^3 and of the derivatives
#: over t of the last two, divided by t (rows: the five functions; columns: powers 0..3).
_TAYLOR = np.array(
    [
        [1, -1 / 6, 1 / 120, -1 / 5040],
        [1 / 2, -1 / 24, 1 / 720, -1 / 40320],
        [1 / 6, -1 / 120, 1 / 5040, -1 / 362880],
        [-1 / 12, 1 / 180, -1 / 6720, 0],
        [-1 / 60, 1 / 1260, -1 / 60480, 0],
    ]
)


def exp_map_coefficients(theta, rows: slice):
    """Of rotation angles t: sin t/t, (1 - cos t)/t^2, (t - sin t)/t^3 and the derivatives over
    t of the last two, divided by t; the ``rows`` of those five.

    Parameters
    ----------
    theta : numpy.ndarray, shape (N,)
        Rotation angles, rad.
    rows : slice
        Which of the five.

    Returns
    -------
    numpy.ndarray, shape (k, N)
    """
    powers = np.empty((4,) + theta.shape)  # 1, t^2, t^4, t^6
    powers[0] = 1.0
    np.multiply(theta, theta, out=powers[1])
    np.multiply(powers[1], powers[1], out=powers[2])
    np.multiply(powers[2], powers[1], out=powers[3])
    out = _TAYLOR[rows].dot(powers)
    if _MAXIMUM(theta, axis=None, initial=0.0) < _SERIES:  # the usual case: every element turns by less
        return out
    big = theta >= _SERIES
    t = theta[big]
    sin, cos = np.sin(t), np.cos(t)
    exact = np.stack(
        [
            sin / t,
            (1 - cos) / t**2,
            (t - sin) / t**3,
            (t * sin - 2 * (1 - cos)) / t**4,
            (t * (1 - cos) - 3 * (t - sin)) / t**5,
        ]
    )
    out[:, big] = exact[rows]
    return out


#: Bases that turn vectors v (N, 3) into flattened 3 x 3 matrices (index 3 i + j) by one product
#: v @ basis (3, 9): [v]x, and the rows and the columns of v v^T (v_i and v_j); and back:
#: (v w^T) @ _TRACELESS = v w^T - (v . w) I, (v w^T) @ _EPS = v x w, ((v @ _ROW9) * A) @ _LEFT =
#: A^T v, ((v @ _COL9) * A) @ _RIGHT = A v.
_HAT9 = hat(np.eye(3)).reshape(3, 9)
_ROW9 = np.kron(np.eye(3), np.ones(3))
_COL9 = np.tile(np.eye(3), 3)
_EYE9 = np.eye(3).ravel()
_TRACELESS = np.eye(9) - np.outer(_EYE9, _EYE9)
_EPS = -_HAT9.T
_LEFT = np.tile(np.eye(3), (3, 1))
_RIGHT = np.kron(np.eye(3), np.ones((3, 1)))
_MAXIMUM = np.maximum.reduce


def _prefix_products(q, out) -> None:
    """out_j = q_0 ... q_j (q, out (N, 3, 3)): by blocks of 8 or 4, where N allows, whose own prefixes
    take 7 or 3 products, then the blocks' by doubling and one product to join them (blocks of 8
    on 200 elements: 13 products of 437 matrices in all, against 11 of 534), else by doubling
    alone (log2(N) products of nearly N matrices each: about 1.5 times the work). The blocks'
    prefixes go to a separate array, position i of every block in one slab, so that no product
    writes where it reads (numpy would copy its operands first)."""
    n_el = len(q)
    block = 8 if n_el % 8 == 0 and n_el >= 64 else 4 if n_el % 4 == 0 and n_el >= 16 else 1
    if block == 1:
        totals = q.copy()
    else:
        slabs = np.empty((block, n_el // block, 3, 3))  # slabs[i, k] = q_{4k} ... q_{4k+i}
        grouped = q.reshape(n_el // block, block, 3, 3)
        slabs[0] = grouped[:, 0]
        for i in range(1, block):
            np.matmul(slabs[i - 1], grouped[:, i], out=slabs[i])
        totals = slabs[-1].copy()
    shift = 1
    while shift < len(totals):
        totals[shift:] = totals[:-shift] @ totals[shift:]
        shift *= 2
    if block == 1:
        out[:] = totals
    else:
        slabs[:, 1:] = totals[:-1] @ slabs[:, 1:]
        out.reshape(n_el // block, block, 3, 3)[:] = slabs.transpose(1, 0, 2, 3)


class Layout(Protocol):
    """What a shape needs of its rod (discrete.Grid): the element length h (mm), the disks' nodes
    (n+1,), the holes in the disk frames mu (C, n+1, 3) mm, and the segments each cable passes
    (C, n) bool."""

    h: float | np.ndarray
    disk_nodes: np.ndarray
    mu: np.ndarray
    passes: np.ndarray


class Shape:
    """The rod's shape at curvatures u (N, 3): frames R (N+1, 3, 3), tangents t (N+1, 3),
    link directions c (N, 3) with |s| = |t_j + t_{j+1}|, nodes p (N+1, 3), Omega (N, 3, 3), and
    the exp-map data for the Jacobian."""

    def __init__(self, grid: Layout, u: np.ndarray) -> None:
        self.u, self.h = u, grid.h
        self.unit: np.ndarray | None = None  # Grid.unit_loads
        self.suffix: np.ndarray | None = None  # Grid.unit_suffix
        self.maps: np.ndarray | None = None  # Grid.segment_maps
        n_el = len(u)
        self.phi = phi = per_element(grid.h, 2) * u
        self.theta = np.sqrt(dot(phi, phi))
        coef = exp_map_coefficients(self.theta, slice(0, 3))
        self.b, self.cc = coef[1], coef[2]
        # Q_j = exp([phi_j]) = I + a [phi] + b [phi]^2 and J_r(phi_j)^T = I + b [phi] + c [phi]^2, with
        # [phi]^2 = phi phi^T - theta^2 I, flattened (N, 9): the two at once, row 0 Q's, row 1 J_r^T's
        scaled = coef[:, :, None] * phi  # a phi, b phi, c phi
        self._parts = scaled[:2] @ _HAT9, ((scaled[1:] @ _ROW9) * phi.dot(_COL9)) @ _TRACELESS
        q = self._parts[0][0] + self._parts[1][0]
        q += _EYE9
        self.frames = frames = np.empty((n_el + 1, 3, 3))
        frames[0] = EYE
        _prefix_products(q.reshape(n_el, 3, 3), frames[1:])
        self.t = frames[:, :, 2]
        s = self.t[:-1] + self.t[1:]
        self.s_norm = np.sqrt(dot(s, s))
        self.c = s / self.s_norm[:, None]
        self.p = np.empty((n_el + 1, 3))
        self.p[0] = 0.0
        (per_element(grid.h, 2) * self.c).cumsum(axis=0, out=self.p[1:])
        holes = grid.disk_nodes
        self.holes = self.p[holes][None] + (self.frames[holes] @ grid.mu[..., None])[..., 0]  # (C, n+1, 3)
        d = self.holes[:, 1:] - self.holes[:, :-1]
        self.chord = np.sqrt(dot(d, d))  # (C, n)
        self.e = d / self.chord[..., None]

    @cached_property
    def jr_t(self) -> np.ndarray:
        """J_r(phi_j)^T = I + beta [phi] + gamma [phi]^2 (N, 9), flattened: the exp map's right Jacobian transposed."""
        out = self._parts[0][1] + self._parts[1][1]
        out += _EYE9
        return out

    @cached_property
    def omega(self) -> np.ndarray:
        """Omega_j = h R_{j+1} J_r(h u_j) (N, 3, 3): how element j's curvature turns what lies beyond."""
        return self.frames[1:] @ (per_element(self.h, 3) * np.swapaxes(self.jr_t.reshape(-1, 3, 3), 1, 2))

    @cached_property
    def txc(self) -> np.ndarray:
        """t_{j+1} x c_j (N, 3)."""
        return cross(self.t[1:], self.c)

    @cached_property
    def b_hat(self) -> np.ndarray:
        """(h / |s_j|) [t_{j+1}] (I - c_j c_j^T) (N, 3, 3): how link j turns as t_{j+1} does."""
        return (self.h / self.s_norm)[:, None, None] * (hat(self.t[1:]) - outer(self.txc, self.c))

    @cached_property
    def moment_map(self) -> np.ndarray:
        """M_j (N, 3, 3): w_j = (sum beyond j of X x phi) + M_j Phi_j (see ``Grid.beyond``)."""
        return self.b_hat - hat(self.p[1:])

    @cached_property
    def force_map(self) -> np.ndarray:
        """[Omega_j; M_j^T Omega_j] (N, 6, 3): the generalised force of loads whose sums beyond element
        j are (X x phi, Phi) is Omega_j^T w_j = [sum X x phi, Phi] @ force_map_j."""
        return np.concatenate([self.omega, np.swapaxes(self.moment_map, 1, 2) @ self.omega], axis=1)

    def generalised(self, arm, force):
        """Omega_j^T w_j of the loads beyond each element, given as one force and its arm about p_{j+1}.

        w_j = arm_j x F_j + (h/|s_j|) t_{j+1} x (P_j F_j) (see ``Grid.beyond``), with Omega_j^T =
        h J_r(phi_j)^T R_{j+1}^T: products of vectors and of matrices with vectors only, no (N, 3, 3)
        products of matrices (for one cable, cheaper than ``force_map``).

        Parameters
        ----------
        arm, force : numpy.ndarray, shape (N, 3)

        Returns
        -------
        numpy.ndarray, shape (N, 3)
        """
        c = self.c
        lever = force - dot(c, force)[:, None] * c
        # the two cross products as one: (arm F^T + (h/|s|) t_{j+1} lever^T) @ _EPS
        outer = arm.dot(_ROW9) * force.dot(_COL9)  # (2-D arrays: ndarray.dot is matmul less its overhead)
        outer += ((self.h / self.s_norm)[:, None] * self.t[1:]).dot(_ROW9) * lever.dot(_COL9)
        w = outer.dot(_EPS)
        y = (w.dot(_ROW9) * self.frames[1:].reshape(-1, 9)).dot(_LEFT)  # R_{j+1}^T w_j
        if np.ndim(self.h):
            return (y.dot(_COL9) * self.jr_t * self.h[:, None]).dot(_RIGHT)
        return (y.dot(_COL9) * self.jr_t).dot(self.h * _RIGHT)

    def lengths(self, grid: Layout) -> np.ndarray:
        """Each cable's length inside the robot (sum of its chords up to its end disk).

        Parameters
        ----------
        grid : Layout

        Returns
        -------
        numpy.ndarray, shape (C,)
            mm.
        """
        return (self.chord * grid.passes).sum(axis=1)
