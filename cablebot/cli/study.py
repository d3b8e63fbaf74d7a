"""The commands of many solves: tolerance (the spread of a shape) and workspace (the reachable
tips), in one process, a local pool (--workers) or a Dask cluster (--scheduler)."""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path

import click

from ..errors import InputError
from .common import (
    Model,
    app,
    check_scheduler,
    clean_errors,
    elements_option,
    err,
    folder_option,
    json_option,
    load,
    model_option,
    number,
    parse_named,
    parse_pulls,
    progress,
    routing_argument,
    run_json,
    samples_option,
    scheduler_option,
    seed_option,
    workers_option,
)
from .limits import check_elements
from .rod import friction_option, needs_mechanics, parse_tensions, tension_option, with_friction

#: The files tolerance writes into its folder (the set replaced as a whole).
TOLERANCE_FILES = ("samples.csv", "bands.csv", "tolerance.json", "tolerance.png", "run.json")
#: The files workspace writes into its folder.
WORKSPACE_FILES = ("points.csv", "workspace.json", "workspace.png", "run.json")
#: Samples a run takes at most (every sample's disk points are kept for the bands).
MAX_SAMPLES = 1_000_000


class Method(StrEnum):
    lhs = "lhs"
    grid = "grid"


def _check_samples(samples: int) -> None:
    if samples < 2:
        raise InputError(f"{samples} sample gives no spread: give at least 2", field="option --samples")
    if samples > MAX_SAMPLES:
        raise InputError(
            f"{samples} is more than {MAX_SAMPLES} samples (every sample's shape is kept)", field="option --samples"
        )


def _calibrated(path: Path, spec, model: str):
    """The fitted parameters of calibration.json and their covariance."""
    import json
    import math

    import numpy as np

    from ..calibrate import parse_fit
    from ..sampling.tolerance import Calibrated

    shown = str(path)
    try:
        body = json.loads(path.read_text(encoding="utf-8"))
        entries = body["parameters"]
        names = [n for n, e in entries.items() if e["value"] is not None]
        correlation = body["correlation"]
    except FileNotFoundError:
        raise InputError("no such file", source=shown) from None
    except (OSError, UnicodeDecodeError, ValueError, KeyError, TypeError, AttributeError) as e:
        raise InputError(
            f"not a calibration.json of cablebot calibrate ({type(e).__name__}: {e})", source=shown
        ) from None
    if not names:
        raise InputError("no parameter the calibration determined", source=shown, field="parameters")
    if body.get("model") not in (None, model):
        raise InputError(
            f"fitted with the {body.get('model')} model: give --model {body.get('model')}", source=shown, field="model"
        )
    try:
        parameters = parse_fit(",".join(names), spec, model)
    except InputError as e:  # the names come from the file, not from an option
        raise InputError(e.message, source=shown, field="parameters") from None

    def number(value, field: str) -> float:
        # calibrate writes null for a value it could not determine (an infinite sd, a NaN
        # correlation): nothing to draw from, so the file cannot be used as it is
        if value is None:
            raise InputError("null: calibrate could not determine it, nothing to draw from", source=shown, field=field)
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise InputError(f"{value!r} is not a number", source=shown, field=field) from None
        if not math.isfinite(x):
            raise InputError(f"{value!r} is not a finite number", source=shown, field=field)
        return x

    def entry(table, where: str, a: str, b: str) -> float:
        try:
            value = table[a][b]
        except (KeyError, TypeError, IndexError):
            raise InputError("missing", source=shown, field=f"{where}.{a}.{b}") from None
        return number(value, f"{where}.{a}.{b}")

    mean = tuple(entry(entries, "parameters", n, "value") for n in names)
    sd = np.array([entry(entries, "parameters", n, "sd") for n in names])
    for n, s in zip(names, sd, strict=True):
        if s < 0:
            raise InputError(f"{s:g} is not a standard deviation (>= 0)", source=shown, field=f"parameters.{n}.sd")
    corr = np.array([[entry(correlation, "correlation", a, b) for b in names] for a in names])
    if not np.allclose(corr, corr.T) or np.any(np.abs(corr) > 1 + 1e-9):
        raise InputError("not a correlation matrix (symmetric, within [-1, 1])", source=shown, field="correlation")
    cov = corr * np.outer(sd, sd)
    if np.linalg.eigvalsh(cov).min() < -1e-9 * max(float(np.abs(cov).max()), 1e-300):
        raise InputError("the covariance it gives is not positive semi-definite", source=shown, field="correlation")
    return Calibrated(parameters, mean, tuple(map(tuple, cov.tolist())))


@app.command()
@routing_argument
@click.option(
    "-d",
    "--pull",
    metavar="MM|NAME=MM",
    multiple=True,
    help="The nominal pull, mm; NAME=MM for each held cable with several (repeat -d).",
)
@tension_option
@click.option(
    "--tolerances",
    metavar="TOL.yaml",
    type=click.Path(path_type=Path),
    help="How much each quantity varies (docs/tolerance.md).",
)
@click.option(
    "--from-calibration",
    metavar="calibration.json",
    type=click.Path(path_type=Path),
    help="Also draw the parameters cablebot calibrate fitted, from their covariance (multivariate normal).",
)
@samples_option("Samples.", 1000)
@seed_option
@model_option
@elements_option
@friction_option
@workers_option
@scheduler_option
@json_option
@folder_option(TOLERANCE_FILES[:4], "tolerance")
@clean_errors
def tolerance(
    routing_file: Path,
    pull: tuple[str, ...],
    tension: tuple[str, ...],
    tolerances: Path | None,
    from_calibration: Path | None,
    samples: int,
    seed: int,
    model: Model,
    elements: int,
    friction: float | None,
    workers: int,
    scheduler: str | None,
    json_: bool,
    output: Path | None,
) -> None:
    """How sure is a shape: sample the tolerances, solve every sample, give the spread.

    DIR/samples.csv holds every sample's drawn values, status and tip; DIR/bands.csv each disk's
    mean, sd and 2.5 and 97.5 percentiles (x, y, z, distance from the nominal point).

    DIR/tolerance.json has the tip's mean, covariance, 95% ellipsoid, each tolerance's share of
    the variance and the failed samples with their reasons; DIR/tolerance.png the bands and the
    tip ellipse. The numbers do not depend on --workers or --scheduler.

    Example: cablebot tolerance routings/paper_phi30.yaml -d 10 --tolerances docs/examples/tolerances.yaml --samples 200
    """  # noqa: E501 (the example is one command)
    from ..output import document, folder_target, json_text, output_folder
    from ..plotting import FigureStyle
    from ..plotting.spread import tolerance_figure
    from ..sampling.tolerance import analyse, plan
    from ..sampling.tolerances import load_tolerances

    check_scheduler(scheduler, workers)
    _check_samples(samples)
    if tolerances is None and from_calibration is None:
        raise InputError(
            "give --tolerances TOL.yaml, --from-calibration calibration.json or both", field="option --tolerances"
        )
    spec = with_friction(load(routing_file), friction)
    pulls = parse_pulls(pull, spec.cables)
    tensions = parse_tensions(tension, spec.cables)
    mechanics = model is Model.mechanics
    needs_mechanics(spec, tensions, mechanics)
    if mechanics:
        check_elements(elements, spec.robot)
    if not pulls and not tensions:
        raise InputError(
            "give the inputs whose shape to study: -d (and -t with --model mechanics)", field="option -d/--pull"
        )
    read = load_tolerances(tolerances) if tolerances is not None else ()
    try:
        calibrated = _calibrated(from_calibration, spec, model.value) if from_calibration is not None else None
        study = plan(
            spec, pulls, tensions, model.value, elements if mechanics else None, read, samples, seed, calibrated
        )
    except InputError as e:
        raise (e.located(source=str(tolerances)) if e.line is not None else e) from None
    folder = output or Path("outputs") / f"{spec.stem}_tolerance"
    inputs = [*spec.files, *(p for p in (tolerances, from_calibration) if p is not None)]
    folder_target(folder, TOLERANCE_FILES, inputs)
    with progress("sampling", samples) as advance:
        result = analyse(study, workers, scheduler, advance)
    body: dict = {"command": "tolerance", "routing_file": str(routing_file)}
    body |= result["document"]
    files = [str(folder / n) for n in TOLERANCE_FILES[:4]]
    body["files"] = files
    with output_folder(folder, TOLERANCE_FILES, inputs) as out:
        out.write_text("samples.csv", _samples_csv(study.columns, result))
        out.write_text("bands.csv", _bands_csv(body["disks"]))
        out.write_text("tolerance.json", json_text(document(body)))
        import numpy as np

        ok = np.array([r is None for r in result["reasons"]])
        with out.open("tolerance.png", binary=True) as f:
            tolerance_figure(
                result["nominal"],
                result["points"][ok],
                f"{spec.name or spec.stem}: tolerance ({samples} samples)",
                f,
                style=FigureStyle(),
                fmt="png",
            )
        out.write_text(
            "run.json",
            run_json({"routing_file": routing_file, "tolerances": tolerances, "calibration": from_calibration}),
        )
    if json_:
        click.echo(json_text(document(body)), nl=False)
    sd, axes = body["tip_sd_mm"], body["tip_ellipsoid_mm"]["semi_axes_mm"]
    err.print(
        f"{routing_file}: {body['solved']} of {samples} samples solved; tip sd "
        + ", ".join(f"{v:.3g}" for v in sd)
        + " mm (x, y, z); 95% ellipsoid semi-axes "
        + ", ".join(f"{v:.3g}" for v in axes)
        + " mm"
    )
    err.print("  shares of the tip's variance: " + ", ".join(f"{k} {v:.3f}" for k, v in body["shares"].items()))
    if body["failed"]["count"]:
        err.warn(
            f"{body['failed']['count']} samples failed ("
            + ", ".join(f"{n} {k}" for k, n in body["failed"]["reasons"].items())
            + "): listed in samples.csv"
        )
    err.print(f"  wrote {', '.join(files)}")


def _samples_csv(columns: list[str], result: dict) -> str:
    from ..output import csv_text

    rows = []
    for i, (values, points, reason) in enumerate(
        zip(result["values"], result["points"], result["reasons"], strict=True)
    ):
        tip = ["", "", ""] if reason is not None else points[-1].tolist()
        rows.append([i, *values.tolist(), "ok" if reason is None else reason, *tip])
    return csv_text(["sample", *columns, "status", "tip_x_mm", "tip_y_mm", "tip_z_mm"], rows)


def _bands_csv(disks: list[dict]) -> str:
    from ..output import csv_text

    columns = ["disk"]
    for axis in "xyz":
        columns += [f"{axis}_mean_mm", f"{axis}_sd_mm", f"{axis}_p2_5_mm", f"{axis}_p97_5_mm"]
    columns += ["distance_mean_mm", "distance_sd_mm", "distance_p2_5_mm", "distance_p97_5_mm"]
    rows = []
    for d in disks:
        row: list = [d["disk"]]
        for k in range(3):
            row += [float(d["mean_mm"][k]), float(d["sd_mm"][k]), float(d["p2_5_mm"][k]), float(d["p97_5_mm"][k])]
        dist = d["distance_mm"]
        row += [dist["mean"], dist["sd"], dist["p2_5"], dist["p97_5"]]
        rows.append(row)
    return csv_text(columns, rows, integer_column=0)


@app.command()
@routing_argument
@click.option("--cables", metavar="A,B,...", required=True, help="The cables that range, comma-separated.")
@click.option(
    "--max-pull",
    metavar="NAME=MM",
    multiple=True,
    help="A cable's pulls range from 0 to MM (default: its largest reachable pull on its own).",
)
@click.option(
    "--max-tension",
    metavar="NAME=N",
    multiple=True,
    help="Mechanics model: the cable is pulled with tensions from 0 to N instead.",
)
@samples_option("Points (a grid: about N).", 500)
@click.option(
    "--method", type=click.Choice(Method), default=Method.lhs, help="lhs: a Latin hypercube; grid: an even grid."
)
@seed_option
@model_option
@elements_option
@friction_option
@workers_option
@scheduler_option
@json_option
@folder_option(WORKSPACE_FILES[:3], "workspace")
@clean_errors
def workspace(
    routing_file: Path,
    cables: str,
    max_pull: tuple[str, ...],
    max_tension: tuple[str, ...],
    samples: int,
    method: Method,
    seed: int,
    model: Model,
    elements: int,
    friction: float | None,
    workers: int,
    scheduler: str | None,
    json_: bool,
    output: Path | None,
) -> None:
    """The reachable tips when the named cables range over their pulls (or tensions), the others free.

    DIR/points.csv holds each solved point's inputs and tip; DIR/workspace.png the tips and
    their hull in three projections.

    DIR/workspace.json has the convex hull's volume (0 for one cable: its tips are a curve) and
    the points not solved with their reasons.

    Where the kinematic model's pulls conflict, the fewest cables that the others' shape leaves
    slack by at least their pull go slack (points.csv's slack_cables); pulls that still conflict
    are counted and skipped.

    Example: cablebot workspace routings/two_cables.yaml --cables A,B --max-pull A=3 --max-pull B=3 --samples 40
    """
    import io

    import numpy as np

    from ..output import csv_text, document, folder_target, json_text, output_folder
    from ..plotting import FigureStyle
    from ..plotting.spread import workspace_figure
    from ..sampling.workspace import MAX_POINTS, Range, Workspace, design, explore, hull_volume, largest_pull

    check_scheduler(scheduler, workers)
    spec = with_friction(load(routing_file), friction)
    names = [n.strip() for n in cables.split(",") if n.strip()]
    if not names:
        raise InputError("name the cables that range (--cables A,B)", field="option --cables")
    for n in names:
        if n not in spec.names:
            raise InputError(f"no cable named {n!r} (cables: {', '.join(spec.names)})", field="option --cables")
    if len(set(names)) != len(names):
        raise InputError("a cable is named twice", field="option --cables")
    pulls_given = parse_named(max_pull or [], spec.cables, "--max-pull", "MM")
    tensions_given = parse_named(max_tension or [], spec.cables, "--max-tension", "N")
    mechanics = model is Model.mechanics
    for given, option in ((pulls_given, "--max-pull"), (tensions_given, "--max-tension")):
        for n in given:
            if n not in names:
                raise InputError(f"cable {n!r} is not one of --cables", field=f"option {option}")
    both = set(pulls_given) & set(tensions_given)
    if both:
        raise InputError(f"cable {sorted(both)[0]!r} has both a pull and a tension range", field="option --max-tension")
    try:
        needs_mechanics(spec, {n: 1.0 for n in tensions_given}, mechanics)
    except InputError as e:  # the tensions come from --max-tension here, not from -t
        if e.field not in ("option -t/--tension", "tension"):
            raise
        raise InputError(e.message.replace("-t needs", "--max-tension needs"), field="option --max-tension") from None
    if mechanics:
        check_elements(elements, spec.robot)
    ranges = []
    for n in names:
        if n in tensions_given:
            high = number(tensions_given[n], "option --max-tension", "a number of N")
            kind = "tension"
        elif n in pulls_given:
            high = number(pulls_given[n], "option --max-pull", "a number of mm")
            kind = "pull"
        else:
            high, kind = largest_pull(spec, n), "pull"
        if not high > 0:
            raise InputError(f"{n}: the range's end {high:g} is not positive", field=f"option --max-{kind}")
        ranges.append(Range(n, kind, high))
    count = samples if method is Method.lhs else max(2, round(samples ** (1 / len(ranges)))) ** len(ranges)
    if count > MAX_POINTS:
        raise InputError(f"{count} points are more than {MAX_POINTS}", field="option --samples")
    folder = output or Path("outputs") / f"{spec.stem}_workspace"
    folder_target(folder, WORKSPACE_FILES, spec.files)
    work = Workspace(spec, tuple(ranges), model.value, elements if mechanics else None)
    inputs = design(work.ranges, samples, method.value, seed)
    with progress("solving", len(inputs)) as advance:
        tips, reasons, slack = explore(work, inputs, workers, scheduler, advance)
    ok = np.array([r is None for r in reasons], dtype=bool)
    columns = [r.column for r in ranges] + ["tip_x_mm", "tip_y_mm", "tip_z_mm"]
    numbers = np.column_stack([inputs[ok], tips[ok]])
    if work.slack_rule:  # which cables the point's shape leaves slack, space-separated
        kept = [" ".join(s) for s, good in zip(slack, ok, strict=True) if good]
        table = csv_text([*columns, "slack_cables"], [[*row, k] for row, k in zip(numbers.tolist(), kept, strict=True)])
    else:
        table = csv_text(columns, numbers)
    # the points as written: the hull is the one of points.csv's numbers, to the last digit
    written = np.loadtxt(io.StringIO(table), delimiter=",", skiprows=1, ndmin=2, usecols=range(len(columns)))
    solved = written[:, len(ranges) :]
    note: str | None
    if len(ranges) == 1:
        volume, note = 0.0, "one cable: its tips are a curve, with no volume"
    else:
        volume, note = hull_volume(solved)
        if note is None and len(ranges) == 2:
            note = "two cables: the tips are a surface; the volume is that of its convex hull"
    kinds: dict[str, int] = {}
    for r in reasons:
        if r is not None:
            kinds[r.split(":", 1)[0]] = kinds.get(r.split(":", 1)[0], 0) + 1
    files = [str(folder / n) for n in WORKSPACE_FILES[:3]]
    body = {
        "command": "workspace",
        "routing_file": str(routing_file),
        "model": model.value,
        "method": method.value,
        "seed": seed,
        "ranges": {r.cable: {"kind": r.kind, "high": r.high, "column": r.column} for r in ranges},
        "points": len(inputs),
        "solved": int(ok.sum()),
        "skipped": {"count": int((~ok).sum()), "reasons": kinds},
        "slack": int(sum(bool(s) for s in slack)),
        "hull_volume_mm3": volume,
        "hull_note": note,
        "tip_min_mm": solved.min(axis=0) if len(solved) else None,
        "tip_max_mm": solved.max(axis=0) if len(solved) else None,
        "files": files,
    }
    if not len(solved):
        from ..errors import CablebotError

        raise CablebotError(f"no point of the workspace solved ({', '.join(f'{n} {k}' for k, n in kinds.items())})")
    with output_folder(folder, WORKSPACE_FILES, spec.files) as out:
        out.write_text("points.csv", table)
        out.write_text("workspace.json", json_text(document(body)))
        with out.open("workspace.png", binary=True) as f:
            workspace_figure(
                solved, f"{spec.name or spec.stem}: workspace of {', '.join(names)}", f, style=FigureStyle(), fmt="png"
            )
        out.write_text("run.json", run_json({"routing_file": routing_file}))
    if json_:
        click.echo(json_text(document(body)), nl=False)
    err.print(
        f"{routing_file}: {body['solved']} of {len(inputs)} points solved; hull volume {volume:.6g} mm^3"
        + (f" ({note})" if note else "")
    )
    if (~ok).any():
        err.warn(f"{int((~ok).sum())} points skipped (" + ", ".join(f"{n} {k}" for k, n in kinds.items()) + ")")
    err.print(f"  wrote {', '.join(files)}")
