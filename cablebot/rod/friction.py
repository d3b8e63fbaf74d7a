"""Friction at the holes (docs/mechanics.md, "Friction at the holes"): the capstan law along each cable, and the
rod's equilibrium with it. Numpy only.

At every intermediate disk k a cable passes, it turns by theta_k, the angle between its chords
k-1 and k; sliding through the hole it loses (pulling, towards the base) or gains (releasing)
tension: T_k = T_{k-1} exp(sigma theta_k), sigma = -mu or +mu. So chord k carries T_0 f_k with
f_k = exp(sigma (theta_1 + ... + theta_k)), T_0 the motor's tension. The forces on the disks,
T_k e_k - T_{k-1} e_{k-1} at each hole, no longer derive from a potential: the equilibrium is
the virtual-work residual of equations.py with these chord tensions, solved by Newton's method.

Its Jacobian is that of the rod with the chord tensions frozen (discrete.py) plus how each
tension follows the turning angles: with g_k the gradient of chord k's length (the
generalised force of a unit tension in it) and F_j = sum_{k >= j} f_k g_k,

    d/du sum_k T_0 f_k g_k = (frozen) + sigma T_0 sum_j F_j (d theta_j / du)^T,

a low-rank update (one term per turn) solved by the Woodbury identity around the frozen
Jacobian's own solve. A held cable's tension column is F_0 (not its length gradient): the
Newton system is unsymmetric. d theta / d(hole) is taken as 0 where a cable runs straight
through a hole (theta = 0, where the capstan law has a corner).
"""

from __future__ import annotations

import numpy as np

from .discrete import Grid
from .equations import Equations
from .linear import Jacobian
from .shape import Shape
from .vectors import cross

#: Below this turn (rad) a cable counts as straight through a hole (the angle's gradient is
#: then set to 0: the capstan law's corner).
_STRAIGHT = 1e-12


def turns(grid: Grid, shape: Shape):
    """Every cable's turning angle at disks 1..n-1 and the angles' gradients with respect to the holes.

    Parameters
    ----------
    grid : Grid
    shape : Shape

    Returns
    -------
    theta : numpy.ndarray, shape (C, n-1)
        rad (0 where the cable does not pass).
    grad : numpy.ndarray, shape (C, n-1, n+1, 3)
        rad / mm.
    """
    e, length = shape.e, shape.chord  # (C, n, 3), (C, n)
    before, after = e[:, :-1], e[:, 1:]
    cos = (before * after).sum(-1)
    turned = cross(before, after)
    sin = np.sqrt((turned * turned).sum(-1))
    inside = grid.passes[:, 1:]  # the turn at disk j needs chord j
    theta = np.where(inside, np.arctan2(sin, cos), 0.0)
    # d theta = -(a-hat . d e_{j-1}) - (b-hat . d e_j), a-hat the part of e_j normal to e_{j-1}
    a = after - cos[..., None] * before
    b = before - cos[..., None] * after
    bent = inside & (sin > _STRAIGHT)
    a = np.where(bent[..., None], a / np.maximum(np.linalg.norm(a, axis=-1), 1e-300)[..., None], 0.0)
    b = np.where(bent[..., None], b / np.maximum(np.linalg.norm(b, axis=-1), 1e-300)[..., None], 0.0)
    a /= length[:, :-1, None]
    b /= length[:, 1:, None]
    c, n1 = len(e), grid.n + 1
    grad = np.zeros((c, n1 - 2, n1, 3))
    j = np.arange(1, n1 - 1)
    grad[:, j - 1, j - 1] = a
    grad[:, j - 1, j] = b - a
    grad[:, j - 1, j + 1] = -b
    return theta, grad


def tension_factors(grid: Grid, theta: np.ndarray, sigma: np.ndarray) -> np.ndarray:
    """Each chord's tension over the motor's, exp(sigma * the turns before it).

    Parameters
    ----------
    grid : Grid
    theta : numpy.ndarray, shape (C, n-1)
        Turning angles, rad.
    sigma : array_like, shape (C,)
        Signed friction coefficients (+mu unloading, -mu loading).

    Returns
    -------
    numpy.ndarray, shape (C, n)
        0 on chords a cable does not pass.
    """
    total = np.concatenate([np.zeros((len(theta), 1)), np.cumsum(theta, axis=1)], axis=1)
    return np.exp(np.asarray(sigma)[:, None] * total) * grid.passes


def segment_tensions(grid: Grid, shape: Shape, motor: np.ndarray, sigma: np.ndarray | None) -> np.ndarray:
    """Every chord's tension on a shape for motor tensions.

    Parameters
    ----------
    grid : Grid
    shape : Shape
        Its capstan factors are reused where a residual there kept them for ``sigma``.
    motor : numpy.ndarray, shape (C,)
        Motor tensions (N, or units of EI).
    sigma : numpy.ndarray, shape (C,), or None
        Signed friction coefficients; None: frictionless.

    Returns
    -------
    numpy.ndarray, shape (C, n)
        In the motor tensions' unit.
    """
    if sigma is None or not np.any(sigma):
        return motor[:, None] * grid.passes
    kept = getattr(shape, "friction", None)
    if kept is not None and np.array_equal(kept[2], sigma):
        return motor[:, None] * kept[0]
    theta, _ = turns(grid, shape)
    return motor[:, None] * tension_factors(grid, theta, sigma)


class FrictionJacobian:
    """J0 + cols @ rows: the frozen-tension Jacobian (linear.Jacobian) with a low-rank update
    (3N, P) @ (P, 3N), solved by Woodbury around J0's own solve; the same calls as J0
    (factor, solve, sign, positive_definite, dense)."""

    def __init__(self, base, cols: np.ndarray, rows: np.ndarray) -> None:
        self.base, self.cols, self.rows = base, cols, rows
        self.blocks = base.blocks
        self._z: np.ndarray | None = None
        self._cap_inv: np.ndarray | None = None

    @property
    def unloaded(self) -> bool:
        """Whether this is the diagonal J = K of the unloaded rod (no friction columns)."""
        return self.base.unloaded and not self.cols.size

    def factor(self) -> FrictionJacobian:
        """Factor J0 and the capacitance I + rows J0^-1 cols once (a chord Newton reuses them).

        Returns
        -------
        FrictionJacobian
            self.
        """
        if self._z is None:
            self.base.factor()
            self._z = self.base.solve(self.cols)
            self._cap_inv = np.linalg.pinv(np.eye(self.rows.shape[0]) + self.rows @ self._z)
        return self

    def solve(self, rhs):
        """J^-1 rhs, by Woodbury on the low-rank friction part.

        Parameters
        ----------
        rhs : numpy.ndarray, shape (3N,) or (3N, r)

        Returns
        -------
        numpy.ndarray, the shape of rhs
        """
        self.factor()
        assert self._z is not None and self._cap_inv is not None
        x = self.base.solve(rhs)
        return x - self._z @ (self._cap_inv @ (self.rows @ x))

    @property
    def sign(self) -> float:
        """The sign of det J: J0's times the capacitance's."""
        cap = np.eye(self.rows.shape[0]) + self.rows @ self.base.solve(self.cols)
        return self.base.sign * np.linalg.slogdet(cap)[0]

    def positive_definite(self, gmat=None, weight: float = 0.0) -> bool:
        """Whether the symmetric part plus weight gmat^T gmat is positive definite.

        That is S0 + U D U^T, S0 the frozen part's (J0's own block Cholesky tests it), U = [cols,
        rows^T] and D = [[0, I], [I, 0]] / 2; with S0 positive definite, Haynsworth's inertia
        additivity makes the whole positive definite exactly when D^-1 + U^T S0^-1 U has as many
        positive eigenvalues as D^-1 (P). S0 is solved as a Jacobian of the same structure (the
        symmetric part of J0's), the penalty by Woodbury; a dense Cholesky when S0 is not definite.

        Parameters
        ----------
        gmat : numpy.ndarray, shape (A, 3N), optional
            Active constraints' gradients.
        weight : float, optional

        Returns
        -------
        bool
        """
        base = self.base
        if not self.cols.size or base.unloaded:
            return base.positive_definite(gmat, weight) if not self.cols.size else self._dense_test(gmat, weight)
        if not base.positive_definite(gmat, weight):
            return self._dense_test(gmat, weight)
        swap = np.swapaxes
        sym = Jacobian(
            0.5 * (base.blocks + swap(base.blocks, 1, 2)),
            0.5 * (base.rows + swap(base.cols, 1, 2)),
            base.omega,
            base.omega_t,
            0.5 * (base.cols + swap(base.rows, 1, 2)),
        )
        u = np.concatenate([self.cols, self.rows.T], axis=1)
        try:
            x = sym.solve(u)
            if gmat is not None and len(gmat) and weight:
                y = sym.solve(gmat.T)
                x = x - y @ np.linalg.solve(np.eye(len(gmat)) / weight + gmat @ y, gmat @ x)
        except np.linalg.LinAlgError:
            return self._dense_test(gmat, weight)
        p = self.cols.shape[1]
        swap_i = np.block([[np.zeros((p, p)), np.eye(p)], [np.eye(p), np.zeros((p, p))]])
        m = 2 * swap_i + u.T @ x
        return int((np.linalg.eigvalsh(0.5 * (m + m.T)) > 0).sum()) == p

    def _dense_test(self, gmat, weight: float) -> bool:
        dense = self.dense()
        sym = 0.5 * (dense + dense.T)
        if gmat is not None and len(gmat):
            sym = sym + weight * gmat.T @ gmat
        try:
            np.linalg.cholesky(sym)
        except np.linalg.LinAlgError:
            return False
        return True

    def dense(self):
        """J as a dense matrix (for tests and small checks).

        Returns
        -------
        numpy.ndarray, shape (3N, 3N)
        """
        return self.base.dense() + self.cols @ self.rows


class FrictionEquations(Equations):
    """The rod's equilibrium with capstan friction (``problem.friction``, sigma per cable):
    ``tensions`` are the motor's (C,); the residual, the held cables' length gradients and
    tension columns, and the Jacobian with the tensions' dependence on the turns. What the
    Jacobian and the tension columns need is kept on the shape the residual was evaluated at."""

    def evaluate(self, u, tensions, fraction):
        """Shape, equilibrium residual and the cables' length gradients, with capstan tensions.

        Parameters
        ----------
        u : numpy.ndarray, shape (N, 3)
            Curvatures, rad / mm.
        tensions : numpy.ndarray, shape (C,)
            Motor tensions, units of EI.
        fraction : float
            Share of the dead loads applied.

        Returns
        -------
        shape : Shape
        residual : numpy.ndarray, shape (N, 3)
        grads : numpy.ndarray, shape (C, N, 3)
            Each cable's length gradient.
        scale : float
            Of the generalised forces (for the relative error).
        """
        grid, prob = self.grid, self.problem
        shape = Shape(grid, u)
        sigma = prob.friction if prob.friction is not None else np.zeros(len(grid.last))
        theta, dtheta = turns(grid, shape)
        factors = tension_factors(grid, theta, sigma)
        c = len(factors)
        # load sets: each cable's unit chords (its length gradient), its chords at their
        # factors (the tension column F_0), the dead loads
        sets = np.zeros((2 * c + 1, c, grid.n + 1, 3))
        sets[np.arange(c), np.arange(c)] = grid.cable_point_forces(shape, grid.passes.astype(float))
        sets[c + np.arange(c), np.arange(c)] = grid.cable_point_forces(shape, factors)
        g = self._generalised(shape, sets, fraction)
        elastic = grid.k_diag.reshape(-1, 3) * u
        columns = g[c : 2 * c]
        residual = elastic + (tensions @ columns.reshape(c, -1)).reshape(-1, 3) + g[-1]
        scale = (
            np.abs(elastic).max()
            + (np.abs(tensions)[:, None] * np.abs(columns).reshape(c, -1)).max()
            + np.abs(g[-1]).max()
            + 1e-300
        )
        shape.friction = (factors, dtheta, sigma, columns)
        return shape, residual, g[:c], scale

    def _generalised(self, shape: Shape, sets: np.ndarray, fraction: float | None) -> np.ndarray:
        """Generalised forces (S, N, 3) of hole load sets (S, C, n+1, 3); with ``fraction``,
        the last set also carries the dead loads at that fraction."""
        grid = self.grid
        nodes = np.zeros((len(sets), grid.count + 1, 3))
        if fraction is not None:
            nodes[-1] = fraction * self.problem.node_phi
        w, _ = grid.moments(shape, sets, nodes)
        if fraction is not None:
            w[-1] -= fraction * self.problem.moment
        return grid.project(shape, w)

    def columns(self, shape, grads):
        """The tension columns of the residual: each cable's chords at their capstan factors.

        Parameters
        ----------
        shape : Shape
            As ``evaluate`` returned it.
        grads : numpy.ndarray, shape (C, N, 3)
            Unused (the frictionless columns).

        Returns
        -------
        numpy.ndarray, shape (C, N, 3)
        """
        return shape.friction[3]

    def jacobian(self, shape, tensions, fraction):
        """d residual / d u: the frictionless part plus the turns' low-rank part.

        Parameters
        ----------
        shape : Shape
        tensions : numpy.ndarray, shape (C,)
            Motor tensions, units of EI.
        fraction : float
            Share of the dead loads applied.

        Returns
        -------
        FrictionJacobian
        """
        if not hasattr(shape, "friction"):
            shape = self.evaluate(shape.u, tensions, fraction)[0]
        factors, dtheta, sigma, _ = shape.friction
        grid = self.grid
        tau = tensions[:, None] * factors
        base = grid.jacobian(
            shape,
            grid.cable_point_forces(shape, tau),
            fraction * self.problem.node_phi,
            fraction * self.problem.moment,
            tau,
        )
        weight = sigma * tensions  # (C,)
        used = (weight != 0)[:, None] & grid.passes[:, 1:]  # (C, n-1): turns that change a tension
        cable, turn = np.nonzero(used)
        if not len(cable):
            return FrictionJacobian(base, np.zeros((3 * grid.count, 0)), np.zeros((0, 3 * grid.count)))
        # F_j (turn j = 1..n-1): cable i's chords k >= j at their factors; and d theta_j / d holes
        count, n = len(cable), grid.n
        later = factors[cable] * (np.arange(n)[None] >= (turn + 1)[:, None])  # (P, n)
        sets = np.zeros((2 * count, len(factors), n + 1, 3))
        sets[np.arange(count), cable] = self._chords(shape, cable, later)
        sets[count + np.arange(count), cable] = dtheta[cable, turn]
        g = self._generalised(shape, sets, None).reshape(2 * count, -1)
        return FrictionJacobian(base, (weight[cable][:, None] * g[:count]).T, g[count:])

    def _chords(self, shape: Shape, cable: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Hole phi (P, n+1, 3) of cable[p] alone with chord tensions tau[p] (P, n)."""
        f = (tau * self.grid.passes[cable])[..., None] * shape.e[cable]
        zero = np.zeros_like(f[:, :1])
        return np.concatenate([zero, f], axis=1) - np.concatenate([f, zero], axis=1)
