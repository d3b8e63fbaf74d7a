"""cablebot calibrate on the elastic rod (every step of a fit solves the rod): issue 26's
recovery of E, mu and a pull offset with the camera, and friction flagged when the shapes are
straight."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from synthetic import CAMERA, SHIFT_MM, measure, truth_spec

import cablebot
from cablebot.calibrate import Problem, calibrate, configuration_steps, measured_points, parse_fit

ROOT = Path(__file__).resolve().parents[1]
TWO_SECTION = ROOT / "routings" / "two_section.yaml"
PULLS = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]


def _problem(spec, fit, measured):
    steps = configuration_steps(measured, {}, {})
    return Problem(spec, parse_fit(fit, spec, "mechanics"), steps, measured_points(measured), "mechanics")


@pytest.mark.slow
def test_recovers_stiffness_friction_offset_and_camera():
    """E 10% above the file's, mu 0.1, a 0.3 mm pull offset on s2a, the camera turned 10 degrees
    and moved, 0.02 mm noise: every parameter inside its 95% interval, the camera within 0.05
    degree, the RMS error after at the noise."""
    spec = cablebot.load(TWO_SECTION)
    truth = np.array([1.1 * spec.robot.E, 0.1, 0.3])
    true = truth_spec(spec, E=truth[0], mu=truth[1])
    data = measure(true, "s2a", PULLS, offset=truth[2], noise=0.02, seed=0, model="mechanics")
    result = calibrate(_problem(spec, "E,mu,pull_offset:s2a", data.measured), register=True)
    assert result.identifiable.all(), result.warnings
    assert np.all((result.lower <= truth) & (truth <= result.upper)), (result.values, result.lower, result.upper)
    rotation = result.camera.rotation
    assert math.degrees(math.acos(min(1.0, (np.trace(rotation @ CAMERA.T) - 1) / 2))) < 0.05
    assert np.allclose(result.camera.translation_mm, SHIFT_MM, atol=0.1)
    assert 0.7 < result.fitted.rms_error_mm / (0.02 * math.sqrt(3)) < 1.3


def test_friction_is_not_determined_by_straight_shapes():
    """No cable pulled: the robot stays straight under its axial payload whatever mu is, so mu
    is named and kept at the file's value; the camera, seen through the holes, is found."""
    spec = cablebot.load(TWO_SECTION)
    data = measure(truth_spec(spec, mu=0.2), "s2a", [0.0, 0.0, 0.0], noise=0.02, seed=4, model="mechanics")
    result = calibrate(_problem(spec, "mu", data.measured), register=True)
    assert not result.identifiable[0] and result.values[0] == 0.0
    assert any(w.startswith("mu:") for w in result.warnings)
    assert result.camera.observable
