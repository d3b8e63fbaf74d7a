"""JSON documents: summaries of results, made plain and refused if not finite."""

from __future__ import annotations

import math

import numpy as np

from ..errors import CablebotError
from ..kinematic.forward import Profile
from .tables import cable_holes


def _cable_entries(profile, pulls_mm: dict, cable_name: str = "cable") -> dict:
    """The ``cables`` object of a profile document, one shape for every model and cable count:
    {name: {mode, pull_mm, slack_mm, tension, segment_tensions, tension_unit, tension_N,
    segment_tensions_N, friction, holes_mm}}. mode is "held" (at pull_mm), "tension" (pulled with
    a given tension, rod only) or "free"; the tension keys are None where the model has no forces
    (the kinematic model), tension_N and segment_tensions_N also for a rod without E and
    diameter; tension is the motor's (segment 0's), friction the cable's mu at the holes."""
    holes = cable_holes(profile, cable_name)
    slack = dict(getattr(profile, "slack_mm", None) or {})
    states = getattr(profile, "cables", None) if hasattr(profile, "tension") else None
    unit = getattr(profile, "tension_unit", None)
    entries = {}
    for name, h in holes.items():
        state = (states or {}).get(name)
        if state is not None:  # the rod
            tensions = list(state.segment_tensions)
            entry = {
                "mode": state.mode,
                "pull_mm": state.pull_mm,
                "slack_mm": state.slack_mm,
                "tension": state.tension,
                "segment_tensions": tensions,
                "tension_unit": unit,
                "tension_N": state.tension if unit == "N" else None,
                "segment_tensions_N": tensions if unit == "N" else None,
                "friction": state.friction,
            }
        else:
            held = pulls_mm.get(name)
            entry = {
                "mode": "free" if held is None else "held",
                "pull_mm": held,
                "slack_mm": slack.get(name, 0.0),
                "tension": None,
                "segment_tensions": None,
                "tension_unit": None,
                "tension_N": None,
                "segment_tensions_N": None,
                "friction": None,
            }
        entries[name] = entry | {"holes_mm": h}
    return entries


def profile_summary(profile, pulls_mm: dict | None = None, cable_name: str = "cable") -> dict:
    """The body of a profile document (``solve --json``): the same keys for every model.

    Parameters
    ----------
    profile : Profile, cables.CablesProfile or RodProfile
        The shape.
    pulls_mm : dict of str to float, optional
        The pulls, mm (default the profile's own).
    cable_name : str, optional
        The name of a one-cable profile's cable.

    Returns
    -------
    dict
        See docs/json-schema.md (points mm, normals, holes mm, tensions in their unit).
    """
    if pulls_mm is None:
        pulls_mm = dict(getattr(profile, "pulls_mm", None) or {cable_name: profile.pull_mm})
    rod = hasattr(profile, "tension")
    iterations = getattr(profile, "iterations", None)
    return {
        "model": "mechanics" if rod else "kinematic",
        "pulls_mm": dict(pulls_mm),
        "max_pull_mm": profile.max_pull_mm if isinstance(profile, Profile) else None,
        "tip_mm": profile.tip,
        "tip_normal": profile.normals[-1],
        "tip_deflection_mm": profile.deflection_mm,
        "tip_bend_deg": profile.tip_bend_deg,
        "points_mm": profile.points,
        "normals": profile.normals,
        "cables": _cable_entries(profile, pulls_mm, cable_name),
        "max_cable_residual_mm": profile.max_residual_mm,
        "iterations": None if iterations is None else int(np.max(iterations)),
        "elements_per_segment": getattr(profile, "elements_per_segment", None),
        "energy": getattr(profile, "energy", None),
        "energy_unit": getattr(profile, "energy_unit", None),
        "loads": profile.loads.summary() if rod and hasattr(profile, "loads") else None,
        "branch": getattr(profile, "branch", None),
        "warnings": list(getattr(profile, "warnings", ())),
    }


#: The version of the JSON documents' shape (docs/json-schema.md); raised when a key changes.
SCHEMA_VERSION = 1


def document(body: dict, timing: dict | None = None) -> dict:
    """A top-level JSON document: ``schema_version`` and ``cablebot_version`` first, then ``body``.

    Times (which change between runs) go only under ``timing``, so that the rest is the same
    bytes for the same inputs.

    Parameters
    ----------
    body : dict
    timing : dict, optional

    Returns
    -------
    dict
    """
    from .. import __version__

    head = {"schema_version": SCHEMA_VERSION, "cablebot_version": __version__}
    return head | body | ({"timing": timing} if timing is not None else {})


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
        raise CablebotError(
            f"the result holds {value} at {where or 'the top'}: not written (a JSON document holds finite numbers only)"
        )
    if value is None or isinstance(value, (str, bool, int, float)):
        return value
    raise TypeError(f"cannot write {type(value).__name__} as JSON (at {where})")


def json_text(document) -> str:
    """JSON text with numpy values made plain, indented, ending in a newline.

    Parameters
    ----------
    document : dict
        The document (numpy arrays and scalars allowed).

    Returns
    -------
    str

    Raises
    ------
    CablebotError
        The document holds NaN or an infinity.
    """
    import json  # here: a run that writes no JSON (a solve's CSV) does not import it

    return json.dumps(_plain(document), indent=2, allow_nan=False) + "\n"
