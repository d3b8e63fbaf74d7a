"""Which solver answers: the only place that chooses between the models and their fast paths.

Both models take the same inputs (held pulls, tensions, loads, friction) and give Shapes. The
kinematic model solves a lone cable fixed at the tip with the batched one-cable solver
(kinematic.forward), in the frame of its start hole, and every other set of cables with the
several-cables solver; tests/test_one_path.py checks the two agree. The rod model has one
solver (rod.model.RodModel) for every robot.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from ..robot.cable_state import CableState
from ..robot.cabling import Cable
from ..robot.loads import Loads
from ..robot.model import Robot
from .shape import MODELS, Shape, Shapes

if TYPE_CHECKING:
    from ..rod.solve import Chord

__all__ = ["ForcesError", "StepColumns", "WarmSolver", "check_model_inputs", "solve_steps", "warm_solver"]


class StepColumns:
    """Steps as columns, one value a step: each held cable's pulls (mm) and each tensioned
    cable's tensions (N). A long sweep stays arrays all the way to the one-cable solver (no
    dict a step); ``rows()`` gives the (pulls, tensions) dicts where a solver takes steps one
    by one.

    Parameters
    ----------
    pulls : dict of str to array_like, shape (P,)
    tensions : dict of str to array_like, shape (P,), optional
    count : int, optional
        P, needed only when there is no column.

    Raises
    ------
    InputError
        Columns of different lengths, or no column and no count.
    """

    def __init__(self, pulls: dict, tensions: dict | None = None, count: int | None = None) -> None:
        self.pulls = {n: np.asarray(v, dtype=float) for n, v in pulls.items()}
        self.tensions = {n: np.asarray(v, dtype=float) for n, v in (tensions or {}).items()}
        lengths = {len(a) for a in (*self.pulls.values(), *self.tensions.values())}
        if count is not None:
            lengths.add(count)
        if len(lengths) != 1:
            raise InputError(f"columns of different lengths ({sorted(lengths)})", field="pulls")
        self.count = lengths.pop()

    def __len__(self) -> int:
        return self.count

    def __getitem__(self, key):
        """One step as (pulls, tensions) dicts for an integer, the columns' share for a slice."""
        if isinstance(key, slice):
            count = len(range(*key.indices(self.count)))
            return StepColumns(
                {n: a[key] for n, a in self.pulls.items()}, {n: a[key] for n, a in self.tensions.items()}, count
            )
        return (
            {n: float(a[key]) for n, a in self.pulls.items()},
            {n: float(a[key]) for n, a in self.tensions.items()},
        )

    def rows(self) -> list[tuple[dict, dict]]:
        """The steps one by one.

        Returns
        -------
        list of (dict, dict)
            (pulls_mm, tensions_N) by cable name.
        """
        pulls = {n: a.tolist() for n, a in self.pulls.items()}
        tensions = {n: a.tolist() for n, a in self.tensions.items()}
        return [
            ({n: v[i] for n, v in pulls.items()}, {n: v[i] for n, v in tensions.items()}) for i in range(self.count)
        ]


class ForcesError(InputError):
    """Forces (tensions, loads, friction) given to the kinematic model, which has none; its
    ``field`` names what was given: "tensions", "loads" or "friction"."""


def _no_forces(parameter: str, what: str) -> ForcesError:
    return ForcesError(f"the kinematic model has no forces: {what} needs the mechanics model", field=parameter)


def check_model_inputs(model: str, cables: tuple[Cable, ...], loads: Loads, tensions: bool, unloading: bool) -> None:
    """Refuse what the chosen model cannot take.

    Parameters
    ----------
    model : str
        "kinematic" or "mechanics".
    cables : tuple of Cable
        With their friction.
    loads : Loads
    tensions : bool
        Some cable is pulled with a tension.
    unloading : bool
        The releasing branch is asked for.

    Raises
    ------
    InputError
        An unknown model, or ``unloading`` without friction.
    ForcesError
        Tensions, loads or friction with the kinematic model.
    """
    if model not in MODELS:
        raise InputError(f"{model!r} is not a model ({' or '.join(MODELS)})", field="model")
    friction = any(c.friction > 0 for c in cables)
    if model == "kinematic":
        if tensions:
            raise _no_forces("tensions", "a tension")
        if not loads.empty:
            raise _no_forces("loads", "a file with loads")
        if friction:
            raise _no_forces("friction", "friction at the holes")
    if unloading and not friction:
        raise InputError("the unloading branch is a friction branch: give the cables friction", field="unloading")


def _lone_cable(robot: Robot, cables: tuple[Cable, ...], steps) -> bool:
    """Whether the one-cable solver answers: one cable, fixed at the tip, held in every step."""
    name = cables[0].name
    if len(cables) != 1 or cables[0].last_disk(robot) != robot.n:
        return False
    if isinstance(steps, StepColumns):
        return set(steps.pulls) == {name}
    return all(set(p) == {name} for p, _ in steps)


def solve_steps(
    robot: Robot,
    cables: tuple[Cable, ...],
    loads: Loads,
    steps: list[tuple[dict, dict]] | StepColumns,
    model: str = "kinematic",
    *,
    branches: list[str] | None = None,
    elements: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    partial: bool = False,
    settings=None,
) -> Shapes:
    """Shapes at a sequence of inputs, each step's held pulls and tensions.

    Parameters
    ----------
    robot : Robot
    cables : tuple of Cable
        With the friction to use.
    loads : Loads
    steps : list of (dict, dict), or StepColumns
        (pulls_mm, tensions_N) by cable name; every step names the same cables.
    model : str, optional
        "kinematic" or "mechanics".
    branches : list of str or dict, optional
        The rod's friction branch of each step, "loading" or "unloading" (default loading), or
        a dict of either by cable name.
    elements : int, optional
        The rod's elements per segment (default rod.DEFAULT_ELEMENTS).
    progress : callable, optional
        ``progress(done, total)`` as steps are solved.
    partial : bool, optional
        Kinematic model: past the first step that cannot be solved (a pull beyond the largest
        reachable one, pulls no shape satisfies), return the steps before it, with the error as
        ``Shapes.stopped`` (raised when not even the first step solves).
    settings : rod.RodSettings, optional
        The rod's budget of each shape (Newton iterations, time).

    Returns
    -------
    Shapes

    Raises
    ------
    InputError
        Bad inputs, or forces given to the kinematic model (ForcesError).
    UnreachablePullError, ConflictingPullsError, SolverError
        As the models raise them.
    """
    if not len(steps):
        raise InputError("no inputs to solve", field="pulls")
    unloading = branches is not None and any(
        "unloading" in (b.values() if isinstance(b, dict) else [b]) for b in branches
    )
    tensioned = bool(steps.tensions) if isinstance(steps, StepColumns) else any(t for _, t in steps)
    check_model_inputs(model, cables, loads, tensioned, unloading)
    laws = {c.name: c for c in cables if c.has_pull_law}
    if not laws:
        return _solve(robot, cables, loads, steps, model, branches, elements, progress, partial, settings)
    if isinstance(steps, StepColumns):  # a pull law: given and effective pulls side by side, step by step
        steps = steps.rows()
    # the one place a cable's pull law applies: the models see effective pulls only
    from ..errors import UnreachablePullError
    from ..kinematic.forward import check_pulls

    given = [p[name] for p, _ in steps for name in laws if name in p]
    if given:
        check_pulls(given)  # a negative given pull is refused, not clamped to 0 by the law
    effective = [({n: laws[n].effective_pull(v) if n in laws else v for n, v in p.items()}, t) for p, t in steps]
    try:
        shapes = _solve(robot, cables, loads, effective, model, branches, elements, progress, partial, settings)
    except UnreachablePullError as e:  # the lone cable's, said in given pulls
        raise _given_unreachable(e, next(iter(laws.values())), steps, effective) from None
    if isinstance(shapes.stopped, UnreachablePullError):
        shapes.stopped = _given_unreachable(shapes.stopped, next(iter(laws.values())), steps, effective)
    return shapes.mapped(lambda i, shape: _given_shape(shape, steps[i][0], laws))


#: Relative difference within which an effective pull is the one an error names: the rounding of
#: a pull law's s p - o, the slack forward.pull_grid allows a pull count.
PULL_MATCH = 1e-12


def _given_unreachable(error, cable: Cable, steps: list, effective: list):
    """An unreachable effective pull as the given pull that asked for it and the largest given pull.

    The step asked is the one whose effective pull is the error's to the rounding of a pull
    (PULL_MATCH, relative): the models report the pull they were given, but matching it
    exactly would fall back to the law's inverse (a given pull rounded, not the one asked)
    on the slightest difference."""
    from ..errors import UnreachablePullError

    pairs = [(p[cable.name], e[cable.name]) for (p, _), (e, _) in zip(steps, effective, strict=True) if cable.name in e]
    near = [g for g, e in pairs if abs(e - error.pull_mm) <= PULL_MATCH * max(abs(error.pull_mm), 1.0)]
    asked = near[0] if near else cable.given_pull(error.pull_mm)
    return UnreachablePullError(asked, cable.given_pull(error.max_pull_mm))


def _given_shape(shape: Shape, given: dict, laws: dict[str, Cable]) -> Shape:
    """A shape solved at effective pulls, reporting the given ones (CableState.pull_mm) beside them."""
    import dataclasses

    states = dict(shape.cables)
    for name, cable in laws.items():
        state = states[name]
        if state.pull_mm is None:  # free: no pull to report
            continue
        pull = given[name] if name in given else cable.given_pull(state.pull_mm)  # tensioned: its path's
        states[name] = dataclasses.replace(state, pull_mm=float(pull), effective_pull_mm=state.pull_mm)
    return dataclasses.replace(
        shape,
        cables=states,
        pulls_mm=dict(given),
        pull_laws={n: (c.pull_scale, c.pull_offset_mm) for n, c in laws.items()},
    )


def _solve(robot, cables, loads, steps, model, branches, elements, progress, partial, settings) -> Shapes:
    """The solver that answers these steps (the pulls as the models take them)."""
    if model == "kinematic":
        if elements is not None:
            raise InputError("elements are the rod model's: give model 'mechanics'", field="elements")
        if _lone_cable(robot, cables, steps):
            name = cables[0].name
            pulls = steps.pulls[name] if isinstance(steps, StepColumns) else [p[name] for p, _ in steps]
            return _one_cable(robot, cables[0], pulls, progress, partial)
        rows = steps.rows() if isinstance(steps, StepColumns) else steps
        return _several_cables(robot, cables, [p for p, _ in rows], partial)
    if settings is not None and model == "kinematic":
        raise InputError("settings are the rod solver's: give model 'mechanics'", field="settings")
    rows = steps.rows() if isinstance(steps, StepColumns) else steps
    return _rod(robot, cables, loads, rows, branches, elements, progress, settings)


def _one_cable(robot: Robot, cable: Cable, pulls, progress, partial: bool = False) -> Shapes:
    """The batched one-cable solver, turned to the cable's start hole."""
    from ..errors import UnreachablePullError
    from ..kinematic.forward import check_pulls, rz, solve_pulls

    stopped = None
    try:
        sweep = solve_pulls(robot, cable.routing, pulls, progress=progress)
    except UnreachablePullError as e:
        values = check_pulls(pulls)
        beyond = np.flatnonzero(values > e.max_pull_mm)
        if not partial or beyond[0] == 0:
            raise
        stopped = UnreachablePullError(float(values[beyond[0]]), e.max_pull_mm)
        sweep = solve_pulls(robot, cable.routing, values[: beyond[0]], progress=progress)
    turn = rz(math.radians(cable.start_hole * robot.hole_spacing_deg)) if cable.start_hole else None
    points, holes, frames = sweep.points, sweep.holes, sweep.frames
    if turn is not None:
        points, holes = points @ turn.T, holes @ turn.T
        frames = np.einsum("ij,...jk->...ik", turn, frames)

    def make(i: int) -> Shape:
        profile = sweep.profile(i)
        pull = float(sweep.pulls_mm[i])
        state = CableState("held", pull, None, None, 0.0, None, robot.n)
        return Shape(
            model="kinematic",
            robot=robot,
            points=points[i],
            frames=frames[i],
            holes={cable.name: holes[i]},
            cables={cable.name: state},
            pulls_mm={cable.name: pull},
            max_residual_mm=profile.max_residual_mm,
            iterations=int(np.max(profile.iterations)),
            native=profile,
        )

    stacked = {
        "robot": robot,
        "points": points,
        "frames": frames,
        "holes": {cable.name: holes},
        "residual": float(np.abs(sweep.residuals).max()),
        "physical": lambda: sweep.physical,  # the same about any turn: z and the disks' distances stay
    }
    return Shapes(stacked=stacked, make=make, stopped=stopped)


def _several_cables(robot: Robot, cables: tuple[Cable, ...], pulls: list[dict], partial: bool = False) -> Shapes:
    """The several-cables kinematic solver (any start holes, end disks, free cables)."""
    from ..kinematic.cables import ConflictingPullsError, solve_cables_many

    stopped = None
    try:
        profiles = solve_cables_many(robot, cables, pulls)
    except ConflictingPullsError as e:
        if not partial:
            raise
        good, bad = 0, len(pulls)  # the longest solvable start, by bisection
        while bad - good > 1:
            mid = (good + bad) // 2
            try:
                solve_cables_many(robot, cables, pulls[:mid], explain=False)
                good = mid
            except ConflictingPullsError:
                bad = mid
        if good == 0:
            raise
        stopped, pulls = e, pulls[:good]
        profiles = solve_cables_many(robot, cables, pulls)
    shapes = []
    for given, profile in zip(pulls, profiles, strict=True):
        states = {}
        for c in cables:
            held = profile.pulls_mm.get(c.name)
            slack = 0.0 if held is not None else float(profile.slack_mm.get(c.name, 0.0))
            states[c.name] = CableState(
                "held" if held is not None else "free", held, None, None, slack, None, c.last_disk(robot)
            )
        shapes.append(
            Shape(
                model="kinematic",
                robot=robot,
                points=profile.points,
                frames=profile.frames,
                holes=dict(profile.holes),
                cables=states,
                pulls_mm=dict(given),
                max_residual_mm=profile.max_residual_mm,
                iterations=int(np.max(profile.iterations)),
                native=profile,
            )
        )
    return Shapes(shapes, stopped=stopped)


def _rod(robot, cables, loads, steps, branches, elements, progress, settings) -> Shapes:
    """The elastic rod, each step continued from the one before."""
    from ..rod import DEFAULT_ELEMENTS, sweep_rod_cables
    from ..rod.budget import DEFAULT_SETTINGS

    rods = sweep_rod_cables(
        robot,
        tuple(cables),
        steps,
        loads,
        DEFAULT_ELEMENTS if elements is None else elements,
        progress=progress,
        branches=branches,
        settings=DEFAULT_SETTINGS if settings is None else settings,
    )
    return Shapes([_rod_shape(robot, pulls, tensions, rod) for (pulls, tensions), rod in zip(steps, rods, strict=True)])


def _rod_shape(robot: Robot, pulls: dict, tensions: dict, rod) -> Shape:
    """A rod profile as a Shape, labelled with the inputs it was solved at."""
    return Shape(
        model="mechanics",
        robot=robot,
        points=rod.points,
        frames=rod.frames,
        holes=dict(rod.holes),
        cables=dict(rod.cables),
        pulls_mm=dict(pulls),
        tensions=dict(tensions),
        loads=rod.loads,
        max_residual_mm=rod.max_residual_mm,
        iterations=int(rod.iterations),
        elements_per_segment=rod.elements_per_segment,
        energy=rod.energy,
        energy_unit=rod.energy_unit,
        tension_unit=rod.tension_unit,
        branch=rod.branch,
        native=rod,
    )


def branches_of(steps: list[tuple[dict, dict]]) -> list[dict]:
    """Each cable's friction branch at each step, from the direction its input changes.

    A cable pulled further (a larger pull or tension than the step before) is on the loading
    branch, one released on the unloading branch, and one unchanged stays on the branch it was
    on; the first step is reached by pulling from the unloaded robot (loading).

    Parameters
    ----------
    steps : list of (dict, dict)
        (pulls_mm, tensions_N) by cable name.

    Returns
    -------
    list of dict of str to str
        "loading" or "unloading" by cable name, one dict per step.
    """
    out: list[dict] = []
    last: dict = {}
    for pulls, tensions in steps:
        now = {**pulls, **tensions}
        out.append(_next_branch(last, out[-1] if out else {}, now))
        last = now
    return out


def _next_branch(before: dict, branch: dict, now: dict) -> dict:
    """The branches at inputs ``now`` after inputs ``before`` on ``branch`` (by cable name)."""
    out = {}
    for name, value in now.items():
        last = before.get(name, 0.0)
        if value > last:
            out[name] = "loading"
        elif value < last:
            out[name] = "unloading"
        else:
            out[name] = branch.get(name, "loading")
    return out


def named_inputs(cables, value, kind: str) -> dict:
    """Inputs by cable name: a dict as given (each name a cable's), a bare value for a one-cable robot.

    Parameters
    ----------
    cables : sequence of Cable
    value : dict of str to float, float or None
    kind : str
        ``"pulls"`` or ``"tensions"``: the field an error names.

    Returns
    -------
    dict of str to float

    Raises
    ------
    InputError
        A name no cable has, or a bare value for several cables.
    """
    if value is None:
        return {}
    names = [c.name for c in cables]
    if isinstance(value, dict):
        for name in value:
            if name not in names:
                raise InputError(f"no cable named {name!r} (cables: {', '.join(names)})", field=kind)
        return dict(value)
    if len(names) != 1:
        raise InputError(f"this robot has cables {', '.join(names)}: give {kind} by name ({{name: value}})", field=kind)
    return {names[0]: value}


class WarmSolver:
    """Shapes of one robot solved one after another, each from the last (a control loop's).

    Made by ``warm_solver`` (``Spec.solver``). The rod model continues each step from the last
    equilibrium, each cable on the friction branch of its own direction of change
    (``branches_of``): predicted along the tangent and corrected by a chord Newton on the last
    factored Jacobian (``RodModel.warm_step``), refactored through the full continuation only
    when that does not contract (a big jump, a branch change, near a limit point); the
    kinematic model's shape is a function of the pulls alone (the natural branch), so each step
    is solved as ``Spec.solve`` would.

    Attributes
    ----------
    shape : Shape or None
        The last step's shape (None before the first step).
    """

    def __init__(self, robot: Robot, cables: tuple[Cable, ...], loads: Loads, model: str, elements, settings) -> None:
        self.robot, self.cables, self.loads, self.model = robot, cables, loads, model
        self.elements, self.settings = elements, settings
        self.shape: Shape | None = None
        self._rod = None
        self._last: tuple | None = None  # the rod's (state, problem, effective inputs, branches)
        self._held: set = set()
        self._pulls: dict = {}  # the kinematic model's last given pulls
        self._chord: Chord | None = None  # the rod's factored Jacobian and slope, reused by the next steps
        self._laws = {c.name: c for c in cables if c.has_pull_law}
        if model == "mechanics":
            from ..rod import DEFAULT_ELEMENTS
            from ..rod.budget import DEFAULT_SETTINGS
            from ..rod.model import RodModel

            self._rod = RodModel(robot, cables, loads, DEFAULT_ELEMENTS if elements is None else elements)
            self._default_settings = DEFAULT_SETTINGS

    def step(self, pulls: dict | float | None = None, tensions: dict | float | None = None) -> Shape:
        """The shape at these inputs, continued from the last step's.

        Parameters
        ----------
        pulls : dict of str to float, or float, optional
            Held cables' given pulls, mm (a bare value for a one-cable robot).
        tensions : dict of str to float, or float, optional
            Pulled cables' tensions, N (rod model; a bare value for a one-cable robot). Every step
            holds and pulls the same cables.

        Returns
        -------
        Shape

        Raises
        ------
        InputError
            Bad inputs, or other cables held or pulled than in the first step.
        SolverError, ConflictingPullsError, UnreachablePullError
            As the models raise them; the solver keeps the last good shape.
        """
        pulls, tensions = named_inputs(self.cables, pulls, "pulls"), named_inputs(self.cables, tensions, "tensions")
        if self._rod is None:
            self.shape = solve_steps(self.robot, self.cables, self.loads, [(pulls, tensions)], self.model)[0]
            self._pulls = pulls
            return self.shape
        check_model_inputs(self.model, self.cables, self.loads, bool(tensions), False)
        laws = self._laws
        if any(n in laws for n in pulls):
            from ..kinematic.forward import check_pulls

            check_pulls([pulls[n] for n in laws if n in pulls])
        effective = {n: laws[n].effective_pull(v) if n in laws else v for n, v in pulls.items()}
        state = problem = None
        inputs: dict = {}
        branch: dict = {}
        now = {**effective, **tensions}
        if self._last is not None:
            state, problem, inputs, branch = self._last
            if set(inputs) != set(now) or set(self._held) != set(effective):
                raise InputError(
                    "every step must hold and pull the same cables as the first (make a new solver to change them)",
                    field="pulls",
                )
        branch = _next_branch(inputs, branch, now)
        new = self._rod.problem(effective, tensions, {n: b == "unloading" for n, b in branch.items()})
        settings = self._default_settings if self.settings is None else self.settings
        solved = None
        if state is not None and problem is not None and self._chord is not None:
            solved = self._rod.warm_step(self._chord, state, problem, new, settings)
        if solved is None:  # the first step, a big jump, a slow chord: the continuation's path
            solved = self._rod.solve_path([new], state=state, begin=problem, settings=settings)[-1]
            self._chord = self._rod.chord(solved, new)
        self._last = (solved, new, now, branch)
        self._held = set(effective)
        shape = _rod_shape(self.robot, effective, tensions, self._rod.profile(solved, new))
        self.shape = _given_shape(shape, pulls, {n: c for n, c in laws.items() if n in pulls}) if laws else shape
        return self.shape

    def jacobian(self, estimate: bool = False) -> dict:
        """d tip / d input at the last step's shape.

        Parameters
        ----------
        estimate : bool, optional
            Rod model: solve with the factored Jacobian the warm steps reuse instead of building
            the one at the shape: no Jacobian is built, and the answer is off by about the
            change since it was factored (a search's slope, not the derivative).

        Returns
        -------
        dict of str to numpy.ndarray, shape (3,)
            By cable name: mm per mm of given pull of each held cable (through its pull law),
            mm per N of tension of each pulled one (rod model).

        Raises
        ------
        InputError
            No step solved yet.
        """
        if self.shape is None:
            raise InputError("no shape yet: call step() first", field="jacobian")
        if self._rod is None:
            from ..inverse.jacobian import tip_jacobian

            return tip_jacobian(self.robot, self.cables, self.shape)
        from ..rod.tangent import tip_jacobian as rod_tip_jacobian

        return self._per_given(rod_tip_jacobian, estimate)

    def normal_jacobian(self, estimate: bool = False) -> dict:
        """d tip normal / d input at the last step's shape.

        The rod model's from its tangent (as ``jacobian``); the kinematic model's by central
        differences of its shape (a function of the pulls alone), 1e-6 mm either side (none below 0).

        Parameters
        ----------
        estimate : bool, optional
            As in ``jacobian`` (rod model).

        Returns
        -------
        dict of str to numpy.ndarray, shape (3,)
            By cable name: per mm of given pull of each held cable, per N of tension of each
            pulled one (rod model).

        Raises
        ------
        InputError
            No step solved yet.
        """
        if self.shape is None:
            raise InputError("no shape yet: call step() first", field="jacobian")
        if self._rod is None:
            pulls, out, h = self._pulls, {}, 1e-6
            for name, pull in pulls.items():
                span = (max(pull - h, 0.0), pull + h)  # no pull below 0
                ends = [
                    solve_steps(self.robot, self.cables, self.loads, [({**pulls, name: v}, {})], self.model)[0]
                    for v in span
                ]
                out[name] = (ends[1].normals[-1] - ends[0].normals[-1]) / (span[1] - span[0])
            return out
        from ..rod.tangent import normal_jacobian

        return self._per_given(normal_jacobian, estimate)

    def _per_given(self, derivative, estimate: bool) -> dict:
        """The rod's ``derivative`` (rod.tangent's tip_jacobian or normal_jacobian) at the last
        step, per mm of given pull (through the pull laws) and per N of tension."""
        assert self._last is not None
        factor = self._chord.jac if estimate and self._chord is not None else None
        columns = derivative(self._rod, self._last[0], self._last[1], factor)
        return {name: column * _law_slope(self, name) for name, column in columns.items()}

    def tension_jacobian(self) -> dict:
        """d tension / d input of every cable at the last step's shape (rod model).

        Returns
        -------
        dict of str to numpy.ndarray, shape (C,)
            By input cable: each cable's tension (in the order of ``cables``), N per mm of given
            pull of a held cable, N per N of a pulled one.

        Raises
        ------
        InputError
            No step solved yet, or the kinematic model.
        """
        return _tension_jacobian(self)


def _tension_jacobian(solver: WarmSolver) -> dict:
    """WarmSolver.tension_jacobian's answer (see there)."""
    if solver.shape is None:
        raise InputError("no shape yet: call step() first", field="jacobian")
    if solver._rod is None:
        raise InputError("the kinematic model has no tensions: give model 'mechanics'", field="jacobian")
    from ..rod.tangent import input_jacobian

    assert solver._last is not None
    names, _tip, tensions = input_jacobian(solver._rod, solver._last[0], solver._last[1])
    return {name: tensions[:, k] * _law_slope(solver, name) for k, name in enumerate(names)}


def _law_slope(solver: WarmSolver, name: str) -> float:
    """d effective pull / d given pull of a cable at the solver's last shape: its pull law's
    scale, 0 where the law clamps, 1 without a law or for a pulled cable (per mm of given pull,
    as the rod's derivatives are per mm of effective pull)."""
    cable = next(c for c in solver.cables if c.name == name)
    assert solver.shape is not None
    if not cable.has_pull_law or name not in solver.shape.pulls_mm:
        return 1.0
    clamped = cable.pull_scale * solver.shape.pulls_mm[name] - cable.pull_offset_mm < 0
    return 0.0 if clamped else cable.pull_scale


def warm_solver(
    robot: Robot, cables: tuple[Cable, ...], loads: Loads, model: str = "kinematic", elements=None, settings=None
) -> WarmSolver:
    """A solver that continues each shape from the last, for a control loop.

    Parameters
    ----------
    robot : Robot
    cables : tuple of Cable
        With their friction.
    loads : Loads
    model : str, optional
        "kinematic" or "mechanics".
    elements : int, optional
        The rod's elements per segment.
    settings : rod.RodSettings, optional
        The rod's budget of each step.

    Returns
    -------
    WarmSolver

    Raises
    ------
    InputError
        An unknown model, or loads or friction with the kinematic model.
    """
    check_model_inputs(model, cables, loads, False, False)
    if model == "kinematic" and (elements is not None or settings is not None):
        raise InputError("elements and settings are the rod solver's: give model 'mechanics'", field="elements")
    return WarmSolver(robot, cables, loads, model, elements, settings)
