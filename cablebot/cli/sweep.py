"""The sweep command: many pulls in one batch, written chunk by chunk as one folder set."""

from __future__ import annotations

import time
from contextlib import contextmanager
from enum import StrEnum
from pathlib import Path

import click

from ..errors import InputError, UnreachablePullError
from . import figures
from .common import (
    Model,
    app,
    check_scheduler,
    clean_errors,
    elements_option,
    err,
    load,
    model_option,
    parse_pulls,
    progress,
    routing_argument,
    run_json,
    scheduler_option,
    strict_float,
    strict_int,
    workers_option,
)
from .limits import check_animation, check_elements, check_picture, check_sweep_size
from .rod import (
    friction_option,
    has_friction,
    hysteresis,
    max_iterations_option,
    needs_mechanics,
    parse_tensions,
    rod_columns,
    rod_settings,
    sweep_steps,
    tension_option,
    unloading_option,
    with_friction,
)


class Format(StrEnum):
    csv = "csv"
    npz = "npz"
    parquet = "parquet"


@app.command()
@routing_argument
@click.option("--start", metavar="MM", type=strict_float, help="First pull, mm.")
@click.option("--stop", metavar="MM", type=strict_float, help="Last pull, mm (included when on the grid).")
@click.option("--step", metavar="MM", type=strict_float, help="Pull step, mm.")
@click.option("--num", metavar="N", type=strict_int, help="Number of pulls, evenly spaced.")
@click.option("--cable", metavar="NAME", help="With several cables: the cable to sweep.")
@click.option(
    "-d",
    "--pull",
    metavar="NAME=MM",
    multiple=True,
    help="With several cables: hold another cable at this pull (repeat); the rest are free.",
)
@click.option(
    "-o",
    "--output",
    metavar="DIR",
    type=click.Path(path_type=Path),
    help="Folder for tip.csv and profiles.csv. Default outputs/<stem>_sweep/.",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(Format),
    default=Format.csv,
    help="csv: tip.csv and profiles.csv; npz: sweep.npz (numpy arrays, docs/outputs.md); parquet: "
    "tip.parquet and profiles.parquet, the CSV's columns (needs pyarrow, the extra parquet).",
)
@figures.plot_option
@figures.figure_option("sweep.png")
@figures.animate_option
@figures.frames_option
@model_option
@elements_option
@max_iterations_option
@figures.style_options
@tension_option
@friction_option
@unloading_option
@click.option(
    "--return",
    "back",
    is_flag=True,
    help="Mechanics model: out to --stop on the loading branch and back on the unloading one "
    "(tip.csv's branch column); --plot draws the hysteresis loop.",
)
@workers_option
@scheduler_option
@click.option(
    "--inputs",
    metavar="TABLE.csv",
    type=click.Path(path_type=Path),
    help="Instead of --start/--stop: a table of inputs (NAME_pull_mm, NAME_tension_N columns), one "
    "shape a row, each from the one before; the tables' first column is row.",
)
@clean_errors
def sweep(
    routing_file: Path,
    start: float | None,
    stop: float | None,
    step: float | None,
    num: int | None,
    cable: str | None,
    pull: tuple[str, ...],
    output: Path | None,
    fmt: Format,
    plot: bool,
    figure: Path | None,
    animate: Path | None,
    frames: int,
    model: Model,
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
    back: bool,
    workers: int,
    scheduler: str | None,
    inputs: Path | None,
) -> None:
    """Sweep the pull in one batch: the tip path (tip.csv) and every profile (profiles.csv).

    Pulls past the largest reachable one are not solved: the rest is written and the exit
    code is 3. With several cables, --cable names the swept one and -d NAME=MM holds others.
    With friction (mechanics model) tip.csv has a branch column, loading or unloading.

    --workers and --scheduler split a frictionless rod sweep into chunks of 100 steps, each
    continued from the straight robot (the same numbers however it is run); a sweep with
    friction follows its path (the hysteresis), cannot be split, and refuses them.

    --inputs runs a recorded sequence instead: with friction each cable's branch follows the
    direction its input changes (tip.csv's NAME_branch columns).

    Example: cablebot sweep routings/paper_phi30.yaml --start 0 --stop 20 --step 0.5 --plot --animate sweep.gif
    """

    from ..kinematic.forward import check_pulls, pull_grid
    from ..output import folder_target, output_folder

    if fmt is Format.parquet:
        from ..output.binary import PARQUET_EXTRA, parquet_missing

        if parquet_missing():
            raise InputError(
                f"--format parquet needs pyarrow, which is not installed: pip install '{PARQUET_EXTRA}'",
                field="option --format",
            )
    spec = with_friction(load(routing_file), friction)
    names = spec.names
    if inputs is not None:
        _refuse_with_inputs()
        return _sweep_inputs(
            spec, routing_file, inputs, output, fmt, plot, figure, model, elements, max_iterations, size, dpi, view,
            no_disks, no_holes, panels, title, no_title, height, animate
        )  # fmt: skip
    if start is None or stop is None:
        raise InputError("give --start MM and --stop MM (or --inputs TABLE.csv)", field="option --start")
    if back and model is not Model.mechanics:
        raise InputError(
            "the kinematic model has no friction, so no way back that differs: --return needs --model mechanics",
            field="option --return",
        )
    if back and unloading:
        raise InputError(
            "--return sweeps both branches (pulling out, releasing back): --unloading, which picks the "
            "releasing one, has nothing to pick; leave it out",
            field="option --unloading",
        )
    if len(names) > 1 and cable is None:
        raise InputError(
            f"this file has cables {', '.join(names)}: name the one to sweep with --cable", field="option --cable"
        )
    if cable is not None and cable not in names:
        raise InputError(f"no cable named {cable!r} (cables: {', '.join(names)})", field="option --cable")
    folder = output or Path("outputs") / f"{spec.stem}_sweep"
    style = figures.figure_style(
        size, dpi, view, no_disks, title=title, no_title=no_title, panels=panels, no_holes=no_holes, height=height
    )
    drawn, movie = figures.sweep_targets(plot, figure, animate, spec.files)
    owned = (*SWEEP_FILES, *(name for t in (drawn, movie) if t is not None for name in t.owned()))
    folder_target(folder, owned, spec.files)
    check_sweep_size(start, stop, step, num, spec, folder, streamed=model is Model.kinematic)
    pulls = check_pulls(pull_grid(start, stop, step, num))
    if drawn is not None and drawn.fmt == "png":
        check_picture(style)
    if movie is not None:
        check_animation(style, min(frames, len(pulls) * (1 + back)), movie.fmt)
        from ..plotting import check_animation_writer

        check_animation_writer(movie.path, movie.fmt)  # after the size checks: their answer is the same anywhere
    held = parse_pulls(pull, spec.cables) if len(names) > 1 else {}
    if cable in held:
        raise InputError(f"cable {cable!r} is the one swept; hold only the others with -d", field="option -d")
    tensions = parse_tensions(tension, spec.cables)
    needs_mechanics(spec, tensions, model is Model.mechanics, unloading)
    swept = cable or names[0]
    if swept in tensions:
        raise InputError(f"cable {swept!r} is the one swept; pull only the others with -t", field="option -t")
    figures.refuse_unused(max_iterations=None if model is Model.mechanics else "--model mechanics")
    check_scheduler(scheduler, workers)
    if (workers != 1 or scheduler is not None) and model is not Model.mechanics:
        raise InputError(
            "--workers and --scheduler split a rod sweep: a kinematic sweep is one batch (give --model mechanics)",
            field="option --scheduler" if scheduler is not None else "option --workers",
        )
    if (workers != 1 or scheduler is not None) and has_friction(spec):
        raise InputError(
            "a sweep with friction follows its path (each step from the one before: the hysteresis), so it "
            "cannot be split without other numbers: leave out --workers and --scheduler",
            field="option --scheduler" if scheduler is not None else "option --workers",
        )
    began = time.perf_counter()
    steps, pulls, branches = sweep_steps(swept, pulls, held, tensions, unloading, back)
    shapes, failure = None, None
    extra: dict = {}
    labels: dict = {}
    if model is Model.mechanics:
        check_elements(elements, spec.robot)
        with progress("solving", len(steps)) as advance:
            settings = rod_settings(max_iterations)
            if has_friction(spec):  # each shape continued from the one before (its path): solved whole
                shapes = spec.sweep_steps(
                    steps, "mechanics", branches=branches, elements=elements, progress=advance, settings=settings
                )
            else:
                from ..sampling.sweeps import sweep_in_chunks

                shapes = sweep_in_chunks(spec, steps, branches, elements, settings, workers, scheduler, advance)
        extra, labels = rod_columns(shapes, spec, branches, back)
    metadata = run_json({"routing_file": routing_file})  # run.json, also inside sweep.npz
    with output_folder(folder, owned, spec.files) as out, progress("sweeping", len(pulls)) as advance:
        written = None if advance is None else lambda done: advance(done, len(pulls))
        with _tables(fmt, out, names, list(extra), list(labels), written, metadata) as tables:
            if shapes is None:  # the kinematic model: solved and written chunk by chunk
                path, failure = _sweep_kinematic(spec, steps, pulls, swept, tables)
            else:
                path = _write_stacked(tables, pulls, shapes, extra, labels)
        solved = pulls[: tables.rows]
        if drawn is not None and back:
            assert shapes is not None  # --return is the rod's
            with drawn.open(out) as f:
                hysteresis(solved, path, extra, labels, shapes[0], swept, spec, f, style, drawn.fmt)
        elif drawn is not None:
            from ..plotting import sweep_figure

            with drawn.open(out) as f:
                sweep_figure(
                    solved,
                    path["tips"],
                    path["deflection"],
                    path["bend"],
                    spec.name or spec.stem,
                    f,
                    style=style,
                    fmt=drawn.fmt,
                )
        if movie is not None:
            if shapes is None:  # streamed: the sampled steps are solved again, a few dozen, not the sweep

                def frames_of(picked):
                    return list(spec.sweep_steps([steps[i] for i in picked]))
            else:

                def frames_of(picked):
                    return [shapes[int(i)] for i in picked]

            with movie.open(out) as f:
                figures.animation(spec, solved, frames_of, frames, f, movie.fmt, style)
        out.write_text("run.json", metadata)
    elapsed = time.perf_counter() - began
    err.print(
        f"{routing_file}: {len(solved)} pulls from {solved[0]:g} to {solved.max():g} mm{' and back' * back} "
        f"solved and written in {elapsed:.2f} s; largest cable-length residual {path['residual']:.1e} mm"
    )
    elsewhere = [str(t.path) for t in (drawn, movie) if t is not None and not t.inside]
    err.print("  wrote " + ", ".join(out.shown_paths() + elsewhere))
    if failure is not None:
        raise failure


def _refuse_with_inputs() -> None:
    """--inputs gives every input of every row: the options that make a grid of pulls are refused."""
    ctx = click.get_current_context(silent=True)
    for name, option in (
        ("start", "--start"), ("stop", "--stop"), ("step", "--step"), ("num", "--num"), ("cable", "--cable"),
        ("pull", "-d"), ("tension", "-t"), ("unloading", "--unloading"), ("back", "--return"),
        ("animate", "--animate"), ("frames", "--frames"), ("workers", "--workers"), ("scheduler", "--scheduler"),
    ):  # fmt: skip
        source = ctx.get_parameter_source(name) if ctx is not None else None
        if source is not None and source.name == "COMMANDLINE":
            why = {
                "unloading": "each cable's branch follows its own direction of change",
                "back": "each cable's branch follows its own direction of change",
                "animate": "an animation of a table of inputs is not made (plot --inputs draws its shapes)",
                "frames": "an animation of a table of inputs is not made (plot --inputs draws its shapes)",
                "workers": "each row is solved from the one before, so the table is not split",
                "scheduler": "each row is solved from the one before, so the table is not split",
            }.get(name, "the table gives every input of every row")
            raise InputError(f"{option} does not go with --inputs: {why}", field=f"option {option}")


def _sweep_inputs(
    spec, routing_file, inputs, output, fmt, plot, figure, model, elements, max_iterations, size, dpi, view,
    no_disks, no_holes, panels, title, no_title, height, animate
) -> None:  # fmt: skip
    """sweep --inputs: every row of a table of inputs, each continued from the one before."""
    import numpy as np

    from ..api.models import branches_of
    from ..measure.measured import load_inputs
    from ..output import folder_target, output_folder
    from .rod import has_friction

    folder = output or Path("outputs") / f"{spec.stem}_sweep"
    style = figures.figure_style(
        size, dpi, view, no_disks, title=title, no_title=no_title, panels=panels, no_holes=no_holes, height=height
    )
    drawn, _movie = figures.sweep_targets(plot, figure, None, spec.files)
    owned = (*SWEEP_FILES, *(drawn.owned() if drawn is not None else ()))
    read = (*spec.files, inputs)
    folder_target(folder, owned, read)
    if drawn is not None and drawn.fmt == "png":
        check_picture(style)
    table = load_inputs(inputs, spec.names)
    steps = table.steps()
    mechanics = model is Model.mechanics
    needs_mechanics(spec, steps[0][1], mechanics)
    figures.refuse_unused(
        max_iterations=None if mechanics else "--model mechanics",
        elements=None if mechanics else "--model mechanics",
    )
    friction = mechanics and has_friction(spec)
    branches = branches_of(steps) if friction else None
    began = time.perf_counter()
    if mechanics:
        check_elements(elements, spec.robot)
    with progress("solving", len(steps)) as advance:
        shapes = spec.sweep_steps(
            steps,
            str(model),
            branches=branches,
            elements=elements if mechanics else None,
            progress=advance if mechanics else None,
            settings=rod_settings(max_iterations) if mechanics else None,
        )
    rows = np.arange(1, len(steps) + 1, dtype=float)
    extra = {c: table.values[:, k] for k, c in enumerate(table.columns)}
    labels: dict = {}
    if mechanics:
        from ..output import tension_columns

        for name, values in ((k, [tension_columns(s)[k] for s in shapes]) for k in tension_columns(shapes[0])):
            extra.setdefault(name, np.array(values))  # a pulled cable's tension is its input column
    if branches is not None:
        labels = {f"{n}_branch": np.array([b[n] for b in branches]) for n in table.cables}
    metadata = run_json({"routing_file": routing_file, "inputs_file": inputs})  # run.json, also inside sweep.npz
    with output_folder(folder, owned, read) as out:
        with _tables(fmt, out, spec.names, list(extra), list(labels), None, metadata, key="row") as tables:
            path = _write_stacked(tables, rows, shapes, extra, labels)
        if drawn is not None:
            from ..plotting import sweep_figure

            with drawn.open(out) as f:
                sweep_figure(
                    rows, path["tips"], path["deflection"], path["bend"], spec.name or spec.stem, f, style=style,
                    fmt=drawn.fmt, x_label="row",
                )  # fmt: skip
        out.write_text("run.json", metadata)
    elapsed = time.perf_counter() - began
    err.print(
        f"{routing_file}: {len(steps)} rows of {inputs} solved and written in {elapsed:.2f} s; largest cable-length "
        f"residual {path['residual']:.1e} mm"
    )
    elsewhere = [str(drawn.path)] if drawn is not None and not drawn.inside else []
    err.print("  wrote " + ", ".join(out.shown_paths() + elsewhere))


#: Every file a sweep writes into its folder (the set replaced as a whole).
SWEEP_FILES = ("tip.csv", "profiles.csv", "tip.parquet", "profiles.parquet", "sweep.*", "run.json")
# (sweep.*: sweep.npz, and the figure and animation in any format)
#: Pulls written per step of a sweep of several cables or the rod, and for any sweep the budget
#: of a step for a robot of 10 disks (fewer pulls a step with more disks): bounds memory (about
#: 3 KiB a pull while solving) and paces the progress bar.
SWEEP_CHUNK = 10_000
#: Pulls solved per step of a one-cable sweep (fewer past 10 disks, by SWEEP_CHUNK's memory
#: bound): larger batches spread the solver's per-call work over more pulls.
SOLVE_CHUNK = 10_000


@contextmanager
def _tables(fmt: Format, out, names, extra_names, label_names, written, metadata: str, key: str = "pull_mm"):
    """The writer of the sweep's rows in its format (each takes ``SweepTables.add``'s arrays)."""
    if fmt is Format.csv:
        from ..output import SweepTables

        with out.open("tip.csv") as tip, out.open("profiles.csv") as profiles:
            yield SweepTables(tip, profiles, names, extra_names, ["physical"], written, label_names, key)
    elif fmt is Format.npz:
        from ..output.binary import SweepArrays

        with SweepArrays(out.root, written, label_names, key) as arrays:
            yield arrays
            with out.open("sweep.npz", binary=True) as f:
                arrays.write(f, metadata)
    else:
        from ..output.binary import SweepParquet

        with out.open("tip.parquet", binary=True) as tip, out.open("profiles.parquet", binary=True) as profiles:
            with SweepParquet(tip, profiles, names, extra_names, written, key) as tables:
                yield tables


def _sweep_kinematic(spec, steps, pulls, swept: str, tables):
    """The kinematic model, chunk by chunk into the tables, up to the first step that cannot be
    solved; returns the tip path (for the figure), the largest residual and what stopped it."""
    import numpy as np

    from ..kinematic.cables import ConflictingPullsError
    from ..output.tables import SweepRows

    tips, deflection, bend, residual, failure = [], [], [], 0.0, None
    # memory grows with disks times pulls: a longer robot than the paper's (10 disks) gets fewer
    # pulls a chunk (10,001 disks: 9 pulls, not 10,000 needing 22 GB and refused)
    chunk = max(1, min(SOLVE_CHUNK, SWEEP_CHUNK * 10 // (spec.robot.n + 1)))
    for first in range(0, len(steps), chunk):
        try:
            part = spec.sweep_steps(steps[first : first + chunk], partial=True)
        except (UnreachablePullError, ConflictingPullsError) as e:  # not even the chunk's first step
            if first == 0:
                raise
            failure, done = e, first
        else:
            count = len(part)
            part_deflection, part_bend = part.deflection_mm, part.tip_bend_deg  # computed once, not cached
            tables.add(
                SweepRows(
                    pulls[first : first + count],
                    part.points,
                    part.holes,
                    part.normals,
                    part_deflection,
                    part_bend,
                    flags={"physical": part.physical},
                )
            )
            tips.append(part.tip)
            deflection.append(part_deflection)
            bend.append(part_bend)
            residual = max(residual, part.max_residual_mm)
            failure, done = part.stopped, first + count
        if failure is not None:
            if isinstance(failure, ConflictingPullsError):
                failure = ConflictingPullsError(f"stopped at {swept} = {pulls[done - 1]:g} mm: {failure}")
            break
    return {
        "tips": np.concatenate(tips),
        "deflection": np.concatenate(deflection),
        "bend": np.concatenate(bend),
        "residual": residual,
    }, failure


def _write_stacked(tables, pulls, shapes, extra, labels=None) -> dict:
    """Shapes solved beforehand (the rod), written in chunks with progress; returns the tip path."""
    from ..output.tables import SweepRows

    count = len(shapes)
    deflection, bend = shapes.deflection_mm, shapes.tip_bend_deg
    rows = SweepRows(
        pulls[:count],
        shapes.points,
        shapes.holes,
        shapes.normals,
        deflection,
        bend,
        extra,
        {"physical": shapes.physical},
        labels or {},
    )
    for first in range(0, count, SWEEP_CHUNK):
        tables.add(rows.part(slice(first, first + SWEEP_CHUNK)))
    return {"tips": shapes.tip, "deflection": deflection, "bend": bend, "residual": shapes.max_residual_mm}
