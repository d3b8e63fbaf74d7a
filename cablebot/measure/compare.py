"""Model against measurement: errors as the paper reports them, a rigid registration of camera
coordinates, and a calibration of the effective pull (what the model leaves out: cable
clearance, friction and stretch, lumped into effective = max(0, scale * pull - offset))."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..api.spec import Spec
from ..errors import InputError, UnreachablePullError
from .measured import Measured
from .registration import Registration, fit_registration, rigid_transform

__all__ = [
    "Comparison",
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
#: The largest friction coefficient a fit tries (a cable in a hole: 0.1 to 0.3; 2 is far past).
_MAX_MU = 2.0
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

    measured: (K, 3) every measured point (backbone points, then cable holes when given), in
    the model frame; model: (K, 3) the model's matching points; errors: (K,) distances, mm;
    pulls_mm: (K,) nominal pull of each point; kinds: (K,) "backbone" or "cable"; disks (K,);
    tip_deflection_mm: {nominal pull: the model's tip deflection there}; friction: the rod
    model's mu at the holes (None for the kinematic model).
    """

    law: PullLaw
    measured: np.ndarray
    model: np.ndarray
    errors: np.ndarray
    pulls_mm: np.ndarray
    kinds: np.ndarray
    disks: np.ndarray
    tip_deflection_mm: dict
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
        """Largest tip deflection of the model over the nominal pulls, mm."""
        return max(self.tip_deflection_mm.values())

    @property
    def max_error_pct_deflection(self) -> float | None:
        """The paper's figure of merit: largest error as a share of the largest tip deflection."""
        d = self.max_deflection_mm
        return 100.0 * self.max_error_mm / d if d > _NO_DEFLECTION_MM else None

    def per_pull(self) -> list[dict]:
        """The errors pull by pull.

        Returns
        -------
        list of dict
            One per nominal pull, ascending: errors and tip deflection, mm, and the error in % of it.
        """
        # grouped in one pass: a mask per pull was pulls x points work (1e10 at 100,000 points)
        pulls, group = np.unique(self.pulls_mm, return_inverse=True)
        points = np.bincount(group, minlength=len(pulls))
        largest = np.zeros(len(pulls))
        np.maximum.at(largest, group, self.errors)
        rms = np.sqrt(np.bincount(group, self.errors**2, minlength=len(pulls)) / points)
        rows = []
        for pull, k, e_max, e_rms in zip(pulls.tolist(), points.tolist(), largest.tolist(), rms.tolist(), strict=True):
            d = self.tip_deflection_mm[pull]
            rows.append(
                {
                    "pull_mm": pull,
                    "points": k,
                    "max_error_mm": e_max,
                    "rms_error_mm": e_rms,
                    "tip_deflection_mm": d,
                    "max_error_pct_deflection": 100.0 * e_max / d if d > _NO_DEFLECTION_MM else None,
                }
            )
        return rows

    def drawn(self, pulls: int = DRAWN_PULLS, points: int = DRAWN_POINTS) -> tuple[np.ndarray, np.ndarray, str]:
        """What the compare figure draws of many pulls and points: the pulls evenly spread, and
        at most ``points`` of their points, an even share of every disk's (a plain stride over the
        rows can fall on one disk: files list each pull's disks in turn).

        Parameters
        ----------
        pulls, points : int, optional
            The most pulls and points drawn.

        Returns
        -------
        pulls : numpy.ndarray of int, shape (p,)
            Indices into the sorted distinct pulls (the order of the report's sweeps).
        points : numpy.ndarray of int, shape (k,)
            Indices of the points drawn.
        note : str
            What was left out, for the figure's caption; "" when everything is drawn.
        """
        distinct = np.unique(self.pulls_mm)
        chosen = evenly(len(distinct), pulls)
        rows = np.flatnonzero(np.isin(np.searchsorted(distinct, self.pulls_mm), chosen))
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
        return (
            chosen,
            rows,
            (
                f"drawn: {len(chosen):,} of {len(distinct):,} pulls, {len(rows):,} of "
                f"{len(self.errors):,} points (errors over all)"
            ),
        )

    def summary(self) -> dict:
        """The comparison, JSON-ready.

        Returns
        -------
        dict
            The overall errors and deflection (mm), the figure of merit, ``points``, ``pulls``.
        """
        return {
            "max_error_mm": self.max_error_mm,
            "rms_error_mm": self.rms_error_mm,
            "max_deflection_mm": self.max_deflection_mm,
            "max_error_pct_deflection": self.max_error_pct_deflection,
            "points": int(len(self.errors)),
            "pulls": self.per_pull(),
        }


@dataclass(frozen=True)
class Report:
    """``nominal``: the model at the pulls as measured; ``fitted``: at the calibrated pull law
    (with --fit), else None; ``registration``: the camera transform (with --register), else None."""

    nominal: Comparison
    fitted: Comparison | None
    registration: Registration | None
    sweeps: dict


def _stack(measured: Measured) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Every measured point with its pull, disk and kind: backbone rows, then cable rows."""
    points, pulls, disks = [measured.points], [measured.pulls_mm], [measured.disks]
    kinds = [np.full(len(measured.disks), "backbone")]
    if measured.cable is not None:
        points.append(measured.cable)
        pulls.append(measured.pulls_mm)
        disks.append(measured.disks)
        kinds.append(np.full(len(measured.disks), "cable"))
    return np.concatenate(points), np.concatenate(pulls), np.concatenate(disks), np.concatenate(kinds)


@dataclass(frozen=True)
class Inputs:
    """What compare holds fixed besides the measured cable's pull: the other cables held at a
    pull or pulled with a tension (the rest free), the model and its settings."""

    held: dict = field(default_factory=dict)
    tensions: dict = field(default_factory=dict)
    model: str = "kinematic"
    elements: int | None = None
    unloading: bool = False


class ModelSweep:
    """The model's shapes at the measured cable's distinct pulls: points and the holes of
    ``hole_cable`` (P, n+1, 3) mm, deflection_mm (P,), pulls_mm (P,), ``profile(i)``."""

    def __init__(self, pulls_mm: np.ndarray, shapes, hole_cable: str) -> None:
        self.pulls_mm, self.shapes = pulls_mm, shapes
        self.points = shapes.points
        self.holes = shapes.holes[hole_cable]
        self.deflection_mm = shapes.deflection_mm

    def __len__(self) -> int:
        return len(self.shapes)

    def profile(self, i: int):
        """The i-th pull's shape.

        Parameters
        ----------
        i : int

        Returns
        -------
        api.Shape
        """
        return self.shapes[i]


def _model_of(spec: Spec, cable: str, inputs: Inputs, friction: float | None = None):
    """The model compare uses: the measured cable's pulls (P,) -> ModelSweep, through the one
    path (Spec.sweep_steps) with the other cables held or tensioned and the file's loads. The
    measured hole columns are the measured cable's, or those of a cable named ``cable``."""
    hole_cable = "cable" if "cable" in spec.names else cable
    branch = "unloading" if inputs.unloading else "loading"

    def model(pulls):
        steps = [(inputs.held | {cable: float(p)}, inputs.tensions) for p in pulls]
        shapes = spec.sweep_steps(
            steps,
            inputs.model,
            friction,
            [branch] * len(steps),
            inputs.elements if inputs.model != "kinematic" else None,
        )
        return ModelSweep(np.asarray(pulls, dtype=float), shapes, hole_cable)

    return model


def _model_points(model, pulls, disks, kinds, law: PullLaw, limit: float):
    """The model's point for every measured one, and the sweep at the distinct effective pulls
    (a calibrated effective pull is held at the largest reachable one)."""
    nominal = np.unique(pulls)
    effective = np.minimum(law.effective(nominal), limit)
    sweep = model(effective)
    row = np.searchsorted(nominal, pulls)
    model = np.where((kinds == "cable")[:, None], sweep.holes[row, disks], sweep.points[row, disks])
    deflection = dict(zip(nominal.tolist(), sweep.deflection_mm.tolist(), strict=True))
    return model, deflection, sweep


def _comparison(measured_xyz, pulls, disks, kinds, law, model_points):
    """Measured against the model's points (what _model_points returns for ``law``)."""
    model, deflection, sweep = model_points
    errors = np.linalg.norm(model - measured_xyz, axis=1)
    return Comparison(
        law=law,
        measured=measured_xyz,
        model=model,
        errors=errors,
        pulls_mm=pulls,
        kinds=kinds,
        disks=disks,
        tip_deflection_mm=deflection,
    ), sweep


def compare(
    spec: Spec,
    measured: Measured,
    *,
    cable: str | None = None,
    inputs: Inputs | None = None,
    register: bool = False,
    fit: bool = False,
) -> Report:
    """Compare measured points with the model, optionally registering and calibrating first.

    Parameters
    ----------
    spec : api.Spec
        The robot, its cables and loads (``Spec.of(robot, routing)`` for one cable).
    measured : measured.Measured
        The measured points, at pulls of ``cable``.
    cable : str, optional
        The measured (pulled) cable; default the only one.
    inputs : Inputs, optional
        The other cables' pulls and tensions, the model and its settings (default: the
        kinematic model, the other cables free).
    register : bool, optional
        Align the points rigidly with the model at their nominal pulls first (on the zero-pull
        points when they fix it, else on all).
    fit : bool, optional
        Fit effective = max(0, scale * pull - offset) by least squares (scipy); with the rod, mu.

    Returns
    -------
    Report

    Raises
    ------
    InputError
        A disk outside the robot, too few points to register, several cables and none named, or
        more than MAX_ROD_PULLS distinct pulls for the rod.
    UnreachablePullError
        A measured pull beyond the largest reachable pull.
    """
    inputs = inputs or Inputs()
    if cable is None:
        if len(spec.cables) > 1:
            raise InputError(f"name the measured cable (cables: {', '.join(spec.names)})", field="cable")
        cable = spec.names[0]
    measured.check_disks(spec.robot.n)
    if inputs.model != "kinematic":
        if (count := len(np.unique(measured.pulls_mm))) > MAX_ROD_PULLS:
            raise InputError(
                f"{count:,} distinct pulls: the elastic rod is solved at each (about 25 ms, more with "
                f"fit); at most {MAX_ROD_PULLS} (the kinematic model takes any number)",
                source=measured.source,
                mentions=("fit",),
            )
        return _compare_rod(spec, cable, inputs, measured, register, fit)
    from ..kinematic.forward import max_pull

    model = _model_of(spec, cable, inputs)
    measured_cable = next(c for c in spec.cables if c.name == cable)
    # the largest measured pull: the file's pull law, if any, applies to the pulls solved
    limit = measured_cable.given_pull(max_pull(spec.robot, measured_cable.routing))
    if measured.pulls_mm.max() > limit:
        raise UnreachablePullError(float(measured.pulls_mm.max()), limit)
    xyz, pulls, disks, kinds = _stack(measured)
    at_nominal = _model_points(model, pulls, disks, kinds, PullLaw(), limit)
    registration = None
    if register:
        registration = fit_registration(xyz, pulls, at_nominal[0], measured.source)
        xyz = registration.apply(xyz)
    nominal, sweep = _comparison(xyz, pulls, disks, kinds, PullLaw(), at_nominal)
    sweeps = {"nominal": sweep}
    fitted = None
    if fit:
        from scipy.optimize import least_squares

        def residuals(params):
            points, _, _ = _model_points(model, pulls, disks, kinds, PullLaw(*params), limit)
            return (points - xyz).ravel()

        result = least_squares(
            residuals,
            x0=[1.0, 0.0],
            bounds=([1e-6, -np.inf], [np.inf, np.inf]),
            x_scale=[0.1, 1.0],
            xtol=1e-12,
            ftol=1e-12,
            gtol=1e-12,
        )
        law = PullLaw(*result.x)
        fitted, sweeps["fitted"] = _comparison(
            xyz, pulls, disks, kinds, law, _model_points(model, pulls, disks, kinds, law, limit)
        )
    return Report(nominal=nominal, fitted=fitted, registration=registration, sweeps=sweeps)


def _compare_rod(spec: Spec, cable: str, inputs: Inputs, measured: Measured, register: bool, fit: bool) -> Report:
    """compare() with the elastic rod: at the cables' own friction and, with ``fit``, at the mu
    (of every cable) that fits the measured points best (least squares, scipy, 0 <= mu <= 2)."""
    xyz, pulls, disks, kinds = _stack(measured)
    mu0 = float(next(c.friction for c in spec.cables if c.name == cable))

    def at(mu: float | None):
        return _model_points(_model_of(spec, cable, inputs, mu), pulls, disks, kinds, PullLaw(), math.inf)

    at_nominal = at(None)
    registration = fit_registration(xyz, pulls, at_nominal[0], measured.source) if register else None
    if registration is not None:
        xyz = registration.apply(xyz)
    nominal, sweep = _comparison(xyz, pulls, disks, kinds, PullLaw(), at_nominal)
    nominal = replace(nominal, friction=mu0)
    sweeps = {"nominal": sweep}
    fitted = None
    if fit:
        from scipy.optimize import least_squares

        result = least_squares(
            lambda x: (at(float(x[0]))[0] - xyz).ravel(),
            x0=[max(mu0, 0.05)],
            bounds=([0.0], [_MAX_MU]),
            x_scale=[0.1],
            xtol=1e-10,
            ftol=1e-12,
            gtol=1e-12,
        )
        mu = float(result.x[0])
        fitted, sweeps["fitted"] = _comparison(xyz, pulls, disks, kinds, PullLaw(), at(mu))
        fitted = replace(fitted, friction=mu)
    return Report(nominal=nominal, fitted=fitted, registration=registration, sweeps=sweeps)


def comparison_rows(report: Report) -> tuple[list[str], np.ndarray, np.ndarray]:
    """The compare.csv table.

    Parameters
    ----------
    report : Report

    Returns
    -------
    columns : list of str
        The header.
    values : numpy.ndarray, shape (K, c)
        The numeric columns (mm, and the disk index).
    kinds : numpy.ndarray, shape (K,)
        "backbone" or "cable" for every row.
    """
    c = report.nominal
    columns = ["pull_mm", "disk", "point", "x_mm", "y_mm", "z_mm", "model_x_mm", "model_y_mm", "model_z_mm", "error_mm"]
    parts = [c.pulls_mm[:, None], c.disks[:, None], c.measured, c.model, c.errors[:, None]]
    if report.fitted is not None:
        columns += ["effective_pull_mm", "fit_model_x_mm", "fit_model_y_mm", "fit_model_z_mm", "fit_error_mm"]
        parts += [report.fitted.law.effective(c.pulls_mm)[:, None], report.fitted.model, report.fitted.errors[:, None]]
    return columns, np.hstack(parts), c.kinds
