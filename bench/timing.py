"""What the benchmarks measure, the same way on Linux, macOS and Windows.

The bench scripts import it from their own folder (``python bench/bench_x.py`` puts bench/ on
the path). Only the standard library: where a platform does not count something (a child
process's CPU time and peak memory on Windows, the load average on Windows), the figure is None
and is printed as "n/a", so that the wall times still come out.
"""

import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

#: The ``cablebot`` console script beside this interpreter (a venv's bin/ or Scripts\\).
CABLEBOT = Path(sys.executable).with_name("cablebot.exe" if os.name == "nt" else "cablebot")


def load() -> str:
    """The machine's 1-minute load average as "load 1.2", or "load n/a" where there is none.

    Returns
    -------
    str
    """
    try:
        return f"load {os.getloadavg()[0]:.1f}"
    except (AttributeError, OSError):  # Windows has no load average
        return "load n/a"


def children_cpu() -> float | None:
    """CPU time (user + system) of this process's finished children so far, s.

    Returns
    -------
    float or None
        None on Windows, where ``os.times`` does not count children.
    """
    if os.name == "nt":
        return None
    times = os.times()
    return times.children_user + times.children_system


def run(cmd, **options) -> tuple[float, float | None]:
    """Run ``cmd`` to its end (its output captured, an error raised on failure).

    Parameters
    ----------
    cmd : list of str
    **options
        As ``subprocess.run`` (``cwd`` for instance).

    Returns
    -------
    wall : float
        Its wall time, s: what a user waits.
    cpu : float or None
        Its CPU time (user + system), s, which the load of a shared machine barely moves; None
        where the platform does not count it.
    """
    before = children_cpu()
    start = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True, **options)
    wall = time.perf_counter() - start
    after = children_cpu()
    return wall, None if before is None or after is None else after - before


def median(values) -> float | None:
    """The median of some figures, or None when one of them is not known.

    Parameters
    ----------
    values : iterable of float or None

    Returns
    -------
    float or None
    """
    values = list(values)
    return None if any(v is None for v in values) else statistics.median(values)


def peak_children_mib() -> float | None:
    """The largest peak memory (resident set) of the finished children so far, MiB.

    Returns
    -------
    float or None
        None where the platform does not report it (Windows).
    """
    try:
        import resource
    except ImportError:
        return None
    peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 1024  # bytes on macOS, KiB elsewhere


def shown(value: float | None, spec: str, unit: str = "") -> str:
    """A figure formatted with ``spec`` and followed by ``unit``, or "n/a".

    Parameters
    ----------
    value : float or None
    spec : str
        A format spec, such as ".2f".
    unit : str, optional

    Returns
    -------
    str
    """
    return "n/a" if value is None else f"{value:{spec}}{unit}"


def ms(seconds: float | None) -> str:
    """A time in whole milliseconds, "123 ms", or "n/a".

    Parameters
    ----------
    seconds : float or None

    Returns
    -------
    str
    """
    return shown(None if seconds is None else seconds * 1e3, ".0f", " ms")


def ratio(value: float | None, base: float | None, spec: str = ".2f") -> str:
    """``value / base`` formatted with ``spec``, or "n/a" when either is unknown.

    Parameters
    ----------
    value, base : float or None
    spec : str, optional

    Returns
    -------
    str
    """
    return "n/a" if value is None or not base else f"{value / base:{spec}}"
