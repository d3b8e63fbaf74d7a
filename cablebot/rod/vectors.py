"""Small vector helpers of the rod's arrays (..., 3): skew matrices, dot, outer and cross
products and the largest magnitude, each cheaper than numpy's general call on the small arrays a
rod's residual takes many of. Numpy only."""

from __future__ import annotations

import numpy as np

EYE = np.eye(3)
_ONES = np.ones(3)
_MAXIMUM = np.maximum.reduce


#: [e_k]x flattened (index 3 i + j), one row per axis k: [v]x = v @ _HAT_BASIS, one product (cheaper
#: than writing the six entries).
_HAT_BASIS = np.zeros((3, 9))
_HAT_BASIS[0, [5, 7]] = -1.0, 1.0  # (1, 2) = -v_0, (2, 1) = v_0
_HAT_BASIS[1, [2, 6]] = 1.0, -1.0  # (0, 2) = v_1, (2, 0) = -v_1
_HAT_BASIS[2, [1, 3]] = -1.0, 1.0  # (0, 1) = -v_2, (1, 0) = v_2


def hat(v):
    """Skew matrices [v]x of vectors.

    Parameters
    ----------
    v : numpy.ndarray, shape (..., 3)

    Returns
    -------
    numpy.ndarray, shape (..., 3, 3)
    """
    v = np.asarray(v, dtype=float)
    return v.reshape(-1, 3).dot(_HAT_BASIS).reshape(v.shape + (3,))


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
    if not isinstance(h, np.ndarray) or h.ndim == 0:  # (np.ndim's dispatch costs more than the product)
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
