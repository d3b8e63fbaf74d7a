"""The measurement commands: compare (the model against measured points) and contrast (the
kinematic model against the elastic rod)."""

from __future__ import annotations

from pathlib import Path

import click

from ..errors import InputError
from . import figures
from .common import (
    Model,
    app,
    clean_errors,
    elements_option,
    err,
    folder_option,
    json_option,
    load,
    model_option,
    parse_pull,
    parse_pulls,
    pick_cable,
    routing_argument,
    run_json,
)
from .figures import (
    FigureTarget,
    Size,
    dpi_option,
    figure_option,
    figure_style,
    no_disks_option,
    refuse_unused,
    size_option,
    view_option,
)
from .limits import check_elements, check_picture
from .rod import (
    friction_option,
    has_friction,
    needs_mechanics,
    parse_tensions,
    tension_option,
    unloading_option,
    with_friction,
)

#: The files compare and contrast write into their folders (each set replaced as a whole).
COMPARE_FILES = ("compare.*", "run.json")  # the table and the figure in any format
CONTRAST_FILES = ("contrast.*", "run.json")
#: An RMS error above this share of L0 without --register: the points are most likely in the
#: camera's coordinates (the paper's example file: 299 mm on a 180 mm robot), not the model's.
UNREGISTERED_SHARE = 0.25


def _targets(command: str, spec, output, figure, inputs, style_options):
    """The folder, figure style, figure target and owned names of compare or contrast, checked
    before any work."""
    from ..output import folder_target

    folder = output or Path("outputs") / f"{spec.stem}_{command}"
    drawn = FigureTarget(figure, f"{command}.png", inputs=inputs)
    owned = (*(COMPARE_FILES if command == "compare" else CONTRAST_FILES), *drawn.owned())
    folder_target(folder, owned, inputs)
    style = figure_style(*style_options)
    refuse_unused(dpi=None if drawn.fmt == "png" else "a PNG figure")  # vector figures have no pixels
    if drawn.fmt == "png":
        check_picture(style)
    return folder, style, drawn, owned


@app.command()
@routing_argument
@click.argument(
    "measured_file",
    metavar="MEASURED.csv",
    help="Measured points: input columns (NAME_pull_mm, NAME_tension_N, or pull_mm), then "
    "disk,x_mm,y_mm,z_mm, then optional holes NAME_x_mm,NAME_y_mm,NAME_z_mm (cable_x_mm... "
    "with pull_mm). Rows with equal inputs are one configuration.",
    type=click.Path(path_type=Path),
)
@click.option(
    "--fit",
    is_flag=True,
    help="Calibrate effective = max(0, scale * pull - offset) of the file's pulls; with "
    "--model mechanics, fit the friction coefficient mu "
    "instead.",
)
@click.option(
    "--register", is_flag=True, help="Align camera coordinates to the model first (least squares over every point)."
)
@click.option(
    "--cable",
    metavar="NAME",
    help="With several cables: the cable a pull_mm column pulls (and cable_x_mm... are the holes of).",
)
@json_option
@folder_option(("compare.csv", "compare.png"), "compare")
@figure_option("compare.png")
@figures.style_options
@figures.exaggerate_option
@model_option
@elements_option
@friction_option
@unloading_option
@click.option(
    "-d",
    "--pull",
    metavar="[NAME=]MM",
    multiple=True,
    help="Hold a cable the file has no column for at this pull in every configuration "
    "(repeat; NAME=MM with several cables); cables in neither the file nor -d/-t are free.",
)
@tension_option
@clean_errors
def compare(
    routing_file: Path,
    measured_file: Path,
    fit: bool,
    register: bool,
    cable: str | None,
    json_: bool,
    output: Path | None,
    figure: Path | None,
    size: Size,
    dpi: float | None,
    view: tuple[float, float] | None,
    no_disks: bool,
    no_holes: bool,
    panels: str | None,
    title: str | None,
    no_title: bool,
    height: float | None,
    exaggerate: float | None,
    model: Model,
    elements: int,
    friction: float | None,
    unloading: bool,
    pull: tuple[str, ...],
    tension: tuple[str, ...],
) -> None:
    """Compare measured points with the model, as the paper does.

    Largest and RMS error, and the largest error as a share of the tip deflection (the
    paper's figure of merit), per configuration (each distinct set of the file's inputs) and
    overall. The figure draws the model, the measured points and an error vector from each
    model point to its measurement.

    With --model mechanics the elastic rod is the model (the file's loads and friction, or
    --friction), and --fit fits the friction coefficient mu at the holes from every profile.

    Example: cablebot compare routings/paper_mixed.yaml docs/examples/mixed_measured.csv --register --fit
    """
    from ..measure.compare import Inputs as CompareInputs
    from ..measure.compare import compare as run_compare
    from ..measure.compare import comparison_rows
    from ..measure.measured import load_measured
    from ..output import csv_text, document, json_text, output_folder
    from ..plotting import compare_figure

    spec = with_friction(load(routing_file), friction)
    if cable is not None:
        pick_cable(spec, cable)  # an unknown name, before any work
    held = parse_pulls(pull, spec.cables)
    tensions = parse_tensions(tension, spec.cables)
    needs_mechanics(spec, tensions, model is Model.mechanics, unloading)
    if model is Model.mechanics:
        check_elements(elements, spec.robot)
    settings = CompareInputs(held, tensions, model.value, elements, unloading)
    inputs = {"routing_file": routing_file, "measured_file": measured_file}
    folder, style, drawn, owned = _targets(
        "compare", spec, output, figure, [*spec.files, measured_file], (size, dpi, view, no_disks)
    )
    measured = load_measured(measured_file, spec.names, cable)
    report = run_compare(spec, measured, inputs=settings, register=register, fit=fit)
    warnings = list(report.warnings)
    rms = report.nominal.rms_error_mm
    if not register and rms > UNREGISTERED_SHARE * spec.robot.L0:
        warnings.append(
            f"the RMS error ({rms:.3g} mm) is more than {UNREGISTERED_SHARE:.0%} of the robot's length "
            f"({spec.robot.L0:g} mm): if the points are in camera coordinates, add --register"
        )
    columns, rows = comparison_rows(report, measured)
    with output_folder(folder, owned, [*spec.files, measured_file]) as out:
        out.write_text("compare.csv", csv_text(columns, rows, columns.index("disk")))
        with drawn.open(out) as f:
            compare_figure(
                report,
                f"{spec.name or spec.stem}: model and measurement",
                f,
                style=figures.shaped(style, title, no_title, panels, no_holes, height),
                fmt=drawn.fmt,
                exaggerate=exaggerate,
            )
        out.write_text("run.json", run_json(inputs))
    if json_:  # built only when asked: per configuration, it is the largest thing compare makes
        click.echo(
            json_text(
                document(
                    _compare_document(
                        report, routing_file, measured_file, measured, held, tensions, warnings, folder, drawn
                    )
                )
            ),
            nl=False,
        )
    if len(spec.cables) > 1:
        err.print(f"{routing_file}: {_inputs_said(spec, measured, held, tensions)}")
    _compare_table(report, str(measured_file))
    err.print(f"  wrote {folder / 'compare.csv'}, {drawn.shown(folder)}")
    for warning in warnings:
        err.warn(warning)


def _compare_document(report, routing_file, measured_file, measured, held, tensions, warnings, folder, drawn) -> dict:
    """compare's JSON document (docs/json-schema.md)."""
    body = {
        "command": "compare",
        "routing_file": str(routing_file),
        "measured_file": str(measured_file),
        "cable": measured.pulled,
        "held": {"pulls_mm": held, "tensions_N": tensions},
    } | report.nominal.summary()
    body["registration"] = None if report.registration is None else report.registration.to_dict()
    body["fit"] = None
    if report.fitted is not None:
        law = report.fitted.law
        calibration = report.calibration or {}
        body["fit"] = {
            "pull_scale": law.scale,
            "pull_offset_mm": law.offset_mm,
            "friction": report.fitted.friction,
            "parameters": calibration.get("parameters"),
            "identifiable": calibration.get("identifiable"),
        } | report.fitted.summary()
    body["warnings"] = warnings
    body["files"] = [str(folder / "compare.csv"), drawn.shown(folder)]
    return body


def _inputs_said(spec, measured, held: dict, tensions: dict) -> str:
    """Which cables the file gives, which -d/-t hold, which are free: ``cable B pulled, A held at
    4 mm, the others (C) free``."""
    first = measured.configurations[0]
    given = [*first.pulls_mm, *first.tensions_N]
    one = measured.columns == ("pull_mm",)
    said = [f"cable {measured.pulled} pulled" if one else f"the file gives {', '.join(given) or 'no inputs'}"]
    said += [f"{n} held at {v:g} mm" for n, v in held.items()]
    said += [f"{n} pulled with {v:g} N" for n, v in tensions.items()]
    free = [n for n in spec.names if n not in given and n not in held and n not in tensions]
    said.append(f"the others ({', '.join(free)}) free" if free else "none free")
    return ", ".join(said)


#: The table shows at most this many configurations (evenly spread): --json gives every one.
TABLE_PULLS = 20


def _compare_table(report, measured_name: str) -> None:
    from rich.table import Table

    from ..measure.compare import evenly

    def add(table, c):
        rows = c.per_configuration()
        shown = evenly(len(rows), TABLE_PULLS)
        what = "pulls" if c.pulled is not None else "configurations"
        if len(shown) < len(rows):
            table.caption = f"{len(shown)} of the {len(rows):,} {what}, evenly spread (--json gives every one)"
        for i in shown.tolist():
            row = rows[i]
            pct = row["max_error_pct_deflection"]
            table.add_row(
                f"{c.configurations[i].pulls_mm[c.pulled]:g}" if c.pulled is not None else c.label(i),
                str(row["points"]),
                f"{row['max_error_mm']:.3f}",
                f"{row['rms_error_mm']:.3f}",
                f"{row['tip_deflection_mm']:.2f}",
                "-" if pct is None else f"{pct:.1f}",
            )
        pct = c.max_error_pct_deflection
        table.add_row(
            "all",
            str(len(c.errors)),
            f"{c.max_error_mm:.3f}",
            f"{c.rms_error_mm:.3f}",
            f"{c.max_deflection_mm:.2f}",
            "-" if pct is None else f"{pct:.1f}",
            style="bold",
        )

    fitted = (
        "model at the fitted friction"
        if report.fitted is not None and report.fitted.friction is not None
        else "model at the fitted pulls"
    )
    measured = "model at the measured pulls" if report.nominal.pulled is not None else "model at the measured inputs"
    for c, title in ((report.nominal, measured), (report.fitted, fitted)):
        if c is None:
            continue
        table = Table(title=f"{measured_name}: {title}")
        first = "pull mm" if c.pulled is not None else "inputs"
        for name in (first, "points", "max error mm", "RMS mm", "tip deflection mm", "max error % defl."):
            table.add_column(name, justify="right")
        add(table, c)
        err.print(table)
    if report.registration is not None:
        reg = report.registration
        t, sd = reg.translation_mm, reg.translation_sd_mm
        angles = ", ".join(
            f"{a} {v:.3f} +- {e:.3f}" if reg.observable[a] else f"{a} not determined"
            for a, v, e in zip(("rx", "ry", "rz"), reg.angles_deg.tolist(), reg.angles_sd_deg.tolist(), strict=True)
        )
        err.print(
            f"  registration on {reg.basis}: rotation ({angles}) deg, translation "
            f"({t[0]:.3f} +- {sd[0]:.3f}, {t[1]:.3f} +- {sd[1]:.3f}, {t[2]:.3f} +- {sd[2]:.3f}) mm, "
            f"RMS residual {reg.rms_mm:.3f} mm"
        )
    if report.fitted is not None:
        for name, entry in (report.calibration or {}).get("parameters", {}).items():
            unit = f" {entry['unit']}" if entry["unit"] else ""
            if entry["identifiable"]:
                low, high = entry["ci95"]
                err.print(
                    f"  fitted {name} = {entry['value']:.5g}{unit} (sd {entry['sd']:.2g}, 95% interval "
                    f"{low:.5g} to {high:.5g}; from {entry['initial']:g})"
                )
            else:
                err.print(f"  {name}: not determined by these measurements (kept at {entry['initial']:g}{unit})")


@app.command()
@routing_argument
@click.option(
    "-d",
    "--pull",
    metavar="MM|NAME=MM",
    multiple=True,
    required=True,
    help="A pull, mm; repeat for several. With several cables, NAME=MM per held cable: one configuration.",
)
@elements_option
@json_option
@folder_option(("contrast.csv", "contrast.png"), "contrast")
@figure_option("contrast.png")
@size_option
@dpi_option
@view_option
@no_disks_option
@clean_errors
def contrast(
    routing_file: Path,
    pull: tuple[str, ...],
    elements: int,
    json_: bool,
    output: Path | None,
    figure: Path | None,
    size: Size,
    dpi: float | None,
    view: tuple[float, float] | None,
    no_disks: bool,
) -> None:
    """Contrast the kinematic model with the elastic rod at each pull.

    How far apart the two are: backbone, cable holes and tip, in mm and as % of the
    kinematic tip deflection, with the rod's cable tension.

    Example: cablebot contrast routings/paper_phi30.yaml -d 5 -d 10
    """
    from rich.table import Table

    from ..measure.contrast import contrast_steps
    from ..output import csv_text, document, json_text, output_folder
    from ..plotting import profiles_figure

    spec = load(routing_file)
    folder, style, drawn, owned = _targets("contrast", spec, output, figure, spec.files, (size, dpi, view, no_disks))
    if not spec.loads.empty or has_friction(spec):  # the kinematic side has no forces to compare under
        raise InputError(
            "contrast compares the two models without forces; this file has "
            f"{'loads' if not spec.loads.empty else 'friction'}: solve it with --model mechanics",
            field="loads" if not spec.loads.empty else "friction",
        )
    check_elements(elements, spec.robot)
    if len(spec.cables) == 1:
        pulls = sorted(parse_pull(p) for p in pull)
        steps: list[tuple[dict, dict]] = [({spec.names[0]: p}, {}) for p in pulls]
    else:
        steps = [(parse_pulls(pull, spec.cables), {})]
    kin, rods, rows = contrast_steps(spec, steps, elements)
    rows = [_contrast_row(r) for r in rows]
    keys = [
        "pull_mm",
        "max_distance_mm",
        "max_hole_distance_mm",
        "tip_distance_mm",
        "kinematic_deflection_mm",
        "pct_of_deflection",
        "hole_pct_of_deflection",
        "tip_pct_of_deflection",
        "tension",
    ]
    unit = rows[0]["tension_unit"].replace("/mm^2", "_per_mm2")
    columns = [k if k != "tension" else f"tension_{unit}" for k in keys]
    with output_folder(folder, owned, spec.files) as out:
        out.write_text(
            "contrast.csv", csv_text(columns, [[r[k] if r[k] is not None else "" for k in keys] for r in rows])
        )
        with drawn.open(out) as f:
            profiles_figure(
                list(kin),
                f"{spec.name or spec.stem}: kinematic model (solid) and elastic rod (dashed)",
                f,
                overlay=list(rods),
                style=style,
                fmt=drawn.fmt,
            )
        out.write_text("run.json", run_json({"routing_file": routing_file}))
    if json_:
        body = {
            "command": "contrast",
            "routing_file": str(routing_file),
            "elements_per_segment": elements,
            "pulls": rows,
            "files": [str(folder / "contrast.csv"), drawn.shown(folder)],
        }
        click.echo(json_text(document(body)), nl=False)
    table = Table(title=f"{routing_file}: kinematic model against the elastic rod ({elements} elements per segment)")
    for name in ("pull mm", "backbone mm", "%", "holes mm", "%", "tip mm", "%", f"tension {rows[0]['tension_unit']}"):
        table.add_column(name, justify="right")
    for r in rows:

        def cell(v):
            return "-" if v is None else f"{v:.2f}"

        table.add_row(
            r["pull_mm"] if isinstance(r["pull_mm"], str) else f"{r['pull_mm']:g}",
            f"{r['max_distance_mm']:.3f}",
            cell(r["pct_of_deflection"]),
            f"{r['max_hole_distance_mm']:.3f}",
            cell(r["hole_pct_of_deflection"]),
            f"{r['tip_distance_mm']:.3f}",
            cell(r["tip_pct_of_deflection"]),
            f"{r['tension']:.4g}",
        )
    err.print(table)
    err.print(f"  wrote {folder / 'contrast.csv'}, {drawn.shown(folder)}")


def _contrast_row(row: dict) -> dict:
    """A contrast row with its pull first: the one cable's pull in mm, or "NAME P mm, ..."."""
    pulls = row["pulls_mm"]
    said = next(iter(pulls.values())) if len(pulls) == 1 else ", ".join(f"{n} {mm:g} mm" for n, mm in pulls.items())
    return {"pull_mm": said} | {k: v for k, v in row.items() if k != "pulls_mm"}
