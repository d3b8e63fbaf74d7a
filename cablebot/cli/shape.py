"""The shape commands: solve, info, sweep and plot."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Annotated

import typer

from ..errors import InputError, UnreachablePullError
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
    check_sweep_size,
    clean_errors,
    err,
    load,
    parse_pulls,
    progress,
    run_json,
    solve_rod,
    strict_float,
    strict_int,
)
from .rod import (
    FrictionOpt,
    TensionOpt,
    UnloadingOpt,
    hysteresis,
    needs_mechanics,
    parse_tensions,
    solve_rod_profile,
    summary_lines,
    sweep_rod_profiles,
    uses_general_rod,
    with_friction,
)


@app.command()
@clean_errors
def solve(
    routing_file: RoutingArg,
    pull: PullOpt = None,  # type: ignore[assignment]  # None: no -d given (the payload alone)
    output: Annotated[str | None, typer.Option(
        "-o", "--output", metavar="PATH",
        help="Profile CSV to write; '-' writes it to stdout. Default outputs/<stem>_d<pull>.csv.")] = None,
    json_: JsonOpt = False,
    model: ModelOpt = Model.kinematic,
    elements: ElementsOpt = DEFAULT_ELEMENTS,
    tension: TensionOpt = None,
    jacobian: Annotated[bool, typer.Option("--jacobian", help="Add d tip / d pull of every pulled cable, mm per "
                                                              "mm (kinematic model, from the KKT system).")] = False,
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
    if output is not None:
        file_target(output, [routing_file])
    spec = with_friction(load(routing_file), friction, unloading)
    pulls = parse_pulls(pull or [], spec.cables)
    tensions = parse_tensions(tension, spec.cables)
    needs_mechanics(spec, tensions, model is Model.mechanics)
    if not pulls and model is not Model.mechanics:
        raise InputError("missing (see cablebot solve --help)", field="option -d/--pull")
    start = time.perf_counter()
    if model is Model.mechanics:
        profile = solve_rod_profile(spec, pulls, tensions, elements, unloading)
        label = number_text(profile.pull_mm) if not isinstance(profile.holes, dict) else "_".join(
            [f"{n}{number_text(mm)}" for n, mm in pulls.items()]
            + [f"{n}t{number_text(t)}" for n, t in tensions.items()]) or "loads"
    elif len(spec.cables) == 1:
        from ..kinematics import solve as solve_profile
        profile = solve_profile(spec.robot, spec.routing, next(iter(pulls.values())))
        label = number_text(profile.pull_mm)
    else:
        from ..cables import solve_cables
        profile = solve_cables(spec.robot, spec.cables, pulls)
        label = "_".join(f"{name}{number_text(mm)}" for name, mm in pulls.items())
    elapsed = time.perf_counter() - start
    tip_jacobian = _tip_jacobian(spec, profile, pulls) if jacobian else None
    target = output or f"outputs/{spec.stem}_d{label}.csv"
    write_text(target, profile_csv(profile, spec.cables[0].name), inputs=[routing_file])
    if json_:
        summary = {"command": "solve", "routing_file": str(routing_file), "name": spec.name,
                   "output": None if target == "-" else target} | profile_summary(profile, pulls, spec.cables[0].name)
        summary["tip_jacobian_mm_per_mm"] = tip_jacobian
        typer.echo(json_text(document(summary, {"solve_s": elapsed})), nl=False)
        return
    tip = profile.tip
    if model is Model.mechanics:
        if not uses_general_rod(spec, tensions):
            err.print(f"{routing_file}: elastic rod ({profile.elements_per_segment} elements per segment), pull "
                      f"{profile.pull_mm:g} mm: tension {profile.tension:.6g} {profile.tension_unit}, "
                      f"energy {profile.energy:.6g} {profile.energy_unit}")
        else:
            err.print(f"{routing_file}: elastic rod ({profile.elements_per_segment} elements per segment), "
                      f"energy {profile.energy:.6g} {profile.energy_unit}")
            for line in summary_lines(profile):
                err.print(line)
    elif len(spec.cables) == 1:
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
    if len(spec.cables) == 1:
        from ..reach import tip_jacobian
        return {spec.cables[0].name: tip_jacobian(spec.robot, spec.routing, profile.pull_mm).tolist()}
    from ..sensitivity import cables_tip_jacobian
    return {k: v.tolist() for k, v in cables_tip_jacobian(spec.robot, spec.cables, profile).items()}


@app.command()
@clean_errors
def info(routing_file: RoutingArg, json_: JsonOpt = False) -> None:
    """Show the robot, the cables, their lengths and the largest reachable pull.

    For every cable: its start hole, its routing and its length in every segment, and La.

    Example: cablebot info routings/paper_phi30.yaml
    """
    from ..errors import floor_text
    from ..kinematics import max_pull
    from ..model import cable_segment_lengths
    from ..output import document, json_text
    from ..physical import largest_physical_pull

    spec = load(routing_file)
    robot = spec.robot
    lengths = [cable_segment_lengths(robot, c.routing) for c in spec.cables]
    limit = max_pull(robot, spec.routing) if len(spec.cables) == 1 else None
    physical = largest_physical_pull(robot, spec.routing) if limit is not None else None
    if json_:
        cables = {c.name: {"start_hole": c.start_hole, "phi_deg": list(c.routing.phi_deg),
                           "segment_cable_mm": la.tolist(), "La_mm": float(la.sum())}
                  for c, la in zip(spec.cables, lengths, strict=True)}
        body = {"command": "info", "routing_file": str(routing_file), "name": spec.name,
                "description": spec.description,
                "robot": {"L0": robot.L0, "n": robot.n, "a": robot.a, "holes": robot.holes,
                          "disk_radius": robot.disk_radius, "disk_thickness": robot.disk_thickness},
                "cables": cables, "max_pull_mm": limit, "max_physical_pull_mm": physical}
        typer.echo(json_text(document(body)), nl=False)
        return
    from rich.console import Console

    out = Console(highlight=False, soft_wrap=True)
    if spec.name:
        out.print(spec.name)
    if spec.description:
        out.print(spec.description.strip())
    extra = ""
    if robot.disk_radius is not None:
        extra += f", disk radius {robot.disk_radius:g} mm"
    if robot.disk_thickness is not None:
        extra += f", disk thickness {robot.disk_thickness:g} mm"
    out.print(f"robot: L0 {robot.L0:g} mm, n {robot.n} segments (l0 {robot.l0:g} mm), a {robot.a:g} mm, "
              f"{robot.holes} holes (every {robot.hole_spacing_deg:g} deg){extra}")
    for cable, la in zip(spec.cables, lengths, strict=True):
        if len(spec.cables) > 1:
            out.print(f"cable {cable.name}: starts in hole {cable.start_hole}")
        out.print("segment  phi_deg  cable_mm")
        for k, (phi, length) in enumerate(zip(cable.routing.phi_deg, la, strict=True)):
            out.print(f"{k:7d}  {phi:7g}  {length:.6f}")
        out.print(f"La (cable inside the robot): {la.sum():.6f} mm")
    if limit is not None:
        out.print(f"largest reachable pull: {floor_text(limit)} mm")
        out.print(f"largest physically possible pull: {floor_text(physical or 0.0)} mm (approximate, to 1e-6 mm: "
                  "beyond it the backbone or a disk goes below the base plane, or disks pass through each other)")


@app.command()
@clean_errors
def sweep(
    routing_file: RoutingArg,
    start: Annotated[float, typer.Option("--start", metavar="MM", help="First pull, mm.", show_default=False,
                                         parser=strict_float)],
    stop: Annotated[float, typer.Option("--stop", metavar="MM", help="Last pull, mm (included when on the grid).",
                                        show_default=False, parser=strict_float)],
    step: Annotated[float | None, typer.Option("--step", metavar="MM", help="Pull step, mm.",
                                               parser=strict_float)] = None,
    num: Annotated[int | None, typer.Option("--num", metavar="N", help="Number of pulls, evenly spaced.",
                                            parser=strict_int)] = None,
    cable: Annotated[str | None, typer.Option("--cable", metavar="NAME",
                                              help="With several cables: the cable to sweep.")] = None,
    pull: Annotated[list[str] | None, typer.Option(
        "-d", "--pull", metavar="NAME=MM", show_default=False,
        help="With several cables: hold another cable at this pull (repeat); the rest are free.")] = None,
    output: Annotated[Path | None, typer.Option("-o", "--output", metavar="DIR",
                                                help="Folder for tip.csv and profiles.csv. "
                                                     "Default outputs/<stem>_sweep/.")] = None,
    plot: figures.PlotOpt = False,
    figure: figures.figure_opt("sweep.png") = None,  # type: ignore[valid-type]  # an Annotated made at import
    animate: figures.AnimateOpt = None,
    frames: figures.FramesOpt = 60,
    model: ModelOpt = Model.kinematic,
    elements: ElementsOpt = DEFAULT_ELEMENTS,
    size: figures.SizeOpt = figures.Size.screen,
    dpi: figures.DpiOpt = None,
    view: figures.ViewOpt = None,
    no_disks: figures.NoDisksOpt = False,
    tension: TensionOpt = None,
    friction: FrictionOpt = None,
    unloading: UnloadingOpt = False,
    back: Annotated[bool, typer.Option(
        "--return", help="Mechanics model: out to --stop on the loading branch and back on the unloading one "
                         "(tip.csv's branch column); --plot draws the hysteresis loop.")] = False,
) -> None:
    """Sweep the pull in one batch: the tip path (tip.csv) and every profile (profiles.csv).

    Pulls past the largest reachable one are not solved: the rest is written and the exit
    code is 3. With several cables, --cable names the swept one and -d NAME=MM holds others.
    With friction (mechanics model) tip.csv has a branch column, loading or unloading.

    Example: cablebot sweep routings/paper_phi30.yaml --start 0 --stop 20 --step 0.5 --plot --animate sweep.gif
    """

    from ..kinematics import check_pulls, pull_grid
    from ..output import SweepTables, folder_target, output_folder

    spec = with_friction(load(routing_file), friction, unloading)
    names = [c.name for c in spec.cables]
    if back and model is not Model.mechanics:
        raise InputError("the kinematic model has no friction, so no way back that differs: --return needs "
                         "--model mechanics", field="option --return")
    if len(names) > 1 and cable is None:
        raise InputError(f"this file has cables {', '.join(names)}: name the one to sweep with --cable",
                         field="option --cable")
    if cable is not None and cable not in names:
        raise InputError(f"no cable named {cable!r} (cables: {', '.join(names)})", field="option --cable")
    folder = output or Path("outputs") / f"{spec.stem}_sweep"
    style = figures.figure_style(size, dpi, view, no_disks)
    drawn, movie = figures.sweep_targets(plot, figure, animate, [routing_file])
    owned = (*SWEEP_FILES, *(name for t in (drawn, movie) if t is not None for name in t.owned()))
    folder_target(folder, owned, [routing_file])
    check_sweep_size(start, stop, step, num, spec, folder, streamed=model is Model.kinematic and len(names) == 1)
    pulls = check_pulls(pull_grid(start, stop, step, num))
    held = parse_pulls(pull or [], spec.cables) if len(names) > 1 else {}
    if cable in held:
        raise InputError(f"cable {cable!r} is the one swept; hold only the others with -d", field="option -d")
    tensions = parse_tensions(tension, spec.cables)
    needs_mechanics(spec, tensions, model is Model.mechanics)
    if (cable or names[0]) in tensions:
        raise InputError(f"cable {cable or names[0]!r} is the one swept; pull only the others with -t",
                         field="option -t")
    began = time.perf_counter()
    shapes, failure, extra, labels = None, None, {}, {}
    if model is Model.mechanics:
        rods, pulls, extra, labels = sweep_rod_profiles(spec, cable or names[0], pulls, held, tensions, elements,
                                                        unloading, back)
        shapes = _stack(rods, names)
    elif len(names) > 1:
        shapes, failure = _sweep_cables(spec, cable, held, pulls)
    with output_folder(folder, owned, [routing_file]) as out, progress("sweeping", len(pulls)) as advance:
        with out.open("tip.csv") as tip_file, out.open("profiles.csv") as profiles_file, \
                SweepTables(tip_file, profiles_file, names, list(extra), ["physical"], parallel=_parallel(len(pulls)),
                            on_written=None if advance is None else lambda done: advance(done, len(pulls)),
                            label_names=list(labels)) as tables:
            if shapes is None:  # one cable, kinematic: solved and written chunk by chunk
                shapes, failure = _sweep_one(spec, pulls, tables)
            else:
                _write_stacked(tables, pulls, shapes, extra, labels)
        solved = pulls[:tables.rows]
        if drawn is not None and back:
            with drawn.open(out) as f:
                hysteresis(solved, shapes, extra, labels, rods[0], cable or names[0], spec, f, style, drawn.fmt)
        elif drawn is not None:
            from ..plotting import sweep_figure
            with drawn.open(out) as f:
                sweep_figure(solved, shapes["tips"], shapes["deflection"], shapes["bend"], spec.name or spec.stem, f,
                             style=style, fmt=drawn.fmt)
        if movie is not None:
            with movie.open(out) as f:
                figures.animation(spec, solved, shapes.get("shape"), frames, f, movie.fmt, style)
        out.write_text("run.json", run_json({"routing_file": routing_file}))
    elapsed = time.perf_counter() - began
    err.print(f"{routing_file}: {len(solved)} pulls from {solved[0]:g} to {solved.max():g} mm{' and back' * back} "
              f"solved and written in {elapsed:.2f} s; largest cable-length residual {shapes['residual']:.1e} mm")
    elsewhere = [str(t.path) for t in (drawn, movie) if t is not None and not t.inside]
    err.print("  wrote " + ", ".join(out.shown_paths() + elsewhere))
    if failure is not None:
        raise failure


#: Every file a sweep writes into its folder (the set replaced as a whole).
SWEEP_FILES = ("tip.csv", "profiles.csv", "sweep.*", "run.json")  # sweep.*: its figure, animation in any format
#: Pulls solved and written per step of a one-cable sweep: bounds memory (about 3 KiB a pull
#: while solving) and paces the progress bar.
SWEEP_CHUNK = 10_000
#: From this many pulls on, a forked process formats profiles.csv while the next pulls are
#: solved (formatting numbers is most of a big sweep's time; bench/bench_sweep.py).
PARALLEL_FROM = 2 * SWEEP_CHUNK


def _parallel(count: int) -> bool:
    import os

    return count >= PARALLEL_FROM and (os.cpu_count() or 1) > 1 and hasattr(os, "fork")


def _sweep_one(spec, pulls, tables):
    """One cable: the batch solver up to the largest reachable pull, chunk by chunk into the
    tables; returns the tip path (for the figure), the largest residual and any failure."""
    import numpy as np

    from ..kinematics import max_pull, solve_pulls

    limit = max_pull(spec.robot, spec.routing)
    reachable = pulls[pulls <= limit]
    if len(reachable) == 0:
        raise UnreachablePullError(float(pulls[0]), limit)
    tips, deflection, bend, residual = [], [], [], 0.0
    for first in range(0, len(reachable), SWEEP_CHUNK):
        r = solve_pulls(spec.robot, spec.routing, reachable[first:first + SWEEP_CHUNK])
        tables.add(r.pulls_mm, r.points, {spec.cables[0].name: r.holes}, r.normals, r.deflection_mm, r.tip_bend_deg,
                   flags={"physical": r.physical})
        tips.append(r.points[:, -1])
        deflection.append(r.deflection_mm)
        bend.append(r.tip_bend_deg)
        residual = max(residual, float(abs(r.residuals).max()))
    failure = UnreachablePullError(float(pulls[len(reachable)]), limit) if len(reachable) < len(pulls) else None
    return {"tips": np.concatenate(tips), "deflection": np.concatenate(deflection), "bend": np.concatenate(bend),
            "residual": residual}, failure


def _write_stacked(tables, pulls, shapes, extra, labels=None) -> None:
    """Shapes solved beforehand (the rod, several cables), written in chunks with progress."""
    from ..physical import physical_flags

    count = len(shapes["points"])
    pulls = pulls[:count]
    for first in range(0, count, SWEEP_CHUNK):
        part = slice(first, first + SWEEP_CHUNK)
        tables.add(pulls[part], shapes["points"][part], {k: h[part] for k, h in shapes["holes"].items()},
                   shapes["normals"][part], shapes["deflection"][part], shapes["bend"][part],
                   {k: v[part] for k, v in extra.items()},
                   {"physical": physical_flags(shapes["robot"], shapes["points"][part], shapes["frames"][part])},
                   {k: v[part] for k, v in (labels or {}).items()})


def _sweep_cables(spec, cable, held, pulls):
    """Several cables: the sweep up to the first pull no shape satisfies."""
    from ..cables import sweep_cable

    shapes, failure = sweep_cable(spec.robot, spec.cables, cable, held, pulls)
    return _stack(shapes, [c.name for c in spec.cables]), failure


def _stack(shapes, names) -> dict:
    """Single profiles of a sweep stacked: points, normals, every cable's holes, tip
    deflection and bend, and the largest cable-length residual."""
    import numpy as np

    from ..output import cable_holes

    return {"points": np.array([s.points for s in shapes]), "normals": np.array([s.normals for s in shapes]),
            "frames": np.array([s.frames for s in shapes]), "robot": shapes[0].robot,
            "holes": {n: np.array([cable_holes(s, n)[n] for s in shapes]) for n in names},
            "deflection": np.array([s.deflection_mm for s in shapes]),
            "tips": np.array([s.tip for s in shapes]),
            "bend": np.array([s.tip_bend_deg for s in shapes]),
            "residual": max(s.max_residual_mm for s in shapes), "shape": shapes.__getitem__}


@app.command()
@clean_errors
def plot(
    routing_file: RoutingArg,
    pull: Annotated[list[str], typer.Option(
        "-d", "--pull", metavar="MM|NAME=MM", show_default=False,
        help="A pull to draw, mm; repeat for several. With several cables, NAME=MM per pulled cable: "
             "one shape.")],
    output: Annotated[str | None, typer.Option(
        "-o", "--output", metavar="FILE",
        help="Figure to write: .png, .pdf, .svg, or .html (an interactive 3D page; needs the extra "
             "cablebot[html]); '-' writes a PNG to stdout. Default outputs/<stem>.png.")] = None,
    model: Annotated[PlotModel, typer.Option("--model", help="kinematic, mechanics, or both (the rod dashed, "
                                                             "over the kinematic shape).")] = PlotModel.kinematic,
    elements: ElementsOpt = DEFAULT_ELEMENTS,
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
    spec = load(routing_file)
    style = figures.figure_style(size, dpi, view, no_disks)
    overlay = None
    if len(spec.cables) == 1:
        from ..kinematics import solve_pulls
        pulls = sorted({0.0, *(mm for p in pull for mm in parse_pulls([p], spec.cables).values())})
        if model is not PlotModel.mechanics:
            result = solve_pulls(spec.robot, spec.routing, pulls)
            shapes: list = [result.profile(i) for i in range(len(result))]
        if model is not PlotModel.kinematic:
            rods = solve_rod(spec, {}, elements, many=pulls)
            shapes, overlay = (rods, None) if model is PlotModel.mechanics else (shapes, rods)
        said = ", ".join(f"{p:g}" for p in pulls) + " mm"
    else:
        from ..cables import solve_cables
        if model is not PlotModel.kinematic:
            raise InputError("the mechanics model takes one cable (this file has several)", field="option --model")
        given = parse_pulls(pull, spec.cables)
        shapes = [solve_cables(spec.robot, spec.cables, {}), solve_cables(spec.robot, spec.cables, given)]
        said = ", ".join(f"{n} {mm:g} mm" for n, mm in given.items())
    target = output or Path("outputs") / f"{spec.stem}.png"
    title = spec.name or spec.stem
    if spec.description:
        title += f"\n{spec.description}"
    labels = None if len(spec.cables) == 1 else ["unpulled", said]
    data = figures.profiles_bytes(shapes, title, labels, overlay, style, fmt)  # whole before the target is touched
    with open_output(target, binary=True, inputs=[routing_file]) as f:
        f.write(data)
    err.print(f"{routing_file}: drew {said}" + ("" if target == "-" else f"; wrote {target}"))


