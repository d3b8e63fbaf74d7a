"""The rod model's command-line pieces: -t tensions, loads, the checks that route them to
--model mechanics, and the per-cable summary lines."""

from __future__ import annotations

from typing import Annotated

import typer

from ..errors import InputError

TensionOpt = Annotated[list[str] | None, typer.Option(
    "-t", "--tension", metavar="N|NAME=N", show_default=False,
    help="Mechanics model: pull a cable with this tension in newtons (needs the robot's E and "
         "backbone_diameter); NAME=N with several cables (repeat -t). Mixes with -d across cables.")]


def parse_tensions(values: list[str] | None, cables) -> dict:
    """The -t options: ``N`` for a file with one cable, else ``NAME=N`` per cable."""
    from .common import number, parse_named

    out: dict[str, float] = {}
    for name, text in parse_named(values, cables, "-t/--tension", "N").items():
        value = number(text, "option -t/--tension", "a tension in newtons")
        if value < 0:
            raise InputError(f"{text!r} is not a tension in newtons (finite, >= 0: a cable cannot push)",
                             field="option -t/--tension")
        out[name] = value
    return out


def needs_mechanics(spec, tensions: dict, mechanics: bool) -> None:
    """Loads and tensions are forces: the kinematic model has none (exit 2, naming the option)."""
    if mechanics:
        if tensions and spec.robot.bending_stiffness is None:
            raise InputError("-t gives tensions in newtons: the robot needs E (MPa) and backbone_diameter (mm)",
                             field="option -t/--tension")
        return
    if tensions:
        raise InputError("the kinematic model has no forces: -t needs --model mechanics", field="option -t/--tension")
    if not spec.loads.empty:
        raise InputError("the kinematic model has no forces: a file with loads needs --model mechanics",
                         field="loads")


def uses_general_rod(spec, tensions: dict) -> bool:
    """Whether the several-cables rod is needed (else the one-cable calls, as before)."""
    return len(spec.cables) > 1 or bool(tensions) or not spec.loads.empty or spec.cables[0].end_disk is not None


def solve_rod_profile(spec, pulls: dict, tensions: dict, elements: int):
    """The rod's shape for a routing file's cables and loads."""
    from ..rod import solve_rod_cables
    from .common import check_elements, solve_rod

    if not uses_general_rod(spec, tensions):
        if not pulls:
            raise InputError("give -d MM (or -t N)", field="option -d/--pull")
        return solve_rod(spec, pulls, elements)
    check_elements(elements, spec.robot)
    if not pulls and not tensions and spec.loads.empty:
        raise InputError("nothing pulls or loads the robot: give -d NAME=MM or -t NAME=N", field="option -d/--pull")
    return solve_rod_cables(spec.robot, spec.cables, pulls, tensions, spec.loads, elements)


def sweep_rod_profiles(spec, cable: str, pulls, held: dict, tensions: dict, elements: int, advance):
    """Rod shapes with ``cable`` at each pull, the others held or pulled as given, under the
    file's loads; ``advance(done, total)`` after each shape."""
    from ..rod import sweep_rod_cables
    from .common import check_elements, solve_rod

    if not uses_general_rod(spec, tensions):
        return solve_rod(spec, {}, elements, many=pulls, progress=advance)
    check_elements(elements, spec.robot)
    inputs = [(held | {cable: float(p)}, tensions) for p in pulls]
    return sweep_rod_cables(spec.robot, spec.cables, inputs, spec.loads, elements, progress=advance)


def summary_lines(profile) -> list[str]:
    """One line per cable: how it is driven, its pull, tension and slack; then the loads."""
    lines = []
    unit = profile.tension_unit
    for name, c in profile.cables.items():
        pull = "-" if c.pull_mm is None else f"{c.pull_mm:.6g} mm"
        how = {"held": "held at", "tension": "pulled with", "free": "free"}[c.mode]
        given = f"{how} {pull}" if c.mode == "held" else (f"{how} {c.tension:.6g} {unit}" if c.mode == "tension"
                                                          else how)
        lines.append(f"  cable {name}: {given}; pull {pull}, tension {c.tension:.6g} {unit}, "
                     f"slack {c.slack_mm:.4f} mm")
    loads = profile.loads.summary()
    if loads:
        lines.append("  loads: " + "; ".join(f"{k} {v}" for k, v in loads.items()))
    return lines
