"""Rows of numbers as ``%.14g`` text, formatted in numpy: the same bytes as Python's ``%``.

profiles.csv of a big sweep is ten million numbers, and Python formats each in about 250 ns
(bench/bench_sweep.py). Here the digits of a whole table are found by integer arithmetic on
arrays and spelled through tables of 4-digit groups, in about half the time; the few numbers
for which that arithmetic cannot vouch are formatted by Python.

Why the digits are Python's. For ``|x|`` in [1e-4, 1e4) with decimal exponent ``e`` (``10**e <=
|x| < 10**(e + 1)``, -4 <= e <= 3), ``%.14g`` writes ``m``, the integer nearest to the exact
``t = |x| * 10**(13 - e)`` (10**13 <= m < 10**14 unless rounding carries to 10**14; a tie to
even), in fixed notation with 13 - e decimals, dropping trailing zeros and a bare point.
numpy's ``y = |x| * 10.0**(13 - e)`` is ``t`` rounded once to a double (powers of ten up to
10**22 are exact), and rounding is monotonic: for any double ``h``, ``t < h`` gives ``y <= h``
and ``t > h`` gives ``y >= h``. Half-integers below 2**52 are doubles, so where ``y`` is strictly
between two of them, so is ``t``, and ``rint(y)`` is ``m``; where ``y`` is in (10**13, 10**14 -
1/2), so is ``t``: ``e`` is the exponent, and nothing carries. Where ``y`` is 10**13 (1.0, 10.0:
common), ``t`` is within 2**-10 of it (half the spacing of doubles there): above it ``m`` is
10**13, below it the exponent is e - 1 and the 14 digits of ``10 t``, within 0.01 of 10**14,
carry to the same text. ``e`` comes from log10, which may be one off next to a power of ten:
the test on ``y`` vouches for it. Zero is "0". Every other number (a ``y`` that is a
half-integer, out of the range, or not finite: rare) is formatted by Python.
"""

from __future__ import annotations

import numpy as np

_POWERS = 10.0 ** np.arange(18)  # exact
_WHOLE_POWERS = 10 ** np.arange(18, dtype=np.int64)


def _words(texts) -> np.ndarray:
    """Texts of up to 4 bytes as uint32 words (NUL-padded): one ``take`` copies a text."""
    return np.array(texts, dtype="S4").view(np.uint32)


#: The integer part, 0 to 9999, without leading zeros.
_WHOLE = _words([b"%d" % g for g in range(10000)])
#: [z * 10000 + g]: a group of 4 decimals, its trailing zeros dropped when z (no later decimal).
_GROUP = _words([b"%04d" % g for g in range(10000)] + [(b"%04d" % g).rstrip(b"0") for g in range(10000)])
#: [z * 10 + d]: the point and the first decimal; nothing when z and d is 0 (no decimals at all).
_POINT = _words([b".%d" % d for d in range(10)] + [b".%d" % d if d else b"" for d in range(10)])
#: [negative, first]: the separator before a cell (none before a row's first) and the sign.
_SIGN = _words([b",", b",-", b"", b"-"])
_SPACE_AS_NUL = bytes.maketrans(b" ", b"\0")
_WORDS = 7  # separator and sign, integer part, point and first decimal, 4 groups of decimals


def _cells(x: np.ndarray) -> np.ndarray:
    """``x`` (N,) as words (7, N): the text of cell i is its column, NUL bytes aside, without the sign."""
    n = len(x)
    a = np.abs(x)
    e = np.clip(np.floor(np.log10(np.fmin(a, 1e4))), -4, 3).astype(np.intp)  # fmin: nan as 1e4
    y = a * _POWERS.take(13 - e)
    sure = (y >= 1e13) & (y < 1e14 - 0.5) & (y - np.floor(y) != 0.5)
    m = np.rint(y, where=sure, out=np.zeros(n)).astype(np.int64)  # 0 where not sure: "0", replaced below
    scale = _WHOLE_POWERS.take(13 - e)
    whole = m // scale
    decimals = (m - whole * scale) * _WHOLE_POWERS.take(e + 4)  # 17 decimals: 1e-17 units
    groups = []
    for size in (10**16, 10**12, 10**8, 10**4):  # the first decimal, then 3 groups of 4 (and the last)
        groups.append(decimals // size)
        decimals -= groups[-1] * size
    first, g1, g2, g3, g4 = *groups, decimals
    z3 = g4 == 0  # every decimal after group 3 is zero
    z2 = z3 & (g3 == 0)
    z1 = z2 & (g2 == 0)
    words = np.empty((_WORDS, n), np.uint32)
    _WHOLE.take(whole, out=words[1])
    _POINT.take((z1 & (g1 == 0)) * 10 + first, out=words[2])
    _GROUP.take(z1 * 10000 + g1, out=words[3])
    _GROUP.take(z2 * 10000 + g2, out=words[4])
    _GROUP.take(z3 * 10000 + g3, out=words[5])
    _GROUP.take(g4 + 10000, out=words[6])
    other = np.flatnonzero(~sure & (a != 0))
    if len(other):  # by Python, space-padded; the sign is the separator word's (%.14g of -v is - and that of v)
        text = ((b"%-24.14g" * len(other)) % tuple(a[other].tolist())).translate(_SPACE_AS_NUL)
        words[1:, other] = np.frombuffer(text, np.uint32).reshape(-1, _WORDS - 1).T
    return words


def g14_rows(table) -> str:
    """CSV rows of a numeric table, every cell as ``"%.14g" % cell`` writes it (-0.0 as 0).

    Parameters
    ----------
    table : numpy.ndarray, shape (R, C)

    Returns
    -------
    str
        R lines, each of C comma-separated cells and a newline.
    """
    with np.errstate(all="ignore"):  # nan, inf, 0 and overflow are cells like others here
        x = (np.asarray(table, dtype=float) + 0.0).ravel()
        words = _cells(x)
    rows, columns = np.shape(table)
    _SIGN.take((x < 0).view(np.int8), out=words[0])
    words[0, ::columns] = _SIGN.take(2 + (x[::columns] < 0))  # a row's first cell: no separator
    lines = np.empty((rows, columns * _WORDS + 1), np.uint32)
    lines[:, :-1] = words.reshape(_WORDS, rows, columns).transpose(1, 2, 0).reshape(rows, columns * _WORDS)
    lines[:, -1] = _words([b"\n"])[0]
    return lines.tobytes().translate(None, b"\0").decode("ascii")
