"""JSON documents: summaries of results, made plain and refused if not finite."""

from __future__ import annotations

import math

import numpy as np

from ..errors import CablebotError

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
