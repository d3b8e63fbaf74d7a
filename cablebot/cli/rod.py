"""The rod model's command-line pieces: -t tensions, loads, friction (--friction, --unloading,
sweep --return), the checks that route them to --model mechanics, and the per-cable summary
lines."""

from __future__ import annotations

import contextvars
import math
from typing import Annotated

import typer

from ..errors import InputError
from .common import positive_int, strict_float
from .limits import check_elements

#: --max-iterations of the running command (None: the solver's default), set by the option's
#: callback so that the commands' bodies need not pass it to the rod solves below.
_max_iterations: contextvars.ContextVar[int | None] = contextvars.ContextVar("max_iterations", default=None)
_LARGEST_BUDGET = 10**9


def _budget(value: int | None) -> int | None:
    """--max-iterations' callback: keep the budget for this command's rod solves."""
    if value is not None and value > _LARGEST_BUDGET:
        raise typer.BadParameter(f"{value} is past the largest budget ({_LARGEST_BUDGET:.0e})")
    _max_iterations.set(value)
    return value


MaxIterationsOpt = Annotated[
    int | None,
    typer.Option(
        "--max-iterations",
        metavar="N",
        parser=positive_int,
        callback=_budget,
        show_default=False,
        help="Mechanics model: Newton iterations each shape may take (default 2000); past them the solve "
        "stops with exit code 1, saying how far it got.",
    ),
]


def rod_settings():
    """The rod solver's settings for this command (--max-iterations).

    Returns
    -------
    cablebot.rod.RodSettings
    """
    from ..rod.budget import DEFAULT_SETTINGS, RodSettings

    value = _max_iterations.get()
    return DEFAULT_SETTINGS if value is None else RodSettings(max_iterations=value)


TensionOpt = Annotated[
    list[str] | None,
    typer.Option(
        "-t",
        "--tension",
        metavar="N|NAME=N",
        show_default=False,
        help="Mechanics model: pull a cable with this tension in newtons (needs the robot's E and "
        "backbone_diameter); NAME=N with several cables (repeat -t). Mixes with -d across cables.",
    ),
]


FrictionOpt = Annotated[
    float | None,
    typer.Option(
        "--friction",
        metavar="MU",
        parser=strict_float,
        show_default=False,
        help="Mechanics model: Coulomb friction coefficient mu between every cable and its holes (the capstan "
        "law; replaces the file's friction: keys). Pulling, each hole takes off exp(-mu theta) of the tension.",
    ),
]
UnloadingOpt = Annotated[
    bool,
    typer.Option(
        "--unloading",
        help="Mechanics model with friction: the releasing branch (cables sliding back towards the "
        "tip) instead of the pulling one.",
    ),
]


def with_friction(spec, mu: float | None, unloading: bool = False):
    """The routing file with every cable's friction set to ``mu`` (None: the file's own).

    Parameters
    ----------
    spec : routing_file.RoutingFile
    mu : float or None
    unloading : bool, optional
        --unloading was given (it needs friction).

    Returns
    -------
    routing_file.RoutingFile

    Raises
    ------
    InputError
        A negative or non-finite mu, or --unloading without friction.
    """
    import dataclasses

    if mu is not None:
        from ..robot.loads import LARGEST_FRICTION

        if not (math.isfinite(mu) and 0 <= mu <= LARGEST_FRICTION):
            raise InputError(
                f"{mu:g} is not a friction coefficient (0 <= mu <= {LARGEST_FRICTION:g})", field="option --friction"
            )
        spec = dataclasses.replace(spec, cables=tuple(dataclasses.replace(c, friction=mu) for c in spec.cables))
    if unloading and not has_friction(spec):
        raise InputError(
            "--unloading picks a friction branch: give --friction MU (or friction: in the file)",
            field="option --unloading",
        )
    return spec


def has_friction(spec) -> bool:
    """Whether any cable of the file has friction at the holes.

    Parameters
    ----------
    spec : routing_file.RoutingFile

    Returns
    -------
    bool
    """
    return any(c.friction > 0 for c in spec.cables)


def parse_tensions(values: list[str] | None, cables) -> dict:
    """The -t options: ``N`` for a file with one cable, else ``NAME=N`` per cable.

    Parameters
    ----------
    values : list of str or None
    cables : sequence of cables.Cable

    Returns
    -------
    dict of str to float
        N.

    Raises
    ------
    InputError
        As ``common.parse_named``, or a value that is not a number >= 0.
    """
    from ..robot.loads import LARGEST_LOAD
    from .common import number, parse_named

    out: dict[str, float] = {}
    for name, text in parse_named(values, cables, "-t/--tension", "N").items():
        value = number(text, "option -t/--tension", "a tension in newtons")
        if value < 0:
            raise InputError(
                f"{text!r} is not a tension in newtons (finite, >= 0: a cable cannot push)", field="option -t/--tension"
            )
        if value > LARGEST_LOAD:
            raise InputError(
                f"{text} N is past the largest load cablebot takes ({LARGEST_LOAD:g} N)", field="option -t/--tension"
            )
        out[name] = value
    return out


def needs_mechanics(spec, tensions: dict, mechanics: bool) -> None:
    """Loads, tensions and friction are forces: refuse them for the kinematic model.

    Parameters
    ----------
    spec : routing_file.RoutingFile
    tensions : dict of str to float
        N.
    mechanics : bool
        The rod model is used.

    Raises
    ------
    InputError
        Naming the option or field; with the rod, tensions for a robot without E and diameter.
    """
    if mechanics:
        if tensions and spec.robot.bending_stiffness is None:
            raise InputError(
                "-t gives tensions in newtons: the robot needs E (MPa) and backbone_diameter (mm)",
                field="option -t/--tension",
            )
        return
    if tensions:
        raise InputError("the kinematic model has no forces: -t needs --model mechanics", field="option -t/--tension")
    if not spec.loads.empty:
        raise InputError("the kinematic model has no forces: a file with loads needs --model mechanics", field="loads")
    if has_friction(spec):
        raise InputError(
            "the kinematic model has no forces: friction at the holes needs --model mechanics", field="friction"
        )


def uses_general_rod(spec, tensions: dict) -> bool:
    """Whether the several-cables rod is needed (else the one-cable calls).

    Parameters
    ----------
    spec : routing_file.RoutingFile
    tensions : dict of str to float

    Returns
    -------
    bool
    """
    return (
        len(spec.cables) > 1
        or bool(tensions)
        or not spec.loads.empty
        or spec.cables[0].end_disk is not None
        or has_friction(spec)
    )


def solve_rod_profile(spec, pulls: dict, tensions: dict, elements: int, unloading: bool = False):
    """The rod's shape for a routing file's cables, loads and friction.

    Parameters
    ----------
    spec : routing_file.RoutingFile
    pulls : dict of str to float
        mm.
    tensions : dict of str to float
        N.
    elements : int
        Elements per segment.
    unloading : bool, optional
        The releasing branch.

    Returns
    -------
    RodProfile

    Raises
    ------
    InputError
        Nothing pulls or loads the robot, or too many elements.
    SolverError
        The rod did not converge.
    """
    from ..rod import solve_rod_cables

    check_elements(elements, spec.robot)
    if not uses_general_rod(spec, tensions):
        from ..rod.mechanics import solve_rod

        if not pulls:
            raise InputError("give -d MM (or -t N)", field="option -d/--pull")
        return solve_rod(spec.robot, spec.routing, next(iter(pulls.values())), elements, settings=rod_settings())
    if not pulls and not tensions and spec.loads.empty:
        raise InputError("nothing pulls or loads the robot: give -d NAME=MM or -t NAME=N", field="option -d/--pull")
    return solve_rod_cables(
        spec.robot, spec.cables, pulls, tensions, spec.loads, elements, unloading=unloading, settings=rod_settings()
    )


def rod_shapes(spec, inputs: list[tuple[dict, dict]], elements: int, progress=None, branches=None) -> list:
    """Rod shapes at a sequence of inputs, each continued from the one before: the one-cable rod's
    batch when it is enough (one frictionless cable to the tip, no loads, no tension, one way),
    else the general rod with the file's cables, end disks, loads and friction.

    Parameters
    ----------
    spec : routing_file.RoutingFile
    inputs : list of (dict, dict)
        (pulls_mm, tensions_N) of each shape: mm and N by cable name.
    elements : int
        Elements per segment.
    progress : callable, optional
        ``progress(done, total)`` after each shape.
    branches : list of str, optional
        "loading" or "unloading" for each input (a there-and-back sweep).

    Returns
    -------
    list of RodProfile

    Raises
    ------
    InputError
        Too many elements.
    SolverError
        The rod did not converge.
    """
    check_elements(elements, spec.robot)
    one_way = branches is None or all(b == "loading" for b in branches)
    if one_way and not any(uses_general_rod(spec, tensions) for _, tensions in inputs):
        from ..rod.mechanics import solve_rod_pulls

        name = spec.cables[0].name
        return solve_rod_pulls(
            spec.robot,
            spec.routing,
            [pulls[name] for pulls, _ in inputs],
            elements,
            progress=progress,
            settings=rod_settings(),
        )
    from ..rod import sweep_rod_cables

    return sweep_rod_cables(
        spec.robot,
        spec.cables,
        inputs,
        spec.loads,
        elements,
        progress=progress,
        branches=branches,
        settings=rod_settings(),
    )


def sweep_rod_profiles(
    spec, cable: str, pulls, held: dict, tensions: dict, elements: int, unloading: bool = False, back: bool = False
):
    """Rod shapes with ``cable`` at each pull, the others held or pulled as given, with a progress bar.

    Parameters
    ----------
    spec : routing_file.RoutingFile
    cable : str
    pulls : numpy.ndarray, shape (P,)
        mm.
    held : dict of str to float
        The other cables' pulls, mm.
    tensions : dict of str to float
        N.
    elements : int
    unloading : bool, optional
        The releasing branch.
    back : bool, optional
        Out on the loading branch and back on the unloading one (the last pull solved on both).

    Returns
    -------
    shapes : list of RodProfile
    pulls : numpy.ndarray, shape (P,) (2P with ``back``)
    extra : dict of str to numpy.ndarray
        tip.csv's tension columns.
    labels : dict of str to numpy.ndarray
        {"branch": ...} with friction or ``back``, else {}.

    Raises
    ------
    InputError
        Too many elements.
    SolverError
        The rod did not converge.
    """
    import numpy as np

    from ..output import tension_column
    from .common import progress

    branches = ["unloading" if unloading else "loading"] * len(pulls)
    if back:
        pulls, branches = np.concatenate([pulls, pulls[::-1]]), ["loading"] * len(pulls) + ["unloading"] * len(pulls)
    with progress("solving", len(pulls)) as advance:
        rods = rod_shapes(spec, [(held | {cable: float(p)}, tensions) for p in pulls], elements, advance, branches)
    unit = tension_column(rods[0].tension_unit)
    names = [c.name for c in spec.cables]
    extra = (
        {f"{n}_{unit}": np.array([r.cables[n].tension for r in rods]) for n in names}
        if isinstance(rods[0].holes, dict)
        else {unit: np.array([r.tension for r in rods])}
    )
    labels = {"branch": np.array(branches)} if back or has_friction(spec) else {}
    return rods, pulls, extra, labels


def hysteresis(pulls, shapes, extra: dict, labels: dict, rod, cable: str, spec, f, style, fmt: str) -> None:
    """The figure of a there-and-back sweep: tip deflection and the motor tension on both branches.

    Parameters
    ----------
    pulls : numpy.ndarray, shape (P,)
        mm.
    shapes : dict
        Its ``deflection`` (P,), mm.
    extra : dict of str to numpy.ndarray
        The tension columns.
    labels : dict
        Its ``branch`` (P,).
    rod : RodProfile
        A shape of the sweep (for the tension unit).
    cable : str
    spec : routing_file.RoutingFile
    f : binary file object
    style : plotting.FigureStyle
    fmt : str
    """
    from ..output import tension_column
    from ..plotting import hysteresis_figure

    column = tension_column(rod.tension_unit)
    tension = extra[column] if column in extra else extra[f"{cable}_{column}"]
    hysteresis_figure(
        pulls,
        shapes["deflection"],
        tension,
        labels["branch"],
        rod.tension_unit,
        spec.name or spec.stem,
        f,
        style=style,
        fmt=fmt,
    )


def summary_lines(profile) -> list[str]:
    """One line per cable: how it is driven, its pull, tension and slack; then the loads.

    A free cable (no tension) slides through the base: it has no slack, only a path that got
    shorter or longer than unloaded, the cable taken in or drawn out at the base.

    Parameters
    ----------
    profile : RodProfile

    Returns
    -------
    list of str
    """
    lines = []
    unit = profile.tension_unit
    for name, c in profile.cables.items():
        if c.mode == "free":  # slack_mm: La minus the path
            change, travel = ("shorter", "to spare at") if c.slack_mm >= 0 else ("longer", "drawn out of")
            lines.append(
                f"  cable {name}: free, tension 0 {unit}; its path is {abs(c.slack_mm):.4f} mm {change} "
                f"than unloaded, that much cable {travel} the base"
            )
        else:
            pull = f"{c.pull_mm:.6g} mm"
            given = f"held at {pull}" if c.mode == "held" else f"pulled with {c.tension:.6g} {unit}"
            lines.append(
                f"  cable {name}: {given}; pull {pull}, tension {c.tension:.6g} {unit}, slack {c.slack_mm:.4f} mm"
            )
        if c.friction > 0 and c.tension > 0:
            lines.append(
                f"    friction mu {c.friction:g} ({profile.branch}): segment tensions "
                f"{c.segment_tensions[0]:.6g} at the base to {c.segment_tensions[-1]:.6g} {unit} at disk "
                f"{len(c.segment_tensions)}"
            )
    loads = profile.loads.summary()
    if loads:
        lines.append("  loads: " + "; ".join(f"{k} {v}" for k, v in loads.items()))
    return lines
