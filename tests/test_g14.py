"""g14_rows writes every number as Python's ``"%.14g" % x`` does (C's correctly rounded
conversion), byte for byte: random doubles of every magnitude and bit pattern, numbers one
unit away from the half-integers where 14-digit rounding turns, powers of ten and their
neighbours, zeros of both signs, nan and infinities."""

import numpy as np
import pytest

from cablebot.output.g14 import g14_rows


def by_python(table):
    table = np.asarray(table, dtype=float) + 0.0  # -0.0 as 0, as the tables write it
    rows, columns = table.shape
    return ((",".join(["%.14g"] * columns) + "\n") * rows) % tuple(table.ravel().tolist())


def edge_values():
    """Where the 14-digit text changes: decades, their neighbours, ties of the 14th digit."""
    values = [
        0.0,
        -0.0,
        np.nan,
        np.inf,
        -np.inf,
        5e-324,
        2.2250738585072014e-308,
        1.7976931348623157e308,
        0.1,
        0.30000000000000004,
        1 / 3,
        2 / 3,
        180.0,
        123456789012.5,
        9.99999999999995e-5,
        2.0**53,
    ]
    for k in range(-25, 25):
        for v in (10.0**k, 0.5 * 10.0**k, 9.99999999999995 * 10.0**k, 9.9999999999999 * 10.0**k):
            values += [v, np.nextafter(v, 0.0), np.nextafter(v, np.inf)]
        for m in (10**13, 10**13 + 1, 5 * 10**13 + 7, 7 * 10**13 + 3, 10**14 - 1):  # m + 1/2 units of the 14th
            tie = (m + 0.5) * 10.0 ** (k - 13)  # digit, and the doubles within 8 units of it
            values += list(tie + np.spacing(tie) * np.arange(-8, 9))
    values = np.array(values)
    return np.concatenate([values, -values])[:, None]


def random_tables():
    rng = np.random.default_rng(15)
    n = 20000
    yield "mm", rng.uniform(-200, 200, (n, 9))
    yield "magnitudes", rng.choice([-1, 1], (n, 7)) * 10.0 ** rng.uniform(-30, 30, (n, 7))
    yield "bits", rng.integers(0, 2**64, (n, 5), dtype=np.uint64).view(float)
    k = rng.integers(0, 15, (n, 5))
    yield "few decimals", np.round(rng.uniform(-1e4, 1e4, (n, 5)) * 10.0**k) / 10.0**k
    yield "whole", rng.integers(-(10**6), 10**6, (n, 3)).astype(float)


@pytest.mark.parametrize(
    "name, table", [*random_tables(), ("edges", edge_values())], ids=lambda v: v if isinstance(v, str) else ""
)
def test_the_same_bytes_as_python(name, table):
    with np.errstate(invalid="ignore"):
        assert g14_rows(table) == by_python(table)


def test_a_table_shape():
    assert g14_rows(np.array([[1.5, -0.0, 2e-5], [10.0, 1e20, -3.25]])) == "1.5,0,2e-05\n10,1e+20,-3.25\n"
    assert g14_rows(np.zeros((0, 4))) == ""
