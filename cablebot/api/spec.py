"""A robot with its cables and loads, as a routing file gives it or as built in Python, and the
one way to solve it: ``Spec.solve`` for one configuration, ``Spec.sweep`` for a sequence."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..robot.cabling import Cable
from ..robot.loads import NO_LOADS, Loads
from ..robot.model import Robot, Routing
from .models import StepColumns, WarmSolver, named_inputs, solve_steps, warm_solver
from .shape import Shape, Shapes

__all__ = ["Spec"]


@dataclass(frozen=True)
class Spec:
    """A robot, its cables and the loads on it: everything a solve needs but the inputs.

    ``cablebot.load(path)`` reads one from a routing file; ``Spec.of(robot, routing)`` makes the
    paper's one-cable robot (the cable is named ``cable``).

    Attributes
    ----------
    robot : Robot
    cables : tuple of Cable
    loads : Loads
    name, description : str or None
        The file's texts.
    path : pathlib.Path or None
        The routing file it was read from.
    robot_file : pathlib.Path or None
        The robot file ``robot:`` names, when it names one.
    """

    robot: Robot
    cables: tuple[Cable, ...]
    loads: Loads = NO_LOADS
    name: str | None = None
    description: str | None = None
    path: Path | None = None
    robot_file: Path | None = None

    @classmethod
    def of(cls, robot: Robot, routing: Routing, loads: Loads = NO_LOADS) -> Spec:
        """The robot with one cable, ``cable``, from hole 0 along ``routing`` to the tip.

        Parameters
        ----------
        robot : Robot
        routing : Routing
        loads : Loads, optional

        Returns
        -------
        Spec
        """
        return cls(robot, (Cable("cable", 0, routing),), loads)

    @property
    def files(self) -> tuple[Path, ...]:
        """Every file read for this spec (the routing file, its robot file): no output may be one."""
        return tuple(p for p in (self.path, self.robot_file) if p is not None)

    @property
    def routing(self) -> Routing:
        """The first cable's routing (the only one in a ``routing:`` file)."""
        return self.cables[0].routing

    @property
    def stem(self) -> str:
        """The file's name without its suffix (``robot`` when not read from a file)."""
        return self.path.stem if self.path is not None else "robot"

    @property
    def names(self) -> list[str]:
        """The cables' names, in order."""
        return [c.name for c in self.cables]

    def with_friction(self, mu: float | None) -> Spec:
        """This spec with every cable's friction coefficient set to ``mu`` (None: unchanged).

        Parameters
        ----------
        mu : float or None

        Returns
        -------
        Spec
        """
        if mu is None:
            return self
        cables = tuple(dataclasses.replace(c, friction=mu) for c in self.cables)
        return dataclasses.replace(self, cables=cables)

    def solve(
        self,
        pulls: dict | float | None = None,
        tensions: dict | float | None = None,
        model: str = "kinematic",
        friction: float | None = None,
        unloading: bool = False,
        elements: int | None = None,
        settings=None,
    ) -> Shape:
        """The shape at one set of inputs.

        Parameters
        ----------
        pulls : dict of str to float, or float, optional
            Held cables' pulls, mm, by name (a number for a one-cable robot); given pulls: a
            cable with a pull law is solved at max(0, pull_scale * pull - pull_offset_mm).
        tensions : dict of str to float, or float, optional
            Cables pulled with a tension, N (rod model; the robot needs E and backbone_diameter).
            Cables given neither are free.
        model : str, optional
            "kinematic" (the paper's model, default) or "mechanics" (the elastic rod).
        friction : float, optional
            mu for every cable (default each cable's own), rod model.
        unloading : bool, optional
            With friction, the releasing branch instead of the pulling one.
        elements : int, optional
            The rod's elements per segment.
        settings : rod.RodSettings, optional
            The rod's budget (Newton iterations, time): past it a SolverError says how far it got.

        Returns
        -------
        Shape

        Raises
        ------
        InputError
            Bad inputs, or forces (tensions, loads, friction) with the kinematic model.
        UnreachablePullError
            A pull past the largest reachable one (kinematic, one cable).
        ConflictingPullsError
            Held cables no shape satisfies together.
        SolverError
            The solver did not converge.
        """
        steps = [(self._named(pulls, "pulls"), self._named(tensions, "tensions"))]
        branches = ["unloading" if unloading else "loading"]
        return self.sweep_steps(steps, model, friction, branches, elements, settings=settings)[0]

    def sweep(
        self,
        pulls: dict | object | None = None,
        tensions: dict | object | None = None,
        model: str = "kinematic",
        friction: float | None = None,
        unloading: bool = False,
        elements: int | None = None,
        progress: Callable[[int, int], None] | None = None,
        settings=None,
    ) -> Shapes:
        """Shapes at a sequence of inputs, each continued from the one before.

        Parameters
        ----------
        pulls : dict of str to array_like, or array_like, optional
            Each held cable's pulls, mm, one per step (a number holds that pull in every step;
            a bare sequence for a one-cable robot).
        tensions : dict of str to array_like, or array_like, optional
            Each tensioned cable's tensions, N, likewise.
        model, friction, unloading, elements, settings
            As for ``solve``.
        progress : callable, optional
            ``progress(done, total)`` as steps are solved.

        Returns
        -------
        Shapes

        Raises
        ------
        InputError
            Sequences of different lengths, no steps, or as ``solve``.
        """
        named = {kind: self._named(v, kind) for kind, v in (("pulls", pulls), ("tensions", tensions))}
        arrays = {k: {n: np.atleast_1d(np.asarray(v, dtype=float)) for n, v in d.items()} for k, d in named.items()}
        lengths = {len(a) for d in arrays.values() for a in d.values() if a.ndim == 1 and len(a) != 1}
        if len(lengths) > 1:
            raise InputError(f"sequences of different lengths ({sorted(lengths)})", field="pulls")
        count = lengths.pop() if lengths else 1
        for kind, d in arrays.items():
            for name, a in d.items():
                if a.ndim != 1:
                    raise InputError(f"{name}: expected one value per step, got shape {a.shape}", field=kind)
                d[name] = np.broadcast_to(a, (count,))
        steps = StepColumns(arrays["pulls"], arrays["tensions"], count)
        branches = ["unloading" if unloading else "loading"] * count
        return self.sweep_steps(steps, model, friction, branches, elements, progress, settings=settings)

    def sweep_steps(
        self,
        steps: list[tuple[dict, dict]] | StepColumns,
        model: str = "kinematic",
        friction: float | None = None,
        branches: list[str] | None = None,
        elements: int | None = None,
        progress: Callable[[int, int], None] | None = None,
        partial: bool = False,
        settings=None,
    ) -> Shapes:
        """Shapes at explicit steps, each (pulls_mm, tensions_N) by cable name.

        Parameters
        ----------
        steps : list of (dict, dict), or api.models.StepColumns
        model, friction, elements, progress, settings
            As for ``sweep``.
        branches : list of str, optional
            "loading" or "unloading" for each step (a there-and-back sweep turns at the reversal).
        partial : bool, optional
            Kinematic model: stop before the first step that cannot be solved and return the
            ones before it, the error in ``Shapes.stopped``.

        Returns
        -------
        Shapes
        """
        spec = self.with_friction(friction)
        return solve_steps(
            spec.robot,
            spec.cables,
            spec.loads,
            steps,
            model,
            branches=branches,
            elements=elements,
            progress=progress,
            partial=partial,
            settings=settings,
        )

    def solver(
        self, model: str = "kinematic", friction: float | None = None, elements: int | None = None, settings=None
    ) -> WarmSolver:
        """A solver for a control loop: ``step(pulls=..., tensions=...)`` continues from the last
        shape, ``jacobian()`` gives d tip / d input there.

        Parameters
        ----------
        model, friction, elements, settings
            As for ``solve``.

        Returns
        -------
        api.models.WarmSolver

        Examples
        --------
        >>> spec = cablebot.load("routings/two_section.yaml")  # doctest: +SKIP
        >>> solver = spec.solver(model="mechanics")  # doctest: +SKIP
        >>> shape = solver.step(tensions={"s1a": 0.5, "s2b": 0.3})  # doctest: +SKIP
        >>> solver.jacobian()["s2b"]  # mm of tip per N  # doctest: +SKIP
        """
        spec = self.with_friction(friction)
        return warm_solver(spec.robot, spec.cables, spec.loads, model, elements, settings)

    def _named(self, value, kind: str) -> dict:
        """Inputs by cable name: a dict as given, a bare value for a one-cable robot."""
        return named_inputs(self.cables, value, kind)
