"""JSON documents: summaries of results, made plain and refused if not finite."""

from __future__ import annotations

import json
import math

import numpy as np

from ..errors import CablebotError
from ..kinematics import Profile
from .tables import cable_holes


def profile_summary(profile, solve_time_s: float | None = None, cable_name: str = "cable") -> dict:
    """A JSON-ready summary of one profile (plain floats and lists): one cable or several."""
    holes = cable_holes(profile, cable_name)
    summary = {
        "tip_mm": profile.tip.tolist(),
        "tip_normal": profile.normals[-1].tolist(),
        "tip_deflection_mm": profile.deflection_mm,
        "tip_bend_deg": profile.tip_bend_deg,
        "points_mm": profile.points.tolist(),
        "normals": profile.normals.tolist(),
    }
    if hasattr(profile, "tension"):
        from ..rod.api import rod_summary

        first = next(iter(holes.values()))
        summary = {"pull_mm": profile.pull_mm, "model": "mechanics",
                   "elements_per_segment": profile.elements_per_segment, "tip_cable_mm": first[-1].tolist()
                   } | summary | {"tension": profile.tension, "tension_unit": profile.tension_unit,
                                  "energy": profile.energy, "energy_unit": profile.energy_unit,
                                  "cable_length_residual_mm": profile.length_residual_mm,
                                  "warnings": list(profile.warnings),
                                  "cable_mm": first.tolist()} | rod_summary(profile)
    elif isinstance(profile, Profile):
        summary = {"pull_mm": profile.pull_mm, "max_pull_mm": profile.max_pull_mm,
                   "cable_length_mm": float(np.linalg.norm(np.diff(profile.holes, axis=0), axis=1).sum()),
                   "tip_cable_mm": profile.holes[-1].tolist()} | summary | {
            "max_cable_residual_mm": profile.max_residual_mm,
            "newton_iterations": int(profile.iterations.max()), "warnings": list(profile.warnings),
            "cable_mm": profile.holes.tolist()}
    else:
        summary = {"pulls_mm": dict(profile.pulls_mm)} | summary | {
            "max_cable_residual_mm": profile.max_residual_mm,
            "slack_mm": dict(profile.slack_mm), "warnings": list(profile.warnings),
            "cables_mm": {name: h.tolist() for name, h in holes.items()}}
    if solve_time_s is not None:
        summary["solve_time_s"] = solve_time_s
    return summary


#: The version of the JSON documents' shape (docs/json-schema.md); raised when a key changes.
SCHEMA_VERSION = 1


def document(body: dict) -> dict:
    """A top-level JSON document: ``schema_version`` and ``cablebot_version`` first, then ``body``."""
    from .. import __version__

    return {"schema_version": SCHEMA_VERSION, "cablebot_version": __version__} | body


def _plain(value, where: str = ""):
    """``value`` with numpy values made plain Python; a NaN or infinity anywhere is an error that
    names its key (a result must never carry one into a document)."""
    if isinstance(value, dict):
        return {str(k): _plain(v, f"{where}.{k}" if where else str(k)) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v, f"{where}[{i}]") for i, v in enumerate(value)]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist(), where)
    if isinstance(value, (np.floating, np.integer, np.bool_)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        raise CablebotError(f"the result holds {value} at {where or 'the top'}: not written (a JSON document "
                            "holds finite numbers only)")
    if value is None or isinstance(value, (str, bool, int, float)):
        return value
    raise TypeError(f"cannot write {type(value).__name__} as JSON (at {where})")


def json_text(document) -> str:
    """JSON with numpy values made plain; NaN and infinities are refused (CablebotError)."""
    return json.dumps(_plain(document), indent=2, allow_nan=False) + "\n"
