"""The workspace: the tips a robot reaches when some of its cables range over their pulls or
tensions and the others are free (``cablebot workspace``, docs/tolerance.md)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..api.spec import Spec
from ..errors import InputError
from ..parallel import Chunk, run_chunks, split
from .solving import solve_many

__all__ = ["CHUNK", "Range", "Workspace", "design", "explore", "hull_volume", "largest_pull", "slack_shape"]

#: Points a chunk, by model (fixed by the work, never by the workers).
CHUNK = {"kinematic": 2000, "mechanics": 50}
#: Points of a workspace at most: the hull and the figure hold them all.
MAX_POINTS = 1_000_000


@dataclass(frozen=True)
class Range:
    """A cable's range: its pull (``kind`` "pull", mm) or tension ("tension", N) from 0 to ``high``."""

    cable: str
    kind: str
    high: float

    @property
    def column(self) -> str:
        """Its column in points.csv."""
        return f"{self.cable}_pull_mm" if self.kind == "pull" else f"{self.cable}_tension_N"


@dataclass(frozen=True)
class Workspace:
    """What a workspace run solves: the spec, the ranged cables, the model."""

    spec: Spec
    ranges: tuple[Range, ...]
    model: str
    elements: int | None

    @property
    def slack_rule(self) -> bool:
        """Whether a point's cables may go slack (see ``slack_shape``): the kinematic model with
        two or more ranged pulls (a lone held cable never conflicts)."""
        return self.model == "kinematic" and sum(r.kind == "pull" for r in self.ranges) > 1


def slack_shape(spec: Spec, pulls: dict[str, float]):
    """The kinematic shape of pulls that conflict when every cable is held: some cables slack.

    A motor at a pull p holds its cable's path at La - p or shorter: taut, or slack when the
    shape leaves its path shorter still. The kinematic model holds a given cable taut (even at
    0), so cables on one side that every shape shortens together conflict. This frees the
    fewest cables (in the order given, for a tie) for which the shape of the others, held as
    ``Spec.solve`` holds them, leaves each freed cable slack by at least its pull.

    Parameters
    ----------
    spec : Spec
    pulls : dict of str to float
        The point's pulls, mm (at least two).

    Returns
    -------
    (numpy.ndarray, tuple of str) or None
        The tip (3,) mm and the slack cables; None when no choice of slack cables solves.
    """
    import itertools

    from ..errors import CablebotError

    names = list(pulls)
    # the path a slack cable leaves: as short as its effective pull (its pull law's) asks, or shorter
    needed = {c.name: c.effective_pull(pulls[c.name]) for c in spec.cables if c.name in pulls}
    for count in range(1, len(names)):
        for slack in itertools.combinations(names, count):
            held = {n: p for n, p in pulls.items() if n not in slack}
            try:
                shape = spec.solve(pulls=held)
            except CablebotError:
                continue
            if all(shape.cables[n].slack_mm >= needed[n] for n in slack):
                return shape.tip, slack
    return None


def largest_pull(spec: Spec, name: str) -> float:
    """A cable's largest reachable pull on its own (the other cables free), kinematic model.

    Parameters
    ----------
    spec : Spec
    name : str

    Returns
    -------
    float
        mm (a given pull: through the cable's pull law).

    Raises
    ------
    InputError
        A cable fixed below the tip (its largest pull is not traced): give its range.
    """
    cable = next(c for c in spec.cables if c.name == name)
    alone = Spec(spec.robot, (cable,))
    largest = alone.solve(pulls={name: 0.0}).max_pull_mm if cable.last_disk(spec.robot) == spec.robot.n else None
    if largest is None:
        raise InputError(
            f"cable {name!r} ends below the tip, where its largest pull is not traced: give its max_pull",
            field="max_pull",
            mentions=("max_pull",),
        )
    return float(largest)


def design(ranges: tuple[Range, ...], samples: int, method: str, seed: int) -> np.ndarray:
    """The inputs to solve: a Latin hypercube of ``samples`` points or a grid, each range from 0.

    Parameters
    ----------
    ranges : tuple of Range
    samples : int
    method : str
        "lhs" (a Latin hypercube from ``seed``) or "grid" (round(samples ** (1 / d))
        values a cable, at least 2).
    seed : int

    Returns
    -------
    numpy.ndarray, shape (S, len(ranges))
    """
    highs = np.array([r.high for r in ranges])
    if method == "grid":
        per = max(2, int(round(samples ** (1.0 / len(ranges)))))
        axes = np.meshgrid(*[np.linspace(0.0, 1.0, per)] * len(ranges), indexing="ij")
        unit = np.stack([a.ravel() for a in axes], axis=1)
    else:
        rng = np.random.default_rng(seed)  # each cable's range in `samples` strata, one point in each
        unit = np.stack([(rng.permutation(samples) + rng.random(samples)) / samples for _ in ranges], axis=1)
    return unit * highs


def solve_chunk(task: tuple[Workspace, np.ndarray]) -> tuple[np.ndarray, list, list]:
    """One chunk of a workspace: its inputs' tips (NaN where not solved), why not, and the slack
    cables of each (module-level: the workers call it by name).

    Parameters
    ----------
    task : (Workspace, numpy.ndarray of shape (S, len(ranges)))

    Returns
    -------
    tips : numpy.ndarray, shape (S, 3)
    reasons : list of str or None
    slack : list of tuple of str
        The cables ``slack_shape`` left slack (empty: every ranged cable held).
    """
    work, inputs = task
    steps = []
    for row in inputs.tolist():
        pulls = {r.cable: v for r, v in zip(work.ranges, row, strict=True) if r.kind == "pull"}
        tensions = {r.cable: v for r, v in zip(work.ranges, row, strict=True) if r.kind == "tension"}
        steps.append((pulls, tensions))
    # the kinematic model solves a batch at once; the rod solves each point from the straight
    # robot (continued across a random design it would jump far between neighbours)
    points, reasons = solve_many(work.spec, steps, work.model, work.elements, batch=work.model == "kinematic")
    tips, slack = points[:, -1, :], [()] * len(steps)
    for i, why in enumerate(reasons):
        if work.slack_rule and why is not None and why.startswith("conflicting pulls"):
            found = slack_shape(work.spec, steps[i][0])
            if found is not None:
                tips[i], slack[i], reasons[i] = found[0], found[1], None
    return tips, reasons, slack


def explore(work: Workspace, inputs: np.ndarray, workers: int = 1, scheduler: str | None = None, progress=None):
    """Every input's tip, in chunks fixed by the design alone.

    Parameters
    ----------
    work : Workspace
    inputs : numpy.ndarray, shape (S, len(ranges))
    workers : int, optional
    scheduler : str, optional
    progress : callable, optional

    Returns
    -------
    tips : numpy.ndarray, shape (S, 3)
        NaN where not solved.
    reasons : list of str or None
    slack : list of tuple of str
        Each input's slack cables (see ``solve_chunk``).
    """
    chunks: list[Chunk] = split(len(inputs), CHUNK[work.model])
    results = run_chunks(solve_chunk, [(work, inputs[c.start : c.stop]) for c in chunks], workers, scheduler, progress)
    tips = np.concatenate([t for t, _, _ in results]) if results else np.empty((0, 3))
    return tips, [x for _, r, _ in results for x in r], [x for _, _, s in results for x in s]


def hull_volume(tips: np.ndarray) -> tuple[float, str | None]:
    """The convex hull's volume of the tips, mm^3, and why it is 0 when it is.

    Parameters
    ----------
    tips : numpy.ndarray, shape (M, 3)

    Returns
    -------
    volume : float
    note : str or None
        Fewer than 4 points, or all in a plane (a curve or a flat patch has no volume).
    """
    from scipy.spatial import ConvexHull, QhullError

    if len(tips) < 4:
        return 0.0, f"{len(tips)} points have no volume"
    try:
        return float(ConvexHull(tips).volume), None
    except QhullError:
        return 0.0, "the tips lie in a plane or on a line: no volume"
