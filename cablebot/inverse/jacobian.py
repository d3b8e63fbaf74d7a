"""The tip's derivative by each held cable's pull at a kinematic shape, for either solver."""

from __future__ import annotations

import math

from ..api.shape import Shape
from ..errors import InputError
from ..kinematic.forward import rz
from ..robot.cabling import Cable
from ..robot.model import Robot, check_uniform

__all__ = ["tip_jacobian"]


def tip_jacobian(robot: Robot, cables: tuple[Cable, ...], shape: Shape) -> dict:
    """d tip / d pull of every held cable at a kinematic shape, from the KKT system.

    Parameters
    ----------
    robot : Robot
    cables : tuple of Cable
    shape : Shape
        A kinematic shape of these cables.

    Returns
    -------
    dict of str to numpy.ndarray, shape (3,)
        mm per mm of given pull (through a cable's pull law), by cable name.

    Raises
    ------
    InputError
        A rod shape.
    """
    check_uniform(robot, "the tip Jacobian")
    if shape.model != "kinematic":
        raise InputError("the tip Jacobian is the kinematic model's", field="jacobian")
    from ..kinematic.cables import CablesProfile

    if not isinstance(shape.native, CablesProfile):  # the one-cable solver's, in the hole-0 frame
        from .reach import tip_jacobian as one_cable_jacobian

        cable = cables[0]
        turn = rz(math.radians(cable.start_hole * robot.hole_spacing_deg))
        effective = shape.cables[cable.name].effective_pull_mm
        pull = shape.pulls_mm[cable.name] if effective is None else effective
        jacobian = {cable.name: turn @ one_cable_jacobian(robot, cable.routing, pull)}
    else:
        from .sensitivity import cables_tip_jacobian

        jacobian = cables_tip_jacobian(robot, cables, shape.native)
    for c in cables:  # per mm of given pull: d effective / d given is the scale, 0 where the law clamps
        if c.has_pull_law and c.name in jacobian:
            jacobian[c.name] = jacobian[c.name] * c.pull_slope(shape.pulls_mm[c.name])
    return jacobian
