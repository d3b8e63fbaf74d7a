"""What a calibration writes: its JSON document (calibration.json, ``--json``), the residuals table
and the calibrated routing file (the file's robot with the fitted values, each commented with its
interval). Numpy only."""

from __future__ import annotations

import math

import numpy as np

from ..api.spec import Spec
from .fit import Calibration
from .parameters import apply_parameters

__all__ = ["INTERVAL", "calibrated_spec", "calibrated_text", "calibration_document", "residual_rows"]

#: How the intervals are made, as the documents say it.
INTERVAL = "value +- t sd, t the Student 97.5% quantile on (residuals - unknowns) degrees of freedom"


def _number(value: float) -> float | None:
    return None if value is None or not math.isfinite(value) else float(value)


def calibration_document(calibration: Calibration, model: str) -> dict:
    """The calibration as calibration.json and ``--json`` give it (docs/calibrate.md).

    Parameters
    ----------
    calibration : fit.Calibration
    model : str
        The model fitted.

    Returns
    -------
    dict
        ``parameters`` (by name as given to --fit: ``value`` (null where the data do not
        determine it), ``sd``, ``ci95``, ``initial``, ``unit``, ``identifiable``), ``correlation``
        (by name, by name), ``identifiable``, ``warnings``, ``rms_error_mm``, ``max_error_mm``,
        ``nominal``, ``holdout``, ``registration``, ``bootstrap``, ``interval``, ``model``,
        ``dof``; the caller adds ``files``.
    """
    c = calibration
    names = [p.name for p in c.parameters]
    boot = c.bootstrap
    parameters = {}
    for j, p in enumerate(c.parameters):
        ok = bool(c.identifiable[j])
        entry = {
            "value": float(c.values[j]) if ok else None,
            "sd": _number(c.sd[j]),
            "ci95": [_number(c.lower[j]), _number(c.upper[j])] if ok else None,
            "initial": p.initial,
            "unit": p.unit,
            "identifiable": ok,
        }
        if boot:
            entry["bootstrap_sd"] = _number(boot["sd"][j])
            entry["bootstrap_ci95"] = [_number(boot["lower"][j]), _number(boot["upper"][j])] if ok else None
        parameters[p.name] = entry
    correlation = {a: {b: _number(c.correlation[i, k]) for k, b in enumerate(names)} for i, a in enumerate(names)}
    holdout = None
    if c.holdout:
        holdout = {
            "configurations": c.holdout["configurations"],
            "points": c.holdout["fitted"].points,
            "rms_error_mm": c.holdout["fitted"].rms_error_mm,
            "max_error_mm": c.holdout["fitted"].max_error_mm,
            "nominal": {k: v for k, v in c.holdout["nominal"].to_dict().items() if k != "points"},
        }
    observable = c.camera is None or c.camera.observable
    return {
        "model": model,
        "parameters": parameters,
        "correlation": correlation,
        "identifiable": bool(c.identifiable.all()) and observable,
        "warnings": list(c.warnings),
        "rms_error_mm": c.fitted.rms_error_mm,
        "max_error_mm": c.fitted.max_error_mm,
        "points": c.fitted.points,
        "nominal": {"rms_error_mm": c.nominal.rms_error_mm, "max_error_mm": c.nominal.max_error_mm},
        "holdout": holdout,
        "registration": None if c.camera is None else c.camera.to_dict(),
        "bootstrap": None if not boot else {"samples": boot["samples"], "failed": boot["failed"], "seed": boot["seed"]},
        "interval": INTERVAL,
        "dof": c.dof,
        "solves": c.solves,
    }


def residual_rows(calibration: Calibration, configuration_names: list[str]) -> tuple[list[str], list[list]]:
    """The residuals.csv table: every measured point, its residual before and after.

    Parameters
    ----------
    calibration : fit.Calibration
    configuration_names : list of str
        Each configuration's inputs as text (``s2a=5``), by index.

    Returns
    -------
    columns : list of str
    rows : list of list
        A residual is model point minus registered measured point, mm.
    """
    c = calibration
    columns = ["configuration", "inputs", "disk", "point", "held_out", "line", "x_mm", "y_mm", "z_mm"]
    columns += ["before_dx_mm", "before_dy_mm", "before_dz_mm", "before_error_mm"]
    columns += ["after_dx_mm", "after_dy_mm", "after_dz_mm", "after_error_mm"]
    before = c.model_before - c.registered_before
    after = c.model_after - c.registered_after
    fitted = np.zeros(len(c.points), bool)
    fitted[c.rows] = True
    rows = []
    for i in range(len(c.points)):
        k = int(c.points.configuration[i])
        rows.append(
            [
                str(k),
                configuration_names[k],
                str(int(c.points.disks[i])),
                c.points.cables[i] or "backbone",
                "0" if fitted[i] else "1",
                str(int(c.points.lines[i])),
                *c.points.xyz[i].tolist(),
                *before[i].tolist(),
                float(np.linalg.norm(before[i])),
                *after[i].tolist(),
                float(np.linalg.norm(after[i])),
            ]
        )
    return columns, rows


def calibrated_spec(spec: Spec, calibration: Calibration) -> Spec:
    """The spec with the fitted values (those the data do not determine at the file's).

    Parameters
    ----------
    spec : api.Spec
    calibration : fit.Calibration

    Returns
    -------
    api.Spec
        Its cables carry each fitted pull law (``pull_scale``, ``pull_offset_mm``).
    """
    return apply_parameters(spec, calibration.parameters, calibration.values)


def calibrated_text(spec: Spec, calibration: Calibration, header: list[str]) -> str:
    """The calibrated routing file: ``solve`` of it at the measured inputs is the fitted model.

    Parameters
    ----------
    spec : api.Spec
        The robot as read.
    calibration : fit.Calibration
    header : list of str
        Comment lines for the top (without ``#``).

    Returns
    -------
    str
        Every fitted value's line ends in its 95% interval; a parameter the data do not
        determine keeps the file's value, said in its comment.
    """
    from ..files.routing_file import routing_file_text

    new = calibrated_spec(spec, calibration)
    comments: dict[str, str] = {}
    notes = list(header)
    for j, p in enumerate(calibration.parameters):
        unit = f" {p.unit}" if p.unit else ""
        if calibration.identifiable[j]:
            said = f"{p.name} = {calibration.values[j]:.6g}{unit}, 95% CI {calibration.lower[j]:.6g} to "
            said += f"{calibration.upper[j]:.6g} (sd {calibration.sd[j]:.3g})"
        else:
            said = f"{p.name}: not determined by the measurements, the file's {p.initial:g}{unit}"
        for f in p.fields(spec.names):
            comments[f] = f"{comments[f]}; {said}" if f in comments else said

    def text(notes, comments):
        return routing_file_text(
            new.robot, new.cables, new.name, notes, new.loads, comments=comments, description=new.description
        )

    placed = {}
    for f, said in comments.items():
        try:
            text([], {f: said})
            placed[f] = said
        except ValueError:  # a value at its default is not written: its comment goes to the top
            notes.append(f"{f}: {said}")
    return text(notes, placed)
