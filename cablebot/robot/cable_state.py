"""What a solved shape says of each cable: how it is driven, its pull, tension and slack."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["CableState"]


@dataclass(frozen=True)
class CableState:
    """One cable in a solved shape, the same for both models.

    mode : "held" (at ``pull_mm``), "tension" (pulled with a given tension, rod model only) or
        "free".
    pull_mm : how much shorter its path is than unloaded (held: the pull given; free: None);
        for a cable with a pull law (Cable.pull_scale, pull_offset_mm), the given pull: the
        motor's reading (a tensioned cable's: the one that gives its path's pull).
    tension, segment_tensions : the motor's tension (segment 0's) and one per segment it passes
        (all equal without friction, else falling towards the tip when pulling), in
        ``tension_unit``; None in the kinematic model, which has no forces.
    slack_mm : held length minus path length (0 when taut); a free cable slides through the
        base: La minus its path, what it gives back at the base (negative: it is drawn out).
    friction : its mu at the holes (None in the kinematic model).
    last_disk : the disk it is fixed to: it passes disks 0..last_disk.
    tension_unit : "N", or "EI/mm^2" for a robot without E and backbone diameter; None without forces.
    effective_pull_mm : for a cable with a pull law, how much shorter its path is than unloaded,
        max(0, scale * pull_mm - offset); None without a law (it is ``pull_mm``) or when free.
    """

    mode: str
    pull_mm: float | None
    tension: float | None
    segment_tensions: tuple[float, ...] | None
    slack_mm: float
    friction: float | None = 0.0
    last_disk: int | None = None
    tension_unit: str | None = None
    effective_pull_mm: float | None = None

    @property
    def tension_N(self) -> float | None:  # noqa: N802 (the unit is part of the name)
        """The tension in newtons, or None (no forces, or a robot without E and diameter)."""
        return self.tension if self.tension_unit == "N" else None

    @property
    def segment_tensions_N(self) -> tuple[float, ...] | None:  # noqa: N802
        """The segment tensions in newtons, or None."""
        return self.segment_tensions if self.tension_unit == "N" else None
