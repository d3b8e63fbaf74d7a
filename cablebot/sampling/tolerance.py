"""Tolerance analysis: the spread of a robot's shape when its parameters and inputs vary
(``cablebot tolerance``, docs/tolerance.md).

Samples are drawn chunk by chunk, each chunk from its own seed spawned from the run's, and solved
through the one path; the statistics are taken over every solved sample. Each tolerance's share
of the tip's variance is first order: the squared central difference of the tip in its
parameters times their variances, over the sum of all of them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..api.spec import Spec
from ..errors import CablebotError, InputError
from ..parallel import Chunk, run_chunks, split
from .solving import failure_reason, solve_many
from .tolerances import Tolerance

__all__ = ["CHUNK", "Calibrated", "Parameter", "Study", "analyse", "plan", "solve_chunk"]

#: Samples a chunk, by model: fixed by the work, never by the workers, so that the same seed
#: gives the same samples however many run them.
CHUNK = {"kinematic": 2000, "mechanics": 50}
#: A central difference's step, in standard deviations of its parameter.
STEP_SD = 0.1
#: chi-square's 95% quantile with 3 degrees of freedom: the 95% ellipsoid of a normal tip.
CHI2_95_3 = 7.814727903251178
#: Failed samples listed by number in the JSON (all are in samples.csv).
LISTED_FAILURES = 20


@dataclass(frozen=True)
class Parameter:
    """One drawn quantity: ``column`` in samples.csv, from ``tolerance``, setting ``target``
    (``pull``, ``tension``, ``E``, ``backbone_diameter``, ``friction``, ``a``, ``hole_angle``,
    ``spacing``) of ``cable`` or of disk or segment ``index`` if any."""

    column: str
    tolerance: str
    target: str
    nominal: float
    cable: str | None = None
    lower: float = -np.inf
    index: int | None = None  # the disk (a, hole_angle) or segment (spacing, from 0) it sets


@dataclass(frozen=True)
class Calibrated:
    """Parameters fitted by ``calibrate``, drawn together from their multivariate normal."""

    parameters: tuple  # of calibrate.Parameter
    mean: tuple[float, ...]
    cov: tuple[tuple[float, ...], ...]


@dataclass(frozen=True)
class Study:
    """What a tolerance run varies about which inputs: everything a chunk needs (sent whole).

    Attributes
    ----------
    spec : Spec
    pulls, tensions : dict
        The nominal inputs by cable name.
    model : str
    elements : int or None
    tolerances : tuple of Tolerance
    parameters : tuple of Parameter
        The drawn quantities of ``tolerances``, in order.
    calibrated : Calibrated or None
    seed : int
    samples : int
    """

    spec: Spec
    pulls: dict
    tensions: dict
    model: str
    elements: int | None
    tolerances: tuple[Tolerance, ...]
    parameters: tuple[Parameter, ...]
    calibrated: Calibrated | None
    seed: int
    samples: int

    @property
    def columns(self) -> list[str]:
        """samples.csv's parameter columns: the tolerances' then the calibration's."""
        cal = [p.name for p in self.calibrated.parameters] if self.calibrated else []
        return [p.column for p in self.parameters] + cal

    @property
    def inputs_only(self) -> bool:
        """Whether only pulls and tensions vary: every sample is the same robot."""
        return self.calibrated is None and all(p.target in ("pull", "tension") for p in self.parameters)

    def by_tolerance(self) -> dict[str, list[int]]:
        """Each tolerance's columns (a calibrated parameter is its own).

        Returns
        -------
        dict of str to list of int
            Column indices by tolerance name.
        """
        out: dict[str, list[int]] = {}
        for j, name in enumerate([p.tolerance for p in self.parameters] + self.columns[len(self.parameters) :]):
            out.setdefault(name, []).append(j)
        return out

    def variances(self) -> np.ndarray:
        """Each column's variance.

        Returns
        -------
        numpy.ndarray, shape (columns,)
        """
        named = {t.name: t for t in self.tolerances}
        own = [named[p.tolerance].variance for p in self.parameters]
        cal = np.diag(np.asarray(self.calibrated.cov)).tolist() if self.calibrated else []
        return np.asarray(own + cal, dtype=float)

    def means(self) -> np.ndarray:
        """Each column's mean value.

        Returns
        -------
        numpy.ndarray, shape (columns,)
        """
        named = {t.name: t for t in self.tolerances}
        own = [p.nominal + named[p.tolerance].mean for p in self.parameters]
        cal = list(self.calibrated.mean) if self.calibrated else []
        return np.asarray(own + cal, dtype=float)

    def draw(self, chunk: Chunk) -> np.ndarray:
        """The chunk's samples, one row each (columns as ``columns``), from its own seed.

        Parameters
        ----------
        chunk : Chunk

        Returns
        -------
        numpy.ndarray, shape (chunk.size, len(columns))
        """
        rng = chunk.rng()
        named = {t.name: t for t in self.tolerances}
        parts = [p.nominal + named[p.tolerance].draw(rng, chunk.size) for p in self.parameters]
        table = np.column_stack(parts) if parts else np.empty((chunk.size, 0))
        if self.calibrated is not None:
            drawn = rng.multivariate_normal(
                np.asarray(self.calibrated.mean), np.asarray(self.calibrated.cov), chunk.size, method="eigh"
            )
            table = np.column_stack([table, drawn])
        return table

    def case(self, row) -> tuple[Spec, dict, dict]:
        """The spec and inputs of one sample.

        Parameters
        ----------
        row : array_like, shape (len(columns),)

        Returns
        -------
        spec : Spec
        pulls, tensions : dict

        Raises
        ------
        InputError
            A drawn value the robot or a cable does not take (a negative modulus, friction).
        """
        from ..robot.cabling import check_friction

        spec, pulls, tensions = self.spec, dict(self.pulls), dict(self.tensions)
        robot, cables = spec.robot, {c.name: c for c in spec.cables}
        values = np.asarray(row, dtype=float).tolist()
        geometry = {"a": robot.hole_radii_mm, "hole_angle": robot.hole_offsets_deg, "spacing": robot.segment_lengths_mm}
        changed: set[str] = set()
        for p, value in zip(self.parameters, values, strict=False):
            if value < p.lower:
                raise InputError(f"{p.column} = {value:g} is below {p.lower:g}", field=p.column)
            if p.target == "pull":
                pulls[p.cable] = value
            elif p.target == "tension":
                tensions[p.cable] = value
            elif p.target == "E":
                robot = dataclasses.replace(robot, E=value)
            elif p.target == "backbone_diameter":
                robot = dataclasses.replace(robot, backbone_diameter=value)
            elif p.target == "friction" and p.cable is not None:
                cables[p.cable] = dataclasses.replace(cables[p.cable], friction=check_friction(value, p.column))
            elif p.target in geometry and p.index is not None:
                geometry[p.target][p.index] = value
                changed.add(p.target)
        if changed:  # per-disk geometry: each disk's own hole circle and offset, each segment's length
            fields = {"a": "a", "hole_angle": "hole_offset_deg", "spacing": "spacing_mm"}
            given: dict[str, Any] = {fields[t]: tuple(geometry[t].tolist()) for t in changed}
            if "spacing" in changed:
                given["L0"] = None  # the new segments' total
            try:
                robot = dataclasses.replace(robot, **given)
            except InputError as e:
                raise InputError(f"the drawn robot: {e}", field="robot") from None
        spec = dataclasses.replace(spec, robot=robot, cables=tuple(cables[c.name] for c in spec.cables))
        if self.calibrated is not None:
            from ..calibrate import apply_parameters

            spec = apply_parameters(spec, self.calibrated.parameters, values[len(self.parameters) :])
        return spec, pulls, tensions


def plan(
    spec: Spec,
    pulls: dict,
    tensions: dict,
    model: str,
    elements: int | None,
    tolerances: tuple[Tolerance, ...],
    samples: int,
    seed: int,
    calibrated: Calibrated | None = None,
) -> Study:
    """The drawn quantities of each tolerance, checked against the robot and the model.

    Parameters
    ----------
    spec : Spec
    pulls, tensions : dict
        Nominal inputs by cable name.
    model : str
    elements : int or None
    tolerances : tuple of Tolerance
    samples, seed : int
    calibrated : Calibrated, optional

    Returns
    -------
    Study

    Raises
    ------
    InputError
        A tolerance on something the file or model lacks (pull_mm without held cables, E with
        the kinematic model...), or one a calibrated parameter also sets.
    """

    def refuse(t: Tolerance, why: str) -> InputError:
        return InputError(why, line=t.line, field=f"tolerances.{t.name}")

    robot = spec.robot
    out: list[Parameter] = []
    for t in tolerances:
        if t.name == "a":
            out += [
                Parameter(f"a_{k}_mm", t.name, "a", float(v), None, 0.0, k) for k, v in enumerate(robot.hole_radii_mm)
            ]
        elif t.name == "hole_angle_deg":
            out += [
                Parameter(f"hole_angle_{k}_deg", t.name, "hole_angle", float(v), None, -np.inf, k)
                for k, v in enumerate(robot.hole_offsets_deg)
            ]
        elif t.name == "spacing_mm":
            out += [
                Parameter(f"spacing_{j + 1}_mm", t.name, "spacing", float(v), None, 0.0, j)
                for j, v in enumerate(robot.segment_lengths_mm)
            ]
        elif t.name == "pull_mm":
            if not pulls:
                raise refuse(t, "no cable is held at a pull (give -d)")
            out += [Parameter(f"{n}_pull_mm", t.name, "pull", v, n, 0.0) for n, v in pulls.items()]
        elif t.name == "tension_N":
            if not tensions:
                raise refuse(t, "no cable is pulled with a tension (give -t)")
            out += [Parameter(f"{n}_tension_N", t.name, "tension", v, n, 0.0) for n, v in tensions.items()]
        else:
            if model == "kinematic":
                raise refuse(t, f"the kinematic model has no {t.name}: it needs --model mechanics")
            if t.name == "friction":
                out += [
                    Parameter(f"{c.name}_friction", t.name, "friction", c.friction, c.name, 0.0) for c in spec.cables
                ]
            else:
                value = getattr(robot, t.name)
                if value is None:
                    raise refuse(t, f"the robot gives no {t.name} (robot.{t.name} in the routing file)")
                column = "E_MPa" if t.name == "E" else "backbone_diameter_mm"
                out.append(Parameter(column, t.name, t.name, float(value), None, 0.0))
    if calibrated is not None:
        mine = {p.tolerance for p in out}
        for p in calibrated.parameters:
            if p.kind in mine or (p.kind == "mu" and "friction" in mine):
                raise InputError(f"{p.name} is both in the tolerances and in the calibration", field="calibration")
    return Study(
        spec, dict(pulls), dict(tensions), model, elements, tuple(tolerances), tuple(out), calibrated, seed, samples
    )


@dataclass
class ChunkResult:
    """A chunk's samples, their disk points (NaN where failed) and why each failed (None: solved)."""

    values: np.ndarray
    points: np.ndarray
    reasons: list = field(default_factory=list)


def solve_chunk(task: tuple[Study, Chunk]) -> ChunkResult:
    """One chunk of a tolerance run: its samples drawn from its seed and solved (module-level:
    the workers call it by name).

    Parameters
    ----------
    task : (Study, Chunk)

    Returns
    -------
    ChunkResult
    """
    study, chunk = task
    values = study.draw(chunk)
    friction = any(c.friction > 0 for c in study.spec.cables)
    if study.inputs_only and (study.model == "kinematic" or not friction):
        steps, bad = [], []
        for i, row in enumerate(values):
            try:
                _, pulls, tensions = study.case(row)
            except InputError as e:
                bad.append((i, failure_reason(e)))
                pulls, tensions = dict(study.pulls), dict(study.tensions)
            steps.append((pulls, tensions))
        good = [i for i in range(len(steps)) if i not in {j for j, _ in bad}]
        points = np.full((chunk.size, study.spec.robot.n + 1, 3), np.nan)
        reasons: list = [None] * chunk.size
        solved, why = solve_many(study.spec, [steps[i] for i in good], study.model, study.elements, batch=True)
        points[good] = solved
        for k, i in enumerate(good):
            reasons[i] = why[k]
        for i, text in bad:
            reasons[i] = text
        return ChunkResult(values, points, reasons)
    points = np.full((chunk.size, study.spec.robot.n + 1, 3), np.nan)
    reasons = [None] * chunk.size
    for i, row in enumerate(values):
        try:
            spec, pulls, tensions = study.case(row)
        except InputError as e:
            reasons[i] = failure_reason(e)
            continue
        one, why = solve_many(spec, [(pulls, tensions)], study.model, study.elements, batch=False)
        points[i], reasons[i] = one[0], why[0]
    return ChunkResult(values, points, reasons)


def _tip(study: Study, row) -> np.ndarray:
    spec, pulls, tensions = study.case(row)
    return spec.sweep_steps([(pulls, tensions)], study.model, elements=study.elements)[0].points[-1]


def _tip_or_none(study: Study, row) -> np.ndarray | None:
    # a step past a limit the file does not state (the largest reachable pull) gives no tip
    try:
        return _tip(study, row)
    except CablebotError:
        return None


def sensitivities(study: Study) -> np.ndarray:
    """d tip / d parameter at the parameters' means, by central differences through the one path.

    Parameters
    ----------
    study : Study

    Returns
    -------
    numpy.ndarray, shape (len(columns), 3)
        mm per unit of each parameter.

    Raises
    ------
    CablebotError
        Neither side of a parameter's mean solves (or the means themselves do not).
    """
    means, sds = study.means(), np.sqrt(study.variances())
    lowers = [p.lower for p in study.parameters] + [-np.inf] * (len(means) - len(study.parameters))
    out = np.zeros((len(means), 3))
    for j in range(len(means)):
        h = STEP_SD * sds[j]
        low, high = max(means[j] - h, lowers[j]), means[j] + h  # one-sided at a bound (a pull of 0)
        rows = np.tile(means, (2, 1))
        rows[0, j], rows[1, j] = low, high
        tip_low, tip_high = _tip_or_none(study, rows[0]), _tip_or_none(study, rows[1])
        if tip_low is None or tip_high is None:  # one-sided on the side that solves
            tip_mean = _tip(study, means)  # the means themselves must solve
            if tip_high is None:
                tip_high, high = tip_mean, means[j]
            if tip_low is None:
                tip_low, low = tip_mean, means[j]
            if high == low:
                raise CablebotError(f"no sensitivity to {study.columns[j]}: neither side of its mean solves")
        out[j] = (tip_high - tip_low) / (high - low)
    return out


def analyse(study: Study, workers: int = 1, scheduler: str | None = None, progress=None) -> dict:
    """Draw, solve and summarise: everything tolerance.json, samples.csv and bands.csv hold.

    Parameters
    ----------
    study : Study
    workers : int, optional
    scheduler : str, optional
    progress : callable, optional

    Returns
    -------
    dict
        ``nominal`` (disk points), ``values`` (S, P), ``points`` (S, n + 1, 3), ``reasons``,
        and ``document``: the JSON body (docs/json-schema.md).

    Raises
    ------
    CablebotError
        Fewer than two samples solved (InputError); or as the nominal solve raises.
    """
    nominal = study.spec.sweep_steps([(study.pulls, study.tensions)], study.model, elements=study.elements)[0]
    chunks = split(study.samples, CHUNK[study.model], study.seed)
    results = run_chunks(solve_chunk, [(study, c) for c in chunks], workers, scheduler, progress)
    values = np.concatenate([r.values for r in results])
    points = np.concatenate([r.points for r in results])
    reasons = [x for r in results for x in r.reasons]
    ok = np.array([r is None for r in reasons])
    if ok.sum() < 2:  # the drawn values are what failed: the tolerances are too wide for the robot
        solved = "no sample" if not ok.any() else "one sample"
        raise InputError(
            f"{solved} of {len(ok)} solved ({_reason_counts(reasons)} failed): a spread needs two; are the "
            "tolerances wider than the robot takes?",
            field="tolerances",
        )
    jac = sensitivities(study)
    document = summary(study, nominal.points, points[ok], jac, reasons)
    return {"nominal": nominal.points, "values": values, "points": points, "reasons": reasons, "document": document}


def _reason_counts(reasons: list) -> str:
    counts = _kinds(reasons)
    return ", ".join(f"{n} {k}" for k, n in counts.items())


def _kinds(reasons: list) -> dict[str, int]:
    counts: dict[str, int] = {}
    for r in reasons:
        if r is not None:
            kind = r.split(":", 1)[0]
            counts[kind] = counts.get(kind, 0) + 1
    return counts


def summary(study: Study, nominal: np.ndarray, points: np.ndarray, jac: np.ndarray, reasons: list) -> dict:
    """The tolerance document's body from the solved samples' disk points.

    Parameters
    ----------
    study : Study
    nominal : numpy.ndarray, shape (n + 1, 3)
    points : numpy.ndarray, shape (M, n + 1, 3)
        The solved samples only.
    jac : numpy.ndarray, shape (P, 3)
    reasons : list of str or None
        Every sample's.

    Returns
    -------
    dict
    """
    tips = points[:, -1, :]
    count = len(tips)
    cov = np.cov(tips, rowvar=False, ddof=1) if count > 1 else np.zeros((3, 3))
    eigenvalues, axes = np.linalg.eigh(cov)
    eigenvalues = np.clip(eigenvalues, 0.0, None)
    parts = (jac**2).sum(axis=1) * study.variances()
    shares = {}
    total = 0.0
    for name, columns in study.by_tolerance().items():
        shares[name] = float(parts[columns].sum())
        total += shares[name]
    shares = {k: (v / total if total > 0 else 0.0) for k, v in shares.items()}
    distance = np.linalg.norm(points - nominal[None], axis=2)
    disks = []
    for k in range(points.shape[1]):
        xyz = points[:, k, :]
        disks.append(
            {
                "disk": k,
                "mean_mm": xyz.mean(axis=0),
                "sd_mm": xyz.std(axis=0, ddof=1) if count > 1 else np.zeros(3),
                "p2_5_mm": np.percentile(xyz, 2.5, axis=0),
                "p97_5_mm": np.percentile(xyz, 97.5, axis=0),
                "distance_mm": {
                    "mean": float(distance[:, k].mean()),
                    "sd": float(distance[:, k].std(ddof=1)) if count > 1 else 0.0,
                    "p2_5": float(np.percentile(distance[:, k], 2.5)),
                    "p97_5": float(np.percentile(distance[:, k], 97.5)),
                },
            }
        )
    failed = [(i, r) for i, r in enumerate(reasons) if r is not None]
    return {
        "model": study.model,
        "seed": study.seed,
        "tolerances": {t.name: t.to_dict() for t in study.tolerances},
        "calibrated": [p.name for p in study.calibrated.parameters] if study.calibrated else [],
        "nominal_tip_mm": nominal[-1],
        "tip_mean_mm": tips.mean(axis=0),
        "tip_sd_mm": np.sqrt(np.diag(cov)),
        "tip_cov_mm2": cov,
        "tip_ellipsoid_mm": {
            "confidence": 0.95,
            "semi_axes_mm": np.sqrt(CHI2_95_3 * eigenvalues),
            "axes": axes.T,
        },
        "shares": shares,
        "sensitivities": {c: jac[j] for j, c in enumerate(study.columns)},
        "samples": len(reasons),
        "solved": count,
        "failed": {
            "count": len(failed),
            "reasons": _kinds(reasons),
            "first": [{"sample": i, "reason": r} for i, r in failed[:LISTED_FAILURES]],
        },
        "disks": disks,
    }
