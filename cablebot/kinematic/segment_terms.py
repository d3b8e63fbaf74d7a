"""The terms of the segment problem (see cablebot.segment): the objective, the cable chord and
one cable's length constraint, each with its first and second derivatives in x = (c1, c2, psi).

Every function takes ``xp``, the elementwise functions to use: numpy's for arrays (the
vectorised path) or Python's math for floats (a few problems, far less overhead).
"""

from __future__ import annotations

import math

import numpy as np

#: Below this angle (rad) the derivative factors of acos(x)^2 use their series.
_SMALL_ANGLE = 1e-3


class NumpyMath:
    """Elementwise functions for arrays: the vectorised path."""

    sqrt, cos, sin, atan2, where = np.sqrt, np.cos, np.sin, np.arctan2, np.where


class _ScalarMath:
    """The same functions for Python floats: for a handful of problems, plain floats beat
    numpy's per-call overhead by an order of magnitude."""

    sqrt, cos, sin, atan2 = math.sqrt, math.cos, math.sin, math.atan2

    @staticmethod
    def where(cond, yes, no):
        return yes if cond else no


def _acos2_parts(cos_t, sin_t, xp):
    """F(x) = acos(x)^2 with F'(x) and F''(x), given cos and sin (>= 0) of the angle."""
    theta = xp.atan2(sin_t, cos_t)
    small = theta < _SMALL_ANGLE
    sin_safe = xp.where(small, 1.0, xp.where(sin_t > 1e-100, sin_t, 1e-100))  # theta = pi: fails, not raises
    th2 = theta * theta
    d1 = xp.where(small, 1.0 + th2 / 6.0, theta / sin_safe)
    d2 = xp.where(small, 1.0 / 3.0 + th2 * (2.0 / 15.0), (sin_t - theta * cos_t) / sin_safe**3)
    return th2, -2.0 * d1, 2.0 * d2


def objective_terms(c1, c2, psi, xp):
    """f = acos(u1)^2 + acos(v2)^2 with its gradient (3) and Hessian (6: 11 12 13 22 23 33).

    Parameters
    ----------
    c1, c2, psi : array_like or float
        The chord components and the twist (rad).
    xp : module
        The math of the arguments (NumpyMath or math).

    Returns
    -------
    tuple
        f, its gradient (3 terms) and its Hessian (6 terms).
    """
    c3 = xp.sqrt(1.0 - c1 * c1 - c2 * c2)
    co, si = xp.cos(psi), xp.sin(psi)
    cm = c1 * co + c2 * si
    cmp = c2 * co - c1 * si
    u1, u2, u3 = co - 2 * cm * c1, si - 2 * cm * c2, -2 * cm * c3
    v1, v2, v3 = -si - 2 * cmp * c1, co - 2 * cmp * c2, -2 * cmp * c3
    # The angles' sines come from cross products (full precision near zero).
    fa, dA, ddA = _acos2_parts(u1, xp.sqrt(u2 * u2 + u3 * u3), xp)
    fb, dB, ddB = _acos2_parts(v2, xp.sqrt(v1 * v1 + v3 * v3), xp)
    # Gradients of u1 = R11 and v2 = R22 with respect to (c1, c2, psi).
    a1, a2, a3 = -2 * (co * c1 + cm), -2 * si * c1, v1
    b1, b2, b3 = 2 * si * c2, -2 * (co * c2 + cmp), -u2
    return (
        fa + fb,
        dA * a1 + dB * b1,
        dA * a2 + dB * b2,
        dA * a3 + dB * b3,
        ddA * a1 * a1 + ddB * b1 * b1 - 4 * co * dA,
        ddA * a1 * a2 + ddB * b1 * b2 + 2 * si * (dB - dA),
        ddA * a1 * a3 + ddB * b1 * b3 + dA * (2 * si * c1 - 2 * cmp) + dB * 2 * co * c2,
        ddA * a2 * a2 + ddB * b2 * b2 - 4 * co * dB,
        ddA * a2 * a3 + ddB * b2 * b3 - dA * 2 * co * c1 + dB * (2 * si * c2 + 2 * cm),
        ddA * a3 * a3 + ddB * b3 * b3 - dA * u1 - dB * v2,
    )


def _chord_terms(c1, c2, psi, cos_eta, sin_eta, l0, a, xp):
    """The cable chord d = l0 c + a (m - 2 (c.m) c) - a (cos eta, sin eta, 0) and its Jacobian
    j_ik = d d_i / d x_k, with the shared factors (c3, cos psi, sin psi, c.m, c.m', l0 - 2 a c.m)."""
    c3 = xp.sqrt(1.0 - c1 * c1 - c2 * c2)
    co, si = xp.cos(psi), xp.sin(psi)
    cm = c1 * co + c2 * si
    cmp = c2 * co - c1 * si
    kap = l0 - 2 * a * cm
    d = (kap * c1 + a * (co - cos_eta), kap * c2 + a * (si - sin_eta), kap * c3)
    r1, r2 = c1 / c3, c2 / c3
    jac = (
        kap - 2 * a * co * c1,
        -2 * a * si * c1,
        -2 * a * cmp * c1 - a * si,
        -2 * a * co * c2,
        kap - 2 * a * si * c2,
        -2 * a * cmp * c2 + a * co,
        -2 * a * co * c3 - kap * r1,
        -2 * a * si * c3 - kap * r2,
        -2 * a * cmp * c3,
    )
    return d, jac, (c3, co, si, cm, cmp, kap, r1, r2)


def cable_terms(c1, c2, psi, cos_eta, sin_eta, length, l0, a, xp):
    """One cable's length constraint g = (|d|^2 - L^2) / (2 L) with its gradient (3) and
    Hessian (6).

    The cable runs from the hole a (cos eta, sin eta, 0) of disk k to the hole of disk k+1 at
    angle psi in its frame (psi: the twist plus the hole's angle on the disk):
    d = l0 c + a (m - 2 (c.m) c) - a (cos eta, sin eta, 0), m = (cos psi, sin psi, 0).

    Parameters
    ----------
    c1, c2, psi : array_like or float
        The chord components and the hole's angle (rad).
    cos_eta, sin_eta : array_like or float
        The hole's direction on disk k.
    length : array_like or float
        The cable's target length L in the segment, mm.
    l0, a : float
        Backbone length of a segment and hole radius, mm.
    xp : module
        The math of the arguments (NumpyMath or math).

    Returns
    -------
    tuple
        g, its gradient (3 terms) and its Hessian (6 terms).
    """
    (d1, d2, d3), jac, (c3, co, si, cm, cmp, kap, r1, r2) = _chord_terms(c1, c2, psi, cos_eta, sin_eta, l0, a, xp)
    j11, j12, j13, j21, j22, j23, j31, j32, j33 = jac
    dc = d1 * c1 + d2 * c2 + d3 * c3
    e1 = d1 - d3 * r1
    e2 = d2 - d3 * r2
    ic3 = kap * d3 / c3**3
    inv_l = 1.0 / length
    return (
        (d1 * d1 + d2 * d2 + d3 * d3 - length * length) * (0.5 * inv_l),
        (-2 * a * co * dc + kap * e1) * inv_l,
        (-2 * a * si * dc + kap * e2) * inv_l,
        (-2 * a * cmp * dc + a * (d2 * co - d1 * si)) * inv_l,
        (j11 * j11 + j21 * j21 + j31 * j31 - 4 * a * co * e1 - ic3 * (1 - c2 * c2)) * inv_l,
        (j11 * j12 + j21 * j22 + j31 * j32 - 2 * a * (co * e2 + si * e1) - ic3 * c1 * c2) * inv_l,
        (j11 * j13 + j21 * j23 + j31 * j33 + 2 * a * (si * dc - cmp * e1)) * inv_l,
        (j12 * j12 + j22 * j22 + j32 * j32 - 4 * a * si * e2 - ic3 * (1 - c1 * c1)) * inv_l,
        (j12 * j13 + j22 * j23 + j32 * j33 - 2 * a * (co * dc + cmp * e2)) * inv_l,
        (j13 * j13 + j23 * j23 + j33 * j33 + 2 * a * cm * dc - a * (d1 * co + d2 * si)) * inv_l,
    )


def rounding_floor(l0, a, length):
    """The relative rounding of a constraint gradient, about eps (l0 + a) / L.

    The chord d is a difference of lengths of order l0 + a, and grad g = J^T d / L. Near zero
    cable length it is the floor below which stationarity cannot be measured; elsewhere it is
    about 1e-15.

    Parameters
    ----------
    l0, a : float
        mm.
    length : array_like or float
        The cable's length L, mm.

    Returns
    -------
    array_like or float
    """
    return 8.0 * 2.220446049250313e-16 * (l0 + a) / length


def kkt_floats(x, lam, psi_j, cos_eta, sin_eta, length, l0, a, m):
    """segment.kkt_system for a few problems, in Python floats (the same terms; far less overhead).

    Parameters
    ----------
    x : sequence of (c1, c2, psi)
    lam : sequence of sequences of float
        Each problem's m multipliers.
    psi_j, cos_eta, sin_eta, length : sequences
        Each problem's cables, as ``segment.Cables`` holds them.
    l0, a : float
        mm.
    m : int
        Cables per problem.

    Returns
    -------
    tuple
        Objective, residuals, errors and Jacobians, as ``segment.kkt_system``.
    """
    size = 3 + m
    objective, residuals, errors, jacs = [], [], [], []
    for i, (c1, c2, psi) in enumerate(x):
        try:
            f, residual, error, jac = _kkt_float(
                c1, c2, psi, lam[i], psi_j[i], cos_eta[i], sin_eta[i], length[i], l0, a, m
            )
        except (ZeroDivisionError, ValueError, OverflowError):  # a turned-over chord: this problem fails
            f, residual, error, jac = math.nan, [math.nan] * size, math.nan, [math.nan] * (size * size)
        objective.append(f)
        residuals.append(residual)
        errors.append(error)
        jacs.append(jac)
    return np.array(objective), np.array(residuals), np.array(errors), np.array(jacs).reshape(len(x), size, size)


def _kkt_float(c1, c2, psi, lam, psi_j, cos_eta, sin_eta, length, l0, a, m):
    f, gf1, gf2, gf3, *hess = objective_terms(c1, c2, psi, _ScalarMath)
    s1, s2, s3, g, grads = gf1, gf2, gf3, [], []
    for j in range(m):
        gj, gg1, gg2, gg3, *hj = cable_terms(c1, c2, psi_j[j], cos_eta[j], sin_eta[j], length[j], l0, a, _ScalarMath)
        lj = lam[j]
        s1, s2, s3 = s1 + lj * gg1, s2 + lj * gg2, s3 + lj * gg3
        hess = [h + lj * e for h, e in zip(hess, hj, strict=True)]
        g.append(gj)
        grads.append((gg1, gg2, gg3))
    h11, h12, h13, h22, h23, h33 = hess
    jac = [
        h11,
        h12,
        h13,
        *(gr[0] for gr in grads),
        h12,
        h22,
        h23,
        *(gr[1] for gr in grads),
        h13,
        h23,
        h33,
        *(gr[2] for gr in grads),
    ]
    for gr in grads:
        jac += [*gr, *([0.0] * m)]
    error = max(
        max(abs(s1), abs(s2), abs(s3)) / (1.0 + max(abs(gf1), abs(gf2), abs(gf3))) - rounding_floor(l0, a, min(length)),
        max(abs(v) for v in g),
    )
    return f, [s1, s2, s3, *g], error, jac
