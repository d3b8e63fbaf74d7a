"""Derivatives of the shape with respect to the pull, from the solver's own KKT system.

A segment problem (cablebot/segment.py) is F(z, L) = 0 with z = (c1, c2, psi, lam_1..lam_m)
and L the cables' target lengths. By the implicit function theorem dz/dL = -J^{-1} dF/dL,
where J is the KKT Jacobian the Newton solver already builds: it is non-singular on the
natural branch (a strict constrained minimum), so the derivative exists there and is exact
up to rounding. The constraint g_j = (|d_j|^2 - L_j^2) / (2 L_j) has dg_j/dL_j = -(1 + g_j/L_j)
and d(grad g_j)/dL_j = -grad g_j / L_j (the numerator of grad g_j does not involve L_j).

The disk placement (kinematics.place_disks) is then differentiated in forward mode, base to
tip: F_{k+1} = F_k T_k, p_{k+1} = p_k + F_k s_k with T_k = Rz(phi_k) Q_k, s_k = l0 Rz(phi_k) c_k.
Numpy only.
"""

from __future__ import annotations

import numpy as np

from ..kinematic.forward import rz
from ..kinematic.segment import Cables, chord_and_rotation, kkt_system
from ..robot.model import check_uniform


def _length_sensitivity(x, lam, cables: Cables, l0: float, a: float) -> np.ndarray:
    """d x / d L of N solved segment problems with m cables: (N, 3, m), x = (c1, c2, psi), per mm
    of each cable's target length. x (N, 3) and lam (N, m) are the solutions."""
    _, residual, _, jac = kkt_system(x, lam, cables, l0, a)
    n_prob, m = lam.shape
    g = residual[:, 3:]  # (N, m), ~0 at a solution; kept for the exact derivative
    grads = jac[:, 3:, :3]  # (N, m, 3)
    rhs = np.zeros((n_prob, 3 + m, m))
    rhs[:, :3, :] = -(lam / cables.length)[:, None, :] * grads.transpose(0, 2, 1)
    rhs[:, 3:, :] = np.einsum("nj,jk->njk", -(1.0 + g / cables.length), np.eye(m))
    return -np.linalg.solve(jac, rhs)[:, :3, :]


def _multipliers(x, cables: Cables, l0: float, a: float) -> np.ndarray:
    """Least-squares Lagrange multipliers (N, m) of solved problems, from stationarity."""
    n_prob, m = cables.length.shape
    _, residual, _, jac = kkt_system(x, np.zeros((n_prob, m)), cables, l0, a)
    grad_f, grads = residual[:, :3], jac[:, 3:, :3]  # (N, 3), (N, m, 3)
    return np.linalg.solve(grads @ grads.transpose(0, 2, 1), -(grads @ grad_f[..., None]))[..., 0]


def _chord_rotation_derivative(x: np.ndarray):
    """Chord c (..., 3), rotation Q (..., 3, 3) and their derivatives with respect to
    x = (c1, c2, psi): dc (..., 3, 3) with dc[..., :, j] = dc/dx_j, dq (..., 3, 3, 3) with
    dq[..., j, :, :] = dQ/dx_j (see segment.chord_and_rotation for Q)."""
    c, q = chord_and_rotation(x)
    c1, c2, c3 = c[..., 0], c[..., 1], c[..., 2]
    co, si = np.cos(x[..., 2]), np.sin(x[..., 2])
    zero = np.zeros_like(c1)
    dc = np.zeros(x.shape + (3,))
    dc[..., 0, 0] = 1.0
    dc[..., 1, 1] = 1.0
    dc[..., 2, 0] = -c1 / c3
    dc[..., 2, 1] = -c2 / c3
    m = np.stack([co, si, zero], -1)
    mp = np.stack([-si, co, zero], -1)
    cm = np.einsum("...i,...i->...", c, m)
    cmp = np.einsum("...i,...i->...", c, mp)
    dq = np.zeros(x.shape[:-1] + (3, 3, 3))
    for j in range(3):
        dcj = dc[..., :, j]
        dm = mp if j == 2 else np.zeros_like(m)
        dmp = -m if j == 2 else np.zeros_like(m)
        dcm = np.einsum("...i,...i->...", dcj, m) + np.einsum("...i,...i->...", c, dm)
        dcmp = np.einsum("...i,...i->...", dcj, mp) + np.einsum("...i,...i->...", c, dmp)
        dq[..., j, :, 0] = dm - 2 * dcm[..., None] * c - 2 * cm[..., None] * dcj
        dq[..., j, :, 1] = dmp - 2 * dcmp[..., None] * c - 2 * cmp[..., None] * dcj
        dq[..., j, :, 2] = 2 * dcj[..., 2:3] * c + 2 * c3[..., None] * dcj
    return c, q, dc, dq


def segment_transforms(x, dx, phi, l0: float):
    """Segment transforms T = Rz(phi) Q, s = l0 Rz(phi) c and their derivatives.

    Parameters
    ----------
    x : numpy.ndarray, shape (..., 3)
        Segment solutions (c1, c2, psi), psi in rad.
    dx : numpy.ndarray, shape (..., 3, P)
        Their derivatives with respect to P parameters.
    phi : array_like, shape (...)
        Routing angles, rad.
    l0 : float
        Segment length, mm.

    Returns
    -------
    T : numpy.ndarray, shape (..., 3, 3)
    s : numpy.ndarray, shape (..., 3)
        mm.
    dT : numpy.ndarray, shape (..., P, 3, 3)
    ds : numpy.ndarray, shape (..., P, 3)
        mm per unit of each parameter.
    """
    c, q, dc, dq = _chord_rotation_derivative(x)
    turn = rz(phi)
    rot = turn @ q
    shift = l0 * np.einsum("...ij,...j->...i", turn, c)
    drot = np.einsum("...ij,...pjk->...pik", turn, np.einsum("...jab,...jp->...pab", dq, dx))
    dshift = l0 * np.einsum("...ij,...jp->...pi", turn, dc @ dx)
    return rot, shift, drot, dshift


def compose(rot, shift, drot, dshift, start):
    """Place the disks base to tip, with derivatives (forward mode).

    Parameters
    ----------
    rot, shift : numpy.ndarray, shapes (n, B.., 3, 3) and (n, B.., 3)
        Segment transforms (``segment_transforms``' T and s, mm).
    drot, dshift : numpy.ndarray, shapes (n, B.., P, 3, 3) and (n, B.., P, 3)
        Their derivatives with respect to P parameters.
    start : numpy.ndarray, shape (B.., 3, 3)
        Disk 0's frame.

    Returns
    -------
    points : numpy.ndarray, shape (n+1, B.., 3)
        Disk centres, mm.
    frames : numpy.ndarray, shape (n+1, B.., 3, 3)
    dpoints : numpy.ndarray, shape (n+1, B.., P, 3)
    dframes : numpy.ndarray, shape (n+1, B.., P, 3, 3)
    """
    n = len(rot)
    frame = np.broadcast_to(start, rot.shape[1:]).copy()
    point = np.zeros(shift.shape[1:])
    dframe = np.zeros(drot.shape[1:])
    dpoint = np.zeros(dshift.shape[1:])
    points, frames, dpoints, dframes = [point], [frame], [dpoint], [dframe]
    for k in range(n):
        dpoint = (
            dpoint
            + np.einsum("...pij,...j->...pi", dframe, shift[k])
            + np.einsum("...ij,...pj->...pi", frame, dshift[k])
        )
        point = point + np.einsum("...ij,...j->...i", frame, shift[k])
        dframe = dframe @ rot[k][..., None, :, :] + frame[..., None, :, :] @ drot[k]
        frame = frame @ rot[k]
        points.append(point)
        frames.append(frame)
        dpoints.append(dpoint)
        dframes.append(dframe)
    return np.stack(points), np.stack(frames), np.stack(dpoints), np.stack(dframes)


def solve_pairs(phi, la, ratios, l0: float, a: float, options):
    """One-cable segment problems on the natural branch, one per (angle, length, ratio) triple.

    All start from their traced branch and are solved in one Newton batch; the few that do not
    land on the branch (near its end) are solved by ``branch.solve_on_branch``.

    Parameters
    ----------
    phi : array_like, shape (K,)
        Routing angles, rad.
    la : array_like, shape (K,)
        Undeformed cable lengths, mm.
    ratios : array_like, shape (K,)
        Shortening ratios 1 - pull/La, each at or above its angle's branch end.
    l0, a : float
        Segment length and hole radius, mm.
    options : SolverOptions
        Tolerance, iteration limit and largest step.

    Returns
    -------
    x : numpy.ndarray, shape (K, 3)
        (c1, c2, psi), psi in rad.
    lam : numpy.ndarray, shape (K,)
        Multipliers, rad^2 / mm.

    Raises
    ------
    SolverError
        A problem could not be solved on its natural branch.
    """
    from ..kinematic.branch import natural_branches, solve_on_branch
    from ..kinematic.continuation import PREDICTOR_TOL
    from ..kinematic.segment import newton

    phi, la, ratios = (np.asarray(v, dtype=float) for v in (phi, la, ratios))
    uniq, which = np.unique(phi, return_inverse=True)
    branches = natural_branches(tuple(uniq.tolist()), l0, a, options)
    x0 = np.empty((len(phi), 3))
    lam0 = np.empty(len(phi))
    for u, b in enumerate(branches):
        mine = which == u
        x0[mine], lam0[mine] = b.at(ratios[mine])
    sol = newton(phi, la * ratios, l0, a, x0, lam0, options)
    x, lam = sol.x, sol.lam
    bad = np.flatnonzero(~(sol.natural & (np.abs(sol.x - x0).max(axis=1) <= 2 * PREDICTOR_TOL)))
    for i in bad:
        xi, _, _ = solve_on_branch(phi[i : i + 1], la[i : i + 1], ratios[i : i + 1], l0, a, options)
        x[i] = xi[0, 0]
        lam[i] = _multipliers(x[i : i + 1], Cables.single(phi[i : i + 1], la[i : i + 1] * ratios[i : i + 1]), l0, a)[
            0, 0
        ]
    return x, lam


def branch_sensitivity(phi, la, ratios, l0: float, a: float, options):
    """One-cable segment solutions on the natural branch and their derivative in the ratio r = 1 - pull/La.

    Parameters
    ----------
    phi, la, ratios : array_like, shape (K,)
        Routing angles (rad), undeformed cable lengths (mm) and shortening ratios, one per problem.
    l0, a : float
        Segment length and hole radius, mm.
    options : SolverOptions
        Tolerance, iteration limit and largest step.

    Returns
    -------
    x : numpy.ndarray, shape (K, 3)
        (c1, c2, psi), psi in rad.
    dx : numpy.ndarray, shape (K, 3)
        dx/dr.

    Raises
    ------
    SolverError
        A problem could not be solved on its natural branch.
    """
    x, lam = solve_pairs(phi, la, ratios, l0, a, options)
    cables = Cables.single(phi, np.asarray(la) * ratios)
    dx = _length_sensitivity(x, lam[:, None], cables, l0, a)[..., 0] * np.asarray(la)[:, None]
    return x, dx


def _segment_unknowns(frames: np.ndarray, phi: np.ndarray) -> np.ndarray:
    """x = (c1, c2, psi) of every segment (n, 3) from the disk frames (n+1, 3, 3) and the first
    cable's routing phi (n,) rad: Q = (F_k Rz(phi_k))^T F_{k+1} = S(c) Rz(psi), w = Q e3 = 2 c3 c - e3."""
    q = np.einsum("kji,kjl->kil", frames[:-1] @ rz(phi), frames[1:])
    w = q[:, :, 2]
    c = w + np.array([0.0, 0.0, 1.0])
    c /= np.linalg.norm(c, axis=1, keepdims=True)
    # S(c)^T Q = Rz(psi), S(c)^T = diag(1, 1, -1) (I - 2 c c^T)
    m = np.einsum("ij,kjl->kil", np.diag([1.0, 1.0, -1.0]), q - 2 * np.einsum("ki,kj,kjl->kil", c, c, q))
    return np.stack([c[:, 0], c[:, 1], np.arctan2(m[:, 1, 0], m[:, 0, 0])], axis=1)


def cables_tip_jacobian(robot, cables, profile) -> dict:
    """d tip / d pull of every pulled cable of a several-cables shape, from the KKT system.

    Parameters
    ----------
    robot : Robot
        The robot.
    cables : tuple of cables.Cable
        Its cables, the first one setting the frames.
    profile : cables.CablesProfile
        A shape from ``cables.solve_cables`` (its pulled cables are held, the others free).

    Returns
    -------
    dict of str to numpy.ndarray, shape (3,)
        For every pulled cable, the tip's derivative in its pull, mm per mm.
    """
    check_uniform(robot, "the tip Jacobian")
    from ..kinematic.cables import hole_angles
    from ..robot.model import cable_segment_lengths

    pulled = [j for j, c in enumerate(cables) if c.name in profile.pulls_mm]
    if not pulled:
        return {}
    n = robot.n
    ends = [c.last_disk(robot) for c in cables]
    alpha = np.array([hole_angles(robot, c) for c in cables])
    beta = alpha - alpha[0]
    la = np.array(
        [cable_segment_lengths(robot, c.routing) * (np.arange(n) < e) for c, e in zip(cables, ends, strict=True)]
    )
    phi1 = cables[0].routing.phi_rad
    x = _segment_unknowns(profile.frames, phi1)
    dx = np.zeros((n, 3, len(pulled)))
    # a segment's problem holds the pulled cables that pass it (cables.solve_cables_many)
    passing = [tuple(i for i, j in enumerate(pulled) if k < ends[j]) for k in range(n)]
    for group in sorted(set(passing) - {()}):
        segs = np.array([k for k in range(n) if passing[k] == group])
        js = [pulled[i] for i in group]
        total = la[js].sum(axis=1)  # (m,)
        share = np.array([profile.pulls_mm[cables[j].name] for j in js]) / total
        eta = beta[js][:, segs].T - phi1[segs, None]
        cab = Cables(np.cos(eta), np.sin(eta), beta[js][:, segs + 1].T, la[js][:, segs].T * (1.0 - share))
        lam = _multipliers(x[segs], cab, robot.l0, robot.a)
        sens = _length_sensitivity(x[segs], lam, cab, robot.l0, robot.a)  # (G, 3, m) per mm of length
        dx[np.ix_(segs, np.arange(3), np.array(group))] = sens * (-la[js][:, segs].T / total)[:, None, :]
    rot, shift, drot, dshift = segment_transforms(x, dx, phi1, robot.l0)
    _, _, dpoints, _ = compose(rot, shift, drot, dshift, rz(alpha[0, 0]))
    return {cables[j].name: dpoints[-1, i] for i, j in enumerate(pulled)}
