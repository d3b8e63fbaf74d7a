"""Calibration of a robot's parameters (and the camera pose) from measured points, with
confidence intervals: ``cablebot calibrate`` (docs/calibrate.md)."""

from .fit import Calibration, CameraFit, Errors, calibrate, choose_holdout
from .parameters import Parameter, apply_parameters, parse_fit
from .problem import Points, Pose, Problem, configuration_steps, measured_points

__all__ = [
    "Calibration",
    "CameraFit",
    "Errors",
    "Parameter",
    "Points",
    "Pose",
    "Problem",
    "apply_parameters",
    "calibrate",
    "choose_holdout",
    "configuration_steps",
    "measured_points",
    "parse_fit",
]
