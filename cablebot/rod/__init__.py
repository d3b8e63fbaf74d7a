"""The elastic-rod model (docs/mechanics.md): a Kirchhoff rod with sliding cables and dead loads.

Its settings (``budget``: the default elements, ``RodSettings``) load at once; the solver's names
load when first used, so that a command's options can show the rod's defaults without importing
the solver (and scipy) on every start-up.
"""

from importlib import import_module

from ..robot.cable_state import CableState
from .budget import DEFAULT_ELEMENTS, RodSettings

#: Where each of the solver's names lives (imported on first use).
_SOLVER_NAMES = {
    "RodModel": "cablebot.rod.model",
    "RodProfile": "cablebot.rod.profile",
    "solve_rod_cables": "cablebot.rod.api",
    "sweep_rod_cables": "cablebot.rod.api",
}

__all__ = ["DEFAULT_ELEMENTS", "CableState", "RodSettings", *_SOLVER_NAMES]


def __getattr__(name: str):
    """The solver's names, imported when first asked for (PEP 562)."""
    if name in _SOLVER_NAMES:
        return getattr(import_module(_SOLVER_NAMES[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
