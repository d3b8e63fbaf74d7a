"""The model compare uses with several cables or the elastic rod: the shapes at many pulls of
one cable (the others free), in the form ``kinematics.solve_pulls`` gives for one cable."""

from __future__ import annotations

import numpy as np

from ..robot.model import Robot


class CableSweep:
    """Shapes of a several-cables robot with one cable pulled (the others free), in the form
    ``solve_pulls`` gives for one cable: points and that cable's holes (P, n+1, 3) mm,
    deflection_mm (P,), pulls_mm (P,), ``profile(i)``."""

    def __init__(self, robot: Robot, cables, name: str, pulls_mm) -> None:
        from ..kinematic.cables import solve_cables_many

        pulls = np.asarray(pulls_mm, dtype=float)
        self._keep(pulls, solve_cables_many(robot, cables, [{name: float(p)} for p in pulls]), name)

    def _keep(self, pulls_mm: np.ndarray, shapes, name: str) -> None:
        self.pulls_mm, self.shapes = pulls_mm, shapes
        self.points = np.array([s.points for s in shapes])
        self.holes = np.array([s.holes[name] for s in shapes])
        self.deflection_mm = np.array([s.deflection_mm for s in shapes])

    def __len__(self) -> int:
        return len(self.shapes)

    def profile(self, i: int):
        """The i-th pull's shape.

        Parameters
        ----------
        i : int
            Index of the pull.

        Returns
        -------
        cables.CablesProfile
        """
        return self.shapes[i]


class RodSweep(CableSweep):
    """The rod model's shapes with ``cable`` held at each pull (the others free), at friction
    ``mu`` on the loading branch (or ``unloading``), in CableSweep's form."""

    def __init__(self, robot: Robot, cables, name: str, pulls_mm, mu: float, unloading: bool, elements: int) -> None:
        from ..rod import sweep_rod_cables

        pulls = np.asarray(pulls_mm, dtype=float)
        self._keep(
            pulls,
            sweep_rod_cables(
                robot,
                tuple(cables),
                [({name: float(p)}, {}) for p in pulls],
                elements_per_segment=elements,
                friction=mu,
                branches=["unloading" if unloading else "loading"] * len(pulls),
            ),
            name,
        )
