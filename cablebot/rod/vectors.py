"""Small vector helpers of the rod's arrays (..., 3): skew matrices, dot, outer and cross
products and the largest magnitude, each cheaper than numpy's general call on the small arrays a
rod's residual takes many of. Numpy only."""

from __future__ import annotations

import numpy as np

EYE = np.eye(3)
_ONES = np.ones(3)
_MAXIMUM = np.maximum.reduce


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


def largest(a) -> float:
    """max |a| (0 for an empty array; nan if any is): ndarray.max without its Python layers, which
    cost more than the maximum itself on a rod's arrays (a residual evaluation takes several).

    Parameters
    ----------
    a : numpy.ndarray

    Returns
    -------
    float
    """
    return float(_MAXIMUM(np.abs(a), axis=None, initial=0.0))


def dot(a, b):
    """Dot products of (..., 3) arrays (a sum over a last axis of 3 is slow in numpy; a product
    with ones is not).

    Parameters
    ----------
    a, b : numpy.ndarray, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (...)
    """
    product = a * b
    return product.dot(_ONES) if product.ndim <= 2 else product @ _ONES  # (dot is slow past 2-D)


def outer(a, b):
    """Outer products a b^T of (..., 3) arrays.

    Parameters
    ----------
    a, b : numpy.ndarray, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
    """
    return a[..., :, None] * b[..., None, :]


_NEXT, _LAST = np.array([1, 2, 0]), np.array([2, 0, 1])


def per_element(h, ndim: int):
    """Element lengths h ready to scale arrays of ``ndim`` dimensions whose first axis is the element.

    Parameters
    ----------
    h : float or numpy.ndarray, shape (N,)
        One length for every element (the rod of equal segments), or one each, mm.
    ndim : int
        The dimensions of the arrays it multiplies.

    Returns
    -------
    float or numpy.ndarray, shape (N, 1, ...)
        ``h`` itself when it is one number.
    """
    if np.ndim(h) == 0:
        return h
    return np.reshape(h, (-1,) + (1,) * (ndim - 1))


def cross(a, b):
    """Cross products of (..., 3) arrays (for small arrays faster than np.cross, or than stacking
    the components: two gathers a side).

    Parameters
    ----------
    a, b : numpy.ndarray, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 3)
    """
    return a[..., _NEXT] * b[..., _LAST] - a[..., _LAST] * b[..., _NEXT]
