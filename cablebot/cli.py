"""The command line: parse, call the library, write files; errors become one line and an exit code.

Exit codes: 0 done; 1 the solver failed; 2 bad input (a file, an option); 3 a pull cannot be
reached; 130 interrupted.
"""

from __future__ import annotations

import functools
import time
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console

from . import __version__
from .errors import CablebotError, InputError, UnreachablePullError
from .mechanics import DEFAULT_ELEMENTS

err = Console(stderr=True, highlight=False, soft_wrap=True)
app = typer.Typer(
    help="Shape of a cable-driven continuum robot for any disk-and-hole cable routing.\n\n"
         "Example: cablebot solve routings/paper_mixed.yaml -d 15",
    no_args_is_help=True, add_completion=False, pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

RoutingArg = Annotated[Path, typer.Argument(metavar="ROUTING.yaml", help="Routing file (robot and routing).",
                                            show_default=False)]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON document on stdout instead of a summary.")]


class Model(StrEnum):
    kinematic = "kinematic"
    mechanics = "mechanics"


class PlotModel(StrEnum):
    kinematic = "kinematic"
    mechanics = "mechanics"
    both = "both"


ModelOpt = Annotated[Model, typer.Option("--model", help="kinematic: the paper's model (MODEL.md); mechanics: "
                                                        "the elastic rod (MECHANICS.md).")]
ElementsOpt = Annotated[int, typer.Option("--elements", metavar="M", min=1,
                                          help="Mechanics model: elements per segment.")]


def _version(value: bool) -> None:
    if value:
        typer.echo(f"cablebot {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                                help="Show the version and exit.")] = False) -> None:
    """Shape of a cable-driven continuum robot for any disk-and-hole cable routing."""


def _clean_errors(command):
    """Turn cablebot's own errors (and Ctrl-C) into one line on stderr and an exit code."""
    @functools.wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except CablebotError as e:
            err.print(f"[bold red]error:[/] {e}", markup=True, soft_wrap=True)
            raise typer.Exit(e.exit_code) from None
        except KeyboardInterrupt:
            err.print("interrupted: no file was left half-written")
            raise typer.Exit(130) from None
    return wrapper


def parse_pull(text: str) -> float:
    """A pull given on the command line, in mm."""
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{text!r} is not a number of mm", field="option -d/--pull") from None


def parse_pulls(values: list[str], cables) -> dict:
    """The -d options: ``MM`` for a file with one cable, else ``NAME=MM`` per pulled cable."""
    names = [c.name for c in cables]
    pulls: dict[str, float] = {}
    for text in values:
        if "=" in text:
            name, _, number = text.partition("=")
            name = name.strip()
            if name not in names:
                raise InputError(f"no cable named {name!r} (cables: {', '.join(names)})", field="option -d/--pull")
        elif len(names) == 1:
            name, number = names[0], text
        else:
            raise InputError(f"{text!r}: this file has cables {', '.join(names)}; give -d NAME=MM for each pulled "
                             "cable", field="option -d/--pull")
        if name in pulls:
            raise InputError(f"cable {name!r} is given twice", field="option -d/--pull")
        pulls[name] = parse_pull(number)
    return pulls


def _solve_rod(spec, pulls: dict, elements: int, many: list | None = None):
    """The mechanics model at one pull, or at ascending ``many`` pulls (a list back)."""
    from .mechanics import solve_rod, solve_rod_pulls

    if len(spec.cables) > 1:
        raise InputError("the mechanics model takes one cable (this file has several)", field="option --model")
    if many is not None:
        return solve_rod_pulls(spec.robot, spec.routing, many, elements)
    return solve_rod(spec.robot, spec.routing, next(iter(pulls.values())), elements)


def _load(path: Path):
    from .routing_file import load_routing_file
    return load_routing_file(path)


PullOpt = Annotated[list[str], typer.Option(
    "-d", "--pull", metavar="MM|NAME=MM", show_default=False,
    help="Cable pull in mm (>= 0). With several cables, NAME=MM for each pulled cable (repeat -d); "
         "cables not given are free.")]


@app.command()
@_clean_errors
def solve(
    routing_file: RoutingArg,
    pull: PullOpt,
    output: Annotated[str | None, typer.Option(
        "-o", "--output", metavar="PATH",
        help="Profile CSV to write; '-' writes it to stdout. Default outputs/<stem>_d<pull>.csv.")] = None,
    json_: JsonOpt = False,
    model: ModelOpt = Model.kinematic,
    elements: ElementsOpt = DEFAULT_ELEMENTS,
) -> None:
    """Solve the shape at one pull: the profile CSV, one row per disk, base to tip.

    With --model mechanics the elastic rod is solved instead, and the CSV adds the tension.

    Example: cablebot solve routings/paper_mixed.yaml -d 15 -o mixed_15.csv
    """

    from .output import json_text, number_text, profile_csv, profile_summary, write_text

    if json_ and output == "-":
        raise InputError("--json prints JSON on stdout; give -o a file for the CSV", field="option -o")
    spec = _load(routing_file)
    pulls = parse_pulls(pull, spec.cables)
    start = time.perf_counter()
    if model is Model.mechanics:
        profile = _solve_rod(spec, pulls, elements)
        label = number_text(profile.pull_mm)
    elif len(spec.cables) == 1:
        from .kinematics import solve as solve_profile
        profile = solve_profile(spec.robot, spec.routing, next(iter(pulls.values())))
        label = number_text(profile.pull_mm)
    else:
        from .cables import solve_cables
        profile = solve_cables(spec.robot, spec.cables, pulls)
        label = "_".join(f"{name}{number_text(mm)}" for name, mm in pulls.items())
    elapsed = time.perf_counter() - start
    target = output or f"outputs/{spec.stem}_d{label}.csv"
    write_text(target, profile_csv(profile, spec.cables[0].name))
    if json_:
        summary = {"routing_file": str(routing_file), "name": spec.name,
                   "output": None if target == "-" else target} | profile_summary(profile, elapsed, spec.cables[0].name)
        typer.echo(json_text(summary), nl=False)
        return
    tip = profile.tip
    if model is Model.mechanics:
        err.print(f"{routing_file}: elastic rod ({profile.elements_per_segment} elements per segment), pull "
                  f"{profile.pull_mm:g} mm: tension {profile.tension:.6g} {profile.tension_unit}, "
                  f"energy {profile.energy:.6g} {profile.energy_unit}")
    elif len(spec.cables) == 1:
        err.print(f"{routing_file}: pull {profile.pull_mm:g} mm (largest reachable {profile.max_pull_mm:.3f} mm)")
    else:
        given = ", ".join(f"{name} {mm:g} mm" for name, mm in pulls.items()) or "none"
        err.print(f"{routing_file}: pulls {given}")
    err.print(f"  tip        x {tip[0]:.4f}  y {tip[1]:.4f}  z {tip[2]:.4f} mm")
    err.print(f"  deflection {profile.deflection_mm:.4f} mm; tip disk bent {profile.tip_bend_deg:.3f} deg")
    err.print(f"  solved in {elapsed * 1e3:.2f} ms; largest cable-length residual {profile.max_residual_mm:.1e} mm")
    for name, slack in getattr(profile, "slack_mm", {}).items():
        state = f"slack by {slack:.4f} mm" if slack >= 0 else f"must be let out {-slack:.4f} mm (it would stretch)"
        err.print(f"  free cable {name}: {state}")
    for warning in getattr(profile, "warnings", ()):
        err.print(f"  [yellow]warning:[/] {warning}", markup=True)
    if target != "-":
        err.print(f"  wrote {target}")


@app.command()
@_clean_errors
def info(routing_file: RoutingArg, json_: JsonOpt = False) -> None:
    """Show the robot, the cables, their lengths and the largest reachable pull.

    For every cable: its start hole, its routing and its length in every segment, and La.

    Example: cablebot info routings/paper_phi30.yaml
    """
    from .kinematics import max_pull
    from .model import cable_segment_lengths
    from .output import json_text

    spec = _load(routing_file)
    robot = spec.robot
    lengths = [cable_segment_lengths(robot, c.routing) for c in spec.cables]
    limit = max_pull(robot, spec.routing) if len(spec.cables) == 1 else None
    if json_:
        cables = [{"name": c.name, "start_hole": c.start_hole, "phi_deg": list(c.routing.phi_deg),
                   "segment_cable_mm": la.tolist(), "La_mm": float(la.sum())}
                  for c, la in zip(spec.cables, lengths, strict=True)]
        document = {"routing_file": str(routing_file), "name": spec.name, "description": spec.description,
                    "robot": {"L0": robot.L0, "n": robot.n, "a": robot.a, "holes": robot.holes,
                              "disk_radius": robot.disk_radius, "disk_thickness": robot.disk_thickness},
                    "cables": cables}
        if limit is not None:
            document |= {"phi_deg": cables[0]["phi_deg"], "segment_cable_mm": cables[0]["segment_cable_mm"],
                         "La_mm": cables[0]["La_mm"], "max_pull_mm": limit}
        typer.echo(json_text(document), nl=False)
        return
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
        out.print(f"largest reachable pull: {limit:.6f} mm")


@app.command()
@_clean_errors
def sweep(
    routing_file: RoutingArg,
    start: Annotated[float, typer.Option("--start", metavar="MM", help="First pull, mm.", show_default=False)],
    stop: Annotated[float, typer.Option("--stop", metavar="MM", help="Last pull, mm (included when on the grid).",
                                        show_default=False)],
    step: Annotated[float | None, typer.Option("--step", metavar="MM", help="Pull step, mm.")] = None,
    num: Annotated[int | None, typer.Option("--num", metavar="N", help="Number of pulls, evenly spaced.")] = None,
    cable: Annotated[str | None, typer.Option("--cable", metavar="NAME",
                                              help="With several cables: the cable to sweep.")] = None,
    pull: Annotated[list[str] | None, typer.Option(
        "-d", "--pull", metavar="NAME=MM", show_default=False,
        help="With several cables: hold another cable at this pull (repeat); the rest are free.")] = None,
    output: Annotated[Path | None, typer.Option("-o", "--output", metavar="DIR",
                                                help="Folder for tip.csv and profiles.csv. "
                                                     "Default outputs/<stem>_sweep/.")] = None,
    plot: Annotated[bool, typer.Option("--plot", help="Also write DIR/sweep.png (tip path, deflection).")] = False,
    model: ModelOpt = Model.kinematic,
    elements: ElementsOpt = DEFAULT_ELEMENTS,
) -> None:
    """Sweep the pull in one batch: the tip path (tip.csv) and every profile (profiles.csv).

    Pulls past the largest reachable one are not solved: the rest is written and the exit
    code is 3. With several cables, --cable names the swept one and -d NAME=MM holds others.

    Example: cablebot sweep routings/paper_phi30.yaml --start 0 --stop 20 --step 0.5 --plot
    """
    import numpy as np

    from .kinematics import check_pulls, pull_grid
    from .output import atomic_file, profiles_csv, tension_column, tip_csv, write_text

    spec = _load(routing_file)
    pulls = check_pulls(pull_grid(start, stop, step, num))
    names = [c.name for c in spec.cables]
    if len(names) > 1 and cable is None:
        raise InputError(f"this file has cables {', '.join(names)}: name the one to sweep with --cable",
                         field="option --cable")
    if cable is not None and cable not in names:
        raise InputError(f"no cable named {cable!r} (cables: {', '.join(names)})", field="option --cable")
    folder = output or Path("outputs") / f"{spec.stem}_sweep"
    began = time.perf_counter()
    if model is Model.mechanics:
        with _progress("solving", 1):
            rods = _solve_rod(spec, {}, elements, many=pulls)
        shapes, failure = _stack(rods, [spec.cables[0].name]), None
        shapes["extra"] = {tension_column(rods[0].tension_unit): np.array([r.tension for r in rods])}
    elif len(names) == 1:
        shapes, failure = _sweep_one(spec, pulls)
    else:
        held = parse_pulls(pull or [], spec.cables)
        if cable in held:
            raise InputError(f"cable {cable!r} is the one swept; hold only the others with -d", field="option -d")
        shapes, failure = _sweep_cables(spec, cable, held, pulls)
    elapsed = time.perf_counter() - began
    solved = pulls[:len(shapes["points"])]
    extra = shapes.get("extra")
    write_text(folder / "tip.csv", tip_csv(solved, shapes["points"][:, -1], shapes["deflection"], shapes["bend"],
                                           extra))
    write_text(folder / "profiles.csv", profiles_csv(solved, shapes["points"], shapes["holes"], shapes["normals"],
                                                     extra))
    written = [folder / "tip.csv", folder / "profiles.csv"]
    if plot:
        from .plotting import sweep_figure
        with atomic_file(folder / "sweep.png", "wb") as f:
            sweep_figure(solved, shapes["points"][:, -1], shapes["deflection"], spec.robot.L0,
                         spec.name or spec.stem, f)
        written.append(folder / "sweep.png")
    err.print(f"{routing_file}: {len(solved)} pulls from {solved[0]:g} to {solved[-1]:g} mm "
              f"solved in {elapsed * 1e3:.1f} ms; largest cable-length residual {shapes['residual']:.1e} mm")
    err.print("  wrote " + ", ".join(str(p) for p in written))
    if failure is not None:
        raise failure


def _sweep_one(spec, pulls):
    """One cable: the batch solver up to the largest reachable pull."""
    from .kinematics import max_pull, solve_pulls

    limit = max_pull(spec.robot, spec.routing)
    reachable = pulls[pulls <= limit]
    if len(reachable) == 0:
        raise UnreachablePullError(float(pulls[0]), limit)
    with _progress("solving", len(reachable)) as advance:
        result = solve_pulls(spec.robot, spec.routing, reachable, progress=advance)
    failure = UnreachablePullError(float(pulls[len(reachable)]), limit) if len(reachable) < len(pulls) else None
    return {"points": result.points, "normals": result.normals, "holes": {spec.cables[0].name: result.holes},
            "deflection": result.deflection_mm, "bend": result.tip_bend_deg,
            "residual": float(abs(result.residuals).max())}, failure


def _sweep_cables(spec, cable, held, pulls):
    """Several cables: the sweep up to the first pull no shape satisfies."""
    from .cables import sweep_cable

    shapes, failure = sweep_cable(spec.robot, spec.cables, cable, held, pulls)
    return _stack(shapes, [c.name for c in spec.cables]), failure


def _stack(shapes, names) -> dict:
    """Single profiles of a sweep stacked: points, normals, every cable's holes, tip
    deflection and bend, and the largest cable-length residual."""
    import numpy as np

    from .output import cable_holes

    return {"points": np.array([s.points for s in shapes]), "normals": np.array([s.normals for s in shapes]),
            "holes": {n: np.array([cable_holes(s, n)[n] for s in shapes]) for n in names},
            "deflection": np.array([s.deflection_mm for s in shapes]),
            "bend": np.array([s.tip_bend_deg for s in shapes]),
            "residual": max(s.max_residual_mm for s in shapes)}


@app.command()
@_clean_errors
def plot(
    routing_file: RoutingArg,
    pull: Annotated[list[str], typer.Option(
        "-d", "--pull", metavar="MM|NAME=MM", show_default=False,
        help="A pull to draw, mm; repeat for several. With several cables, NAME=MM per pulled cable: "
             "one shape.")],
    output: Annotated[Path | None, typer.Option("-o", "--output", metavar="FILE.png",
                                                help="Figure to write. Default outputs/<stem>.png.")] = None,
    model: Annotated[PlotModel, typer.Option("--model", help="kinematic, mechanics, or both (the rod dashed, "
                                                             "over the kinematic shape).")] = PlotModel.kinematic,
    elements: ElementsOpt = DEFAULT_ELEMENTS,
) -> None:
    """Draw the unpulled robot and each pull: a 3D view and three projections.

    Backbone points are green, cable holes red, joined by the cable (each cable in its own
    colour); every disk is a thin circle (disk_radius, default 1.25 a).

    Example: cablebot plot routings/paper_mixed.yaml -d 5 -d 10 -d 15 -o mixed.png
    """
    from .output import atomic_file
    from .plotting import profiles_figure

    spec = _load(routing_file)
    overlay = None
    if len(spec.cables) == 1:
        from .kinematics import solve_pulls
        pulls = sorted({0.0, *(mm for p in pull for mm in parse_pulls([p], spec.cables).values())})
        if model is not PlotModel.mechanics:
            result = solve_pulls(spec.robot, spec.routing, pulls)
            shapes = [result.profile(i) for i in range(len(result))]
        if model is not PlotModel.kinematic:
            rods = _solve_rod(spec, {}, elements, many=pulls)
            shapes, overlay = (rods, None) if model is PlotModel.mechanics else (shapes, rods)
        said = ", ".join(f"{p:g}" for p in pulls) + " mm"
    else:
        from .cables import solve_cables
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
    with atomic_file(target, "wb") as f:
        profiles_figure(shapes, title, f, labels=labels, overlay=overlay)
    err.print(f"{routing_file}: drew {said}; wrote {target}")


@app.command()
@_clean_errors
def compare(
    routing_file: RoutingArg,
    measured_file: Annotated[Path, typer.Argument(metavar="MEASURED.csv", show_default=False,
                                                  help="Measured points: pull_mm,disk,x_mm,y_mm,z_mm "
                                                       "[,cable_x_mm,cable_y_mm,cable_z_mm].")],
    fit: Annotated[bool, typer.Option("--fit", help="Calibrate effective = max(0, scale * pull - offset).")] = False,
    register: Annotated[bool, typer.Option("--register", help="Align camera coordinates to the model first.")] = False,
    json_: JsonOpt = False,
    output: Annotated[Path | None, typer.Option("-o", "--output", metavar="DIR",
                                                help="Folder for compare.csv and compare.png. "
                                                     "Default outputs/<stem>_compare/.")] = None,
) -> None:
    """Compare measured points with the model, as the paper does.

    Largest and RMS error, and the largest error as a share of the tip deflection (the
    paper's figure of merit), per pull and overall.

    Example: cablebot compare routings/paper_mixed.yaml docs/examples/mixed_measured.csv --fit
    """
    from .compare import compare as run_compare
    from .compare import comparison_rows
    from .measured import load_measured
    from .output import atomic_file, csv_text, json_text, write_text
    from .plotting import profiles_figure

    spec = _load(routing_file)
    measured = load_measured(measured_file)
    report = run_compare(spec.robot, spec.routing, measured, register=register, fit=fit)
    folder = output or Path("outputs") / f"{spec.stem}_compare"
    columns, table, kinds = comparison_rows(report)
    rows = [[*row[:2], kind, *row[2:]] for row, kind in zip(table.tolist(), kinds.tolist(), strict=True)]
    write_text(folder / "compare.csv", csv_text(columns, rows, 1))
    final = report.fitted or report.nominal
    sweep = report.sweeps["fitted" if report.fitted is not None else "nominal"]
    pulls = sorted(final.tip_deflection_mm)
    markers = [final.measured[final.pulls_mm == p] for p in pulls]
    labels = [f"pull {p:g} mm" + (f" (effective {e:.3f})" if report.fitted is not None else "")
              for p, e in zip(pulls, sweep.pulls_mm, strict=True)]
    with atomic_file(folder / "compare.png", "wb") as f:
        profiles_figure([sweep.profile(i) for i in range(len(sweep))], f"{spec.name or spec.stem}: model and "
                        f"measurement{' (fitted pull)' if report.fitted is not None else ''}", f, markers=markers,
                        labels=labels)
    document = report.nominal.summary()
    if report.registration is not None:
        reg = report.registration
        document["registration"] = {"rotation": reg.rotation.tolist(), "angle_deg": reg.angle_deg,
                                    "translation_mm": reg.translation_mm.tolist(), "basis": reg.basis}
    if report.fitted is not None:
        law = report.fitted.law
        document["fit"] = {"pull_scale": law.scale, "pull_offset_mm": law.offset_mm} | report.fitted.summary()
    document["files"] = [str(folder / "compare.csv"), str(folder / "compare.png")]
    if json_:
        typer.echo(json_text(document), nl=False)
    _compare_table(report, str(measured_file))
    err.print(f"  wrote {folder / 'compare.csv'}, {folder / 'compare.png'}")


def _compare_table(report, measured_name: str) -> None:
    from rich.table import Table

    def add(table, c):
        for row in c.per_pull():
            pct = row["max_error_pct_deflection"]
            table.add_row(f"{row['pull_mm']:g}", str(row["points"]), f"{row['max_error_mm']:.3f}",
                          f"{row['rms_error_mm']:.3f}", f"{row['tip_deflection_mm']:.2f}",
                          "-" if pct is None else f"{pct:.1f}")
        pct = c.max_error_pct_deflection
        table.add_row("all", str(len(c.errors)), f"{c.max_error_mm:.3f}", f"{c.rms_error_mm:.3f}",
                      f"{c.max_deflection_mm:.2f}", "-" if pct is None else f"{pct:.1f}", style="bold")

    for c, title in ((report.nominal, "model at the measured pulls"), (report.fitted, "model at the fitted pulls")):
        if c is None:
            continue
        table = Table(title=f"{measured_name}: {title}")
        for name in ("pull mm", "points", "max error mm", "RMS mm", "tip deflection mm", "max error % defl."):
            table.add_column(name, justify="right")
        add(table, c)
        err.print(table)
    if report.registration is not None:
        reg = report.registration
        t = reg.translation_mm
        err.print(f"  registration on {reg.basis}: rotation {reg.angle_deg:.3f} deg, "
                  f"translation ({t[0]:.3f}, {t[1]:.3f}, {t[2]:.3f}) mm")
    if report.fitted is not None:
        law = report.fitted.law
        sign = "-" if law.offset_mm >= 0 else "+"
        err.print(f"  fitted pull law: effective = max(0, {law.scale:.5f} * pull {sign} {abs(law.offset_mm):.4f} mm)")


TipOpt = Annotated[tuple[float, float, float] | None, typer.Option(
    "--tip", metavar="X Y Z", help="Target tip point, mm.", show_default=False)]


@app.command()
@_clean_errors
def reach(
    routing_file: RoutingArg,
    tip: Annotated[tuple[float, float, float], typer.Option("--tip", metavar="X Y Z", help="Target tip point, mm.",
                                                            show_default=False)],
    output: Annotated[str | None, typer.Option(
        "-o", "--output", metavar="PATH",
        help="Profile CSV at the best pull; '-' for stdout. Default outputs/<stem>_reach.csv.")] = None,
    json_: JsonOpt = False,
) -> None:
    """Find the pull whose tip comes closest to a target point; write the profile there.

    Example: cablebot reach routings/paper_mixed.yaml --tip 30 70 150
    """
    import numpy as np

    from .design import reach as find_pull
    from .output import json_text, profile_csv, write_text

    if json_ and output == "-":
        raise InputError("--json prints JSON on stdout; give -o a file for the CSV", field="option -o")
    spec = _load(routing_file)
    target = np.array(tip, dtype=float)
    pull, profile, distance = find_pull(spec.robot, spec.routing, target)
    path = output or f"outputs/{spec.stem}_reach.csv"
    write_text(path, profile_csv(profile))
    if json_:
        typer.echo(json_text({"routing_file": str(routing_file), "target_mm": target.tolist(), "pull_mm": pull,
                              "tip_mm": profile.tip.tolist(), "distance_mm": distance,
                              "max_pull_mm": profile.max_pull_mm, "output": None if path == "-" else path}), nl=False)
        return
    t = profile.tip
    err.print(f"{routing_file}: best pull {pull:.6f} mm puts the tip at ({t[0]:.4f}, {t[1]:.4f}, {t[2]:.4f}) mm, "
              f"{distance:.4f} mm from the target")
    if path != "-":
        err.print(f"  wrote {path}")


@app.command()
@_clean_errors
def design(
    robot_file: Annotated[Path, typer.Argument(metavar="ROBOT.yaml", help="A file with a robot: mapping.",
                                               show_default=False)],
    tip: TipOpt = None,
    target: Annotated[Path | None, typer.Option("--target", metavar="PROFILE.csv",
                                                help="Target profile: disk,x_mm,y_mm,z_mm for every disk.")] = None,
    top: Annotated[int, typer.Option("--top", metavar="K", min=1, help="How many designs to keep.")] = 5,
    max_phi: Annotated[float | None, typer.Option("--max-phi", metavar="DEG",
                                                  help="Allow only |phi| <= DEG.")] = None,
    output: Annotated[Path | None, typer.Option("-o", "--output", metavar="DIR",
                                                help="Folder for design_1.yaml ... Default outputs/<stem>_design/.")]
    = None,
    json_: JsonOpt = False,
) -> None:
    """Find the routing and pull that best reach a target tip point or profile.

    Searches every routing the robot allows together with the pull, and writes the best as
    routing files that `cablebot solve` reads.

    Example: cablebot design routings/paper_robot.yaml --tip 30 70 150 --top 3
    """
    import numpy as np

    from .design import design as search
    from .measured import load_target_profile
    from .output import json_text, write_text
    from .routing_file import load_robot_file, routing_file_text

    if (tip is None) == (target is None):
        raise InputError("give --tip X Y Z or --target PROFILE.csv (one of them)", field="target")
    robot, _name = load_robot_file(robot_file)
    if max_phi is not None and not (0 <= max_phi < 180):
        raise InputError(f"{max_phi:g} is not an angle in [0, 180) degrees", field="option --max-phi")
    profile = load_target_profile(target, robot.n) if target is not None else None
    began = time.perf_counter()
    with _progress("searching", 1) as advance:
        result = search(robot, tip=None if tip is None else np.array(tip, float), target_profile=profile, top=top,
                        max_phi_deg=max_phi, progress=advance)
    elapsed = time.perf_counter() - began
    folder = output or Path("outputs") / f"{Path(robot_file).stem}_design"
    what = f"tip ({', '.join(f'{v:g}' for v in tip)}) mm" if tip is not None else f"profile {target}"
    entries = []
    for k, cand in enumerate(result.candidates, start=1):
        path = folder / f"design_{k}.yaml"
        error = (f"profile RMS error {cand.profile_rms_mm:.6f} mm, " if cand.profile_rms_mm is not None else "") + \
            f"tip error {cand.tip_error_mm:.6f} mm"
        write_text(path, routing_file_text(robot, cand.routing.phi_deg, f"design_{k}", [
            f"cablebot design, candidate {k} of {len(result.candidates)} for {what}",
            f"pull {cand.pull_mm:.6f} mm: {error}",
            f"try: cablebot solve {path} -d {cand.pull_mm:.6f}"]))
        entry = {"rank": k, "phi": list(cand.routing.phi_deg), "pull_mm": cand.pull_mm,
                 "tip_error_mm": cand.tip_error_mm, "file": str(path)}
        if cand.profile_rms_mm is not None:
            entry["profile_rms_mm"] = cand.profile_rms_mm
        entries.append(entry)
    if json_:
        typer.echo(json_text(entries), nl=False)
    err.print(f"{robot_file}: searched {result.routings_searched:,} routings at {result.ratios} shortening ratios "
              f"in {elapsed:.1f} s; refined the best {result.refined} with the solver")
    if entries:
        best = entries[0].get("profile_rms_mm", entries[0]["tip_error_mm"])
        if best > 1e-3:
            err.print(f"  the target is not met: the closest design stays {best:.4f} mm from it")
    for e in entries:
        rms = f"  RMS {e['profile_rms_mm']:.4f} mm" if "profile_rms_mm" in e else ""
        err.print(f"  {e['rank']}. phi {e['phi']}  pull {e['pull_mm']:.4f} mm  tip error "
                  f"{e['tip_error_mm']:.4f} mm{rms}  -> {e['file']}")


@app.command()
@_clean_errors
def contrast(
    routing_file: RoutingArg,
    pull: Annotated[list[str], typer.Option("-d", "--pull", metavar="MM", help="A pull, mm; repeat for several.",
                                            show_default=False)],
    elements: ElementsOpt = DEFAULT_ELEMENTS,
    json_: JsonOpt = False,
    output: Annotated[Path | None, typer.Option("-o", "--output", metavar="DIR",
                                                help="Folder for contrast.csv and contrast.png. "
                                                     "Default outputs/<stem>_contrast/.")] = None,
) -> None:
    """Contrast the kinematic model with the elastic rod at each pull.

    How far apart the two are: backbone, cable holes and tip, in mm and as % of the
    kinematic tip deflection, with the rod's cable tension.

    Example: cablebot contrast routings/paper_phi30.yaml -d 5 -d 10
    """
    from rich.table import Table

    from .mechanics import contrast as run_contrast
    from .output import atomic_file, csv_text, json_text, write_text
    from .plotting import profiles_figure

    spec = _load(routing_file)
    if len(spec.cables) > 1:
        raise InputError("the mechanics model takes one cable (this file has several)", field="cables")
    kin, rods, rows = run_contrast(spec.robot, spec.routing, [parse_pull(p) for p in pull], elements)
    folder = output or Path("outputs") / f"{spec.stem}_contrast"
    keys = ["pull_mm", "max_distance_mm", "max_hole_distance_mm", "tip_distance_mm", "kinematic_deflection_mm",
            "pct_of_deflection", "hole_pct_of_deflection", "tip_pct_of_deflection", "tension"]
    unit = rows[0]["tension_unit"].replace("/mm^2", "_per_mm2")
    columns = [k if k != "tension" else f"tension_{unit}" for k in keys]
    write_text(folder / "contrast.csv", csv_text(columns, [[r[k] if r[k] is not None else "" for k in keys]
                                                           for r in rows]))
    with atomic_file(folder / "contrast.png", "wb") as f:
        profiles_figure(kin, f"{spec.name or spec.stem}: kinematic model (solid) and elastic rod (dashed)", f,
                        overlay=rods)
    if json_:
        typer.echo(json_text(rows), nl=False)
    table = Table(title=f"{routing_file}: kinematic model against the elastic rod ({elements} elements per segment)")
    for name in ("pull mm", "backbone mm", "%", "holes mm", "%", "tip mm", "%", f"tension {rows[0]['tension_unit']}"):
        table.add_column(name, justify="right")
    for r in rows:
        def cell(v):
            return "-" if v is None else f"{v:.2f}"
        table.add_row(f"{r['pull_mm']:g}", f"{r['max_distance_mm']:.3f}", cell(r["pct_of_deflection"]),
                      f"{r['max_hole_distance_mm']:.3f}", cell(r["hole_pct_of_deflection"]),
                      f"{r['tip_distance_mm']:.3f}", cell(r["tip_pct_of_deflection"]), f"{r['tension']:.4g}")
    err.print(table)
    err.print(f"  wrote {folder / 'contrast.csv'}, {folder / 'contrast.png'}")


class _progress:
    """A Rich progress bar on stderr, only when stderr is a terminal; yields ``advance(done, total)``."""

    def __init__(self, what: str, total: int) -> None:
        self.what, self.total, self.bar = what, total, None

    def __enter__(self):
        if not err.is_terminal:
            return None
        from rich.progress import Progress
        self.bar = Progress(console=err, transient=True, redirect_stdout=False, redirect_stderr=False)
        self.bar.start()
        task = self.bar.add_task(self.what, total=self.total)
        return lambda done, total: self.bar.update(task, completed=done)

    def __exit__(self, *exc) -> None:
        if self.bar is not None:
            self.bar.stop()


def main() -> None:
    """Entry point of the ``cablebot`` command."""
    app()
