"""The rod model's command-line pieces: -t tensions, loads, friction (--friction, --unloading,
sweep --return), the checks that route them to --model mechanics, and the per-cable summary
lines."""

from __future__ import annotations

from collections.abc import Sequence

import click

from ..errors import InputError
from .common import positive_int, strict_float

max_iterations_option = click.option(
    "--max-iterations",
    metavar="N",
    type=positive_int,
    help="Mechanics model: Newton iterations each shape may take (default 2000); past them the solve "
    "stops with exit code 1, saying how far it got.",
)


def rod_settings(max_iterations: int | None):
    """The rod solver's settings for --max-iterations (None: the solver's default).

    Parameters
    ----------
    max_iterations : int or None

    Returns
    -------
    cablebot.rod.RodSettings

    Raises
    ------
    InputError
        Past the largest budget (RodSettings says so).
    """
    from ..rod.budget import DEFAULT_SETTINGS, RodSettings

    if max_iterations is None:
        return DEFAULT_SETTINGS
    try:
        return RodSettings(max_iterations=max_iterations)
    except InputError as e:
        raise InputError(e.message, field="option --max-iterations") from None


tension_option = click.option(
    "-t",
    "--tension",
    metavar="N|NAME=N",
    multiple=True,
    help="Mechanics model: pull a cable with this tension in newtons (needs the robot's E and "
    "backbone_diameter); NAME=N with several cables (repeat -t). Mixes with -d across cables.",
)
friction_option = click.option(
    "--friction",
    metavar="MU",
    type=strict_float,
    help="Mechanics model: Coulomb friction coefficient mu between every cable and its holes (the capstan "
    "law; replaces the file's friction: keys). Pulling, each hole takes off exp(-mu theta) of the tension.",
)
unloading_option = click.option(
    "--unloading",
    is_flag=True,
    help="Mechanics model with friction: the releasing branch (cables sliding back towards the "
    "tip) instead of the pulling one.",
)


def with_friction(spec, mu: float | None):
    """The routing file with every cable's friction set to ``mu`` (None: the file's own).

    Parameters
    ----------
    spec : api.Spec
    mu : float or None
        Checked by Cable (an error names the parameter ``friction``).

    Returns
    -------
    api.Spec

    Raises
    ------
    InputError
        A negative or non-finite mu.
    """
    return spec.with_friction(mu)


def has_friction(spec) -> bool:
    """Whether any cable of the file has friction at the holes.

    Parameters
    ----------
    spec : api.Spec

    Returns
    -------
    bool
    """
    return any(c.friction > 0 for c in spec.cables)


def parse_tensions(values: Sequence[str] | None, cables) -> dict:
    """The -t options: ``N`` for a file with one cable, else ``NAME=N`` per cable.

    Parameters
    ----------
    values : sequence of str or None
    cables : sequence of cables.Cable

    Returns
    -------
    dict of str to float
        N.

    Raises
    ------
    InputError
        As ``common.parse_named``, or a value that is not a number or that ``loads.check_tension`` refuses.
    """
    from ..robot.loads import check_tension
    from .common import number, parse_named

    given = parse_named(values, cables, "-t/--tension", "N").items()
    return {name: check_tension(number(text, "option -t/--tension", "a tension in newtons")) for name, text in given}


#: The command line's words for forces given to the kinematic model: the field and what was given.
_FORCES = {
    "tensions": ("option -t/--tension", "-t"),
    "loads": ("loads", "a file with loads"),
    "friction": ("friction", "friction at the holes"),
}


def needs_mechanics(spec, tensions: dict, mechanics: bool, unloading: bool = False) -> None:
    """The library's rule of what each model takes (api.check_model_inputs), in the command
    line's words: loads, tensions and friction are forces, which need --model mechanics.

    Parameters
    ----------
    spec : api.Spec
    tensions : dict of str to float
        N.
    mechanics : bool
        The rod model is used.
    unloading : bool, optional
        --unloading was given (it needs friction).

    Raises
    ------
    InputError
        Naming the option or field; with the rod, tensions for a robot without E and diameter.
    """
    from ..api import ForcesError, check_model_inputs

    if not mechanics:
        from .figures import refuse_unused

        refuse_unused(friction="--model mechanics")  # (before the file's friction, which it replaced)
    if mechanics:
        from ..robot.loads import check_tensions

        check_tensions(spec.robot, tensions)  # before any work
    try:
        model = "mechanics" if mechanics else "kinematic"
        check_model_inputs(model, spec.cables, spec.loads, bool(tensions), unloading)
    except ForcesError as e:
        field, what = _FORCES[e.field or ""]
        raise InputError(f"the kinematic model has no forces: {what} needs --model mechanics", field=field) from None
    except InputError as e:
        if e.field != "unloading":
            raise
        raise InputError(
            "--unloading picks a friction branch: give --friction MU (or friction: in the file)",
            field="option --unloading",
        ) from None


def sweep_steps(cable: str, pulls, held: dict, tensions: dict, unloading: bool = False, back: bool = False):
    """The steps of a sweep of ``cable`` over ``pulls``, the others held or pulled as given.

    Parameters
    ----------
    cable : str
    pulls : numpy.ndarray, shape (P,)
        mm.
    held : dict of str to float
        The other cables' pulls, mm.
    tensions : dict of str to float
        N.
    unloading : bool, optional
        The releasing branch.
    back : bool, optional
        Out on the loading branch and back on the unloading one (the last pull solved on both).

    Returns
    -------
    steps : api.models.StepColumns
        Every cable's column, one value a pull (no dict a pull: sweeps of millions).
    pulls : numpy.ndarray, shape (P,) (2P with ``back``)
    branches : list of str
    """
    import numpy as np

    from ..api.models import StepColumns

    branches = ["unloading" if unloading else "loading"] * len(pulls)
    if back:
        pulls, branches = np.concatenate([pulls, pulls[::-1]]), ["loading"] * len(pulls) + ["unloading"] * len(pulls)
    count = len(pulls)
    columns = {name: np.full(count, float(v)) for name, v in held.items()} | {cable: np.asarray(pulls, dtype=float)}
    pulled = {name: np.full(count, float(v)) for name, v in tensions.items()}
    return StepColumns(columns, pulled, count), pulls, branches


def rod_columns(shapes, spec, branches: list[str], back: bool) -> tuple[dict, dict]:
    """tip.csv's tension columns and branch labels of a rod sweep.

    Parameters
    ----------
    shapes : api.Shapes
    spec : api.Spec
    branches : list of str
    back : bool

    Returns
    -------
    extra : dict of str to numpy.ndarray
    labels : dict of str to numpy.ndarray
        {"branch": ...} with friction or ``back``, else {}.
    """
    import numpy as np

    from ..output import tension_columns

    rows = [tension_columns(s) for s in shapes]
    extra = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    labels = {"branch": np.array(branches)} if back or has_friction(spec) else {}
    return extra, labels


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
    spec : api.Spec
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
