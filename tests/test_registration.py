"""The camera registration (issue 26 point 2): least squares over every point of every
configuration, standard deviations that cover the error, and the rotation a straight backbone
cannot fix said and not fitted (it was fitted to noise: "rotation 180 deg", 249 mm errors)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.cli import app
from cablebot.measure.compare import Inputs, compare
from cablebot.measure.measured import load_measured
from cablebot.measure.registration import fit_registration

ROBOT = "robot: {L0: 180, n: 9, a: 8, holes: 12}\n"
STRAIGHT = ROBOT + "routing:\n  phi: 0\n"
TWO = ROBOT + "cables:\n  - {name: A, start_hole: 0, phi: 0}\n  - {name: B, start_hole: 3, phi: 0}\n"


def rotation(axis, degrees):
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.radians(degrees)
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


def vector_deg(r):
    """The rotation vector of r, degrees (independent of the module: from the axis and angle)."""
    angle = np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))
    axis = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]) / (2 * np.sin(angle))
    return np.degrees(angle * axis)


def angle_between(a, b):
    return np.degrees(np.arccos(np.clip((np.trace(a @ b.T) - 1) / 2, -1, 1)))


def camera_file(tmp_path, text, configurations, *, rot, shift, noise, holes=(), seed=3):
    """The model's points at ``configurations`` (pull dicts), seen by a camera: rot @ p + shift +
    noise; the one-cable form for one cable."""
    (tmp_path / "r.yaml").write_text(text)
    spec = cablebot.load(tmp_path / "r.yaml")
    rng = np.random.default_rng(seed)
    names = sorted({n for c in configurations for n in c})
    one = len(spec.cables) == 1
    head = (["pull_mm"] if one else [f"{n}_pull_mm" for n in names]) + ["disk", "x_mm", "y_mm", "z_mm"]
    head += [
        c
        for n in holes
        for c in (("cable_x_mm", "cable_y_mm", "cable_z_mm") if one else (f"{n}_x_mm", f"{n}_y_mm", f"{n}_z_mm"))
    ]
    lines = [",".join(head)]
    for pulls in configurations:
        shape = spec.solve(pulls)
        for disk in range(10):
            cells = [pulls.get(n, 0.0) for n in names] + [disk]
            for p in [shape.points[disk]] + [shape.holes[n][disk] for n in holes]:
                cells += list(rot @ p + shift + rng.normal(0, noise, 3))
            lines.append(",".join(repr(float(c)) if k != len(names) else str(c) for k, c in enumerate(cells)))
    (tmp_path / "m.csv").write_text("\n".join(lines) + "\n")
    return spec, load_measured(tmp_path / "m.csv", spec.names)


def test_a_straight_backbone_does_not_fix_the_rotation_about_it(tmp_path):
    rot, shift = rotation([0, 0, 1], 10.0), np.array([12.0, -40.0, 300.0])
    spec, measured = camera_file(tmp_path, STRAIGHT, [{"cable": 0.0}] * 3, rot=rot, shift=shift, noise=0.3)
    report = compare(spec, measured, register=True)
    reg = report.registration.to_dict()
    assert reg["observable"] == {"rx": True, "ry": True, "rz": False}
    assert reg["angles_deg"]["rz"] is None and reg["angles_sd_deg"]["rz"] is None  # never a fitted value
    for axis in ("rx", "ry"):  # the truth is 0 about x and y
        assert abs(reg["angles_deg"][axis]) < 3 * reg["angles_sd_deg"][axis]
    assert (
        len(report.warnings) == 1 and "not determined" in report.warnings[0] and "rz not reported" in report.warnings[0]
    )
    # the rotation applied turns nothing about z (fixed at 0), and the errors stay at the noise
    # (0.3 mm a coordinate is 0.52 mm a point), not 249 mm
    assert abs(vector_deg(np.array(reg["rotation"]))[2]) < 1e-9
    assert report.nominal.rms_error_mm < 0.6 and report.nominal.max_error_mm < 2.0
    np.testing.assert_allclose(reg["translation_mm"][2], -300.0, atol=1.0)


@pytest.mark.slow  # a figure
def test_compare_says_so_in_json_and_on_stderr(tmp_path):
    rot, shift = rotation([0, 0, 1], 10.0), np.array([12.0, -40.0, 300.0])
    camera_file(tmp_path, STRAIGHT, [{"cable": 0.0}] * 3, rot=rot, shift=shift, noise=0.3)
    r = CliRunner().invoke(
        app,
        [
            "compare",
            str(tmp_path / "r.yaml"),
            str(tmp_path / "m.csv"),
            "--register",
            "--json",
            "-o",
            str(tmp_path / "o"),
        ],
    )
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["registration"]["observable"]["rz"] is False and doc["registration"]["angles_deg"]["rz"] is None
    assert any("rz not reported" in w for w in doc["warnings"])
    text = " ".join(r.stderr.split())
    assert "rz not reported" in text and "rz not determined" in text and doc["rms_error_mm"] < 0.6


def test_the_issue_case_a_straight_routing_bent_to_15_mm_is_determined(tmp_path):
    # the issue's numbers: a straight routing bent to 15 mm, 0.3 mm noise, 10 degrees about z:
    # "rotation 180 deg" and 249 mm before; the bend fixes the rotation
    rot, shift = rotation([0, 0, 1], 10.0), np.array([12.0, -40.0, 300.0])
    spec, measured = camera_file(tmp_path, STRAIGHT, [{"cable": 0.0}, {"cable": 1.35}], rot=rot, shift=shift, noise=0.3)
    assert 12 < spec.solve(1.35).deflection_mm < 18
    report = compare(spec, measured, register=True)
    reg = report.registration
    assert all(reg.observable.values()) and not reg.warnings
    assert angle_between(reg.rotation, rot.T) < 1.0
    assert report.nominal.rms_error_mm < 0.6


CASES = {
    # two directions of bend, no holes: A and B a quarter turn apart
    "two directions": (TWO, [{"A": 0.0, "B": 0.0}, {"A": 3.0, "B": 0.0}, {"A": 0.0, "B": 3.0}], ()),
    # straight shapes, but the cable holes given: they fix the rotation about the backbone
    "holes given": (STRAIGHT, [{"cable": 0.0}, {"cable": 0.0}], ("cable",)),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bent_shapes_or_holes_find_a_10_degree_camera_within_a_degree(tmp_path, case):
    text, configurations, holes = CASES[case]
    rot, shift = rotation([1.0, -2.0, 0.7], 10.0), np.array([-20.0, 35.0, 410.0])
    spec, measured = camera_file(tmp_path, text, configurations, rot=rot, shift=shift, noise=0.3, holes=holes)
    reg = compare(spec, measured, register=True, inputs=Inputs()).registration
    assert all(reg.observable.values()) and not reg.warnings
    assert angle_between(reg.rotation, rot.T) < 1.0
    # the standard deviations cover the error (3 sd: a 0.3% chance of failing on a fair sd)
    truth = np.concatenate([vector_deg(rot.T), -rot.T @ shift])
    found = np.concatenate([reg.angles_deg, reg.translation_mm])
    sd = np.concatenate([reg.angles_sd_deg, reg.translation_sd_mm])
    assert np.all(np.abs(found - truth) < 3 * sd), (found - truth) / sd
    assert np.all(sd < [1, 1, 1, 1, 1, 1])  # and are not so wide they cover anything


def test_exact_data_give_the_transform_to_1e_9(tmp_path):
    rot, shift = rotation([0.3, 1.0, -0.5], 10.0), np.array([5.0, -7.0, 250.0])
    text, configurations, _ = CASES["two directions"]
    spec, measured = camera_file(tmp_path, text, configurations, rot=rot, shift=shift, noise=0.0)
    report = compare(spec, measured, register=True)
    reg = report.registration
    np.testing.assert_allclose(reg.rotation, rot.T, atol=1e-9)
    np.testing.assert_allclose(reg.translation_mm, -rot.T @ shift, atol=1e-9)
    np.testing.assert_allclose(reg.angles_deg, vector_deg(rot.T), atol=1e-9)
    assert report.nominal.max_error_mm < 1e-9 and reg.rms_mm < 1e-9


def test_the_95_percent_intervals_hold_the_truth_95_times_in_100():
    """Over 400 noise draws on a bent robot's points (no model error), each angle and shift lies
    within 1.96 sd of the truth in about 95% of them (3,000 draws: 94.5% to 95.3%). The bounds
    are 4 binomial sds below and 3 above: an sd 25% too small would give 86%, 25% too large 98.6%."""
    spec = cablebot.Spec.of(cablebot.Robot(180, 9, 8, 12), cablebot.Robot(180, 9, 8, 12).routing(0))
    model = np.concatenate([spec.solve(p).points for p in (0.0, 1.0, 2.0)])
    rot, shift = rotation([2.0, 1.0, -1.0], 10.0), np.array([3.0, 4.0, 200.0])
    truth = np.concatenate([vector_deg(rot.T), -rot.T @ shift])
    hits = np.zeros(6)
    draws = 400
    for seed in range(draws):
        noisy = model @ rot.T + shift + np.random.default_rng(seed).normal(0, 0.3, model.shape)
        reg = fit_registration(noisy, model, "m.csv")
        found = np.concatenate([reg.angles_deg, reg.translation_mm])
        hits += np.abs(found - truth) < 1.96 * np.concatenate([reg.angles_sd_deg, reg.translation_sd_mm])
    assert np.all((hits / draws > 0.90) & (hits / draws < 0.985)), hits / draws


def test_a_line_across_the_axes_leaves_the_angles_it_enters_unobservable():
    d = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)
    model = np.outer(np.linspace(0, 100, 12), d)
    measured = model @ rotation([0, 0, 1], 5.0).T + [1.0, 2.0, 3.0]
    reg = fit_registration(measured, model, "m.csv")
    assert reg.observable == {"rx": False, "ry": False, "rz": True}
    assert np.isnan(reg.angles_deg[:2]).all() and reg.to_dict()["angles_deg"]["rx"] is None
    np.testing.assert_allclose(reg.apply(measured), model, atol=1e-9)  # the line itself is laid on exactly
    # the rotation about the line is 0: the rotation vector is across it
    assert abs(np.dot(vector_deg(reg.rotation), d)) < 1e-9


def test_too_few_points_or_all_at_one_place_are_refused():
    from cablebot import InputError

    with pytest.raises(InputError, match=r"^m\.csv: registration needs at least three measured points$"):
        fit_registration(np.zeros((2, 3)), np.zeros((2, 3)), "m.csv")
    with pytest.raises(InputError, match=r"^m\.csv: registration needs measured points at more than one place$"):
        fit_registration(np.ones((4, 3)), np.arange(12.0).reshape(4, 3), "m.csv")
