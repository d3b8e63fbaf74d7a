"""The shape commands: solve, info and plot (sweep has its own module)."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError
from . import figures
from .common import (
    DEFAULT_ELEMENTS,
    ElementsOpt,
    JsonOpt,
    Model,
    ModelOpt,
    PlotModel,
    PullOpt,
    RoutingArg,
    app,
    clean_errors,
    err,
    load,
    parse_pulls,
    stdout_option,
)
from .limits import check_picture
from .rod import (
    FrictionOpt,
    MaxIterationsOpt,
    TensionOpt,
    UnloadingOpt,
    needs_mechanics,
    parse_tensions,
    rod_shapes,
    solve_rod_profile,
    summary_lines,
    uses_general_rod,
    with_friction,
)


@app.command()
@clean_errors
def solve(
    routing_file: RoutingArg,
    pull: PullOpt = None,  # type: ignore[assignment]  # None: no -d given (the payload alone)
    output: Annotated[
        str | None,
        typer.Option(
            "-o",
            "--output",
            metavar="PATH",
            callback=stdout_option,
            help="Profile CSV to write; '-' writes it to stdout. Default outputs/<stem>_d<pull>.csv.",
        ),
    ] = None,
    json_: JsonOpt = False,
    model: ModelOpt = Model.kinematic,
    elements: ElementsOpt = DEFAULT_ELEMENTS,
    max_iterations: MaxIterationsOpt = None,
    tension: TensionOpt = None,
    jacobian: Annotated[
        bool,
        typer.Option(
            "--jacobian",
            help="Add d tip / d pull of every pulled cable, mm per mm (kinematic model, from the KKT system).",
        ),
    ] = False,
    friction: FrictionOpt = None,
    unloading: UnloadingOpt = False,
) -> None:
    """Solve the shape at one pull: the profile CSV, one row per disk, base to tip.

    With --model mechanics the elastic rod is solved instead, and the CSV adds the tension:
    cables held with -d, pulled with -t (newtons), the others free, under the file's loads
    and with the friction at the holes (--friction; the tension is then the motor's).

    Example: cablebot solve routings/paper_mixed.yaml -d 15 -o mixed_15.csv
    """

    from ..output import document, file_target, json_text, number_text, profile_csv, profile_summary, write_text

    if json_ and output == "-":
        raise InputError("--json prints JSON on stdout; give -o a file for the CSV", field="option -o")
    spec = with_friction(load(routing_file), friction, unloading)
    if output is not None:
        file_target(output, spec.files)  # the routing file and the robot file it names
    pulls = parse_pulls(pull or [], spec.cables)
    tensions = parse_tensions(tension, spec.cables)
    needs_mechanics(spec, tensions, model is Model.mechanics)
    if not pulls and model is not Model.mechanics:
        raise InputError("missing (see cablebot solve --help)", field="option -d/--pull")
    start = time.perf_counter()
    if model is Model.mechanics:
        profile = solve_rod_profile(spec, pulls, tensions, elements, unloading)
        label = (
            number_text(profile.pull_mm)
            if not isinstance(profile.holes, dict)
            else "_".join(
                [f"{n}{number_text(mm)}" for n, mm in pulls.items()]
                + [f"{n}t{number_text(t)}" for n, t in tensions.items()]
            )
            or "loads"
        )
    elif spec.single:
        from ..kinematic.forward import solve as solve_profile

        profile = solve_profile(spec.robot, spec.routing, next(iter(pulls.values())))
        label = number_text(profile.pull_mm)
    else:
        from ..kinematic.cables import solve_cables

        profile = solve_cables(spec.robot, spec.cables, pulls)
        label = "_".join(f"{name}{number_text(mm)}" for name, mm in pulls.items())
    elapsed = time.perf_counter() - start
    tip_jacobian = _tip_jacobian(spec, profile, pulls) if jacobian else None
    target = output or f"outputs/{spec.stem}_d{label}.csv"
    write_text(target, profile_csv(profile, spec.cables[0].name), inputs=spec.files)
    if json_:
        summary = {
            "command": "solve",
            "routing_file": str(routing_file),
            "name": spec.name,
            "output": None if target == "-" else target,
        } | profile_summary(profile, pulls, spec.cables[0].name)
        summary["tip_jacobian_mm_per_mm"] = tip_jacobian
        typer.echo(json_text(document(summary, {"solve_s": elapsed})), nl=False)
        return
    tip = profile.tip
    if model is Model.mechanics:
        if not uses_general_rod(spec, tensions):
            err.print(
                f"{routing_file}: elastic rod ({profile.elements_per_segment} elements per segment), pull "
                f"{profile.pull_mm:g} mm: tension {profile.tension:.6g} {profile.tension_unit}, "
                f"energy {profile.energy:.6g} {profile.energy_unit}"
            )
        else:
            err.print(
                f"{routing_file}: elastic rod ({profile.elements_per_segment} elements per segment), "
                f"energy {profile.energy:.6g} {profile.energy_unit}"
            )
            for line in summary_lines(profile):
                err.print(line)
    elif spec.single:
        # (the largest reachable pull is not traced for a summary: `info` gives it)
        err.print(f"{routing_file}: pull {profile.pull_mm:g} mm")
    else:
        given = ", ".join(f"{name} {mm:g} mm" for name, mm in pulls.items()) or "none"
        err.print(f"{routing_file}: pulls {given}")
    err.print(f"  tip        x {tip[0]:.4f}  y {tip[1]:.4f}  z {tip[2]:.4f} mm")
    err.print(f"  deflection {profile.deflection_mm:.4f} mm; tip disk bent {profile.tip_bend_deg:.3f} deg")
    err.print(f"  solved in {elapsed * 1e3:.2f} ms; largest cable-length residual {profile.max_residual_mm:.1e} mm")
    for name, d in (tip_jacobian or {}).items():
        err.print(f"  d tip / d pull {name}: ({d[0]:.6f}, {d[1]:.6f}, {d[2]:.6f}) mm/mm")
    for name, slack in getattr(profile, "slack_mm", {}).items():
        state = f"slack by {slack:.4f} mm" if slack >= 0 else f"must be let out {-slack:.4f} mm (it would stretch)"
        err.print(f"  free cable {name}: {state}")
    for warning in getattr(profile, "warnings", ()):
        err.print(f"  [yellow]warning:[/] {warning}", markup=True)
    if target != "-":
        err.print(f"  wrote {target}")


def _tip_jacobian(spec, profile, pulls) -> dict:
    """d tip / d pull of every pulled cable ({name: [x, y, z]} mm per mm), kinematic model."""
    if hasattr(profile, "tension"):
        raise InputError("--jacobian is for the kinematic model", field="option --jacobian")
    if spec.single:
        from ..inverse.reach import tip_jacobian

        return {spec.cables[0].name: tip_jacobian(spec.robot, spec.routing, profile.pull_mm).tolist()}
    from ..inverse.sensitivity import cables_tip_jacobian

    return {k: v.tolist() for k, v in cables_tip_jacobian(spec.robot, spec.cables, profile).items()}


@app.command()
@clean_errors
def info(routing_file: RoutingArg, json_: JsonOpt = False) -> None:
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
        typer.echo(json_text(document(body)), nl=False)
        return
    from rich.console import Console

    out = Console(highlight=False, soft_wrap=True)
    for line in _info_lines(spec, read):
        out.print(line)


def _info_of(spec) -> dict:
    """What ``info`` shows, as the JSON document holds it (mm, N, MPa, degrees)."""
    from dataclasses import asdict

    from ..kinematic.forward import max_pull
    from ..kinematic.physical import largest_physical_pull
    from ..robot.model import Robot, cable_segment_lengths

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
        }
    limit = physical = None
    if len(spec.cables) == 1:  # a lone cable fixed to disk e: the robot of disks 0..e is the one that bends
        last = spec.cables[0].last_disk(robot)
        part = (
            robot
            if last == robot.n
            else Robot(
                L0=robot.l0 * last,
                n=last,
                a=robot.a,
                holes=robot.holes,
                disk_radius=robot.disk_radius,
                disk_thickness=robot.disk_thickness,
            )
        )
        routing = part.routing(list(spec.routing.phi_deg[:last]))
        limit = max_pull(part, routing)
        physical = largest_physical_pull(robot, spec.routing) if spec.single else None
    # the loads given, under the routing file's keys
    loads = {k: v for k, v in asdict(spec.loads).items() if v not in (None, 0.0, ()) and k != "disk_forces"}
    if spec.loads.disk_forces:
        loads["disk_forces_N"] = [{"disk": f.disk, "force": list(f.force_N)} for f in spec.loads.disk_forces]
    return {
        "robot": {
            "L0": robot.L0,
            "n": robot.n,
            "a": robot.a,
            "holes": robot.holes,
            "disk_radius": robot.disk_radius,
            "disk_thickness": robot.disk_thickness,
            "E": robot.E,
            "backbone_diameter": robot.backbone_diameter,
            "nu": robot.nu,
        },
        "cables": cables,
        "loads": loads,
        "max_pull_mm": limit,
        "max_physical_pull_mm": physical,
    }


def _info_lines(spec, read: dict) -> list[str]:
    """The text of ``info``."""
    from ..errors import floor_text

    robot = spec.robot
    lines = [t.strip() for t in (spec.name, spec.description) if t]
    extra = "".join(
        f", {label} {value:g} {unit}"
        for label, value, unit in (
            ("disk radius", robot.disk_radius, "mm"),
            ("disk thickness", robot.disk_thickness, "mm"),
            ("E", robot.E, "MPa"),
            ("backbone diameter", robot.backbone_diameter, "mm"),
        )
        if value is not None
    )
    lines.append(
        f"robot: L0 {robot.L0:g} mm, n {robot.n} segments (l0 {robot.l0:g} mm), a {robot.a:g} mm, "
        f"{robot.holes} holes (every {robot.hole_spacing_deg:g} deg){extra}, nu {robot.nu:g}"
    )
    for name, c in read["cables"].items():
        ends = "the tip" if c["end_disk"] == robot.n else f"disk {c['end_disk']}"
        friction = f", friction mu {c['friction']:g}" if c["friction"] else ""
        lines.append(f"cable {name}: starts in hole {c['start_hole']}, fixed to {ends}{friction}")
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
            if spec.single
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
@clean_errors
def plot(
    routing_file: RoutingArg,
    pull: Annotated[
        list[str],
        typer.Option(
            "-d",
            "--pull",
            metavar="MM|NAME=MM",
            show_default=False,
            help="A pull to draw, mm; repeat for several. With several cables, NAME=MM per pulled cable: one shape.",
        ),
    ],
    output: Annotated[
        str | None,
        typer.Option(
            "-o",
            "--output",
            metavar="FILE",
            callback=stdout_option,
            help="Figure to write: .png, .pdf, .svg, or .html (an interactive 3D page; needs the extra "
            "cablebot\\[html]); '-' writes a PNG to stdout. Default outputs/<stem>.png.",
        ),
    ] = None,
    model: Annotated[
        PlotModel,
        typer.Option("--model", help="kinematic, mechanics, or both (the rod dashed, over the kinematic shape)."),
    ] = PlotModel.kinematic,
    elements: ElementsOpt = DEFAULT_ELEMENTS,
    max_iterations: MaxIterationsOpt = None,
    size: figures.SizeOpt = figures.Size.screen,
    dpi: figures.DpiOpt = None,
    view: figures.ViewOpt = None,
    no_disks: figures.NoDisksOpt = False,
) -> None:
    """Draw the unpulled robot and each pull: a 3D view and three projections.

    Backbone points are green, cable holes red, joined by the cable (each cable in its own
    colour); pulls go from light blue to dark purple, the unpulled robot is light grey.

    Every disk is a thin circle in its profile's colour (disk_radius, default 1.25 a). The
    format follows the suffix; --size column makes a 3.5 in wide figure for a paper.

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
    spec = load(routing_file)
    if output is not None:
        file_target(output, spec.files)  # now its robot file is known too
    style = figures.figure_style(size, dpi, view, no_disks)
    if fmt == "png":
        check_picture(style)
    needs_mechanics(spec, {}, model is PlotModel.mechanics)  # the kinematic shape has no loads nor friction
    names = [c.name for c in spec.cables]
    if len(names) == 1:
        pulls = sorted({0.0, *(mm for p in pull for mm in parse_pulls([p], spec.cables).values())})
        sets = [{names[0]: p} for p in pulls]
        said = ", ".join(f"{p:g}" for p in pulls) + " mm"
    else:
        given = parse_pulls(pull, spec.cables)
        sets = [dict.fromkeys(given, 0.0), given]  # the unpulled robot, then the pulls
        said = ", ".join(f"{n} {mm:g} mm" for n, mm in given.items())
    shapes = overlay = None
    if model is not PlotModel.mechanics:
        shapes = _kinematic_shapes(spec, sets)
    if model is not PlotModel.kinematic:
        rods = rod_shapes(spec, [(s, {}) for s in sets], elements)
        shapes, overlay = (rods, None) if shapes is None else (shapes, rods)
    target = output or Path("outputs") / f"{spec.stem}.png"
    labels = (
        None
        if spec.single
        else ["unpulled" if not any(s.values()) else ", ".join(f"{n} {mm:g} mm" for n, mm in s.items()) for s in sets]
    )
    data = figures.profiles_bytes(
        shapes, spec.name or spec.stem, spec.description, labels, overlay, style, fmt
    )  # whole before the target is touched
    with open_output(target, binary=True, inputs=spec.files) as f:
        f.write(data)
    err.print(f"{routing_file}: drew {said}" + ("" if target == "-" else f"; wrote {target}"))


def _kinematic_shapes(spec, sets: list[dict]) -> list:
    """The kinematic shapes at each set of pulls ({name: mm}): one cable in one batch."""
    if spec.single:
        from ..kinematic.forward import solve_pulls

        result = solve_pulls(spec.robot, spec.routing, [s[spec.cables[0].name] for s in sets])
        return [result.profile(i) for i in range(len(result))]
    from ..kinematic.cables import solve_cables

    return [solve_cables(spec.robot, spec.cables, s) for s in sets]
