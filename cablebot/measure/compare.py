"""Model against measurement: errors as the paper reports them, per configuration of the
measured file, a rigid registration of camera coordinates, and a calibration of the effective
pull (what the model leaves out: cable clearance, friction and stretch, lumped into effective =
max(0, scale * pull - offset))."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..api.spec import Spec
from ..errors import InputError
from .measured import Configuration, Measured, input_cable, input_value
from .registration import Registration, fit_registration, rigid_transform

__all__ = [
    "Comparison",
    "Configuration",
    "PullLaw",
    "Registration",
    "Report",
    "Inputs",
    "ModelSweep",
    "compare",
    "comparison_rows",
    "evenly",
    "rigid_transform",
]

#: Below this tip deflection a share of it is not reported (a pull that barely moves the tip).
_NO_DEFLECTION_MM = 1e-3
#: The compare figure draws at most this many of the measured pulls and this many measured
#: points with their error vectors: more is a blur of lines (and a 100 MB SVG), not a clearer
#: picture. The errors reported are over every point.
DRAWN_PULLS = 12
DRAWN_POINTS = 2000
#: Most distinct pulls compared with the elastic rod: it is solved at each (about 25 ms, and at
#: every step of a --fit), so 500 take some 15 s, and 60 s with --fit.
MAX_ROD_PULLS = 500


def evenly(count: int, most: int) -> np.ndarray:
    """At most ``most`` of the indices 0..count-1, evenly spread, the first and the last among them.

    Parameters
    ----------
    count, most : int

    Returns
    -------
    numpy.ndarray of int, shape (min(count, most),)
        Ascending.
    """
    if count <= most:
        return np.arange(count)
    return np.unique(np.round(np.linspace(0, count - 1, most)).astype(int))


@dataclass(frozen=True)
class PullLaw:
    """effective pull = max(0, scale * pull - offset_mm)."""

    scale: float = 1.0
    offset_mm: float = 0.0

    def effective(self, pulls: np.ndarray) -> np.ndarray:
        """The effective pulls max(0, scale * pull - offset_mm).

        Parameters
        ----------
        pulls : array_like, shape (K,)
            Nominal pulls, mm.

        Returns
        -------
        numpy.ndarray, shape (K,)
            mm.
        """
        return np.maximum(0.0, self.scale * np.asarray(pulls) - self.offset_mm)


@dataclass(frozen=True)
class Comparison:
    """Measured points against the model at one pull law.

    measured: (K, 3) every measured point (backbone points, then each cable's holes when given),
    in the model frame; model: (K, 3) the model's matching points; errors: (K,) distances, mm;
    configuration: (K,) each point's index into ``configurations`` (the inputs as solved at the
    nominal pulls: the file's and the -d/-t held ones); kinds: (K,) "backbone", "cable" (the
    one-cable form's holes) or the cable whose hole it is; disks (K,); tip_deflection_mm: (C,) the
    model's tip deflection at each configuration; pulled: the cable of the one-cable form's
    ``pull_mm`` when it is the file's only input (then ``per_pull`` applies), else None;
    friction: the rod model's mu at the holes (None for the kinematic model).
    """

    law: PullLaw
    measured: np.ndarray
    model: np.ndarray
    errors: np.ndarray
    configuration: np.ndarray
    kinds: np.ndarray
    disks: np.ndarray
    configurations: tuple[Configuration, ...]
    tip_deflection_mm: np.ndarray
    pulled: str | None = None
    friction: float | None = None

    @property
    def max_error_mm(self) -> float:
        """Largest error over the points, mm."""
        return float(self.errors.max())

    @property
    def rms_error_mm(self) -> float:
        """Root mean square error over the points, mm."""
        return float(np.sqrt(np.mean(self.errors**2)))

    @property
    def max_deflection_mm(self) -> float:
        """Largest tip deflection of the model over the configurations, mm."""
        return float(np.max(self.tip_deflection_mm))

    @property
    def max_error_pct_deflection(self) -> float | None:
        """The paper's figure of merit: largest error as a share of the largest tip deflection."""
        d = self.max_deflection_mm
        return 100.0 * self.max_error_mm / d if d > _NO_DEFLECTION_MM else None

    @property
    def pulls_mm(self) -> np.ndarray | None:
        """The one-cable form's pull of every point (K,), mm, or None for another form."""
        if self.pulled is None:
            return None
        return np.array([c.pulls_mm[self.pulled] for c in self.configurations])[self.configuration]

    def label(self, i: int) -> str:
        """Configuration i in words: ``pull 5 mm`` (one-cable form) or ``A 3 mm, B 0.5 N``.

        Parameters
        ----------
        i : int

        Returns
        -------
        str
        """
        c = self.configurations[i]
        return f"pull {c.pulls_mm[self.pulled]:g} mm" if self.pulled is not None else c.label()

    def per_configuration(self) -> list[dict]:
        """The errors configuration by configuration.

        Returns
        -------
        list of dict
            One per configuration, in order: its inputs (``pulls_mm``, ``tensions_N`` by cable, as
            solved), ``points``, errors and tip deflection, mm, and the error in % of it.
        """
        # grouped in one pass: a mask per configuration was configurations x points work
        count = len(self.configurations)
        points = np.bincount(self.configuration, minlength=count)
        largest = np.zeros(count)
        np.maximum.at(largest, self.configuration, self.errors)
        rms = np.sqrt(np.bincount(self.configuration, self.errors**2, minlength=count) / np.maximum(points, 1))
        rows = []
        for c, k, e_max, e_rms, d in zip(
            self.configurations,
            points.tolist(),
            largest.tolist(),
            rms.tolist(),
            np.asarray(self.tip_deflection_mm).tolist(),
            strict=True,
        ):
            rows.append(
                {
                    "pulls_mm": dict(c.pulls_mm),
                    "tensions_N": dict(c.tensions_N),
                    "points": k,
                    "max_error_mm": e_max,
                    "rms_error_mm": e_rms,
                    "tip_deflection_mm": d,
                    "max_error_pct_deflection": 100.0 * e_max / d if d > _NO_DEFLECTION_MM else None,
                }
            )
        return rows

    def per_pull(self) -> list[dict] | None:
        """The errors pull by pull, for the one-cable form (``pull_mm`` the file's only input).

        Returns
        -------
        list of dict or None
            One per nominal pull, ascending: errors and tip deflection, mm, and the error in % of
            it; None for another form (see ``per_configuration``).
        """
        if self.pulled is None:
            return None
        return [
            {"pull_mm": row["pulls_mm"][self.pulled]}
            | {k: v for k, v in row.items() if k not in ("pulls_mm", "tensions_N")}
            for row in self.per_configuration()
        ]

    def drawn(
        self, configurations: int = DRAWN_PULLS, points: int = DRAWN_POINTS
    ) -> tuple[np.ndarray, np.ndarray, str]:
        """What the compare figure draws of many configurations and points: the configurations
        evenly spread, and at most ``points`` of their points, an even share of every disk's (a
        plain stride over the rows can fall on one disk: files list each pull's disks in turn).

        Parameters
        ----------
        configurations, points : int, optional
            The most configurations and points drawn.

        Returns
        -------
        configurations : numpy.ndarray of int, shape (p,)
            Indices into ``configurations`` (the order of the report's sweeps).
        points : numpy.ndarray of int, shape (k,)
            Indices of the points drawn.
        note : str
            What was left out, for the figure's caption; "" when everything is drawn.
        """
        count = len(self.configurations)
        chosen = evenly(count, configurations)
        rows = np.flatnonzero(np.isin(self.configuration, chosen))
        if len(rows) > points:  # the same share of every disk's rows, evenly spread in each
            disks = self.disks[rows]
            share = points / len(rows)
            order = np.argsort(disks, kind="stable")  # each disk's rows together, ascending (not a mask a disk)
            parts = np.split(rows[order], np.flatnonzero(np.diff(disks[order])) + 1)
            rows = np.concatenate([part[evenly(len(part), max(1, int(share * len(part))))] for part in parts])
            rows = np.sort(rows)
            rows = rows[evenly(len(rows), points)]  # more disks than points: one row of some of them
        if len(rows) == len(self.errors):
            return chosen, rows, ""
        what = "pulls" if self.pulled is not None else "configurations"
        return (
            chosen,
            rows,
            (
                f"drawn: {len(chosen):,} of {count:,} {what}, {len(rows):,} of "
                f"{len(self.errors):,} points (errors over all)"
            ),
        )

    def summary(self) -> dict:
        """The comparison, JSON-ready.

        Returns
        -------
        dict
            The overall errors and deflection (mm), the figure of merit, ``points``, ``pulls``
            (the one-cable form, else None) and ``configurations``.
        """
        return {
            "max_error_mm": self.max_error_mm,
            "rms_error_mm": self.rms_error_mm,
            "max_deflection_mm": self.max_deflection_mm,
            "max_error_pct_deflection": self.max_error_pct_deflection,
            "points": int(len(self.errors)),
            "pulls": self.per_pull(),
            "configurations": self.per_configuration(),
        }


@dataclass(frozen=True)
class Report:
    """``nominal``: the model at the inputs as measured; ``fitted``: at the calibrated pull law
    or friction (with fit), else None; ``registration``: the camera transform (with register),
    else None; ``sweeps``: the model's shapes of each (``"nominal"``, ``"fitted"``);
    ``warnings``: what the caller should say (columns not read, the registration's, the fit's);
    ``calibration``: with fit, calibrate's document of the fitted parameters (``pull_scale`` and
    ``pull_offset``, or ``mu``: value, sd, 95% interval, identifiable), else None."""

    nominal: Comparison
    fitted: Comparison | None
    registration: Registration | None
    sweeps: dict
    warnings: tuple[str, ...] = ()
    calibration: dict | None = None


@dataclass(frozen=True)
class Inputs:
    """What compare holds fixed besides the file's inputs: the cables the file has no column for
    held at a pull or pulled with a tension in every configuration (the rest free), the model
    and its settings."""

    held: dict = field(default_factory=dict)
    tensions: dict = field(default_factory=dict)
    model: str = "kinematic"
    elements: int | None = None
    unloading: bool = False


class ModelSweep:
    """The model's shapes at the configurations: points (C, n+1, 3) and every cable's holes
    {name: (C, n+1, 3)} mm, deflection_mm (C,), the configurations as solved (effective pulls),
    ``profile(i)``."""

    def __init__(self, steps: list[tuple[dict, dict]], shapes) -> None:
        self.steps, self.shapes = steps, shapes
        self.points = shapes.points
        self.holes = shapes.holes
        self.deflection_mm = shapes.deflection_mm

    @property
    def configurations(self) -> tuple[Configuration, ...]:
        """The inputs solved, one per configuration (made when asked: a fit solves many)."""
        return tuple(Configuration(pulls_mm=p, tensions_N=t) for p, t in self.steps)

    def __len__(self) -> int:
        return len(self.shapes)

    def profile(self, i: int):
        """The i-th configuration's shape.

        Parameters
        ----------
        i : int

        Returns
        -------
        api.Shape
        """
        return self.shapes[i]


@dataclass(frozen=True)
class _Points:
    """Every measured point with its configuration, disk, kind and cable ("" for the backbone):
    backbone rows, then each cable's hole rows."""

    xyz: np.ndarray
    configuration: np.ndarray
    disks: np.ndarray
    kinds: np.ndarray
    cables: np.ndarray


def _stack(measured: Measured, rank: np.ndarray) -> _Points:
    m = len(measured.disks)
    configuration = rank[measured.configuration]
    xyz, kinds, cables = [measured.points], [np.full(m, "backbone", dtype=object)], [np.full(m, "", dtype=object)]
    for name, holes in measured.holes.items():
        xyz.append(holes)
        kinds.append(np.full(m, "cable" if name == measured.cable_columns else name, dtype=object))
        cables.append(np.full(m, name, dtype=object))
    count = 1 + len(measured.holes)
    return _Points(
        np.concatenate(xyz),
        np.tile(configuration, count),
        np.tile(measured.disks, count),
        np.concatenate(kinds).astype(str),
        np.concatenate(cables).astype(str),
    )


def _model_of(spec: Spec, inputs: Inputs, friction: float | None = None):
    """The model compare uses: steps [(pulls, tensions)] -> ModelSweep, through the one path
    (Spec.sweep_steps) with the file's loads and the cables' (or the given) friction."""
    branch = "unloading" if inputs.unloading else "loading"

    def model(steps: list[tuple[dict, dict]]) -> ModelSweep:
        shapes = spec.sweep_steps(
            steps,
            inputs.model,
            friction,
            [branch] * len(steps),
            inputs.elements if inputs.model != "kinematic" else None,
        )
        return ModelSweep(steps, shapes)

    return model


def _law_steps(nominal: tuple[Configuration, ...], cables: set[str], limits: dict):
    """law -> the steps of ``nominal`` with the law applied to the pulls of ``cables`` (the
    file's), each held at most at its cable's largest reachable pull (``limits``): one array
    operation per cable, as a fit asks for it at every trial."""
    given = {n: np.array([c.pulls_mm[n] for c in nominal]) for n in sorted(cables)}

    def steps(law: PullLaw) -> list[tuple[dict, dict]]:
        if law == PullLaw():
            return [(dict(c.pulls_mm), dict(c.tensions_N)) for c in nominal]
        effective = {n: np.minimum(law.effective(p), limits.get(n, math.inf)).tolist() for n, p in given.items()}
        return [
            (c.pulls_mm | {n: e[i] for n, e in effective.items()}, dict(c.tensions_N)) for i, c in enumerate(nominal)
        ]

    return steps


def _model_points(model, points: _Points, steps):
    """The model's point for every measured one, and the sweep at ``steps``."""
    sweep = model(steps)
    at = sweep.points[points.configuration, points.disks]
    for name in set(points.cables.tolist()) - {""}:
        rows = points.cables == name
        at[rows] = sweep.holes[name][points.configuration[rows], points.disks[rows]]
    return at, sweep


def _comparison(xyz, points: _Points, nominal, law, pulled, model_points) -> tuple[Comparison, ModelSweep]:
    """Measured against the model's points (what _model_points returns)."""
    model, sweep = model_points
    return Comparison(
        law=law,
        measured=xyz,
        model=model,
        errors=np.linalg.norm(model - xyz, axis=1),
        configuration=points.configuration,
        kinds=points.kinds,
        disks=points.disks,
        configurations=nominal,
        tip_deflection_mm=np.asarray(sweep.deflection_mm, float),
        pulled=pulled,
    ), sweep


def compare(
    spec: Spec,
    measured: Measured,
    *,
    inputs: Inputs | None = None,
    register: bool = False,
    fit: bool = False,
) -> Report:
    """Compare measured points with the model, optionally registering and calibrating first.

    Every configuration of the file is solved through the one path (``Spec.sweep_steps``) at its
    pulls and tensions, with the cables the file does not give held by ``inputs`` (or free), the
    file's loads and friction.

    Parameters
    ----------
    spec : api.Spec
        The robot, its cables and loads (``Spec.of(robot, routing)`` for one cable).
    measured : measured.Measured
        The measured points (``load_measured(path, spec.names, ...)``).
    inputs : Inputs, optional
        The other cables' pulls and tensions, the model and its settings (default: the
        kinematic model, the other cables free).
    register : bool, optional
        Align the points rigidly with the model at their nominal inputs first: least squares
        over every point (``fit_registration``); with ``fit``, the transform is fitted with the
        law (re-registered at every trial) and the one reported is at the fitted model.
    fit : bool, optional
        Fit effective = max(0, scale * pull - offset) of the file's pulls by least squares
        (scipy); with the rod, the mu of every cable.

    Returns
    -------
    Report

    Raises
    ------
    InputError
        A disk outside the robot, a cable held here that the file gives, a tension column with
        the kinematic model, too few points to register, or more than MAX_ROD_PULLS
        configurations for the rod.
    UnreachablePullError
        A measured pull beyond the largest reachable pull.
    """
    inputs = inputs or Inputs()
    measured.check_disks(spec.robot.n)
    tensioned = [c for c in measured.columns if c.endswith("_tension_N")]
    if tensioned and inputs.model == "kinematic":  # said at the file's column, before any solve
        raise InputError(
            "the kinematic model has no forces: a tension column needs the mechanics model",
            source=measured.source,
            line=1,
            field=tensioned[0],
        )
    nominal = measured.with_held(inputs.held, inputs.tensions)
    pulled = measured.pulled if measured.columns == ("pull_mm",) else None
    what = "pulls" if pulled is not None else "configurations"
    if inputs.model != "kinematic" and (count := len(nominal)) > MAX_ROD_PULLS:
        raise InputError(
            f"{count:,} distinct {what}: the elastic rod is solved at each (about 25 ms, more with "
            f"fit); at most {MAX_ROD_PULLS} (the kinematic model takes any number)",
            source=measured.source,
            mentions=("fit",),
        )
    # the one-cable form in ascending pulls (its table and figure read so); others in file order
    order = np.arange(len(nominal))
    if pulled is not None:
        order = np.argsort([c.pulls_mm[pulled] for c in nominal], kind="stable")
    rank = np.empty(len(order), int)
    rank[order] = np.arange(len(order))
    nominal = tuple(nominal[i] for i in order.tolist())
    points = _stack(measured, rank)
    warnings = []
    if measured.ignored:
        many = "s" if len(measured.ignored) > 1 else ""
        warnings.append(f"{measured.source}:1: column{many} not read: {', '.join(measured.ignored)}")
    file_pulls = {input_cable(c, measured.pulled) for c in measured.columns}
    file_pulls = {n for n in file_pulls if n in nominal[0].pulls_mm}  # not the tensions
    rod = inputs.model != "kinematic"
    if fit and not rod and not file_pulls:  # the law would move nothing: its "fit" would be the start
        raise InputError(
            "fit calibrates the pull law of the file's pulls, and this file has no pull column "
            "(pull_mm or NAME_pull_mm)",
            source=measured.source,
            mentions=("fit",),
        )
    mu0 = float(next(c.friction for c in spec.cables if c.name == (measured.pulled or c.name))) if rod else None
    limits: dict = {}  # a fitted effective pull is held at the largest reachable one (kinematic)
    fit_spec = spec  # a fitted pull law replaces the file's own: it is solved with none
    if not rod:
        from ..kinematic.forward import max_pull

        limits = {c.name: max_pull(spec.robot, c.routing) for c in spec.cables if c.name in file_pulls}
        plain = tuple(
            replace(c, pull_scale=1.0, pull_offset_mm=0.0) if c.name in file_pulls else c for c in spec.cables
        )
        fit_spec = replace(spec, cables=plain)

    law_steps = _law_steps(nominal, file_pulls, limits)

    def at(law: PullLaw, mu: float | None = None, model_spec: Spec = spec):
        return _model_points(_model_of(model_spec, inputs, mu), points, law_steps(law))

    at_nominal = at(PullLaw())
    xyz = points.xyz
    registration = None
    if register:
        registration = fit_registration(xyz, at_nominal[0], measured.source)
        xyz = registration.apply(xyz)
        warnings += registration.warnings
    first, sweep = _comparison(xyz, points, nominal, PullLaw(), pulled, at_nominal)
    if rod:
        first = replace(first, friction=mu0)
    sweeps = {"nominal": sweep}
    fitted = None
    calibration = None
    if fit:  # calibrate's pull-law (or friction) case: the same engine, intervals and warnings
        from ..calibrate import Problem, calibrate, configuration_steps, measured_points, parse_fit
        from ..calibrate.report import calibration_document

        steps = configuration_steps(measured, inputs.held, inputs.tensions)
        parameters = parse_fit("mu" if rod else "pull_scale,pull_offset", spec, inputs.model, file_pulls)
        problem = Problem(
            spec,
            parameters,
            steps,
            measured_points(measured),
            inputs.model,
            inputs.elements if rod else None,
            inputs.unloading,
        )
        result = calibrate(problem, register=register)
        calibration = calibration_document(result, inputs.model)
        warnings += result.warnings
        values = [float(v) for v in result.values]  # an undetermined one stays at the file's value
        law, mu = (PullLaw(), values[0]) if rod else (PullLaw(*values), None)
        at_fit = at(law, mu, fit_spec)
        if register:
            registration = fit_registration(points.xyz, at_fit[0], measured.source)
            xyz = registration.apply(points.xyz)
        fitted, sweeps["fitted"] = _comparison(xyz, points, nominal, law, pulled, at_fit)
        if rod:
            fitted = replace(fitted, friction=mu)
    return Report(
        nominal=first,
        fitted=fitted,
        registration=registration,
        sweeps=sweeps,
        warnings=tuple(warnings),
        calibration=calibration,
    )


def comparison_rows(report: Report, measured: Measured) -> tuple[list[str], list[list]]:
    """The compare.csv table: the file's input columns of each point's row, then the point.

    Parameters
    ----------
    report : Report
    measured : measured.Measured
        What was compared (its input columns).

    Returns
    -------
    columns : list of str
        The header: the inputs (``pull_mm`` or ``NAME_pull_mm``, ``NAME_tension_N``), ``disk``,
        ``point`` ("backbone", "cable" or the cable whose hole it is), the measured point in the
        model frame, the model's, the error; with a fit, the effective pulls and the fitted model.
    rows : list of list
        One per measured point (backbone rows, then each cable's holes).
    """
    c = report.nominal
    names, _ = measured.input_table()
    per = [[input_value(k, name, measured.pulled) for name in names] for k in c.configurations]
    columns = [*names, "disk", "point", "x_mm", "y_mm", "z_mm", "model_x_mm", "model_y_mm", "model_z_mm", "error_mm"]
    numbers = [c.measured, c.model, c.errors[:, None]]
    if report.fitted is not None:
        pulls = [n for n in names if n.endswith("pull_mm")]
        effective = report.sweeps["fitted"].configurations
        per_fit = [[input_value(k, name, measured.pulled) for name in pulls] for k in effective]
        columns += [f"effective_{n}" for n in pulls]
        columns += ["fit_model_x_mm", "fit_model_y_mm", "fit_model_z_mm", "fit_error_mm"]
        numbers += [report.fitted.model, report.fitted.errors[:, None]]
    values = np.hstack(numbers).tolist()
    rows = []
    for i, (k, disk, kind) in enumerate(zip(c.configuration.tolist(), c.disks.tolist(), c.kinds.tolist(), strict=True)):
        row = [*per[k], disk, kind, *values[i][:7]]
        if report.fitted is not None:
            row += [*per_fit[k], *values[i][7:]]
        rows.append(row)
    return columns, rows
