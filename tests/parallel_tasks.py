"""Chunk functions for tests/test_parallel.py: module-level, so spawned workers import them."""

import os
from pathlib import Path


def square(x):
    return x * x


def lost_once(task):
    """With a marker path: kills its worker the first time (as a machine lost mid-chunk) and
    answers the second; without one, answers."""
    marker, value = task
    if marker is not None and not Path(marker).exists():
        Path(marker).write_text("lost")
        os._exit(1)
    return value + 1


def always_lost(task):
    os._exit(1)
