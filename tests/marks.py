"""Marks shared by the test modules."""

import pytest


def first_fast(values, fast: int = 1) -> list:
    """The parameters of a heavy check: the first ``fast`` in the fast set, the rest marked slow
    (``pytest -m slow``, which CI runs too). A tuple is one case of several arguments."""
    return [
        pytest.param(*(v if isinstance(v, tuple) else (v,)), marks=[] if i < fast else [pytest.mark.slow])
        for i, v in enumerate(values)
    ]
