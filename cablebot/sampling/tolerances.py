"""TOL.yaml: how much each quantity of a robot and its inputs varies (docs/tolerance.md).

A number is a normal distribution's standard deviation; ``[lo, hi]`` a uniform range; both are
deviations added to the file's value (friction ``[0.05, 0.2]`` on a frictionless file: mu from
0.05 to 0.2).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import yaml

from ..errors import InputError
from ..files.yaml_nodes import Reader

__all__ = ["GEOMETRY", "NAMES", "Tolerance", "load_tolerances"]

#: Every tolerance TOL.yaml takes, with what it varies (its unit).
NAMES = {
    "pull_mm": "every held cable's pull, mm",
    "tension_N": "every tensioned cable's tension, N",
    "E": "the backbone's Young's modulus, MPa",
    "backbone_diameter": "the backbone's diameter, mm",
    "friction": "every cable's friction coefficient",
    "a": "each disk's hole circle radius, mm",
    "hole_angle_deg": "each disk's holes turned, degrees",
    "spacing_mm": "each segment's length, mm",
}
#: The tolerances of each disk's geometry: they need per-disk geometry in the robot.
GEOMETRY = ("a", "hole_angle_deg", "spacing_mm")


@dataclass(frozen=True)
class Tolerance:
    """One line of TOL.yaml: a normal deviation (``sd``) or a uniform range (``low``, ``high``).

    Attributes
    ----------
    name : str
    sd : float or None
    low, high : float or None
    line : int or None
        Its line in the file, for errors.
    """

    name: str
    sd: float | None = None
    low: float | None = None
    high: float | None = None
    line: int | None = None

    @property
    def mean(self) -> float:
        """The deviation's mean (0 for a normal one)."""
        return 0.0 if self.sd is not None else 0.5 * (float(self.low) + float(self.high))  # type: ignore[arg-type]

    @property
    def variance(self) -> float:
        """The deviation's variance."""
        if self.sd is not None:
            return self.sd**2
        return (float(self.high) - float(self.low)) ** 2 / 12.0  # type: ignore[arg-type]

    def draw(self, rng, size: int):
        """``size`` deviations.

        Parameters
        ----------
        rng : numpy.random.Generator
        size : int

        Returns
        -------
        numpy.ndarray, shape (size,)
        """
        if self.sd is not None:
            return rng.normal(0.0, self.sd, size)
        return rng.uniform(self.low, self.high, size)

    def to_dict(self) -> dict:
        """The tolerance as the JSON document gives it.

        Returns
        -------
        dict
            ``{"sd": ...}`` or ``{"uniform": [lo, hi]}``.
        """
        return {"sd": self.sd} if self.sd is not None else {"uniform": [self.low, self.high]}


def load_tolerances(path: Path) -> tuple[Tolerance, ...]:
    """Read TOL.yaml.

    Parameters
    ----------
    path : pathlib.Path

    Returns
    -------
    tuple of Tolerance
        In the file's order.

    Raises
    ------
    InputError
        ``file:line: field: message`` for a missing file, an unknown name, a value that is not
        a positive number or a ``[lo, hi]`` range with lo < hi.
    """
    reader = Reader(path, str(path))
    top = reader.mapping(reader.compose("tolerances:"), "", ("tolerances",))
    if "tolerances" not in top:
        raise InputError(
            "missing (a tolerance file holds tolerances: mapping)", source=str(path), line=1, field="tolerances"
        )
    entries = reader.mapping(top["tolerances"][1], "tolerances", tuple(NAMES))
    if not entries:
        raise reader.error(top["tolerances"][1], "tolerances", "no tolerances given")
    out = []
    for name, (_, node) in entries.items():
        field = f"tolerances.{name}"
        line = node.start_mark.line + 1
        if isinstance(node, yaml.SequenceNode):
            values, _ = reader.numbers(node, field)
            if len(values) != 2 or not values[0] < values[1]:
                raise reader.error(node, field, "a uniform range is [lo, hi] with lo < hi")
            out.append(Tolerance(name, low=values[0], high=values[1], line=line))
        else:
            sd = reader.number(node, field)
            if sd <= 0:
                raise reader.error(node, field, f"{sd:g} is not a standard deviation (> 0)")
            out.append(Tolerance(name, sd=sd, line=line))
    return tuple(out)
