"""What a solve returns, whatever the model and the number of cables: a Shape (one configuration)
and Shapes (a sweep, stacked)."""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..kinematic.shapes import Shape as ShapeMeasures
from ..robot.cable_state import CableState
from ..robot.loads import NO_LOADS, Loads
from ..robot.model import Robot

__all__ = ["Shape", "Shapes"]

MODELS = ("kinematic", "mechanics")


@dataclass(frozen=True, eq=False)
class Shape(ShapeMeasures):
    """The robot's shape in one configuration; ``normals``, ``tip``, ``deflection_mm``,
    ``tip_bend_deg`` and ``warnings`` as every shape has them (kinematic.shapes.Shape).

    Attributes
    ----------
    model : str
        "kinematic" or "mechanics".
    robot : Robot
    points : numpy.ndarray, shape (n+1, 3)
        Backbone points (disk centres), base to tip, mm.
    frames : numpy.ndarray, shape (n+1, 3, 3)
        Disk frames [u v w] in the base frame (w the disk normal, u towards the first cable's
        hole).
    holes : dict of str to numpy.ndarray, shape (n+1, 3)
        Every cable's hole in every disk, mm (by the cable's name; ``cable`` for a ``routing:``
        file).
    cables : dict of str to CableState
    pulls_mm : dict of str to float
        The held cables' pulls as given, mm (before a cable's pull law: CableState.effective_pull_mm).
    tensions : dict of str to float
        The tensioned cables' tensions as given, N.
    loads : Loads
        The loads applied (none in the kinematic model).
    max_residual_mm : float
        The largest cable-length residual of the taut held cables, mm.
    iterations : int or None
        The most solver iterations any part took.
    elements_per_segment, energy, energy_unit, tension_unit, branch
        The rod model's (None in the kinematic model); ``branch`` is "loading" or "unloading"
        with friction.
    native : object
        The model's own result (kinematic Profile or CablesProfile, or RodProfile), for
        model-specific detail.
    pull_laws : dict of str to (float, float)
        (pull_scale, pull_offset_mm) of every cable with a pull law (Cable): the model solved
        at max(0, scale * pull - offset).
    """

    model: str
    robot: Robot
    points: np.ndarray
    frames: np.ndarray
    holes: dict[str, np.ndarray]
    cables: dict[str, CableState]
    pulls_mm: dict[str, float]
    tensions: dict[str, float] = field(default_factory=dict)
    loads: Loads = NO_LOADS
    max_residual_mm: float = 0.0
    iterations: int | None = None
    elements_per_segment: int | None = None
    energy: float | None = None
    energy_unit: str | None = None
    tension_unit: str | None = None
    branch: str | None = None
    native: object = field(default=None, repr=False)
    pull_laws: dict[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def max_pull_mm(self) -> float | None:
        """The largest reachable pull of a one-cable robot in the kinematic model, mm (None
        otherwise): traced on first use."""
        from ..kinematic.shapes import Profile

        if not isinstance(self.native, Profile):
            return None
        largest = self.native.max_pull_mm
        if self.pull_laws:  # the one cable's: the given pull that makes the largest effective one
            from ..robot.cabling import law_given_pull

            return law_given_pull(largest, *next(iter(self.pull_laws.values())))
        return largest

    @property
    def single(self) -> bool:
        """One cable: its tension column and legend are not named by cable."""
        return len(self.cables) == 1

    def to_dict(self) -> dict:
        """The shape as plain data: the body of ``cablebot solve --json`` (docs/json-schema.md).

        Returns
        -------
        dict
            Numbers in mm, N (or units of EI), degrees; arrays as numpy arrays.
        """
        rod = self.model == "mechanics"
        unit = self.tension_unit
        cables = {}
        for name, state in self.cables.items():
            tensions = None if state.segment_tensions is None else list(state.segment_tensions)
            cables[name] = {
                "mode": state.mode,
                "pull_mm": state.pull_mm,
                "slack_mm": state.slack_mm,
                "tension": state.tension,
                "segment_tensions": tensions,
                "tension_unit": unit if rod else None,
                "tension_N": state.tension_N,
                "segment_tensions_N": None if tensions is None or unit != "N" else tensions,
                "friction": state.friction,
                "holes_mm": self.holes[name],
            }
            if name in self.pull_laws:  # only then: the files' and tools' documents stay as they were
                cables[name]["effective_pull_mm"] = state.effective_pull_mm
        return {
            "model": self.model,
            "pulls_mm": dict(self.pulls_mm),
            "max_pull_mm": self.max_pull_mm,
            "tip_mm": self.tip,
            "tip_normal": self.normals[-1],
            "tip_deflection_mm": self.deflection_mm,
            "tip_bend_deg": self.tip_bend_deg,
            "points_mm": self.points,
            "normals": self.normals,
            "cables": cables,
            "max_cable_residual_mm": self.max_residual_mm,
            "iterations": self.iterations,
            "elements_per_segment": self.elements_per_segment,
            "energy": self.energy,
            "energy_unit": self.energy_unit,
            "loads": self.loads.summary() if rod else None,
            "branch": self.branch,
            "warnings": list(self.warnings),
        }


class Shapes(Sequence[Shape]):
    """Shapes of one robot at a sequence of inputs (a sweep), in order.

    ``points``, ``frames``, ``holes`` and the tip measures are stacked along a leading axis of
    length P; ``shapes[i]`` is the i-th Shape. A one-cable kinematic sweep keeps only the
    stacked arrays (a million pulls fit) and makes a Shape when one is asked for.
    """

    def __init__(self, shapes: Sequence[Shape] | None = None, *, stacked=None, make=None, stopped=None) -> None:
        self._shapes: list[Shape] = list(shapes or [])
        # stacked: robot, points, frames, holes {name: (P, n+1, 3)}, residual (float), physical (callable)
        self._stacked = stacked
        self._make = make  # i -> Shape, for stacked results
        #: With ``partial``, the error that stopped the sweep short (these are the steps before it).
        self.stopped = stopped

    def __len__(self) -> int:
        return len(self._shapes) if self._stacked is None else len(self._stacked["points"])

    def __getitem__(self, i):  # an int gives a Shape, a slice a list
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(len(self)))]
        if self._stacked is None:
            return self._shapes[i]
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        return self._make(i % len(self))

    def __iter__(self) -> Iterator[Shape]:
        return (self[i] for i in range(len(self)))

    def mapped(self, change: Callable[[int, Shape], Shape]) -> Shapes:
        """These shapes with ``change(i, shape)`` made of each; the stacked arrays are kept, so
        ``change`` must keep each shape's points, frames and holes.

        Parameters
        ----------
        change : callable
            ``change(i, shape) -> Shape`` for the i-th shape.

        Returns
        -------
        Shapes
        """
        if self._stacked is None:
            return Shapes([change(i, s) for i, s in enumerate(self._shapes)], stopped=self.stopped)
        make = self._make
        return Shapes(stacked=self._stacked, make=lambda i: change(i, make(i)), stopped=self.stopped)

    def _stack(self, key: str) -> np.ndarray:
        if self._stacked is None:  # stacked once: tip, deflection and bend all read them
            self._stacked_lists = getattr(self, "_stacked_lists", {})
            if key not in self._stacked_lists:
                self._stacked_lists[key] = np.array([getattr(s, key) for s in self._shapes])
            return self._stacked_lists[key]
        return self._stacked[key]

    @property
    def points(self) -> np.ndarray:
        """Backbone points, (P, n+1, 3) mm."""
        return self._stack("points")

    @property
    def frames(self) -> np.ndarray:
        """Disk frames, (P, n+1, 3, 3)."""
        return self._stack("frames")

    @property
    def normals(self) -> np.ndarray:
        """Disk normals, (P, n+1, 3)."""
        return self.frames[..., 2]

    @property
    def holes(self) -> dict:
        """Every cable's holes, {name: (P, n+1, 3)} mm."""
        if self._stacked is not None:
            return self._stacked["holes"]
        return {name: np.array([s.holes[name] for s in self._shapes]) for name in self._shapes[0].holes}

    @property
    def tip(self) -> np.ndarray:
        """Tip points, (P, 3) mm."""
        return self.points[:, -1]

    @property
    def deflection_mm(self) -> np.ndarray:
        """Tip distances from the unloaded tip, (P,) mm."""
        robot = self._robot
        return np.linalg.norm(self.tip - np.array([0.0, 0.0, robot.L0]), axis=-1)

    @property
    def tip_bend_deg(self) -> np.ndarray:
        """Tip disks' angles from z, (P,) degrees."""
        w = self.frames[:, -1, :, 2]
        return np.degrees(np.arctan2(np.hypot(w[:, 0], w[:, 1]), w[:, 2]))

    @property
    def max_residual_mm(self) -> float:
        """The largest cable-length residual of any shape, mm."""
        if self._stacked is not None:
            return self._stacked["residual"]
        return max(s.max_residual_mm for s in self._shapes)

    @cached_property
    def physical(self) -> np.ndarray:
        """(P,) bool: each shape is physically possible (kinematic.physical)."""
        if self._stacked is not None:
            return self._stacked["physical"]()
        from ..kinematic.physical import physical_flags

        return physical_flags(self._robot, self.points, self.frames)

    @property
    def _robot(self) -> Robot:
        return self[0].robot if self._stacked is None else self._stacked["robot"]

    def to_numpy(self) -> dict:
        """The stacked arrays: ``points_mm``, ``normals``, ``tip_mm`` and ``holes_mm/NAME``.

        Returns
        -------
        dict of str to numpy.ndarray
        """
        out = {"points_mm": self.points, "normals": self.normals, "tip_mm": self.tip}
        return out | {f"holes_mm/{name}": h for name, h in self.holes.items()}

    def to_dataframe(self):
        """One row per shape and disk, the columns of profiles.csv after ``shape`` (the shape's
        index) and ``disk``: the backbone point, each cable's hole, the disk normal. Needs pandas.

        Returns
        -------
        pandas.DataFrame

        Raises
        ------
        ImportError
            pandas is not installed.
        """
        import pandas as pd

        from ..output.tables import profile_columns

        points, holes = self.points, self.holes
        count, n1 = points.shape[:2]
        columns = profile_columns(holes)
        cells = np.concatenate([points, *holes.values(), self.normals], axis=2).reshape(count * n1, -1)
        frame = pd.DataFrame(cells, columns=columns[1:])
        frame.insert(0, "disk", np.tile(np.arange(n1), count))
        frame.insert(0, "shape", np.repeat(np.arange(count), n1))
        return frame
