"""The calibrate command: fit a robot's parameters (and the camera pose) to measured points, with
confidence intervals, and write the calibrated routing file."""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import InputError
from .common import (
    Model,
    app,
    clean_errors,
    elements_option,
    err,
    json_option,
    load,
    model_option,
    parse_pulls,
    routing_argument,
    run_json,
    strict_float,
    strict_int,
)
from .limits import check_elements
from .rod import needs_mechanics, parse_tensions, tension_option

#: The files calibrate writes into its folder (the set replaced as a whole).
CALIBRATE_FILES = ("calibrated.yaml", "calibration.json", "residuals.csv", "calibration.png", "run.json")
#: Most bootstrap resamplings: each is a whole fit.
MAX_BOOTSTRAP = 10_000


def _inputs_text(configuration) -> str:
    parts = [f"{n}={v:g}mm" for n, v in configuration.pulls_mm.items()]
    parts += [f"{n}={v:g}N" for n, v in configuration.tensions_N.items()]
    return " ".join(parts) or "none"


@app.command()
@routing_argument
@click.argument(
    "measured_file",
    metavar="MEASURED.csv",
    help="Measured points: input columns (NAME_pull_mm, NAME_tension_N, or pull_mm), "
    "disk,x_mm,y_mm,z_mm [,NAME_x_mm,NAME_y_mm,NAME_z_mm holes].",
    type=click.Path(path_type=Path),
)
@click.option(
    "--fit",
    metavar="LIST",
    required=True,
    help="Parameters, comma-separated: E (MPa), a (mm), mu or mu:NAME, pull_scale[:NAME], "
    "pull_offset[:NAME] (effective pull = scale * pull - offset), tip_mass_g, disk_mass_g.",
)
@model_option
@click.option("--register", is_flag=True, help="Fit the camera pose (rotation, translation) with the parameters.")
@click.option(
    "-d",
    "--pull",
    metavar="NAME=MM",
    multiple=True,
    help="Hold a cable the file has no column for at this pull in every configuration (repeat).",
)
@tension_option
@click.option("--cable", metavar="NAME", help="With several cables: the cable a file's pull_mm column pulls.")
@click.option(
    "--holdout",
    metavar="FRACTION",
    type=strict_float,
    default=0.0,
    help="Share of the configurations left out of the fit, checked.",
)
@click.option("--seed", type=strict_int, default=0, help="Seed of --holdout's choice and of --bootstrap.")
@click.option(
    "--bootstrap",
    metavar="N",
    type=strict_int,
    default=0,
    help="Also fit N resamplings of the configurations (slow: N fits).",
)
@elements_option
@json_option
@click.option(
    "-o",
    "--output",
    metavar="DIR",
    type=click.Path(path_type=Path),
    help="Folder for calibrated.yaml, calibration.json, residuals.csv and calibration.png. "
    "Default outputs/<stem>_calibrate/.",
)
@clean_errors
def calibrate(
    routing_file: Path,
    measured_file: Path,
    fit: str,
    model: Model,
    register: bool,
    pull: tuple[str, ...],
    tension: tuple[str, ...],
    cable: str | None,
    holdout: float,
    seed: int,
    bootstrap: int,
    elements: int,
    json_: bool,
    output: Path | None,
) -> None:
    """Calibrate a robot's parameters from measured points, with 95% intervals.

    Weighted least squares of model point minus measured point over every point of every
    configuration, from the file's values.

    Each parameter's value, standard deviation and interval (from the Jacobian at the optimum),
    their correlations, the errors before and after; a parameter the data do not determine is
    named and kept at the file's value.

    DIR/calibrated.yaml is the file with the fitted values: solve it at the measured pulls.

    Example: cablebot calibrate routings/paper_mixed.yaml docs/examples/mixed_measured.csv --register --fit pull_scale,pull_offset
    """  # noqa: E501 (the example is one command)
    from ..calibrate import Problem, calibrate, choose_holdout, configuration_steps, measured_points, parse_fit
    from ..calibrate.report import calibrated_text, calibration_document, residual_rows
    from ..measure.measured import load_measured
    from ..output import csv_text, document, folder_target, json_text, output_folder
    from ..plotting import FigureStyle
    from ..plotting.calibration import calibration_figure

    spec = load(routing_file)
    parse_fit(fit, spec, model.value)  # its mistakes said before the measurements are read
    held = parse_pulls(pull, spec.cables) if pull else {}
    tensions = parse_tensions(tension, spec.cables)
    needs_mechanics(spec, tensions, model is Model.mechanics)
    if model is Model.mechanics:
        check_elements(elements, spec.robot)
    if not 0 <= bootstrap <= MAX_BOOTSTRAP:
        raise InputError(
            f"{bootstrap} is not a count of resamplings (0 to {MAX_BOOTSTRAP})", field="option --bootstrap"
        )
    folder = output or Path("outputs") / f"{spec.stem}_calibrate"
    inputs = [*spec.files, measured_file]
    folder_target(folder, CALIBRATE_FILES, inputs)
    measured = load_measured(measured_file, spec.names, cable)
    measured.check_disks(spec.robot.n)
    if measured.ignored:
        err.warn(f"{measured_file}:1: columns not read: {', '.join(measured.ignored)}")
    steps = configuration_steps(measured, held, tensions)
    parameters = parse_fit(fit, spec, model.value, {name for pulls, _ in steps for name in pulls})
    problem = Problem(
        spec, parameters, steps, measured_points(measured), model.value, elements if model is Model.mechanics else None
    )
    chosen = choose_holdout(len(steps), holdout, seed)
    result = calibrate(problem, register=register, holdout=chosen, bootstrap=bootstrap, seed=seed)
    body: dict = {"command": "calibrate", "routing_file": str(routing_file), "measured_file": str(measured_file)}
    body |= calibration_document(result, model.value)
    names = [_inputs_text(c) for c in measured.configurations]
    columns, rows = residual_rows(result, names)
    header = [
        f"calibrated by cablebot calibrate from {measured_file} ({model.value} model, --fit {fit})",
        f"RMS error {result.nominal.rms_error_mm:.4g} mm before, {result.fitted.rms_error_mm:.4g} mm after; "
        "intervals: 95%, t quantile",
    ]
    files = [str(folder / n) for n in CALIBRATE_FILES[:4]]
    body["files"] = files
    with output_folder(folder, CALIBRATE_FILES, inputs) as out:
        out.write_text("calibrated.yaml", calibrated_text(spec, result, header))
        out.write_text("calibration.json", json_text(document(body)))
        out.write_text("residuals.csv", csv_text(columns, rows))
        with out.open("calibration.png", binary=True) as f:
            calibration_figure(result, f"{spec.name or spec.stem}: calibration", f, style=FigureStyle(), fmt="png")
        out.write_text("run.json", run_json({"routing_file": routing_file, "measured_file": measured_file}))
    if json_:
        click.echo(json_text(document(body)), nl=False)
    _summary(result, str(measured_file))
    for warning in result.warnings:
        err.warn(warning)
    err.print(f"  wrote {', '.join(files)}")


def _summary(result, measured_name: str) -> None:
    import numpy as np
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=escape(f"{measured_name}: calibration (95% intervals, t on {result.dof} dof)"))
    boot = result.bootstrap
    heads = ["parameter", "value", "sd", "95% interval", "initial", "unit"]
    heads += [f"bootstrap sd ({boot['samples']})", "bootstrap 95%"] if boot else []
    for name in heads:
        table.add_column(name, justify="right")
    for j, p in enumerate(result.parameters):
        ok = bool(result.identifiable[j])
        cells = [f"{result.values[j]:.6g}", f"{result.sd[j]:.3g}"] if ok else ["not determined", "-"]
        cells += [f"{result.lower[j]:.6g} to {result.upper[j]:.6g}" if ok else "-", f"{p.initial:g}", p.unit]
        if boot:
            ok = ok and bool(np.isfinite(boot["sd"][j]))
            cells += [f"{boot['sd'][j]:.3g}", f"{boot['lower'][j]:.6g} to {boot['upper'][j]:.6g}"] if ok else ["-", "-"]
        table.add_row(escape(p.name), *cells)
    err.print(table)
    if len(result.parameters) > 1:
        names = [p.name for p in result.parameters]
        grid = Table(title="correlation")
        grid.add_column("")
        for name in names:
            grid.add_column(escape(name), justify="right")
        for i, name in enumerate(names):
            row = result.correlation[i]
            grid.add_row(escape(name), *("-" if not np.isfinite(v) else f"{v:.3f}" for v in row.tolist()))
        err.print(grid)
    err.print(
        f"  RMS error {result.nominal.rms_error_mm:.4g} mm before, {result.fitted.rms_error_mm:.4g} mm after; "
        f"largest {result.nominal.max_error_mm:.4g} mm before, {result.fitted.max_error_mm:.4g} mm after "
        f"({result.fitted.points} points)"
    )
    if result.holdout:
        h, n = result.holdout["fitted"], result.holdout["nominal"]
        err.print(
            f"  held out {len(result.holdout['configurations'])} configurations ({h.points} points): RMS "
            f"{n.rms_error_mm:.4g} mm before, {h.rms_error_mm:.4g} mm after; largest {h.max_error_mm:.4g} mm"
        )
    if result.camera is not None:
        cam = result.camera
        t = cam.translation_mm
        err.print(
            f"  camera: rotation {cam.angle_deg:.4f} deg (sd about x, y, z: "
            + ", ".join(f"{v:.2g}" for v in cam.rotation_sd_deg)
            + f" deg), translation ({t[0]:.4f}, {t[1]:.4f}, {t[2]:.4f}) mm"
        )
