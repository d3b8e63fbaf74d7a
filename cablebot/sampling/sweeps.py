"""A frictionless rod sweep in chunks of steps fixed by the sweep alone, each chunk continued from
the straight robot: the same numbers in one process, on --workers or on a cluster.

Without friction the rod's shape at a step does not depend on the path to it, so a chunk may
start afresh; with friction it does (the hysteresis), and such a sweep is solved whole.
"""

from __future__ import annotations

from ..api.shape import Shapes
from ..api.spec import Spec
from ..parallel import run_chunks, split

__all__ = ["ROD_SWEEP_CHUNK", "sweep_in_chunks"]

#: Steps of a rod sweep continued one from another before the next chunk starts from the
#: straight robot (a constant of the sweep, never of the workers).
ROD_SWEEP_CHUNK = 100


def solve_sweep_chunk(task: tuple) -> list:
    """One chunk of a sweep: its steps continued from the straight robot (module-level: the
    workers call it by name).

    Parameters
    ----------
    task : (Spec, list of steps, list of str, int or None, RodSettings or None)

    Returns
    -------
    list of Shape
    """
    spec, steps, branches, elements, settings = task
    return list(spec.sweep_steps(steps, "mechanics", branches=branches, elements=elements, settings=settings))


def sweep_in_chunks(
    spec: Spec,
    steps: list,
    branches: list[str],
    elements: int | None,
    settings=None,
    workers: int = 1,
    scheduler: str | None = None,
    progress=None,
) -> Shapes:
    """A frictionless rod sweep, chunk by chunk.

    Parameters
    ----------
    spec : Spec
        Without friction.
    steps : list of (dict, dict)
    branches : list of str
    elements : int or None
    settings : rod.RodSettings, optional
    workers : int, optional
    scheduler : str, optional
    progress : callable, optional
        ``progress(done, total)`` in steps.

    Returns
    -------
    Shapes
    """
    if any(c.friction > 0 for c in spec.cables):
        raise ValueError("a sweep with friction depends on its path: it is solved whole")
    chunks = split(len(steps), ROD_SWEEP_CHUNK)
    tasks = [(spec, steps[c.start : c.stop], branches[c.start : c.stop], elements, settings) for c in chunks]
    stepped = None
    if progress is not None:

        def stepped(done: int, total: int) -> None:
            progress(sum(c.size for c in chunks[:done]), len(steps))

    parts = run_chunks(solve_sweep_chunk, tasks, workers, scheduler, stepped)
    return Shapes([shape for part in parts for shape in part])
