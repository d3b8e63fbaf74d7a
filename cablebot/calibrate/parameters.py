"""What ``calibrate --fit`` can fit: each parameter a name, a unit, its value in a Spec, a scale and
bounds, and the new Spec it makes (``dataclasses.replace`` on the robot, the cables or the loads),
so that every solve of a calibration goes through ``Spec.sweep_steps``. Numpy only."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ..api.spec import Spec
from ..errors import InputError
from ..robot.cabling import LARGEST_FRICTION

__all__ = ["KINDS", "Parameter", "apply_parameters", "parse_fit"]

#: Every parameter name ``--fit`` takes, with its unit and whether it needs the elastic rod
#: (the kinematic model has no stiffness, friction or weight).
KINDS = {
    "E": ("MPa", True),
    "a": ("mm", False),
    "mu": ("", True),
    "pull_scale": ("", False),
    "pull_offset": ("mm", False),
    "tip_mass_g": ("g", True),
    "disk_mass_g": ("g", True),
}
#: Kinds that may name a cable (``mu:NAME``); without a name they set every cable to one value.
PER_CABLE = ("mu", "pull_scale", "pull_offset")
#: A gram under g m/s^2 weighs this many newtons.
_G_TO_N = 1e-3
#: The scale of a friction coefficient (a cable in a hole: 0.1 to 0.3), of a pull offset (mm)
#: and of a mass (g) when the file's own value is smaller: an interval wider than it says the
#: data do not fix the parameter.
_MU_SCALE, _OFFSET_SCALE_MM, _MASS_SCALE_G = 0.1, 1.0, 1.0
_OPTION = "option --fit"
#: What the kinematic model lacks for each parameter only the rod has.
_NEEDS_ROD = {"E": "a stiffness", "mu": "friction", "tip_mass_g": "a weight", "disk_mass_g": "a weight"}


@dataclass(frozen=True)
class Parameter:
    """One fitted quantity.

    name: as given to ``--fit`` (``E``, ``mu``, ``mu:s1a``, ``pull_offset:s2a``); kind: the name
    without its cable; cables: the cables it sets (every cable for ``mu``, ``pull_scale`` and
    ``pull_offset`` without a name); unit; initial: its value in the file; scale: its size (the
    least-squares scaling, and the width past which an interval says it is not determined);
    lower, upper: bounds the fit keeps to.
    """

    name: str
    kind: str
    cables: tuple[str, ...]
    unit: str
    initial: float
    scale: float
    lower: float
    upper: float

    @property
    def field(self) -> str:
        """Where the value goes in a routing file (``robot.E``, ``cables[i].friction``...), first cable."""
        return {
            "E": "robot.E",
            "a": "robot.a",
            "tip_mass_g": "loads.tip_force_N",
            "disk_mass_g": "loads.disk_mass_g",
        }.get(self.kind, "")

    @property
    def start(self) -> float:
        """Where the fit starts: the file's value, kept off a bound a derivative cannot see past
        (a friction of 0 is where the rod's friction branch begins)."""
        if self.kind == "mu":
            return max(self.initial, 0.05)
        return min(max(self.initial, self.lower), self.upper)


def _cable_parameter(kind: str, spec: Spec, cables: tuple[str, ...], name: str) -> Parameter:
    first = next(c for c in spec.cables if c.name == cables[0])
    unit = KINDS[kind][0]
    if kind == "mu":
        mu = float(first.friction)
        return Parameter(name, kind, cables, unit, mu, max(mu, _MU_SCALE), 0.0, LARGEST_FRICTION)
    if kind == "pull_scale":
        scale = float(first.pull_scale)
        return Parameter(name, kind, cables, unit, scale, scale, 1e-3 * scale, math.inf)
    offset = float(first.pull_offset_mm)
    return Parameter(name, kind, cables, unit, offset, max(abs(offset), _OFFSET_SCALE_MM), -math.inf, math.inf)


def _one(token: str, spec: Spec, model: str, held: tuple[str, ...]) -> Parameter:
    kind, _, cable = token.partition(":")
    if kind not in KINDS:
        raise InputError(f"{kind!r} is not a parameter calibrate fits ({', '.join(KINDS)})", field=_OPTION)
    unit, rod_only = KINDS[kind]
    if rod_only and model == "kinematic":
        raise InputError(
            f"{kind} is {_NEEDS_ROD[kind]}, which the kinematic equations lack: fit it with model mechanics",
            field=_OPTION,
            mentions=("model",),
        )
    if ":" in token:
        if kind not in PER_CABLE:
            raise InputError(f"{token!r}: {kind} is the robot's, not a cable's (give {kind})", field=_OPTION)
        if cable not in spec.names:
            raise InputError(f"{token!r}: no cable named {cable!r} (cables: {', '.join(spec.names)})", field=_OPTION)
        return _cable_parameter(kind, spec, (cable,), token)
    if kind in PER_CABLE:
        cables = tuple(spec.names) if kind == "mu" else held
        if not cables:
            raise InputError(f"{kind}: no cable is held at a pull in the measurements", field=_OPTION)
        return _cable_parameter(kind, spec, cables, token)
    robot, loads = spec.robot, spec.loads
    if kind == "E":
        if robot.E is None or robot.backbone_diameter is None:
            raise InputError(
                "fitting E needs the robot's E (MPa) and backbone_diameter (mm) to start from", field=_OPTION
            )
        return Parameter(token, kind, (), unit, robot.E, robot.E, 1e-3 * robot.E, 1e3 * robot.E)
    if kind == "a":
        a = robot.hole_radius_mm  # one radius is fitted: a tapered robot's list is refused
        upper = float(robot.disk_radii_mm.min()) if robot.disk_radii_mm is not None else math.inf
        return Parameter(token, kind, (), unit, a, a, 1e-3 * a, upper)
    if loads.gravity_m_s2 is None or not any(loads.gravity_m_s2):
        raise InputError(
            f"{kind} is a mass under the file's gravity, and this file has no loads.gravity_m_s2", field=_OPTION
        )
    mass = 0.0 if kind == "tip_mass_g" else loads.disk_mass_g
    return Parameter(token, kind, (), unit, mass, max(mass, _MASS_SCALE_G), 0.0, 1e6)


def parse_fit(text: str, spec: Spec, model: str, held=None) -> tuple[Parameter, ...]:
    """The parameters of ``--fit E,mu,pull_offset:s2a``, checked against the robot and the model.

    Parameters
    ----------
    text : str
        Comma-separated names (``E``, ``a``, ``mu[:NAME]``, ``pull_scale[:NAME]``,
        ``pull_offset[:NAME]``, ``tip_mass_g``, ``disk_mass_g``).
    spec : api.Spec
        The robot they belong to: their initial values are its.
    model : str
        "kinematic" or "mechanics".
    held : iterable of str, optional
        The cables held at a pull in some configuration: ``pull_scale`` and ``pull_offset``
        without a name are one value for these (a pull law changes nothing else). Default: every
        cable. ``mu`` without a name is every cable's.

    Returns
    -------
    tuple of Parameter
        In the order given.

    Raises
    ------
    InputError
        An unknown name or cable, a parameter the model does not have, one given twice or set
        twice for one cable, a mass without gravity, E for a robot without E, or a pull law
        when no cable is held (field ``option --fit``).
    """
    tokens = [t.strip() for t in text.split(",")]
    if not any(tokens) or not all(tokens):
        raise InputError(f"{text!r}: give parameters separated by commas (such as E,mu)", field=_OPTION)
    chosen = tuple(spec.names) if held is None else tuple(n for n in spec.names if n in set(held))
    parameters = [_one(t, spec, model, chosen) for t in tokens]
    seen: dict[tuple[str, str], str] = {}
    for p in parameters:
        for key in [(p.kind, c) for c in p.cables] or [(p.kind, "")]:
            if key in seen:
                raise InputError(f"{p.name} and {seen[key]} both set {'/'.join(filter(None, key))}", field=_OPTION)
            seen[key] = p.name
    return tuple(parameters)


def apply_parameters(spec: Spec, parameters: tuple[Parameter, ...], values) -> Spec:
    """The spec with the parameters at ``values``.

    Parameters
    ----------
    spec : api.Spec
    parameters : tuple of Parameter
    values : array_like, shape (len(parameters),)

    Returns
    -------
    api.Spec
        A new spec: the robot, cables (friction, pull law) and loads replaced as the parameters
        say. A cable's pull law is applied by the one path (``Spec.sweep_steps``).
    """
    robot, loads = spec.robot, spec.loads
    cables = {c.name: c for c in spec.cables}
    tip_mass = 0.0
    for p, value in zip(parameters, np.asarray(values, dtype=float).tolist(), strict=True):
        if p.kind == "E":
            robot = dataclasses.replace(robot, E=value)
        elif p.kind == "a":
            robot = dataclasses.replace(robot, a=value)
        elif p.kind == "tip_mass_g":
            tip_mass = value
        elif p.kind == "disk_mass_g":
            loads = dataclasses.replace(loads, disk_mass_g=value)
        elif p.kind == "mu":
            cables |= {n: dataclasses.replace(cables[n], friction=value) for n in p.cables}
        elif p.kind == "pull_scale":
            cables |= {n: dataclasses.replace(cables[n], pull_scale=value) for n in p.cables}
        else:
            cables |= {n: dataclasses.replace(cables[n], pull_offset_mm=value) for n in p.cables}
    if tip_mass:
        gravity = np.asarray(loads.gravity_m_s2, dtype=float)
        force = np.asarray(loads.tip_force_N or (0.0, 0.0, 0.0)) + gravity * tip_mass * _G_TO_N
        loads = dataclasses.replace(loads, tip_force_N=tuple(force.tolist()))
    return dataclasses.replace(spec, robot=robot, cables=tuple(cables[c.name] for c in spec.cables), loads=loads)
