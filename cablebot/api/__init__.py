"""The one path from a robot to its shape, whatever the model and the number of cables.

A Spec (the robot, its cables and loads: ``cablebot.load(path)`` reads one from a routing file)
solves into a Shape (``Spec.solve``) or Shapes (``Spec.sweep``). Every command and the Python
API go through it; models.py alone chooses the solver.
"""

from .models import ForcesError, check_model_inputs, solve_steps
from .shape import MODELS, Shape, Shapes
from .spec import Spec

__all__ = ["MODELS", "ForcesError", "Shape", "Shapes", "Spec", "check_model_inputs", "solve_steps"]
