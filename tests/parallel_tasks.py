"""Chunk functions for tests/test_parallel.py: module-level, so spawned workers import them."""

import os
from pathlib import Path


def square(x):
    return x * x


def lost_once(task):
    """Kills its worker the first time (as a machine lost mid-chunk), answers the second."""
    marker, value = task
    if not Path(marker).exists():
        Path(marker).write_text("lost")
        os._exit(1)
    return value + 1


def always_lost(task):
    os._exit(1)
