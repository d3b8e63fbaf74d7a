"""The segment problem of docs/model.md, solved by Newton's method on its KKT system, batched.

Everything here is in the frame F = R_k Rz(phi_k) of disk k+1's undeformed pose, with the
origin at disk k's centre. There disk k's normal is e3 and its hole is a (cos phi, -sin phi, 0).

Unknowns, x = (c1, c2, psi): the unit chord c = (c1, c2, sqrt(1 - c1^2 - c2^2)) and the twist
psi. Disk k+1's rotation relative to F is Q = S(c) Rz(psi), where S(c) = (I - 2cc^T)(I - 2e3e3^T)
is the rotation that takes e3 to w = 2 c3 c - e3 about an axis perpendicular to both. This
covers every disk pose whose normal is not turned over (c3 > 0), and it makes the chord bisect
the two normals by construction. With m = (cos psi, sin psi, 0) and m' = (-sin psi, cos psi, 0):

    u = Q e1 = m - 2 (c.m) c,        v = Q e2 = m' - 2 (c.m') c,
    cable chord  d = l0 c + a u - a (cos phi, -sin phi, 0),
    objective    f = acos(u1)^2 + acos(v2)^2   (= angle(e1, u)^2 + angle(e2, v)^2),
    constraint   g = (|d|^2 - L^2) / (2 L) = 0  (a length in mm, ~ |d| - L).

acos(x)^2 is analytic at x = 1, and its derivatives are written in terms of the angle
theta = atan2(|e x u|, e.u), which keeps full precision near zero.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..errors import InputError
from .segment_terms import NumpyMath, cable_terms, kkt_floats, objective_terms, rounding_floor


@dataclass(frozen=True)
class SolverOptions:
    """Settings of the segment Newton solver.

    tol: largest KKT residual accepted: mm for the cable length; for stationarity relative to
        1 + |grad f| (Newton converges quadratically, so the result is usually far closer).
    max_iter: Newton iterations allowed per solve before it counts as not converged.
    continuation_step: largest change of the shortening ratio 1 - pull/La between two
        points of the traced natural branch (smaller steps are taken where it bends).
    """

    tol: float = 1e-10
    max_iter: int = 30
    continuation_step: float = 0.02

    def __post_init__(self) -> None:
        for name, low, high in (("tol", 0.0, 1.0), ("continuation_step", 0.0, 1.0)):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not low < value <= high:
                raise InputError(f"{value!r} is not in ({low:g}, {high:g}]", field=f"options.{name}")
        if isinstance(self.max_iter, bool) or not isinstance(self.max_iter, int) or not 1 <= self.max_iter <= 10_000:
            raise InputError(f"{self.max_iter!r} is not a whole number from 1 to 10000", field="options.max_iter")


DEFAULT_OPTIONS = SolverOptions()


def check_options(options: object) -> SolverOptions:
    """``options`` if it is a SolverOptions.

    Parameters
    ----------
    options : object

    Returns
    -------
    SolverOptions

    Raises
    ------
    InputError
        Anything else.
    """
    if not isinstance(options, SolverOptions):
        raise InputError(f"expected SolverOptions, got {type(options).__name__}", field="options")
    return options


@dataclass
class SegmentSolution:
    """Solutions of N segment problems.

    x: (N, 3) chord components c1, c2 and twist psi (rad); lam: (N,) Lagrange multiplier;
    objective: (N,) value of f; residual: (N,) largest KKT residual; iterations: (N,) Newton
    iterations each took; converged: (N,) bool; natural: (N,) bool, True where the solution is a
    strict constrained minimum (the reduced Hessian is positive definite).
    """

    x: np.ndarray
    lam: np.ndarray
    objective: np.ndarray
    residual: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    natural: np.ndarray


def undeformed_length(phi, l0, a, rho=1.0):
    """Undeformed cable length of a segment, sqrt(l0^2 + (2 a sin(phi/2))^2).

    With holes on circles of different radii (rho a on disk k, a on disk k+1), it is
    sqrt(l0^2 + a^2 ((1 - rho)^2 + 4 rho sin^2(phi/2))), the same form (no cancellation).

    Parameters
    ----------
    phi : float or array_like, shape (N,)
        Routing angles, rad.
    l0, a : float or array_like, shape (N,)
        Segment length and disk k+1's hole radius, mm.
    rho : float or array_like, shape (N,), optional
        Disk k's hole radius over disk k+1's (default 1).

    Returns
    -------
    numpy.ndarray, shape (N,) (or a scalar array)
        Cable lengths between the two disks' holes, mm.
    """
    if np.all(np.asarray(rho) == 1.0):
        return np.sqrt(l0 * l0 + (2.0 * a * np.sin(np.asarray(phi) / 2.0)) ** 2)
    s = np.sin(np.asarray(phi) / 2.0)
    return np.sqrt(l0 * l0 + a * a * ((1.0 - rho) ** 2 + 4.0 * rho * s * s))


#: Up to this many problems, the KKT entries are evaluated with Python floats.
_SCALAR_BATCH = 12
#: The 6 distinct entries of a symmetric 3 x 3 matrix, in the order the terms give them.
_SYM = [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]


@dataclass(frozen=True)
class Cables:
    """The cable constraints of N segment problems, m pulled cables each (arrays (N, m)): the
    angle eta of the cable's hole in disk k, in the frame F; the angle gamma of its hole in
    disk k+1 on that disk (from u); and the target cable length, mm."""

    cos_eta: np.ndarray
    sin_eta: np.ndarray
    gamma: np.ndarray
    length: np.ndarray

    @classmethod
    def single(cls, phi, length, rho=1.0) -> Cables:
        """The one cable of docs/model.md: from a (cos phi, -sin phi, 0) to disk k+1's hole at u.

        Parameters
        ----------
        phi : array_like, shape (N,)
            Routing angles, rad.
        length : array_like, shape (N,)
            Target cable lengths, mm.
        rho : float, optional
            Disk k's hole radius over disk k+1's (a tapered robot): the hole of disk k is at
            rho a (cos phi, -sin phi, 0). cos_eta and sin_eta are then rho cos and sin: they
            enter the chord only as that point, d = l0 c + a u - a (cos eta, sin eta, 0).

        Returns
        -------
        Cables
            Constraints with m = 1 (arrays (N, 1); gamma = 0).
        """
        phi = np.asarray(phi, dtype=float)
        co, si = np.cos(phi)[:, None], -np.sin(phi)[:, None]
        if rho != 1.0:
            co, si = rho * co, rho * si
        return cls(co, si, np.zeros((len(phi), 1)), np.asarray(length, dtype=float)[:, None])


def kkt_system(x, lam, cables: Cables, l0, a):
    """Residual and Jacobian of the KKT system of N segment problems with m cables each.

    Parameters
    ----------
    x : numpy.ndarray, shape (N, 3)
        Unknowns (c1, c2, psi): chord components and twist, rad.
    lam : numpy.ndarray, shape (N, m)
        Lagrange multipliers, rad^2 / mm.
    cables : Cables
        The constraints, arrays (N, m).
    l0, a : float
        Segment length and hole radius, mm.

    Returns
    -------
    objective : numpy.ndarray, shape (N,)
        f, rad^2.
    residual : numpy.ndarray, shape (N, 3 + m)
        (grad f + sum_j lam_j grad g_j, g): stationarity, then the constraints in mm.
    error : numpy.ndarray, shape (N,)
        Largest residual, stationarity relative to 1 + max|grad f| less its rounding floor.
    jacobian : numpy.ndarray, shape (N, 3 + m, 3 + m)
        The residual's derivative in (x, lam).
    """
    n_prob, m = lam.shape
    if n_prob <= _SCALAR_BATCH:
        return kkt_floats(
            x.tolist(),
            lam.tolist(),
            (x[:, 2:3] + cables.gamma).tolist(),
            cables.cos_eta.tolist(),
            cables.sin_eta.tolist(),
            cables.length.tolist(),
            l0,
            a,
            m,
        )
    obj = np.stack(objective_terms(x[:, 0], x[:, 1], x[:, 2], NumpyMath), axis=1)
    cab = np.stack(
        [
            np.stack(
                cable_terms(
                    x[:, 0],
                    x[:, 1],
                    x[:, 2] + cables.gamma[:, j],
                    cables.cos_eta[:, j],
                    cables.sin_eta[:, j],
                    cables.length[:, j],
                    l0,
                    a,
                    NumpyMath,
                ),
                axis=1,
            )
            for j in range(m)
        ],
        axis=1,
    )  # (N, m, 10)
    grad_f, grads, g = obj[:, 1:4], cab[:, :, 1:4], cab[:, :, 0]
    hess = obj[:, 4:] + np.einsum("nj,njk->nk", lam, cab[:, :, 4:])  # (N, 6)
    stationarity = grad_f + np.einsum("nj,njk->nk", lam, grads)
    residual = np.concatenate([stationarity, g], axis=1)
    # Stationarity is measured relative to the objective's gradient: near a turned-over disk
    # the multiplier grows without bound, and the rounding of lam * grad g with it.
    error = np.maximum(
        np.abs(stationarity).max(axis=1) / (1.0 + np.abs(grad_f).max(axis=1))
        - rounding_floor(l0, a, cables.length.min(axis=1)),
        np.abs(g).max(axis=1),
    )
    jac = np.zeros((n_prob, 3 + m, 3 + m))
    for k, (i, j) in enumerate(_SYM):
        jac[:, i, j] = jac[:, j, i] = hess[:, k]
    jac[:, 3:, :3] = grads
    jac[:, :3, 3:] = grads.transpose(0, 2, 1)
    return obj[:, 0], residual, error, jac


def newton(
    phi,
    length,
    l0,
    a,
    x0=None,
    lam0=None,
    options: SolverOptions = SolverOptions(),
    extra_steps: int = 0,
    rho: float = 1.0,
):
    """Solve N one-cable segment problems (docs/model.md) by Newton's method, all at once.

    Parameters
    ----------
    phi : array_like, shape (N,)
        Routing angles, rad.
    length : array_like, shape (N,)
        Target cable lengths, mm.
    l0, a : float
        Segment length and hole radius, mm.
    x0 : numpy.ndarray, shape (N, 3), optional
        Starting (c1, c2, psi); default the undeformed pose x = 0.
    lam0 : array_like, shape (N,), optional
        Starting multipliers; default 0.
    options : SolverOptions, optional
        Tolerance and iteration limit.
    extra_steps : int, optional
        Newton steps taken past the tolerance (see newton_cables).
    rho : float, optional
        Disk k's hole radius over disk k+1's, ``a`` (see Cables.single).

    Returns
    -------
    SegmentSolution
        ``lam`` (N,). Never raises for non-convergence: see ``converged``.
    """
    lam0 = None if lam0 is None else np.asarray(lam0, dtype=float)[:, None]
    sol = newton_cables(Cables.single(phi, length, rho), l0, a, x0, lam0, options, extra_steps)
    return replace(sol, lam=sol.lam[:, 0])


def newton_cables(
    cables: Cables, l0, a, x0=None, lam0=None, options: SolverOptions = SolverOptions(), extra_steps: int = 0
):
    """Solve N segment problems with m cable constraints each by Newton's method on the KKT system.

    Parameters
    ----------
    cables : Cables
        The constraints, arrays (N, m).
    l0, a : float
        Segment length and hole radius, mm.
    x0 : numpy.ndarray, shape (N, 3), optional
        Starting (c1, c2, psi), default x = 0 (a turned-over start is pulled back inside).
    lam0 : numpy.ndarray, shape (N, m), optional
        Starting multipliers; default 0.
    options : SolverOptions, optional
        Tolerance and iteration limit.
    extra_steps : int, optional
        Newton steps taken once a problem is within the tolerance, before it is done: an
        iterate within it can still be 1e-11 off in c1, c2, psi (1e-8 mm at the tip of a long
        robot), where one more step (quadratic convergence) lands at rounding level.

    Returns
    -------
    SegmentSolution
        ``lam`` (N, m); ``natural``: a strict constrained minimum. Never raises: see ``converged``.
    """
    n_prob, m = cables.length.shape
    z = np.zeros((n_prob, 3 + m))  # (c1, c2, psi, lam_1 .. lam_m)
    if x0 is not None:
        z[:, :3] = x0
    if lam0 is not None:
        z[:, 3:] = lam0
    q = z[:, 0] ** 2 + z[:, 1] ** 2
    if (q >= 1.0).any():  # a starting guess extrapolated past the turned-over disk
        z[q >= 1.0, :2] *= (0.999 / np.sqrt(q[q >= 1.0]))[:, None]
    with np.errstate(all="ignore"):  # a non-finite step fails its problem (see converged)
        if m == 1 and n_prob > _SCALAR_BATCH:
            return _newton_one_cable(z, cables, l0, a, options, extra_steps)
        return _newton_loop(z, cables, l0, a, options, extra_steps)


#: The largest Newton step (max-norm in c1, c2, psi) that the one-cable batch takes from within
#: the tolerance without evaluating its result (see _newton_one_cable): quadratic convergence
#: leaves an error of order its square.
SETTLED_STEP = 1e-8
#: The negative diagonal added to the multiplier block of the KKT matrix with several cables.
_DUAL_REGULARISATION = 1e-10


def _newton_loop(z, cables, l0, a, options, extra_steps=0):
    iterations = np.zeros(len(z), dtype=int)
    streak = np.zeros(len(z), dtype=int)  # evaluations within the tolerance in a row
    for it in range(options.max_iter + 1):
        objective, res, err, jac = kkt_system(z[:, :3], z[:, 3:], cables, l0, a)
        if jac.shape[1] > 4:
            # Several cables can be redundant to first order (three straight cables, or two
            # held on the neutral axis of a bend): the constraint gradients are then dependent
            # and the KKT matrix singular although the constraints hold. A small negative
            # diagonal in the multiplier block keeps the step defined; it changes the step, not
            # the solution (the residual is unchanged), and the inertia check below stays the
            # second-order test: H + J^T J / eps is positive definite iff H is on J's null space.
            jac[:, 3:, 3:] -= _DUAL_REGULARISATION * np.eye(jac.shape[1] - 3)
        within = err <= options.tol
        streak = np.where(within, streak + 1, 0)
        done = within & ((streak > extra_steps) | (it == options.max_iter))
        if it == options.max_iter or done.all():
            break
        step = _newton_steps(jac, res)
        step[done] = 0.0
        iterations += ~done
        # Keep the chord inside the unit disk (c3 > 0): a step that would leave it goes half
        # of the way to its edge instead (the fraction-to-the-boundary rule).
        xn = z[:, :2] + step[:, :2]
        outside = (xn * xn).sum(axis=1) >= 1.0
        if outside.any():
            c, dc = z[outside, :2], step[outside, :2]
            qa, qb, qc = (dc * dc).sum(1), (c * dc).sum(1), (c * c).sum(1) - 1.0
            t_edge = (-qb + np.sqrt(qb * qb - qa * qc)) / qa
            step[outside] *= 0.5 * t_edge[:, None]
        z = z + step
    converged = done & np.isfinite(z).all(axis=1)
    # Second-order check: the reduced Hessian is positive definite iff the KKT matrix has
    # exactly m negative eigenvalues and none zero (with one cable: iff det < 0, along a
    # branch that starts at a minimum).
    m = z.shape[1] - 3
    if m == 1:
        minimum = np.linalg.det(jac) < 0.0
    else:
        eig = np.linalg.eigvalsh(np.where(np.isfinite(jac), jac, 0.0))
        minimum = ((eig < 0).sum(axis=1) == m) & (np.abs(eig).min(axis=1) > 0)
    return SegmentSolution(
        x=z[:, :3],
        lam=z[:, 3:],
        objective=objective,
        residual=err,
        iterations=iterations,
        converged=converged,
        natural=converged & minimum,
    )


def _newton_one_cable(z, cables, l0, a, options, extra_steps=0):
    """``_newton_loop`` for one cable and many problems, on the KKT system's entries.

    The iterates of ``_newton_loop`` (the same terms, the same updates) up to rounding: the
    4 x 4 systems are solved in closed form (kkt_steps) rather than stacked for LAPACK, and
    det M < 0 (kkt_determinant) is the second-order test of ``_newton_loop``. With
    ``extra_steps``, a problem within the tolerance whose step is at most SETTLED_STEP takes
    that step and is done without another evaluation: by quadratic convergence its error is
    then of order the step squared (1e-16); its objective is carried along to first order,
    f + grad f . dx, and its residual and second-order test are those of the last evaluation.
    A larger step within the tolerance is taken and evaluated, as ``_newton_loop`` does.
    """
    c1, c2, psi, lam = (z[:, i].copy() for i in range(4))
    cos_eta, sin_eta, gamma, length = (v[:, 0] for v in (cables.cos_eta, cables.sin_eta, cables.gamma, cables.length))
    floor = rounding_floor(l0, a, length)
    iterations = np.zeros(len(z), dtype=int)
    done = np.zeros(len(z), dtype=bool)
    last = None  # the step taken after the last evaluation, when the loop ends on it
    for it in range(options.max_iter + 1):
        f, gf1, gf2, gf3, ho11, ho12, ho13, ho22, ho23, ho33 = objective_terms(c1, c2, psi, NumpyMath)
        g, gg1, gg2, gg3, hc11, hc12, hc13, hc22, hc23, hc33 = cable_terms(
            c1, c2, psi + gamma, cos_eta, sin_eta, length, l0, a, NumpyMath
        )
        r1, r2, r3 = gf1 + lam * gg1, gf2 + lam * gg2, gf3 + lam * gg3
        h11, h12, h13 = ho11 + lam * hc11, ho12 + lam * hc12, ho13 + lam * hc13
        h22, h23, h33 = ho22 + lam * hc22, ho23 + lam * hc23, ho33 + lam * hc33
        grad_max = np.maximum(np.maximum(np.abs(gf1), np.abs(gf2)), np.abs(gf3))
        stat_max = np.maximum(np.maximum(np.abs(r1), np.abs(r2)), np.abs(r3))
        err = np.maximum(stat_max / (1.0 + grad_max) - floor, np.abs(g))
        within = err <= options.tol
        if not extra_steps:
            done = within
        if it == options.max_iter:
            done |= within
            break
        if done.all():
            break
        step = kkt_steps((h11, h12, h13, h22, h23, h33), (gg1, gg2, gg3), (r1, r2, r3), g)
        d1, d2, d3, dl = (np.where(done, 0.0, d) for d in step)
        iterations += ~done
        # the fraction-to-the-boundary rule of _newton_loop
        n1, n2 = c1 + d1, c2 + d2
        outside = n1 * n1 + n2 * n2 >= 1.0
        if outside.any():
            oc1, oc2, od1, od2 = c1[outside], c2[outside], d1[outside], d2[outside]
            qa, qb, qc = od1 * od1 + od2 * od2, oc1 * od1 + oc2 * od2, oc1 * oc1 + oc2 * oc2 - 1.0
            t_edge = 0.5 * (-qb + np.sqrt(qb * qb - qa * qc)) / qa
            for d in (d1, d2, d3, dl):
                d[outside] *= t_edge
        c1, c2, psi, lam = c1 + d1, c2 + d2, psi + d3, lam + dl
        if extra_steps:
            small = np.maximum(np.maximum(np.abs(d1), np.abs(d2)), np.abs(d3)) <= SETTLED_STEP
            done |= within & small
            if done.all():
                last = (d1, d2, d3)
                break
    if last is not None:
        f = f + gf1 * last[0] + gf2 * last[1] + gf3 * last[2]
    x = np.stack([c1, c2, psi], axis=1)
    converged = done & np.isfinite(x).all(axis=1) & np.isfinite(lam)
    det = kkt_determinant((h11, h12, h13, h22, h23, h33), (gg1, gg2, gg3))
    return SegmentSolution(
        x=x,
        lam=lam[:, None],
        objective=f,
        residual=err,
        iterations=iterations,
        converged=converged,
        natural=converged & (det < 0.0),
    )


def _adjugate_terms(h, gg):
    """adj H's first row, A g and det M = -g^T A g of the KKT matrices M = [[H, g], [g^T, 0]]."""
    h11, h12, h13, h22, h23, h33 = h
    gg1, gg2, gg3 = gg
    a11, a12, a13 = h22 * h33 - h23 * h23, h13 * h23 - h12 * h33, h12 * h23 - h13 * h22
    a22, a23, a33 = h11 * h33 - h13 * h13, h12 * h13 - h11 * h23, h11 * h22 - h12 * h12
    ag1 = a11 * gg1 + a12 * gg2 + a13 * gg3
    ag2 = a12 * gg1 + a22 * gg2 + a23 * gg3
    ag3 = a13 * gg1 + a23 * gg2 + a33 * gg3
    return (a11, a12, a13), (ag1, ag2, ag3), -(gg1 * ag1 + gg2 * ag2 + gg3 * ag3)


def kkt_determinant(h, gg):
    """The determinants of one cable's KKT matrices M = [[H, g], [g^T, 0]].

    Parameters
    ----------
    h : tuple of numpy.ndarray
        H's entries (h11, h12, h13, h22, h23, h33), each shape (N,).
    gg : tuple of numpy.ndarray
        The constraint's gradient (g1, g2, g3), each shape (N,).

    Returns
    -------
    numpy.ndarray, shape (N,)
        det M = -g^T adj(H) g: negative where H is positive definite on g's tangent plane.
    """
    return _adjugate_terms(h, gg)[2]


def kkt_steps(h, gg, r, s):
    """Newton steps of one cable's KKT systems M (dx, dlam) = -(r, s), in closed form.

    With M = [[H, g], [g^T, 0]], A = adj H and X = [g]x (the cross-product matrix of g),

        adj M = [[-X H X^T, -A g], [-(A g)^T, det H]],    det M = -g^T A g,

    so dx = (g x (H (r x g)) + s A g) / det M and dlam = ((A g) . r - s det H) / det M: a
    few dozen products per problem instead of a stacked LAPACK call; no division by det H
    (a singular H with a regular M is solved); a singular M gives a non-finite step, which
    fails its problem's convergence test.

    Parameters
    ----------
    h : tuple of numpy.ndarray
        H's entries (h11, h12, h13, h22, h23, h33), each shape (N,).
    gg : tuple of numpy.ndarray
        The constraint's gradient (g1, g2, g3), each shape (N,).
    r : tuple of numpy.ndarray
        The stationarity residual (r1, r2, r3), each shape (N,).
    s : numpy.ndarray, shape (N,)
        The constraint's residual.

    Returns
    -------
    tuple of numpy.ndarray
        (dc1, dc2, dpsi, dlam), each shape (N,).
    """
    h11, h12, h13, h22, h23, h33 = h
    gg1, gg2, gg3 = gg
    r1, r2, r3 = r
    (a11, a12, a13), (ag1, ag2, ag3), det = _adjugate_terms(h, gg)
    w1, w2, w3 = r2 * gg3 - r3 * gg2, r3 * gg1 - r1 * gg3, r1 * gg2 - r2 * gg1
    v1 = h11 * w1 + h12 * w2 + h13 * w3
    v2 = h12 * w1 + h22 * w2 + h23 * w3
    v3 = h13 * w1 + h23 * w2 + h33 * w3
    det_h = h11 * a11 + h12 * a12 + h13 * a13
    inv = 1.0 / det
    return (
        (gg2 * v3 - gg3 * v2 + s * ag1) * inv,
        (gg3 * v1 - gg1 * v3 + s * ag2) * inv,
        (gg1 * v2 - gg2 * v1 + s * ag3) * inv,
        (ag1 * r1 + ag2 * r2 + ag3 * r3 - s * det_h) * inv,
    )


def _newton_steps(jac, res):
    """Solve jac @ step = -res for every problem; a singular system gives a NaN step."""
    try:
        return np.linalg.solve(jac, -res[..., None])[..., 0]
    except np.linalg.LinAlgError:
        steps = np.full(res.shape, np.nan)
        for i in range(len(res)):
            try:
                steps[i] = np.linalg.solve(jac[i], -res[i])
            except np.linalg.LinAlgError:
                pass
        return steps


def objective(x: np.ndarray) -> np.ndarray:
    """The segment objective f = acos(u1)^2 + acos(v2)^2.

    Parameters
    ----------
    x : numpy.ndarray, shape (N, 3)
        Unknowns (c1, c2, psi), psi in rad.

    Returns
    -------
    numpy.ndarray, shape (N,)
        f, rad^2.
    """
    return objective_terms(x[:, 0], x[:, 1], x[:, 2], NumpyMath)[0]


def zero_length_pose(phi, x0, l0, a, options: SolverOptions = SolverOptions()):
    """Where the one cable of docs/model.md reaches zero length: the natural branch's end at r = 0.

    The holes coincide (d = 0) on a line of poses: psi = -phi and c . m = l0 / (2 a), with
    m = (cos phi, -sin phi) the hole's direction (so only when a > l0 / 2); the objective picks
    the pose on it, found by Newton's method on the line's parameter s (c = l0/(2a) m + s m_perp)
    from the point of that line nearest to x0.

    Parameters
    ----------
    phi : array_like, shape (N,)
        Routing angles, rad.
    x0 : numpy.ndarray, shape (N, 3)
        A point of the branch just before its end, (c1, c2, psi).
    l0, a : float
        Segment length and hole radius, mm.
    options : SolverOptions, optional
        Tolerance and iteration limit.

    Returns
    -------
    x : numpy.ndarray, shape (N, 3)
        The pose (c1, c2, psi).
    ok : numpy.ndarray of bool, shape (N,)
        Converged to a minimum along the line, chord not turned over.
    """
    phi = np.asarray(phi, dtype=float)
    co, si = np.cos(phi), np.sin(phi)
    rho = l0 / (2.0 * a)
    s = x0[:, 0] * si + x0[:, 1] * co  # the component along m_perp = (sin phi, cos phi)

    def pose(s):
        return np.stack([rho * co + s * si, -rho * si + s * co, -phi], axis=1)

    ok = np.zeros(len(phi), dtype=bool)
    with np.errstate(all="ignore"):
        for _ in range(options.max_iter):
            x = pose(s)
            _, g1, g2, _, h11, h12, _, h22, _, _ = objective_terms(x[:, 0], x[:, 1], x[:, 2], NumpyMath)
            slope = g1 * si + g2 * co
            curve = h11 * si * si + 2 * h12 * si * co + h22 * co * co
            ok = (np.abs(slope) <= options.tol * (1.0 + np.abs(g1) + np.abs(g2))) & (curve > 0)
            if ok.all():
                break
            s = s - np.where(ok, 0.0, slope / curve)
        ok &= np.isfinite(s) & (rho * rho + s * s < 1.0)
    return pose(s), ok


def chord_and_rotation(x: np.ndarray):
    """Chord unit vectors and disk rotations Q = S(c) Rz(psi) from the unknowns.

    Parameters
    ----------
    x : numpy.ndarray, shape (..., 3)
        Unknowns (c1, c2, psi), psi in rad.

    Returns
    -------
    c : numpy.ndarray, shape (..., 3)
        Unit chords, c3 = sqrt(1 - c1^2 - c2^2).
    q : numpy.ndarray, shape (..., 3, 3)
        Rotations of disk k+1 relative to the frame F.
    """
    c1, c2 = x[..., 0], x[..., 1]
    c3 = np.sqrt(1.0 - c1**2 - c2**2)
    co, si = np.cos(x[..., 2]), np.sin(x[..., 2])
    # columns u = m - 2 (c.m) c, v = m' - 2 (c.m') c, w = S(c) e3 = 2 c3 c - e3; stored entry
    # by entry (each a contiguous array, as place_disks reads them), handed out (..., 3, 3)
    cm, cmp = -2.0 * (c1 * co + c2 * si), -2.0 * (c2 * co - c1 * si)
    w = 2.0 * c3
    c = np.stack([c1, c2, c3])
    q = np.stack(
        [cm * c1 + co, cmp * c1 - si, w * c1, cm * c2 + si, cmp * c2 + co, w * c2, cm * c3, cmp * c3, w * c3 - 1.0]
    )
    return np.moveaxis(c, 0, -1), np.moveaxis(q.reshape((3, 3) + c1.shape), (0, 1), (-2, -1))
