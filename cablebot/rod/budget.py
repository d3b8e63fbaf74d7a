"""The budget of a rod solve (RodSettings: Newton iterations and wall-clock time) and its
accounting during one continuation (Budget). Long numpy calls run in a worker thread while the
caller waits in short slices, so that the time limit and Ctrl-C (SIGINT, delivered to the main
thread only between bytecodes) are answered within a fraction of a second. Standard library only.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import InputError

#: Newton iterations a shape may take by default, over every step tried (failed and cut ones too).
#: The rod's tests take at most a few hundred (a column brought to buckling, whose last steps are
#: cut down to 1/4096 of the path); a step that fails costs 30.
DEFAULT_MAX_ITERATIONS = 2000
#: How often a wait for a worker thread looks at the clock (s).
_SLICE = 0.05


#: Elements per segment by default: the tip is converged to 0.01 mm on the paper's routings
#: (bench/bench_mechanics.py shows the study).
DEFAULT_ELEMENTS = 20


@dataclass(frozen=True)
class RodSettings:
    """Settings of the rod's solver: the budget of each shape (a sweep's every shape has its own).

    max_iterations: Newton iterations allowed, counted over every continuation step tried.
    time_limit_s: wall-clock seconds allowed, or None for no limit.
    """

    max_iterations: int = DEFAULT_MAX_ITERATIONS
    time_limit_s: float | None = None

    def __post_init__(self) -> None:
        m = self.max_iterations
        if isinstance(m, bool) or not isinstance(m, int) or not 1 <= m <= 10**9:
            raise InputError(f"{m!r} is not a whole number from 1 to 1e9", field="settings.max_iterations")
        t = self.time_limit_s
        if t is not None and (
            isinstance(t, bool) or not isinstance(t, (int, float)) or not (math.isfinite(t) and t > 0)
        ):
            raise InputError(f"{t!r} is not a time in seconds (> 0) or None", field="settings.time_limit_s")


DEFAULT_SETTINGS = RodSettings()


class BudgetSpent(Exception):
    """The budget ran out: ``what`` it was (for the message) and the last Newton error seen."""

    def __init__(self, what: str, residual: float) -> None:
        super().__init__(what)
        self.what, self.residual = what, residual


class Budget:
    """One shape's account: iterations spent, the clock, the last Newton error seen and the path
    fraction ``reached`` (kept by the continuation, for the message)."""

    def __init__(self, settings: RodSettings) -> None:
        self.settings = settings
        self.spent = 0
        self.reached = 0.0
        self.residual = math.nan
        limit = settings.time_limit_s
        self.deadline = math.inf if limit is None else time.monotonic() + limit

    def _check(self) -> None:
        """Raise BudgetSpent past the iterations or the time allowed."""
        if self.spent > self.settings.max_iterations:
            raise BudgetSpent(f"its budget of {self.settings.max_iterations} Newton iterations", self.residual)
        if time.monotonic() > self.deadline:
            raise BudgetSpent(f"its time limit of {self.settings.time_limit_s:g} s", self.residual)

    def spend(self, error: float) -> None:
        """Count one Newton iteration from an iterate of this error.

        Parameters
        ----------
        error : float

        Raises
        ------
        BudgetSpent
        """
        self.spent += 1
        self.residual = error
        self._check()

    def run(self, call: Callable[..., Any], *args: Any) -> Any:
        """``call(*args)`` in a worker thread (numpy's linear algebra releases the GIL), waited for
        in short slices: the time limit and Ctrl-C are answered while it runs. Past the limit
        it is left to finish in the background (a daemon thread: it holds no lock of ours).

        Parameters
        ----------
        call : callable
        *args
            Its arguments.

        Returns
        -------
        object
            What ``call`` returns.

        Raises
        ------
        BudgetSpent
            The time ran out (or what ``call`` raised).
        """
        out: list[Any] = []
        failed: list[BaseException] = []

        def work() -> None:
            try:
                out.append(call(*args))
            except BaseException as e:  # handed to the caller's thread
                failed.append(e)

        worker = threading.Thread(target=work, name="cablebot-rod", daemon=True)
        worker.start()
        while worker.is_alive():
            worker.join(_SLICE)
            self._check()
        if failed:
            raise failed[0]
        return out[0]
