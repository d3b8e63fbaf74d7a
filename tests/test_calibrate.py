"""cablebot calibrate on the kinematic model: recovery of known parameters and camera pose from
synthetic measurements, intervals that hold the truth, unidentifiable sets flagged, the holdout
and the bootstrap, and the command's files and errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from synthetic import CAMERA, SHIFT_MM, measure, truth_spec

import cablebot
from cablebot.calibrate import Problem, calibrate, choose_holdout, configuration_steps, measured_points, parse_fit
from cablebot.calibrate.parameters import apply_parameters
from cablebot.calibrate.report import calibration_document
from cablebot.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
PHI30 = ROOT / "routings" / "paper_phi30.yaml"
STRAIGHT = ROOT / "routings" / "straight.yaml"
PULLS = [0.0, 3.0, 6.0, 9.0, 12.0]
NOISE = 0.02


def _problem(spec, fit, measured, model="kinematic"):
    return Problem(
        spec, parse_fit(fit, spec, model), configuration_steps(measured, {}, {}), measured_points(measured), model
    )


def _angle_deg(a, b) -> float:
    return math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(a @ b.T) - 1) / 2))))


def test_recovers_a_pull_law_and_the_camera_within_their_intervals():
    """a off by 4%, scale 0.95, offset 0.3 mm, the camera turned 10 degrees and moved, 0.02 mm
    noise: every parameter inside its 95% interval, the camera within 0.05 degree and 0.1 mm, and
    the RMS error after at the noise (0.02 sqrt(3) mm for a 3D distance)."""
    spec = cablebot.load(PHI30)
    data = measure(truth_spec(spec, a=8.3), "cable", PULLS, scale=0.95, offset=0.3, noise=NOISE, seed=3)
    result = calibrate(_problem(spec, "a,pull_scale,pull_offset", data.measured), register=True)
    truth = np.array([8.3, 0.95, 0.3])
    assert result.identifiable.all() and not result.warnings
    assert np.all((result.lower <= truth) & (truth <= result.upper)), (result.values, result.lower, result.upper)
    assert np.all(result.sd < 0.01 * np.abs(truth))
    assert _angle_deg(result.camera.rotation, CAMERA) < 0.05
    assert np.allclose(result.camera.translation_mm, SHIFT_MM, atol=0.1)
    assert result.camera.observable
    assert 0.7 < result.fitted.rms_error_mm / (NOISE * math.sqrt(3)) < 1.3
    assert result.nominal.rms_error_mm > 20 * result.fitted.rms_error_mm


@pytest.mark.slow
def test_intervals_cover_the_truth_over_20_noise_seeds():
    """Issue 26: over 20 noise seeds the 95% intervals hold the truth about 19 times, never
    fewer than 16, for every parameter (a, scale, offset, with the camera fitted too)."""
    spec = cablebot.load(PHI30)
    truth = np.array([8.3, 0.95, 0.3])
    true = truth_spec(spec, a=8.3)
    held = np.zeros(3, int)
    for seed in range(20):
        data = measure(true, "cable", PULLS, scale=0.95, offset=0.3, noise=NOISE, seed=100 + seed)
        result = calibrate(_problem(spec, "a,pull_scale,pull_offset", data.measured), register=True)
        held += (result.lower <= truth) & (truth <= result.upper)
    assert np.all(held >= 16), held


def test_noise_free_data_are_fitted_exactly():
    """Without noise the optimum is the truth (to the solver's tolerance) and the camera exact."""
    spec = cablebot.load(PHI30)
    data = measure(truth_spec(spec), "cable", PULLS, scale=1.02, offset=0.5)
    result = calibrate(_problem(spec, "pull_scale,pull_offset", data.measured), register=True)
    assert np.allclose(result.values, [1.02, 0.5], atol=1e-6)
    assert result.fitted.max_error_mm < 1e-5
    assert _angle_deg(result.camera.rotation, CAMERA) < 1e-5


def test_model_points_are_the_one_paths_at_the_effective_pulls():
    """The model a calibration fits is Spec.sweep_steps at max(0, scale * pull - offset), worked
    out here by hand, at every measured point (backbone and holes)."""
    spec = cablebot.load(PHI30)
    data = measure(spec, "cable", PULLS, camera=False)
    problem = _problem(spec, "a,pull_scale,pull_offset", data.measured)
    got = problem.model_xyz([8.2, 0.9, 1.5], np.arange(len(problem.points)))
    changed = truth_spec(spec, a=8.2)
    shapes = changed.sweep_steps([({"cable": max(0.0, 0.9 * p - 1.5)}, {}) for p in PULLS])
    p = problem.points
    expected = np.where(
        (p.cables == "")[:, None],
        shapes.points[p.configuration, p.disks],
        shapes.holes["cable"][p.configuration, p.disks],
    )
    assert np.abs(got - expected).max() < 1e-12


def test_camera_is_found_within_a_degree_at_03_mm_noise():
    """Issue 26: 10 degrees with 0.3 mm noise on bent shapes (backbone points only) is found
    within 1 degree, and its sds say how well (the error within 4 of them)."""
    spec = cablebot.load(PHI30)
    data = measure(spec, "cable", [0.0, 5.0, 10.0, 15.0], noise=0.3, seed=11, holes=False)
    result = calibrate(_problem(spec, "pull_offset", data.measured), register=True)
    assert result.camera.observable
    error = _angle_deg(result.camera.rotation, CAMERA)
    assert error < 1.0
    assert error < 4 * np.linalg.norm(result.camera.rotation_sd_deg)


def test_two_pulls_do_not_determine_scale_and_offset():
    """Pulls 0 and 5 only: the shape at 5 fixes scale * 5 - offset and nothing else. Both are
    named, not reported as fitted, and kept at the file's values (issue 26: compare gave 1.305
    and 2.559 for a true 0.92 and 0.6)."""
    spec = cablebot.load(PHI30)
    data = measure(spec, "cable", [0.0, 5.0], scale=0.92, offset=0.6, noise=0.05, seed=1)
    result = calibrate(_problem(spec, "pull_scale,pull_offset", data.measured), register=True)
    assert not result.identifiable.any()
    assert list(result.values) == [1.0, 0.0]
    doc = calibration_document(result, "kinematic")
    assert doc["identifiable"] is False
    assert all(doc["parameters"][n]["value"] is None for n in ("pull_scale", "pull_offset"))
    assert any(w.startswith("pull_scale:") for w in doc["warnings"])
    assert any(w.startswith("pull_offset:") for w in doc["warnings"])


def test_one_of_the_pair_alone_is_determined_by_two_pulls():
    """The same two pulls fix the offset when the scale is not fitted: the flag is about the
    set, not about a pull count."""
    spec = cablebot.load(PHI30)
    data = measure(spec, "cable", [0.0, 5.0], offset=0.6, noise=0.02, seed=1)
    result = calibrate(_problem(spec, "pull_offset", data.measured), register=True)
    assert result.identifiable.all()
    assert result.lower[0] <= 0.6 <= result.upper[0]


def test_rotation_about_a_straight_backbone_is_not_reported():
    """Straight shapes and no holes: all points on one line, so the camera's turn about it is
    unseen. It is named, held at the angle nearest none, and the other two angles are found."""
    spec = cablebot.load(STRAIGHT)
    data = measure(spec, "cable", [0.0, 0.0], noise=0.02, seed=2, holes=False)
    result = calibrate(_problem(spec, "a", data.measured), register=True)
    camera = result.camera
    assert not camera.observable and len(camera.fixed_axes) == 1
    axis = np.array(camera.fixed_axes[0])
    assert abs(abs(axis[2]) - 1) < 1e-3  # the backbone's line, z
    assert any("rotation about" in w for w in result.warnings)
    assert not result.identifiable[0]  # a does not change a straight robot
    # the turn that is seen: the backbone's direction in the camera frame is brought onto z
    z_camera = CAMERA.T @ np.array([0.0, 0.0, 1.0])
    assert np.allclose(camera.rotation @ z_camera, [0, 0, 1], atol=2e-3)
    # held at no turn about z: of all rotations taking z_camera to z, the one nearest none
    assert camera.angle_deg <= _angle_deg(CAMERA, np.eye(3)) + 1e-6
    assert calibration_document(result, "kinematic")["registration"]["observable"] is False


def test_holdout_is_chosen_by_the_seed_and_reported():
    assert choose_holdout(10, 0.3, 4).tolist() == choose_holdout(10, 0.3, 4).tolist()
    assert len(choose_holdout(10, 0.3, 4)) == 3 and len(choose_holdout(3, 0.01, 0)) == 1
    assert choose_holdout(10, 0.3, 4).tolist() != choose_holdout(10, 0.3, 5).tolist()
    with pytest.raises(InputError, match="leaves none to fit"):
        choose_holdout(1, 0.5, 0)
    spec = cablebot.load(PHI30)
    data = measure(
        spec, "cable", [0.0, 2.0, 4.0, 6.0, 8.0, 10.0], scale=0.95, offset=0.3, noise=NOISE, seed=5, camera=False
    )
    held = choose_holdout(6, 0.34, 1)
    result = calibrate(_problem(spec, "pull_scale,pull_offset", data.measured), holdout=held)
    assert result.holdout["configurations"] == held.tolist()
    fitted_configs = set(result.points.configuration[result.rows].tolist())
    assert not fitted_configs & set(held.tolist())
    out = result.holdout["fitted"]
    assert out.points == sum(int((data.measured.configuration == k).sum()) * 2 for k in held)
    assert out.rms_error_mm < 2 * NOISE * math.sqrt(3) < result.holdout["nominal"].rms_error_mm


@pytest.mark.slow
def test_bootstrap_agrees_with_the_jacobian_intervals():
    """Resampling configurations (seeded) gives sds of the size the Jacobian gives (60 fits)."""
    spec = cablebot.load(PHI30)
    pulls = [0.0, 1.5, 3.0, 4.5, 6.0, 7.5, 9.0, 10.5, 12.0]
    data = measure(spec, "cable", pulls, scale=0.95, offset=0.3, noise=0.05, seed=7, camera=False)
    problem = _problem(spec, "pull_scale,pull_offset", data.measured)
    one = calibrate(problem, bootstrap=30, seed=2)
    two = calibrate(problem, bootstrap=30, seed=2)
    assert np.array_equal(one.bootstrap["sd"], two.bootstrap["sd"])
    assert one.bootstrap["samples"] == 30
    ratio = one.bootstrap["sd"] / one.sd
    assert np.all((0.3 < ratio) & (ratio < 3)), ratio


def test_bootstrap_counts_the_samples_the_model_cannot_solve(monkeypatch):
    """A resample whose model fails is counted as failed, not as a fit at the start values."""
    spec = cablebot.load(PHI30)
    data = measure(spec, "cable", [0.0, 3.0, 6.0, 9.0, 12.0], scale=0.95, noise=0.05, seed=3, camera=False)
    problem = _problem(spec, "pull_scale", data.measured)
    first = np.flatnonzero(data.measured.configuration == 0)
    solve = problem.model_xyz

    def fails_without_the_first_configuration(values, rows):
        if not np.isin(first, rows).any():
            raise InputError("no equilibrium (test)", field="pulls")
        return solve(values, rows)

    monkeypatch.setattr(problem, "model_xyz", fails_without_the_first_configuration)
    result = calibrate(problem, bootstrap=8, seed=1)
    assert result.bootstrap["failed"] > 0
    assert result.bootstrap["samples"] + result.bootstrap["failed"] == 8


@pytest.mark.parametrize(
    ("fit", "model", "message"),
    [
        ("Q", "kinematic", "'Q' is not a parameter calibrate fits"),
        ("mu:nope", "mechanics", "no cable named 'nope'"),
        ("E", "kinematic", "fit it with model mechanics"),
        ("mu", "kinematic", "fit it with model mechanics"),
        ("tip_mass_g", "mechanics", "no loads.gravity_m_s2"),
        ("a,a", "kinematic", "both set"),
        ("mu,mu:cable", "mechanics", "both set"),
        ("E:cable", "mechanics", "the robot's, not a cable's"),
        ("a,", "kinematic", "separated by commas"),
    ],
)
def test_bad_fit_lists_name_the_option(fit, model, message):
    spec = cablebot.load(PHI30)
    with pytest.raises(InputError, match=message) as e:
        parse_fit(fit, spec, model)
    assert e.value.field == "option --fit"


def test_parameters_make_new_specs():
    """Each parameter replaces its field (the file's spec untouched); tip_mass_g adds its weight
    under the file's gravity to the tip force."""
    spec = cablebot.load(ROOT / "routings" / "two_section.yaml")
    spec = spec.__class__(
        spec.robot,
        spec.cables,
        type(spec.loads)(tip_force_N=(0, 0, -0.02), gravity_m_s2=(0, 0, -9.81), disk_mass_g=1.0),
    )
    params = parse_fit("E,a,mu:s1b,tip_mass_g,disk_mass_g", spec, "mechanics")
    new = apply_parameters(spec, params, [60000, 7.5, 0.2, 3.0, 2.0])
    assert (new.robot.E, new.robot.a, new.loads.disk_mass_g) == (60000, 7.5, 2.0)
    assert [c.friction for c in new.cables] == [0, 0.2, 0, 0, 0, 0]
    assert np.allclose(new.loads.tip_force_N, [0, 0, -0.02 - 9.81 * 3e-3])
    assert spec.robot.E == 54000 and spec.loads.disk_mass_g == 1.0
    assert [p.initial for p in params] == [54000, 8, 0, 0, 1.0]


def test_a_bare_pull_law_is_the_held_cables_one():
    """pull_scale and pull_offset without a name set the cables held at a pull (a law changes
    nothing else); mu without a name is every cable's."""
    spec = cablebot.load(ROOT / "routings" / "two_section.yaml")
    scale, mu = parse_fit("pull_scale,mu", spec, "mechanics", {"s2a", "s1b"})
    assert scale.cables == ("s1b", "s2a") and mu.cables == tuple(spec.names)
    new = apply_parameters(spec, (scale,), [0.9])
    assert [c.pull_scale for c in new.cables] == [1, 0.9, 1, 0.9, 1, 1]
    with pytest.raises(InputError, match="no cable is held"):
        parse_fit("pull_offset", spec, "mechanics", set())


def test_command_line_inputs_join_every_configuration():
    """-d and -t hold the cables the file leaves, in every configuration; a cable the file gives
    cannot be held again."""
    spec = cablebot.load(PHI30)
    data = measure(spec, "cable", [0.0, 4.0], camera=False)
    steps = configuration_steps(data.measured, {"other": 2.0}, {"third": 1.5})
    assert steps == [({"cable": 0.0, "other": 2.0}, {"third": 1.5}), ({"cable": 4.0, "other": 2.0}, {"third": 1.5})]
    with pytest.raises(InputError, match="has a column in .*its inputs are the file's") as e:
        configuration_steps(data.measured, {"cable": 1.0}, {})
    assert e.value.field == "held_pulls"
