"""The rod's Jacobian with its structure (``Grid.jacobian`` in discrete.py builds it): a dense
block inside each segment plus, between segments, a part of rank 6 per segment. Solves by the
Woodbury identity, factored once for several solves (a chord Newton reuses it), the sign of its
determinant and a positive-definiteness test, all without forming the dense (3N, 3N) matrix.
Numpy only."""

from __future__ import annotations

import numpy as np


def _inverse(blocks):
    """The inverses of square blocks (n, k, k), by their 2 x 2 partition: half the size twice and
    a few products cost less than one LAPACK inverse of the whole (numpy's batched inverses of
    small matrices are bound by overheads, not arithmetic). Without pivoting between the halves:
    the rod's segment blocks are dominated by the elastic stiffness (condition number about 1.4 on
    the paper's robot at 10 mm), and an inaccurate inverse would only slow Newton, whose residual
    decides convergence. Where a half is singular, numpy's inverse of the whole."""
    k = blocks.shape[1] // 2
    if k < 8:
        return np.linalg.inv(blocks)
    a, b, c, d = blocks[:, :k, :k], blocks[:, :k, k:], blocks[:, k:, :k], blocks[:, k:, k:]
    try:
        a_inv = np.linalg.inv(a)
        a_b, c_a = a_inv @ b, c @ a_inv
        s_inv = np.linalg.inv(d - c @ a_b)
    except np.linalg.LinAlgError:
        return np.linalg.inv(blocks)
    out = np.empty_like(blocks)
    out[:, k:, k:] = s_inv
    upper, lower = np.matmul(a_b, s_inv, out=out[:, :k, k:]), np.matmul(s_inv, c_a, out=out[:, k:, :k])
    np.negative(upper, out=upper)
    np.negative(lower, out=lower)
    np.subtract(a_inv, upper @ c_a, out=out[:, :k, :k])  # a^-1 + a^-1 b s^-1 c a^-1
    return out


#: A factored solve of at most this many right-hand sides goes column by column (``_solve_columns``).
_COLUMNS = 3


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
        self._omcl = np.concatenate([self._om, self._cl], axis=1)  # (n, 6, 3m)
        self._diagonal: np.ndarray | None = None  # (3N,) when J is diagonal
        self._factors: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None  # blocks^-1, B^-1 U, capacitance^-1
        self._cap: np.ndarray | None = None
        self._sign: float | None = None

    @classmethod
    def diagonal(cls, k_diag, n: int) -> Jacobian:
        """The diagonal Jacobian diag(k_diag) on n segments (the unloaded rod: J = K).

        Parameters
        ----------
        k_diag : numpy.ndarray, shape (3N,)
        n : int

        Returns
        -------
        Jacobian
        """
        mm = len(k_diag) // n
        blocks = np.zeros((n, mm, mm))
        blocks.reshape(n, -1)[:, :: mm + 1] = k_diag.reshape(n, mm)
        zero = np.zeros((len(k_diag) // 3, 3, 3))
        jac = cls(blocks, zero, zero, zero, zero)
        jac._diagonal = k_diag
        return jac

    @property
    def unloaded(self) -> bool:
        """Whether this is the diagonal J = K of the unloaded rod."""
        return self._diagonal is not None

    def _vt(self, y):
        """V^T y for y (n, 3m, r) -> (n, 6, r): the sums of the segments before and after."""
        a = self._om @ y
        c = self._cl @ y
        before = np.cumsum(a, axis=0) - a
        after = np.cumsum(c[::-1], axis=0)[::-1] - c
        return np.concatenate([before, after], axis=1)

    def _capacitance(self, bu):
        """I + V^T B^-1 U (6n, 6n) from B^-1 U (n, 3m, 6): column blocks of U are per segment."""
        n = self.n
        cap = np.zeros((n, 6, n, 6))
        a = self._om @ bu  # (n, 3, 6): segment t's contribution to later "before"
        c = self._cl @ bu
        s_idx = np.arange(n)
        later = s_idx[:, None] > s_idx[None]  # row segment s, column segment t < s
        cap[:, :3] = np.where(later[:, None, :, None], a.transpose(1, 0, 2)[None], 0.0)
        cap[:, 3:] = np.where(later.T[:, None, :, None], c.transpose(1, 0, 2)[None], 0.0)
        self._cap = cap.reshape(6 * n, 6 * n) + np.eye(6 * n)
        return self._cap

    def factor(self) -> Jacobian:
        """Invert the segment blocks and the capacitance once, so that every later ``solve`` is a few products.

        A chord Newton step reuses the Jacobian.

        Returns
        -------
        Jacobian
            self.
        """
        if self._factors is None and self._diagonal is None:
            inv = _inverse(self.blocks)
            bu = inv @ self._u
            self._factors = (inv, bu, np.linalg.inv(self._capacitance(bu)))
        return self

    def solve(self, rhs):
        """J^{-1} rhs.

        Parameters
        ----------
        rhs : numpy.ndarray, shape (3N, r)

        Returns
        -------
        numpy.ndarray, shape (3N, r)
        """
        if self._diagonal is not None:
            return rhs / self._diagonal[:, None]
        n, mm = self.n, self.blocks.shape[1]
        r = rhs.shape[1]
        if self._factors is not None and r <= _COLUMNS:
            return self._solve_columns(rhs)
        if self._factors is not None:
            inv, bu, cap_inv = self._factors
            z = inv @ rhs.reshape(n, mm, r)
            y = cap_inv @ self._vt(z).reshape(6 * n, r)
        else:
            both = np.linalg.solve(self.blocks, np.concatenate([rhs.reshape(n, mm, r), self._u], axis=2))
            z, bu = both[..., :r], both[..., r:]  # B^-1 rhs, B^-1 U
            y = np.linalg.solve(self._capacitance(bu), self._vt(z).reshape(6 * n, r))
        x = z - bu @ y.reshape(n, 6, r)
        return x.reshape(n * mm, r)

    def _solve_columns(self, rhs):
        """``solve`` on the factors, every column at once as a batch of matrix-vector products
        (r, n, ...): numpy's batched products of matrices with a few columns take a slower path
        than as many with one (on 10 segments of 20 elements, two columns: half the time)."""
        n, mm = self.n, self.blocks.shape[1]
        r = rhs.shape[1]
        inv, bu, cap_inv = self._factors
        z = inv @ np.ascontiguousarray(rhs.T).reshape(r, n, mm, 1)  # B^-1 rhs
        ac = self._omcl @ z  # (r, n, 6, 1): each segment's omega z and cols z
        vt = np.empty_like(ac)  # V^T z: the sums of the segments before (omega) and after (cols)
        np.cumsum(ac[:, :, :3], axis=1, out=vt[:, :, :3])
        np.cumsum(ac[:, ::-1, 3:], axis=1, out=vt[:, ::-1, 3:])
        vt -= ac
        y = vt.reshape(r, 6 * n) @ cap_inv.T
        x = z - bu @ y.reshape(r, n, 6, 1)
        return x.reshape(r, n * mm).T.copy()

    @property
    def sign(self) -> float:
        """The sign of det J: the blocks' determinants times the capacitance's (computed when
        first asked: only the states a continuation keeps need it)."""
        if self._sign is None:
            if self._diagonal is not None:
                self._sign = float(np.prod(np.sign(self._diagonal)))
            else:
                cap = self._cap if self._cap is not None else self._capacitance(np.linalg.solve(self.blocks, self._u))
                self._sign = float(np.prod(np.linalg.slogdet(self.blocks)[0]) * np.linalg.slogdet(cap)[0])
        return self._sign

    def positive_definite(self, gmat=None, weight: float = 0.0) -> bool:
        """Whether the symmetric part of J plus ``weight`` gmat^T gmat is positive definite.

        A block Cholesky factorisation segment by segment, the same arithmetic as a dense one.

        Parameters
        ----------
        gmat : numpy.ndarray, shape (k, 3N), optional
        weight : float, optional

        Returns
        -------
        bool
        """
        if self._diagonal is not None:
            return bool(np.all(self._diagonal > 0))
        n, mm = self.n, self.blocks.shape[1]
        sym = 0.5 * (self.blocks + np.swapaxes(self.blocks, 1, 2))
        g_rows = 0.5 * (self.rows.reshape(n, mm, 3) + np.swapaxes(self._cl, 1, 2))
        h_cols = self._om
        if gmat is not None and len(gmat):
            g = gmat.reshape(len(gmat), n, mm).transpose(1, 0, 2)  # (n, k, 3m)
            sym = sym + weight * np.swapaxes(g, 1, 2) @ g
            g_rows = np.concatenate([g_rows, weight * np.swapaxes(g, 1, 2)], axis=2)
            h_cols = np.concatenate([h_cols, g], axis=1)
        carried = np.zeros((g_rows.shape[2],) * 2)
        for s in range(n):
            d = sym[s] - g_rows[s] @ carried @ g_rows[s].T
            try:
                np.linalg.cholesky(d)
            except np.linalg.LinAlgError:
                return False
            y = h_cols[s] - carried @ g_rows[s].T
            carried = carried + y @ np.linalg.solve(d, y.T)
        return True

    def dense(self):
        """The whole Jacobian (for checks).

        Returns
        -------
        numpy.ndarray, shape (3N, 3N)
        """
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
            out[s * mm : (s + 1) * mm, s * mm : (s + 1) * mm] = self.blocks[s]
        return out


class Kkt:
    """The linear system of a Newton step: the Jacobian, the taut held cables' length gradients
    gmat (k, 3N) and the Schur complement gmat J^-1 gmat^T (k, k); ``sign``: sign of det KKT."""

    def __init__(self, jac, gmat, schur) -> None:
        self.jac, self.gmat, self.schur = jac, gmat, schur

    @property
    def sign(self) -> float:
        """The sign of det KKT: the Jacobian's times that of minus the Schur complement."""
        return self.jac.sign * (np.linalg.slogdet(-self.schur)[0] if len(self.schur) else 1.0)
