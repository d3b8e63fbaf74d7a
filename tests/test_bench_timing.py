"""bench/timing.py: the benchmarks' figures where a platform lacks one (Windows: no child CPU
time, no peak memory, no load average) come out as "n/a", and the wall times still do."""

from __future__ import annotations

import builtins
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "bench"))
import timing  # noqa: E402


def test_figures_on_this_platform():
    wall, cpu = timing.run([sys.executable, "-c", "sum(range(10**6))"])
    assert wall > 0
    if os.name != "nt":
        assert cpu is not None and 0 < cpu < 60
        assert timing.load().startswith("load ") and timing.load() != "load n/a"


def test_a_platform_without_them(monkeypatch):
    monkeypatch.delattr(os, "getloadavg", raising=False)
    monkeypatch.setattr(os, "name", "nt")
    real_import = builtins.__import__

    def no_resource(name, *args, **kwargs):
        if name == "resource":
            raise ImportError(name)
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_resource)
    assert timing.load() == "load n/a"
    assert timing.children_cpu() is None and timing.peak_children_mib() is None
    wall, cpu = timing.run([sys.executable, "-c", "pass"])
    assert wall > 0 and cpu is None
    b = timing.median([cpu, cpu])
    assert b is None and timing.ms(b) == "n/a" and timing.ratio(1.0, b) == "n/a"
    assert timing.shown(None, ".1f", " s") == "n/a"


@pytest.mark.parametrize("values,expected", [([1.0, 3.0, 2.0], "2.00"), ([1.0, None], "n/a")])
def test_median_and_ratio(values, expected):
    assert timing.ratio(timing.median(values), 1.0) == expected
    assert timing.ms(0.1234) == "123 ms"
