"""Example routing files shipped with cablebot, and the commented starter file ``cablebot init`` writes.

The files are the repository's ``routings/``: the wheel installs them here, beside this
module, so that a user of the wheel has them too; in a source checkout (an editable install)
they are read from ``routings/`` itself.

>>> from cablebot.examples import example_path
>>> from cablebot.routing_file import load_routing_file
>>> spec = load_routing_file(example_path("paper_mixed"))
"""

from __future__ import annotations

import re
from pathlib import Path

from ..errors import InputError

_HERE = Path(__file__).parent
#: Where the example files are: installed beside this module, or a source checkout's routings/.
EXAMPLES_DIR = _HERE if any(_HERE.glob("*.yaml")) else _HERE.parents[1] / "routings"

#: The robots ``cablebot init --robot`` starts from: the example file each comes from, and the
#: options of a first ``cablebot solve`` of it.
STARTERS = {"paper": ("paper_robot", "-d 10"), "two_section": ("two_section", "--model mechanics -t s1a=1 -d s2b=3")}

_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")

_HEADER = """\
# {name}: a routing file to start from, made by `cablebot init` (robot: {robot}).
# Units are mm, degrees, MPa and N. Solve it with:  cablebot solve {file} {solve}
# Anything not described here is an error; `cablebot info {file}` shows what was read.
"""
_PAPER_NAME = """\
name: {name}
description: "the paper's prototype with its mixed routing (its Fig. 12); edit to taste"
"""

_PAPER_ROUTING = """\
routing:
  # phi[k] turns the cable's hole in disk k+1 from its hole in disk k, in degrees,
  # right-handed about the disk normal (positive turns from x towards y at the base).
  # Each must be a multiple of 360/holes (here 30) with |phi| < 180; one number means
  # the same angle in every segment, and 0 everywhere is the classic straight routing.
  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]
# Several cables: replace routing: by a list, one entry per cable, for example
# cables:
#   - {name: A, start_hole: 0, phi: 0}
#   - {name: B, start_hole: 2, phi: 30}
# and pull them with -d A=MM -d B=MM.
"""


def example_names() -> list[str]:
    """The stems of the shipped example files, sorted.

    Returns
    -------
    list of str
        For example ``["paper_mixed", "paper_phi30", ...]``; each is a file
        ``EXAMPLES_DIR / f"{stem}.yaml"``.
    """
    return sorted(p.stem for p in EXAMPLES_DIR.glob("*.yaml"))


def example_path(stem: str) -> Path:
    """The path of a shipped example file.

    Parameters
    ----------
    stem : str
        The file's name without ``.yaml``, one of :func:`example_names`.

    Returns
    -------
    pathlib.Path
        The installed file (it may be read with ``load_routing_file``).

    Raises
    ------
    InputError
        No example has that name.
    """
    path = EXAMPLES_DIR / f"{stem}.yaml"
    if not path.is_file():
        raise InputError(f"no example {stem!r} (examples: {', '.join(example_names())})", field="example")
    return path


def starter_name(text: str) -> str:
    """The routing's name from the NAME ``cablebot init`` is given (``mine`` or ``mine.yaml``).

    Parameters
    ----------
    text : str
        The NAME as given.

    Returns
    -------
    str
        The name without a ``.yaml`` or ``.yml`` suffix.

    Raises
    ------
    InputError
        The name is empty or holds characters other than letters, digits, ``_``, ``-`` and ``.``
        (in particular a path separator; field ``name``).
    """
    name = re.sub(r"\.ya?ml$", "", text)
    if not _NAME.fullmatch(name):
        raise InputError(f"{text!r} is not a name: use letters, digits, _, - and .", field="name")
    return name


def starter_text(name: str, robot: str = "paper", file: str | None = None) -> str:
    """A commented routing file to start from, which ``load_routing_file`` reads.

    Parameters
    ----------
    name : str
        The routing's ``name:`` (see :func:`starter_name`).
    robot : str
        A key of :data:`STARTERS`: ``paper`` (the paper's prototype, 9 segments, with its
        mixed routing) or ``two_section`` (the shipped two-section robot: six cables, three
        ending at disk 5, a tip load; solved with the rod model).
    file : str, optional
        The file name the text will be written to, quoted in its comments (default
        ``NAME.yaml``).

    Returns
    -------
    str
        The file's text, self-contained (the robot is written in it, not referred to).

    Raises
    ------
    InputError
        ``robot`` is not a key of STARTERS.
    """
    if robot not in STARTERS:
        raise InputError(f"{robot!r} is not a starter robot (choose from {', '.join(STARTERS)})", field="robot")
    from ..files.yaml_nodes import yaml_text

    stem, solve = STARTERS[robot]
    header = _HEADER.format(name=name, robot=robot, file=file or f"{name}.yaml", solve=solve)
    source = example_path(stem).read_text(encoding="utf-8")
    if robot == "paper":  # a robot file: the routing is added, and the name
        return header + _PAPER_NAME.format(name=yaml_text(name)) + source + _PAPER_ROUTING
    body, count = re.subn(r"(?m)^name:.*$", lambda _: f"name: {yaml_text(name)}", source, count=1)
    return header + (body if count else f"name: {yaml_text(name)}\n" + source)
