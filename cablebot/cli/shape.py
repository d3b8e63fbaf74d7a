"""The shape commands: solve, info and plot (sweep has its own module)."""

from __future__ import annotations

import time
from pathlib import Path

import click

from ..errors import InputError
from . import figures
from .common import (
    Model,
    PlotModel,
    app,
    clean_errors,
    elements_option,
    err,
    json_option,
    load,
    model_option,
    parse_pulls,
    pull_option,
    routing_argument,
    stdout_option,
)
from .limits import check_elements, check_picture
from .rod import (
    friction_option,
    has_friction,
    max_iterations_option,
    needs_mechanics,
    parse_tensions,
    rod_settings,
    summary_lines,
    tension_option,
    unloading_option,
    with_friction,
)


@app.command()
@routing_argument
@pull_option
@click.option(
    "-o",
    "--output",
    metavar="PATH",
    callback=stdout_option,
    help="Profile CSV to write; '-' writes it to stdout. Default outputs/<stem>_d<pull>.csv.",
)
@json_option
@model_option
@elements_option
@max_iterations_option
@tension_option
@click.option(
    "--jacobian",
    is_flag=True,
    help="Add d tip / d pull of every pulled cable, mm per mm (kinematic model, from the KKT system).",
)
@friction_option
@unloading_option
@clean_errors
def solve(
    routing_file: Path,
    pull: tuple[str, ...],
    output: str | None,
    json_: bool,
    model: Model,
    elements: int,
    max_iterations: int | None,
    tension: tuple[str, ...],
    jacobian: bool,
    friction: float | None,
    unloading: bool,
) -> None:
    """Solve the shape at one pull: the profile CSV, one row per disk, base to tip.

    With --model mechanics the elastic rod is solved instead, and the CSV adds the tension:
    cables held with -d, pulled with -t (newtons), the others free, under the file's loads
    and with the friction at the holes (--friction; the tension is then the motor's).

    Example: cablebot solve routings/paper_mixed.yaml -d 15 -o mixed_15.csv
    """

    from ..output import document, file_target, json_text, number_text, profile_csv, write_text

    if json_ and output == "-":
        raise InputError("--json prints JSON on stdout; give -o a file for the CSV", field="option -o")
    spec = with_friction(load(routing_file), friction)
    if output is not None:
        file_target(output, spec.files)  # the routing file and the robot file it names
    pulls = parse_pulls(pull, spec.cables)
    tensions = parse_tensions(tension, spec.cables)
    needs_mechanics(spec, tensions, model is Model.mechanics, unloading)
    if not pulls and model is not Model.mechanics:
        raise InputError("missing (see cablebot solve --help)", field="option -d/--pull")
    if not pulls and not tensions and spec.loads.empty:
        given = "give -d MM (or -t N)" if len(spec.cables) == 1 else "give -d NAME=MM or -t NAME=N"
        raise InputError(f"nothing pulls or loads the robot: {given}", field="option -d/--pull")
    start = time.perf_counter()
    figures.refuse_unused(max_iterations=None if model is Model.mechanics else "--model mechanics")
    if model is Model.mechanics:
        check_elements(elements, spec.robot)
    shape = spec.solve(
        pulls,
        tensions,
        model=model.value,
        unloading=unloading,
        elements=elements if model is Model.mechanics else None,
        settings=rod_settings(max_iterations) if model is Model.mechanics else None,
    )
    if shape.single and pulls and not tensions:
        label = number_text(next(iter(pulls.values())))
    else:
        label = "_".join(
            [f"{n}{number_text(mm)}" for n, mm in pulls.items()]
            + [f"{n}t{number_text(t)}" for n, t in tensions.items()]
        )
    elapsed = time.perf_counter() - start
    tip_jacobian = _tip_jacobian(spec, shape) if jacobian else None
    target = output or f"outputs/{spec.stem}_d{label or 'loads'}.csv"
    write_text(target, profile_csv(shape), inputs=spec.files)
    if json_:
        summary = {
            "command": "solve",
            "routing_file": str(routing_file),
            "name": spec.name,
            "output": None if target == "-" else target,
        } | shape.to_dict()
        summary["tip_jacobian_mm_per_mm"] = tip_jacobian
        click.echo(json_text(document(summary, {"solve_s": elapsed})), nl=False)
        return
    tip = shape.tip
    if model is Model.mechanics:
        rod = f"{routing_file}: elastic rod ({shape.elements_per_segment} elements per segment)"
        if shape.single and not tensions and spec.loads.empty and not has_friction(spec):
            state = next(iter(shape.cables.values()))
            err.print(
                f"{rod}, pull {state.pull_mm:g} mm: tension {state.tension:.6g} {shape.tension_unit}, "
                f"energy {shape.energy:.6g} {shape.energy_unit}"
            )
        else:
            err.print(f"{rod}, energy {shape.energy:.6g} {shape.energy_unit}")
            for line in summary_lines(shape):
                err.print(line)
    elif shape.single and pulls:
        # (the largest reachable pull is not traced for a summary: `info` gives it)
        err.print(f"{routing_file}: pull {next(iter(pulls.values())):g} mm")
    else:
        given = ", ".join(f"{name} {mm:g} mm" for name, mm in pulls.items()) or "none"
        err.print(f"{routing_file}: pulls {given}")
    err.print(f"  tip        x {tip[0]:.4f}  y {tip[1]:.4f}  z {tip[2]:.4f} mm")
    err.print(f"  deflection {shape.deflection_mm:.4f} mm; tip disk bent {shape.tip_bend_deg:.3f} deg")
    err.print(f"  solved in {elapsed * 1e3:.2f} ms; largest cable-length residual {shape.max_residual_mm:.1e} mm")
    for name, d in (tip_jacobian or {}).items():
        if d is not None:
            err.print(f"  d tip / d pull {name}: ({d[0]:.6f}, {d[1]:.6f}, {d[2]:.6f}) mm/mm")
    for name, c in shape.cables.items():
        if c.effective_pull_mm is not None:
            err.print(f"  cable {name}: effective pull {c.effective_pull_mm:.6g} mm (its pull law of {c.pull_mm:g} mm)")
    if shape.model == "kinematic":
        for name, c in shape.cables.items():
            if c.mode == "free":
                slack = c.slack_mm
                state = (
                    f"slack by {slack:.4f} mm" if slack >= 0 else f"must be let out {-slack:.4f} mm (it would stretch)"
                )
                err.print(f"  free cable {name}: {state}")
    for warning in shape.warnings:
        err.warn(warning, "  ")
    if target != "-":
        err.print(f"  wrote {target}")


def _tip_jacobian(spec, shape) -> dict:
    """d tip / d pull of every pulled cable ({name: [x, y, z]} mm per mm), kinematic model; None
    (with a warning) for a cable whose derivative is not finite."""
    import numpy as np

    if shape.model != "kinematic":
        raise InputError("--jacobian is for the kinematic model", field="option --jacobian")
    from ..inverse.jacobian import tip_jacobian

    out = {}
    for name, d in tip_jacobian(spec.robot, spec.cables, shape).items():
        out[name] = d.tolist() if np.all(np.isfinite(d)) else None
        if out[name] is None:
            err.warn(f"d tip / d pull {name} has no finite value at this pull (the end of the branch): null", "  ")
    return out


@app.command()
@routing_argument
@json_option
@clean_errors
def info(routing_file: Path, json_: bool) -> None:
    """Show everything the routing file says, the cables' lengths and the largest reachable pull.

    The robot (with its elastic constants), every cable (start hole, end disk, friction, its
    routing and its length in every segment it passes, and La), the loads, and for a lone
    cable its largest reachable pull (exact to 1e-9 mm: every pull up to it solves, none above).

    Example: cablebot info routings/paper_phi30.yaml
    """
    from ..output import document, json_text

    spec = load(routing_file)
    read = _info_of(spec)
    if json_:
        body = {
            "command": "info",
            "routing_file": str(routing_file),
            "name": spec.name,
            "description": spec.description,
        } | read
        click.echo(json_text(document(body)), nl=False)
        return
    from rich.console import Console

    out = Console(highlight=False, soft_wrap=True, markup=False, emoji=False)  # user text, literally
    for line in _info_lines(spec, read):
        out.print(line)


def _info_of(spec) -> dict:
    """What ``info`` shows, as the JSON document holds it (mm, N, MPa, degrees)."""
    from dataclasses import asdict

    from ..kinematic.forward import largest_physical_pull, max_pull
    from ..robot.model import cable_segment_lengths

    robot = spec.robot
    cables = {}
    for c in spec.cables:
        last = c.last_disk(robot)
        la = cable_segment_lengths(robot, c.routing)[:last]
        cables[c.name] = {
            "start_hole": c.start_hole,
            "end_disk": last,
            "friction": c.friction,
            "phi_deg": list(c.routing.phi_deg[:last]),
            "segment_cable_mm": la.tolist(),
            "La_mm": float(la.sum()),
            "pull_scale": c.pull_scale,
            "pull_offset_mm": c.pull_offset_mm,
        }
    limit = physical = None
    if len(spec.cables) == 1:  # a lone cable fixed to disk e: the robot of disks 0..e is the one that bends
        last = spec.cables[0].last_disk(robot)
        part = robot.first_disks(last)
        routing = part.routing(list(spec.routing.phi_deg[:last]))
        limit = max_pull(part, routing)
        physical = largest_physical_pull(robot, spec.routing) if last == robot.n else None
        # as -d takes them: the given pulls, through the cable's pull law
        limit = spec.cables[0].given_pull(limit)
        physical = None if physical is None else spec.cables[0].given_pull(physical)
    # the loads given, under the routing file's keys
    loads = {k: v for k, v in asdict(spec.loads).items() if v not in (None, 0.0, ()) and k != "disk_forces"}
    if spec.loads.disk_forces:
        loads["disk_forces_N"] = [{"disk": f.disk, "force": list(f.force_N)} for f in spec.loads.disk_forces]
    return {
        "robot": {
            "L0": float(robot.L0),
            "n": robot.n,
            "a": _listed(robot.a),
            "holes": robot.holes,
            "disk_radius": _listed(robot.disk_radius),
            "disk_thickness": robot.disk_thickness,
            "E": robot.E,
            "backbone_diameter": robot.backbone_diameter,
            "nu": robot.nu,
            **({"spacing_mm": list(robot.spacing_mm)} if robot.spacing_mm is not None else {}),
            **({"hole_offset_deg": _listed(robot.hole_offset_deg)} if robot.hole_offset_deg != 0.0 else {}),
        },
        "cables": cables,
        "loads": loads,
        "max_pull_mm": limit,
        "max_physical_pull_mm": physical,
    }


def _listed(value):
    """A per-disk value as a document gives it: a number, or a list for one value per disk."""
    return list(value) if isinstance(value, tuple) else value


def _values_text(value) -> str:
    """A per-disk value as ``info`` prints it: the number, or the range of its list."""
    if isinstance(value, tuple):
        return f"{min(value):g} to {max(value):g} (per disk)"
    return f"{value:g}"


def _spacing_text(robot) -> str:
    """The segments' length as ``info`` prints it."""
    if robot.spacing_mm is None:
        return f"l0 {robot.l0:g} mm"
    return f"spacing {min(robot.spacing_mm):g} to {max(robot.spacing_mm):g} mm"


def _info_lines(spec, read: dict) -> list[str]:
    """The text of ``info``."""
    from ..errors import floor_text

    robot = spec.robot
    lines = [t.strip() for t in (spec.name, spec.description) if t]
    extra = "".join(
        f", {label} {_values_text(value)} {unit}"
        for label, value, unit in (
            ("disk radius", robot.disk_radius, "mm"),
            ("hole offset", robot.hole_offset_deg or None, "deg"),
            ("disk thickness", robot.disk_thickness, "mm"),
            ("E", robot.E, "MPa"),
            ("backbone diameter", robot.backbone_diameter, "mm"),
        )
        if value is not None
    )
    lines.append(
        f"robot: L0 {robot.L0:g} mm, n {robot.n} segments ({_spacing_text(robot)}), a {_values_text(robot.a)} mm, "
        f"{robot.holes} holes (every {robot.hole_spacing_deg:g} deg){extra}, nu {robot.nu:g}"
    )
    for name, c in read["cables"].items():
        ends = "the tip" if c["end_disk"] == robot.n else f"disk {c['end_disk']}"
        friction = f", friction mu {c['friction']:g}" if c["friction"] else ""
        law = ""
        if c["pull_scale"] != 1.0 or c["pull_offset_mm"] != 0.0:
            law = f", effective pull max(0, {c['pull_scale']:g} * pull - {c['pull_offset_mm']:g} mm)"
        lines.append(f"cable {name}: starts in hole {c['start_hole']}, fixed to {ends}{friction}{law}")
        lines.append("segment  phi_deg  cable_mm")
        lines += [
            f"{k:7d}  {phi:7g}  {length:.6f}"
            for k, (phi, length) in enumerate(zip(c["phi_deg"], c["segment_cable_mm"], strict=True))
        ]
        lines.append(f"La (cable inside the robot): {c['La_mm']:.6f} mm")
    for key, value in read["loads"].items():
        lines.append(f"load {key}: {_load_text(value)}")
    if read["max_pull_mm"] is not None:
        how = (
            "every pull up to it solves, none above"
            if spec.cables[0].last_disk(robot) == robot.n
            else "of the disks below its end disk; the "
            "several-cables solver that solves this file stops within about 1e-9 mm of it"
        )
        lines.append(f"largest reachable pull: {read['max_pull_mm']!r} mm ({how})")
    if read["max_physical_pull_mm"] is not None:
        lines.append(
            f"largest physically possible pull: {floor_text(read['max_physical_pull_mm'])} mm (approximate, "
            "to 1e-6 mm: beyond it the backbone or a disk goes below the base plane, or disks pass through "
            "each other)"
        )
    return lines


def _load_text(value) -> str:
    """A load field as text: a number, a vector, or disk forces."""
    if isinstance(value, (int, float)):
        return f"{value:g}"
    if value and isinstance(value[0], dict):
        return "; ".join(f"disk {f['disk']}: {_load_text(f['force'])} N" for f in value)
    return "(" + ", ".join(f"{v:g}" for v in value) + ")"


@app.command()
@routing_argument
@click.option(
    "-d",
    "--pull",
    metavar="MM|NAME=MM",
    multiple=True,
    help="A pull to draw, mm; repeat for several. With several cables, NAME=MM per pulled cable: one shape.",
)
@click.option(
    "-o",
    "--output",
    metavar="FILE",
    callback=stdout_option,
    help="Figure to write: .png, .pdf, .svg, or .html (an interactive 3D page; needs the extra "
    "cablebot[html]); '-' writes a PNG to stdout. Default outputs/<stem>.png.",
)
@click.option(
    "--model",
    type=click.Choice(PlotModel),
    default=PlotModel.kinematic,
    help="kinematic, mechanics, or both (the rod dashed, over the kinematic shape).",
)
@elements_option
@max_iterations_option
@figures.style_options
@tension_option
@friction_option
@unloading_option
@click.option(
    "--inputs",
    metavar="TABLE.csv",
    type=click.Path(path_type=Path),
    help="Instead of -d/-t: draw one profile per row of a table of inputs (as sweep --inputs reads it).",
)
@clean_errors
def plot(
    routing_file: Path,
    pull: tuple[str, ...],
    output: str | None,
    model: PlotModel,
    elements: int,
    max_iterations: int | None,
    size: figures.Size,
    dpi: float | None,
    view: tuple[float, float] | None,
    no_disks: bool,
    no_holes: bool,
    panels: str | None,
    title: str | None,
    no_title: bool,
    height: float | None,
    tension: tuple[str, ...],
    friction: float | None,
    unloading: bool,
    inputs: Path | None,
) -> None:
    """Draw the unpulled robot and each pull: a 3D view and three projections.

    Backbone points are green, cable holes red, joined by the cable (each cable in its own
    colour); pulls go from light blue to dark purple, the unpulled robot is light grey.

    Every disk is a thin circle in its profile's colour (disk_radius, default 1.25 a). The
    format follows the suffix; --size column makes a 3.5 in wide figure for a paper, and
    --panels xz --no-title one panel of it. Cables that end at the same disk (a section)
    share a hue family and a legend entry.

    Example: cablebot plot routings/paper_mixed.yaml -d 5 -d 10 -d 15 --size column -o mixed.pdf
    """
    from ..output import file_target, open_output
    from ..plotting import FIGURE_FORMATS, figure_format

    if output is not None:
        file_target(output, [routing_file])
    fmt = "png" if output == "-" else figure_format(output or "x.png", (*FIGURE_FORMATS, "html"))
    if fmt == "html":
        figures.check_html(model is PlotModel.both)
    figures.refuse_unused(dpi=None if fmt == "png" else "a PNG figure")  # vector figures have no pixels
    # the HTML view is one interactive 3D view, of any size
    still = None if fmt != "html" else "a .png, .pdf or .svg figure"
    figures.refuse_unused(panels=still, height=still, no_holes=still)
    spec = with_friction(load(routing_file), friction)
    if output is not None:
        file_target(output, spec.files)  # now its robot file is known too
    style = figures.figure_style(
        size, dpi, view, no_disks, title=title, no_title=no_title, panels=panels, no_holes=no_holes, height=height
    )
    if fmt == "png":
        check_picture(style)
    tensions = parse_tensions(tension, spec.cables)
    if inputs is not None and (pull or tensions or unloading):
        option = "-d" if pull else "-t" if tensions else "--unloading"
        why = (
            "each cable's branch follows its own direction of change"
            if unloading and not (pull or tensions)
            else "the table gives every input of every row"
        )
        raise InputError(f"{option} does not go with --inputs: {why}", field=f"option {option}")
    # (with both models drawn, the kinematic shape takes neither loads nor friction)
    needs_mechanics(spec, tensions, model is PlotModel.mechanics, unloading)
    names = spec.names
    branches: list | None = None
    if inputs is not None:
        from ..api.models import branches_of
        from ..measure.measured import load_inputs

        if output is not None:
            file_target(output, [*spec.files, inputs])
        table = load_inputs(inputs, names)
        steps = table.steps()
        needs_mechanics(spec, steps[0][1], model is PlotModel.mechanics)
        labels = [f"row {k}" for k in range(1, len(steps) + 1)]
        said = f"{len(steps)} rows of {inputs}"
        if model is not PlotModel.kinematic and has_friction(spec):
            branches = branches_of(steps)
    elif len(names) == 1:
        given = sorted({0.0, *(mm for p in pull for mm in parse_pulls([p], spec.cables).values())})
        kind, values = ("tension", sorted({0.0, *tensions.values()})) if tensions else ("pull", given)
        if tensions and pull:
            raise InputError("one cable: draw pulls (-d) or tensions (-t), not both", field="option -t/--tension")
        steps = [({}, {names[0]: v}) if tensions else ({names[0]: v}, {}) for v in values]
        unit = "N" if tensions else "mm"
        said = ", ".join(f"{v:g}" for v in values) + f" {unit}"
        labels = None
    else:
        pulls = parse_pulls(pull, spec.cables)
        steps = [(dict.fromkeys(pulls, 0.0), dict.fromkeys(tensions, 0.0)), (pulls, tensions)]  # unloaded, then
        parts = [f"{n} {mm:g} mm" for n, mm in pulls.items()] + [f"{n} {t:g} N" for n, t in tensions.items()]
        said = ", ".join(parts)
        labels = ["unpulled" if not any(pulls.values()) and not any(tensions.values()) else said for _ in steps]
        labels[0] = "unpulled"
    if inputs is None and not any(p or t for p, t in steps):
        raise InputError("missing (see cablebot plot --help)", field="option -d/--pull")
    figures.refuse_unused(max_iterations=None if model is not PlotModel.kinematic else "--model mechanics")
    if branches is None:
        branches = ["unloading" if unloading else "loading"] * len(steps)
    shapes = overlay = None
    if model is not PlotModel.mechanics:
        shapes = list(spec.sweep_steps(steps))
    if model is not PlotModel.kinematic:
        check_elements(elements, spec.robot)
        settings = rod_settings(max_iterations)
        rods = list(spec.sweep_steps(steps, "mechanics", branches=branches, elements=elements, settings=settings))
        shapes, overlay = (rods, None) if shapes is None else (shapes, rods)
    target = output or Path("outputs") / f"{spec.stem}.png"
    data = figures.profiles_bytes(
        shapes, spec.name or spec.stem, spec.description, labels, overlay, style, fmt
    )  # whole before the target is touched
    with open_output(target, binary=True, inputs=(*spec.files, *([inputs] if inputs is not None else []))) as f:
        f.write(data)
    err.print(f"{routing_file}: drew {said}" + ("" if target == "-" else f"; wrote {target}"))
