"""The tip's derivative by each held cable's pull at a kinematic shape, for either solver."""

from __future__ import annotations

import math

from ..api.shape import Shape
from ..errors import InputError
from ..kinematic.forward import rz
from ..robot.cabling import Cable
from ..robot.model import Robot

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
        mm per mm of pull, by cable name.

    Raises
    ------
    InputError
        A rod shape.
    """
    if shape.model != "kinematic":
        raise InputError("the tip Jacobian is the kinematic model's", field="jacobian")
    from ..kinematic.cables import CablesProfile

    if not isinstance(shape.native, CablesProfile):  # the one-cable solver's, in the hole-0 frame
        from .reach import tip_jacobian as one_cable_jacobian

        cable = cables[0]
        turn = rz(math.radians(cable.start_hole * robot.hole_spacing_deg))
        return {cable.name: turn @ one_cable_jacobian(robot, cable.routing, shape.pulls_mm[cable.name])}
    from .sensitivity import cables_tip_jacobian

    return cables_tip_jacobian(robot, cables, shape.native)
