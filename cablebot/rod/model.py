"""A robot's rod with its cables and loads, discretised once (RodModel): inputs checked and
turned into the solver's problems, paths of them solved by continuation, solved states turned
into RodProfiles."""

from __future__ import annotations

import math
from collections.abc import Callable
from functools import cached_property, lru_cache

import numpy as np

from ..errors import InputError, SolverError, count_text, size_text
from ..kinematic.cables import Cable, ConflictingPullsError, check_cables, hole_angles
from ..kinematic.forward import check_pulls
from ..robot.cable_state import CableState
from ..robot.cabling import check_friction
from ..robot.loads import NO_LOADS, Loads, check_tensions
from ..robot.model import Robot
from .budget import DEFAULT_ELEMENTS, DEFAULT_SETTINGS, Budget, BudgetSpent, RodSettings
from .discrete import Grid
from .equations import Equations, Problem, State, dead_loads
from .friction import FrictionEquations, segment_tensions
from .profile import RodProfile
from .shape import Shape
from .solve import Chord, continuation
from .vectors import per_element

#: Tensions closer to 0 than this share of EI / (a L0) (the tension that bends the robot by about a
#: radian) are rounding, and negative ones are 0 (a cable cannot push).
TENSION_ROUNDING = 1e-9


@lru_cache(maxsize=8)
def _grid(robot: Robot, cables: tuple[Cable, ...], m: int) -> Grid:
    """The cables checked against the robot and the discretised rod, kept for the next solve of
    the same robot (a sweep, a bench)."""
    check_cables(robot, cables)
    angles = np.array([hole_angles(robot, c) for c in cables])
    return Grid(robot, angles, tuple(c.last_disk(robot) for c in cables), m)


def _behind(first: Problem, second: Problem, third: Problem) -> float:
    """How far the second problem's inputs (pulls, tensions) lie behind the third's, in steps
    from the second to the third, when the three lie on one line in that order; else 0."""
    if any(
        (p.friction is None) != (second.friction is None)
        or (p.friction is not None and np.any(p.friction != second.friction))
        for p in (first, third)
    ):
        return 0.0  # a friction branch changes (a sweep's reversal): not one line
    ahead = np.concatenate([third.pulls - second.pulls, third.tensions - second.tensions])
    back = np.concatenate([second.pulls - first.pulls, second.tensions - first.tensions])
    size = float(ahead @ ahead)
    if size == 0.0:
        return 0.0
    ratio = float(back @ ahead) / size
    return ratio if ratio > 0 and np.abs(back - ratio * ahead).max() <= 1e-9 * np.abs(ahead).max() else 0.0


#: Memory the rod's dense Jacobian and its finite-difference batch may take.
MEMORY_BUDGET = 2 * 2**30


def check_elements(elements: int, robot: Robot) -> None:
    """The one rule for the rod's elements per segment: a whole number >= 1 whose rod fits in MEMORY_BUDGET.

    Parameters
    ----------
    elements : int
        Elements per segment.
    robot : Robot

    Raises
    ------
    InputError
        Not a whole number >= 1, or too many (the message gives the largest count that fits).
    """
    if isinstance(elements, bool) or not isinstance(elements, (int, np.integer)) or elements < 1:
        raise InputError(f"{elements!r} is not a number of elements (>= 1)", field="elements")
    count = robot.n * int(elements)
    need = 8 * (3 * count + 1) ** 2 + 3 * count * count * 9 * 8 * 2
    if need > MEMORY_BUDGET:
        per = 8 * 9 + 3 * 9 * 8 * 2
        fits = int((MEMORY_BUDGET / per) ** 0.5)  # elements in all
        most = fits // robot.n
        what = f"{count_text(elements)} elements per segment make" if elements != 1 else "1 element per segment makes"
        fix = (
            f"at most {most:,} per segment for n = {robot.n} fit"
            if most >= 1
            else f"even 1 per segment is too many: the mechanics model takes robots of at most {fits:,} segments"
        )
        raise InputError(
            f"{what} a rod of {count_text(count)} elements, whose dense Jacobian and finite-difference batch "
            f"need about {size_text(need)}; {fix} in {size_text(MEMORY_BUDGET)}",
            field="elements",
        )


class RodModel:
    """A robot's rod with its cables and loads, discretised once; ``problem`` turns pulls and
    tensions into what the solver takes, ``profile`` a solved state into a RodProfile."""

    def __init__(
        self,
        robot: Robot,
        cables: tuple[Cable, ...],
        loads: Loads = NO_LOADS,
        elements_per_segment: int = DEFAULT_ELEMENTS,
        routing_given: bool = False,
        friction: float | dict | None = None,
    ) -> None:
        check_elements(elements_per_segment, robot)
        try:
            self.grid = _grid(robot, tuple(cables), int(elements_per_segment))
        except TypeError:  # not hashable, so not what a model takes: check_cables says what is wrong
            check_cables(robot, cables)
            raise
        if not isinstance(loads, Loads):
            raise InputError(f"{loads!r} is not a Loads", field="loads")
        loads.check(robot)
        self.robot, self.cables, self.loads = robot, cables, loads
        self.names = [c.name for c in cables]
        self.routing_given = routing_given
        self.ei = robot.bending_stiffness
        self.node_phi, self.moment = dead_loads(self.grid, loads, self.ei)
        self.node_phi.flags.writeable = False  # every problem shares it (Grid.at_disks keeps its answer)
        self.mu = friction_coefficients(cables, friction)

    @property
    def friction(self) -> bool:
        """Whether any cable has friction at the holes."""
        return bool(self.mu.any())

    @cached_property
    def _profile_constants(self) -> tuple[list[str], list[float], list[int], np.ndarray, float]:
        """What every ``profile`` reads of the model: the cables' names, mu and last disks, the
        elastic energy's weights h * stiffness (3N,), and the tensions that are rounding (EI)."""
        grid = self.grid
        weights = (per_element(grid.h, 2) * grid.stiffness * np.ones((grid.count, 3))).ravel()
        rounding = TENSION_ROUNDING / (float(self.robot.hole_radii_mm.max()) * self.robot.L0)
        return list(self.names), self.mu.tolist(), grid.last.tolist(), weights, rounding

    def problem(self, pulls_mm: dict, tensions: dict, unloading: bool | dict = False) -> Problem:
        """Check the inputs and make the solver's problem.

        Parameters
        ----------
        pulls_mm : dict of str to float
            Held cables' pulls, mm.
        tensions : dict of str to float
            Pulled cables' tensions, N.
        unloading : bool or dict of str to bool, optional
            With friction, the releasing branch instead of the loading one: for every cable, or
            by cable name (a recorded sequence releases some cables while it pulls others).

        Returns
        -------
        Problem
            Tensions in units of EI (1/mm^2).

        Raises
        ------
        InputError
            An unknown cable, one given both, tensions without E, or a bad pull or tension.
        """
        for kind, named in (("pull", pulls_mm), ("tension", tensions)):
            for name in named:
                if name not in self.names:
                    raise InputError(f"no cable named {name!r} (cables: {', '.join(self.names)})", field=kind)
        both = sorted(set(pulls_mm) & set(tensions))
        if both:
            raise InputError(f"cable {both[0]!r} is given both a pull and a tension", field="tension")
        tensions = check_tensions(self.robot, tensions)
        c = len(self.cables)
        held = np.array([name in pulls_mm for name in self.names])
        pulls = np.zeros(c)
        given = np.zeros(c)
        for j, name in enumerate(self.names):
            if name in pulls_mm:
                pull = pulls_mm[name]  # a finite float >= 0 is what check_pulls makes of it: no array for it
                pulls[j] = pull if type(pull) is float and 0 <= pull < math.inf else check_pulls([pull])[0]
            if name in tensions:
                assert self.ei is not None  # check_tensions: newtons need the stiffness
                given[j] = tensions[name] / self.ei
        tensioned = np.array([name in tensions for name in self.names])
        sigma = None
        if self.friction:
            if isinstance(unloading, dict):
                releasing = np.array([bool(unloading.get(name, False)) for name in self.names])
            else:
                releasing = np.full(c, bool(unloading))
            sigma = np.where(releasing, 1.0, -1.0) * self.mu
        return Problem(held, pulls, given, self.node_phi, self.moment, tensioned, sigma)

    def start(self) -> State:
        """The unloaded straight robot.

        Returns
        -------
        State
        """
        c = len(self.cables)
        return State(np.zeros((self.grid.count, 3)), np.zeros(c), np.zeros(c, dtype=bool), 0.0)

    def describe(self, begin: Problem | None, end: Problem) -> Callable[[float], str]:
        """Says where a path point is, for error messages: the pulls, tensions and load there.

        Parameters
        ----------
        begin : Problem or None
            The path's start (None: the unloaded robot).
        end : Problem

        Returns
        -------
        callable
            ``where(s)`` for a path fraction s in [0, 1].
        """

        def where(s: float) -> str:
            if begin is None and s == 0:  # (not "s1a = 0 N, 0% of the loads")
                return "the unloaded robot"
            parts = []
            for j, name in enumerate(self.names):
                a = begin.pulls[j] if begin is not None else 0.0
                b = begin.tensions[j] if begin is not None else 0.0
                if end.held[j] and (end.pulls[j] or a):
                    parts.append(f"{name} = {a + s * (end.pulls[j] - a):.4g} mm")
                elif end.tensions[j] or b:
                    parts.append(f"{name} = {(b + s * (end.tensions[j] - b)) * self.ei:.4g} N")
            if not self.loads.empty:
                parts.append(f"{100 * (s if begin is None else 1.0):.5g}% of the loads")
            return ", ".join(parts) or "the unloaded robot"

        return where

    def solve_path(
        self,
        problems: list[Problem],
        state: State | None = None,
        begin: Problem | None = None,
        progress: Callable[[int, int], None] | None = None,
        settings: RodSettings = DEFAULT_SETTINGS,
    ) -> list[State]:
        """States at each problem in turn, each continued from the one before.

        Parameters
        ----------
        problems : list of Problem
        state : State, optional
            The state at ``begin`` (default the unloaded robot).
        begin : Problem, optional
        progress : callable, optional
            ``progress(done, total)`` after each problem.
        settings : RodSettings, optional
            The budget of each problem's path.

        Returns
        -------
        list of State

        Raises
        ------
        SolverError
            No equilibrium follows, or the budget ran out (saying where it stopped).
        ConflictingPullsError
            Taut held cables lock the robot (see ``check_unlocked``).
        """
        eq = (FrictionEquations if self.friction else Equations)(self.grid, problems[0])
        out: list[State] = []
        state = self.start() if state is None else state
        for i, prob in enumerate(problems):
            # inputs moving on a line (a sweep): the state before the last one seeds a predictor
            behind = _behind(problems[i - 2], begin, prob) if i >= 2 and begin is not None else 0.0
            try:
                state = continuation(
                    eq,
                    state,
                    begin,
                    prob,
                    self.describe(begin, prob),
                    previous=out[-2] if behind else None,
                    behind=behind,
                    settings=settings,
                )
            except SolverError:
                if begin is None:
                    self.check_untied(prob)
                raise
            self.check_unlocked(state, prob)
            out.append(state)
            begin = prob
            if progress is not None:
                progress(i + 1, len(problems))
        return out

    def chord(self, state: State, problem: Problem) -> Chord | None:
        """The warm steps' chord from a solved state: on its last Newton step's factored
        Jacobian (kept for the stability check), else the one at the state; None on the
        unloaded rod.

        Parameters
        ----------
        state : State
            Solved at ``problem``.
        problem : Problem

        Returns
        -------
        solve.Chord or None
        """
        if state.kkt is not None and not state.kkt.jac.unloaded:
            return Chord(state.kkt.jac.factor())
        eq = (FrictionEquations if self.friction else Equations)(self.grid, problem)
        shape, _residual, _grads, _scale = eq.evaluate(state.u, state.tensions, 1.0)
        jac = eq.jacobian(shape, state.tensions, 1.0)
        if jac.unloaded:
            return None
        state.shape = shape
        return Chord(jac.factor())

    def warm_step(
        self, chord: Chord, state: State, begin: Problem, problem: Problem, settings: RodSettings = DEFAULT_SETTINGS
    ) -> State | None:
        """The state at ``problem`` from the one at ``begin`` by ``chord`` (solve.Chord), or
        None where the full continuation must answer.

        Parameters
        ----------
        chord : solve.Chord
        state : State
            Solved at ``begin``.
        begin, problem : Problem
        settings : RodSettings, optional

        Returns
        -------
        State or None
        """
        eq = (FrictionEquations if self.friction else Equations)(self.grid, problem)
        try:
            new = chord.step(eq, state, begin, Budget(settings))
        except BudgetSpent:
            return None  # the continuation says where it stopped
        if new is not None:
            self.check_unlocked(new, problem)
        return new

    def check_untied(self, problem: Problem) -> None:
        """After a path from the straight robot found no equilibrium: refuse held pulls that its
        cables' lengths cannot take together to first order.

        Near the straight robot the held cables' length gradients can be dependent (three straight
        cables 120 degrees apart: pulling all of them would shorten the inextensible backbone; two
        opposite ones, one pulled and one held at 0, which would have to lengthen); the pulls are
        then outside what their lengths can do together.

        Parameters
        ----------
        problem : Problem

        Raises
        ------
        ConflictingPullsError
            The pulls are not in the range of the cables' first-order length changes.
        """
        pulled = problem.held  # a cable held at 0 counts: it cannot lengthen
        if pulled.sum() < 2 or not np.any(problem.pulls[pulled] > 0):
            return
        grads = self.grid.unit_loads(self.grid.straight)[pulled].reshape(int(pulled.sum()), -1)
        scaled = grads / np.sqrt(self.grid.k_diag)  # the length changes of K^-1/2-sized bends
        schur = scaled @ scaled.T
        pulls = problem.pulls[pulled]
        fit = np.linalg.lstsq(schur, pulls, rcond=1e-10)[0]
        if np.linalg.norm(schur @ fit - pulls) <= 1e-6 * np.linalg.norm(pulls):
            return
        held = [f"{self.names[j]} ({problem.pulls[j]:g} mm)" for j in np.flatnonzero(pulled)]
        raise ConflictingPullsError(
            f"the held cables {', '.join(held[:-1])} and {held[-1]} cannot take these lengths together: from the "
            "straight robot no bend of the inextensible backbone changes their lengths by these pulls (their "
            "length changes are tied to each other); leave one of them free, or pull it with a tension"
        )

    def check_unlocked(self, state: State, problem: Problem) -> None:
        """Refuse a state where the taut held cables lock the robot.

        Their lengths can then be kept only by buckling the backbone between two disks, at a
        compression of at least pi^2 EI / l0^2 (a pinned segment's Euler load). Cables opposite each
        other are the usual case: pulling one lengthens the other's path, so the other, held, cannot
        give way (tests/test_rod_shooting.py shows it with the independent solver).

        Parameters
        ----------
        state : State
        problem : Problem

        Raises
        ------
        ConflictingPullsError
            Two or more taut held cables compress a segment past its Euler load.
        """
        taut = problem.held & state.active
        if taut.sum() < 2:
            return
        euler = math.pi**2 / float(self.robot.segment_lengths_mm.max()) ** 2  # the longest segment's, units of EI
        compression = (state.tensions[taut, None] * self.grid.passes[taut]).sum(axis=0)
        if compression.max() < euler:
            return
        scale, unit = (1.0, "EI/mm^2") if self.ei is None else (self.ei, "N")
        held = [f"{self.names[j]} ({problem.pulls[j]:g} mm)" for j in np.flatnonzero(taut)]
        raise ConflictingPullsError(
            f"the held cables {', '.join(held[:-1])} and {held[-1]} lock the robot: pulling one lengthens the path "
            "of a cable opposite it, and the only shapes that keep these lengths buckle the backbone between "
            f"disks (they need {state.tensions[taut].max() * scale:.4g} {unit}; a segment buckles at "
            f"{euler * scale:.4g} {unit}): leave one of them free, or pull it with a tension"
        )

    def profile(self, state: State, problem: Problem) -> RodProfile:
        """The RodProfile of a solved state.

        Parameters
        ----------
        state : State
        problem : Problem

        Returns
        -------
        RodProfile
            Points and holes (n+1, 3) mm, frames (n+1, 3, 3), tensions and energy in N and N mm, or
            units of EI without E.
        """
        grid, robot = self.grid, self.robot
        shape = state.shape if state.shape is not None else Shape(grid, state.u)
        lengths = shape.lengths(grid)
        scale, t_unit, e_unit = (1.0, "EI/mm^2", "EI/mm") if self.ei is None else (self.ei, "N", "N mm")
        names, mus, lasts, energy_weights, rounding = self._profile_constants
        # A cable cannot push: a tension a rounding below 0 (about 1e-18 EI/mm^2 back at pull 0 on
        # the releasing branch) is 0; the scale is a tension that bends the robot by a radian.
        tensions = [(0.0 if -rounding < t < 0 else t) * scale for t in state.tensions.tolist()]
        chords = None  # without friction, each chord's is the cable's tension
        if problem.friction is not None:
            chords = segment_tensions(grid, shape, state.tensions, problem.friction)
            chords = (np.where((-rounding < chords) & (chords < 0), 0.0, chords) * scale).tolist()
        gaps = (grid.rest_lengths - problem.pulls - lengths).tolist()  # held: target less path
        paths = (grid.rest_lengths - lengths).tolist()  # the path's pull
        tensioned = problem.tensioned.tolist() if problem.tensioned is not None else [False] * len(names)
        cables, residual = {}, 0.0
        for j, (tension, held, active, pull) in enumerate(
            zip(tensions, problem.held.tolist(), state.active.tolist(), problem.pulls.tolist(), strict=True)
        ):
            segs = (tension,) * lasts[j] if chords is None else tuple(chords[j][: lasts[j]])
            if held:
                gap = gaps[j]
                if active and abs(gap) > abs(residual):
                    residual = -gap
                cables[names[j]] = CableState(
                    "held", pull, tension, segs, 0.0 if active else gap, mus[j], lasts[j], t_unit
                )
            elif tensioned[j]:
                cables[names[j]] = CableState("tension", paths[j], tension, segs, 0.0, mus[j], lasts[j], t_unit)
            else:
                cables[names[j]] = CableState("free", None, tension, segs, paths[j], mus[j], lasts[j], t_unit)
        holes = dict(zip(names, shape.holes, strict=True))
        first = names[0]
        energy = 0.5 * float(energy_weights.dot((state.u * state.u).ravel()))
        disks = grid.disk_nodes
        return RodProfile(
            robot=robot,
            routing=self.cables[0].routing,
            pull_mm=cables[first].pull_mm or 0.0,
            points=shape.p[disks],
            holes=holes[first] if self.routing_given else holes,
            frames=shape.frames[disks],
            tension=float(cables[first].tension or 0.0),
            energy=energy * scale,
            tension_unit=t_unit,
            energy_unit=e_unit,
            length_residual_mm=residual,
            elements_per_segment=grid.m,
            iterations=state.iterations,
            curvatures=state.u,
            cables=cables,
            loads=self.loads,
            state=state,
            branch=None if problem.friction is None else ("unloading" if problem.friction.max() > 0 else "loading"),
            # (cables on both branches, as a recorded sequence can have them: "unloading")
        )


def friction_coefficients(cables: tuple[Cable, ...], friction: float | dict | None) -> np.ndarray:
    """Each cable's mu: its own ``friction``, or ``friction`` for all (a number) or by name.

    Parameters
    ----------
    cables : tuple of Cable
    friction : float, dict of str to float, or None
        By name, the others keep their own.

    Returns
    -------
    numpy.ndarray, shape (C,)

    Raises
    ------
    InputError
        An unknown name or a value that is not a friction coefficient (cabling.check_friction).
    """
    mu = np.array([float(c.friction) for c in cables])
    given = friction if isinstance(friction, dict) else ({} if friction is None else {c.name: friction for c in cables})
    names = [c.name for c in cables]
    for name, value in given.items():
        if name not in names:
            raise InputError(f"no cable named {name!r} (cables: {', '.join(names)})", field="friction")
        mu[names.index(name)] = check_friction(value)
    return mu
