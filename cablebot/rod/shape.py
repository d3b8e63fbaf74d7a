"""The discretised rod's shape (docs/mechanics.md, "Discretisation and solution"): frames, nodes
and holes from the curvatures, and the exp-map coefficients the Jacobian needs. Numpy only.

N = n m elements of length h, each with a constant body curvature u_j, so frame j+1 is
R_j exp(h [u_j]); link j is a straight piece of length h along c_j, the mean of the tangents
t_j and t_{j+1} (the midpoint rule). Disk k is node k m.
"""

from __future__ import annotations

from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .discrete import Grid

_SERIES = 0.1  # below this rotation angle (rad), series for the exp-map coefficients
_EYE = np.eye(3)


def hat(v):
    """Skew matrices [v]x of vectors.

    Parameters
    ----------
    v : numpy.ndarray, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
    """
    out = np.zeros(v.shape + (3,))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


#: Taylor coefficients in t^2 (rows: powers 0..3) of sin t/t, (1 - cos t)/t^2, (t - sin t)/t^3 and of
#: the derivatives over t of the last two, divided by t.
_TAYLOR = np.array([[1, 1 / 2, 1 / 6, -1 / 12, -1 / 60], [-1 / 6, -1 / 24, -1 / 120, 1 / 180, 1 / 1260],
                    [1 / 120, 1 / 720, 1 / 5040, -1 / 6720, -1 / 60480], [-1 / 5040, -1 / 40320, -1 / 362880, 0, 0]])


def _powers(theta):
    """1, t^2, t^4, t^6 of angles t (N,) -> (N, 4)."""
    out = np.empty(theta.shape + (4,))
    out[:, 0] = 1.0
    np.multiply(theta, theta, out=out[:, 1])
    np.multiply(out[:, 1], out[:, 1], out=out[:, 2])
    np.multiply(out[:, 2], out[:, 1], out=out[:, 3])
    return out


def _coefficients(theta, columns: slice):
    """Of rotation angles t (N,): sin t/t, (1 - cos t)/t^2, (t - sin t)/t^3 and the derivatives
    over t of the last two, divided by t; the ``columns`` of those five, (N, k)."""
    out = _powers(theta) @ _TAYLOR[:, columns]
    if theta.max(initial=0.0) < _SERIES:  # the usual case: every element turns by less
        return out
    big = theta >= _SERIES
    t = theta[big]
    sin, cos = np.sin(t), np.cos(t)
    exact = np.stack([sin / t, (1 - cos) / t**2, (t - sin) / t**3, (t * sin - 2 * (1 - cos)) / t**4,
                      (t * (1 - cos) - 3 * (t - sin)) / t**5], axis=1)
    out[big] = exact[:, columns]
    return out


def _dot(a, b):
    """Dot products of (..., 3) arrays -> (...) (a sum over a last axis of 3 is slow in numpy)."""
    return np.einsum("...i,...i->...", a, b)


def _outer(a, b):
    """Outer products a b^T of (..., 3) arrays -> (..., 3, 3)."""
    return a[..., :, None] * b[..., None, :]


_NEXT, _LAST = np.array([1, 2, 0]), np.array([2, 0, 1])


def _cross(a, b):
    """Cross product of (..., 3) arrays (for small arrays faster than np.cross, or than stacking
    the components: two gathers a side)."""
    return a[..., _NEXT] * b[..., _LAST] - a[..., _LAST] * b[..., _NEXT]


def _prefix_products(q) -> None:
    """q_j becomes q_0 ... q_j (in place, q (N, 3, 3)): by blocks of 4, where N allows, whose own
    prefixes take 3 products, then the blocks' by doubling and one product to join them; else by
    doubling alone (log2(N) products of nearly N matrices each: about 1.5 times the work)."""
    n_el = len(q)
    block = 4 if n_el % 4 == 0 and n_el >= 16 else 1
    grouped = q.reshape(n_el // block, block, 3, 3)
    for i in range(1, block):
        np.matmul(grouped[:, i - 1], grouped[:, i], out=grouped[:, i])
    totals = grouped[:, -1].copy()
    shift = 1
    while shift < len(totals):
        totals[shift:] = totals[:-shift] @ totals[shift:]
        shift *= 2
    if block > 1:
        grouped[1:] = totals[:-1, None] @ grouped[1:]
    else:
        q[:] = totals


class Shape:
    """The rod's shape at curvatures u (N, 3): frames R (N+1, 3, 3), tangents t (N+1, 3),
    link directions c (N, 3) with |s| = |t_j + t_{j+1}|, nodes p (N+1, 3), Omega (N, 3, 3), and
    the exp-map data for the Jacobian."""

    def __init__(self, grid: Grid, u: np.ndarray) -> None:
        self.u, self.h = u, grid.h
        self.unit: np.ndarray | None = None  # Grid.unit_loads
        self.suffix: tuple[np.ndarray, np.ndarray] | None = None  # Grid.unit_suffix
        n_el = len(u)
        phi = grid.h * u
        self.theta = np.sqrt(_dot(phi, phi))
        coef = _coefficients(self.theta, slice(0, 3))
        self.phi, self.b, self.cc = phi, coef[:, 1], coef[:, 2]
        self.frames = frames = np.empty((n_el + 1, 3, 3))
        frames[0] = _EYE
        # Q_j = exp([phi_j]) = I + a [phi] + b [phi]^2, [phi]^2 = phi phi^T - theta^2 I
        np.add(coef[:, 0, None, None] * hat(phi), coef[:, 1, None, None] * _outer(phi, phi), out=frames[1:])
        frames[1:].reshape(-1, 9)[:, ::4] += (1.0 - coef[:, 1] * self.theta * self.theta)[:, None]
        _prefix_products(frames[1:])
        self.t = frames[:, :, 2]
        s = self.t[:-1] + self.t[1:]
        self.s_norm = np.sqrt(_dot(s, s))
        self.c = s / self.s_norm[:, None]
        self.p = np.empty((n_el + 1, 3))
        self.p[0] = 0.0
        np.cumsum(grid.h * self.c, axis=0, out=self.p[1:])
        holes = grid.disk_nodes
        self.holes = self.p[holes][None] + (self.frames[holes] @ grid.mu[..., None])[..., 0]  # (C, n+1, 3)
        d = self.holes[:, 1:] - self.holes[:, :-1]
        self.chord = np.sqrt(_dot(d, d))  # (C, n)
        self.e = d / self.chord[..., None]

    @cached_property
    def omega(self) -> np.ndarray:
        """Omega_j = h R_{j+1} J_r(h u_j) (N, 3, 3): how element j's curvature turns what lies beyond."""
        k = hat(self.phi)
        return self.frames[1:] @ (self.h * (_EYE - self.b[:, None, None] * k + self.cc[:, None, None] * (k @ k)))

    @cached_property
    def txc(self) -> np.ndarray:
        """t_{j+1} x c_j (N, 3)."""
        return _cross(self.t[1:], self.c)

    @cached_property
    def b_hat(self) -> np.ndarray:
        """(h / |s_j|) [t_{j+1}] (I - c_j c_j^T) (N, 3, 3): how link j turns as t_{j+1} does."""
        return (self.h / self.s_norm)[:, None, None] * (hat(self.t[1:]) - _outer(self.txc, self.c))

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
        h J_r(phi_j)^T R_{j+1}^T and J_r^T y = y + beta phi x y + gamma phi x (phi x y): vector
        products only, no (N, 3, 3) one (for one cable, cheaper than ``force_map``).

        Parameters
        ----------
        arm, force : numpy.ndarray, shape (S, N, 3)

        Returns
        -------
        numpy.ndarray, shape (S, N, 3)
        """
        t1, c = self.t[1:], self.c
        lever = force - _dot(c, force)[..., None] * c
        w = _cross(arm, force) + (self.h / self.s_norm)[:, None] * _cross(t1, lever)
        y = np.einsum("nji,snj->sni", self.frames[1:], w)
        phi = self.phi
        return self.h * (y + self.b[:, None] * _cross(phi, y)
                         + self.cc[:, None] * (_dot(phi, y)[..., None] * phi - (self.theta * self.theta)[:, None] * y))

    def lengths(self, grid: Grid) -> np.ndarray:
        """Each cable's length inside the robot (sum of its chords up to its end disk).

        Parameters
        ----------
        grid : Grid

        Returns
        -------
        numpy.ndarray, shape (C,)
            mm.
        """
        return (self.chord * grid.passes).sum(axis=1)
