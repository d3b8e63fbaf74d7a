"""The kinematic model against the elastic rod at the same inputs: how far apart the two are."""

from __future__ import annotations

import numpy as np

from ..api.spec import Spec
from ..robot.model import Robot, Routing

__all__ = ["contrast", "contrast_steps"]


def contrast_steps(spec: Spec, steps: list[tuple[dict, dict]], elements: int | None = None):
    """Both models at each step (held pulls; no forces, which the kinematic model lacks).

    Parameters
    ----------
    spec : api.Spec
    steps : list of (dict, dict)
        (pulls_mm, tensions_N) by cable name; the tensions must be empty.
    elements : int, optional
        The rod's elements per segment.

    Returns
    -------
    kinematic, rods : api.Shapes
    rows : list of dict
        Per step: ``pulls_mm``, the largest distance between the two models' backbone points
        (``max_distance_mm``) and cable holes, the tip distance (``tip_distance_mm``), each in mm
        and as % of the kinematic tip deflection (``pct_of_deflection``), and the rod's tension
        of the first held cable (``tension``, ``tension_unit``).
    """
    kin = spec.sweep_steps(steps)
    rods = spec.sweep_steps(steps, "mechanics", elements=elements)
    rows = []
    for (pulls, _), k, rod in zip(steps, kin, rods, strict=True):
        deflection = k.deflection_mm
        backbone = float(np.linalg.norm(rod.points - k.points, axis=1).max())
        holes = max(float(np.linalg.norm(rod.holes[n] - k.holes[n], axis=1).max()) for n in k.holes)
        tip = float(np.linalg.norm(rod.tip - k.tip))

        def pct(value, deflection=deflection):
            return 100.0 * value / deflection if deflection > 1e-9 else None

        first = next(iter(pulls), spec.names[0])
        rows.append(
            {
                "pulls_mm": dict(pulls),
                "max_distance_mm": backbone,
                "max_hole_distance_mm": holes,
                "tip_distance_mm": tip,
                "kinematic_deflection_mm": deflection,
                "pct_of_deflection": pct(backbone),
                "hole_pct_of_deflection": pct(holes),
                "tip_pct_of_deflection": pct(tip),
                "tension": rod.cables[first].tension,
                "tension_unit": rod.tension_unit,
            }
        )
    return kin, rods, rows


def contrast(robot: Robot, routing: Routing, pulls_mm, elements_per_segment: int | None = None):
    """The kinematic model against the elastic rod at every pull of one cable.

    Parameters
    ----------
    robot : Robot
        The robot (lengths in mm).
    routing : Routing
        The cable's routing, n angles.
    pulls_mm : array_like, shape (P,)
        Pulls, mm (>= 0), in any order (they are sorted).
    elements_per_segment : int, optional
        Elements m per segment of the rod.

    Returns
    -------
    kinematic : list of Profile, length P
        The kinematic profiles at the sorted pulls.
    rods : list of RodProfile, length P
        The rod's shapes there.
    rows : list of dict, length P
        As ``contrast_steps``, with ``pull_mm`` for ``pulls_mm``.
    """
    from ..kinematic.forward import check_pulls

    pulls = np.sort(check_pulls(pulls_mm))
    kin, rods, rows = contrast_steps(
        Spec.of(robot, routing), [({"cable": float(p)}, {}) for p in pulls], elements_per_segment
    )
    rows = [{"pull_mm": r["pulls_mm"]["cable"]} | {k: v for k, v in r.items() if k != "pulls_mm"} for r in rows]
    from dataclasses import replace

    # the one-cable form of today's API: a rod's holes (n+1, 3), not {name: holes}
    return [s.native for s in kin], [replace(s.native, holes=s.holes["cable"]) for s in rods], rows
