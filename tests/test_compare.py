"""cablebot compare: errors, registration and pull calibration recovered from synthetic
measurements made from the model with a known effective-pull law, camera pose and noise."""

import json
import os
from dataclasses import replace

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import InputError, Robot, solve_pulls
from cablebot.api import Spec
from cablebot.cli import app
from cablebot.measure.compare import Inputs, compare, rigid_transform
from cablebot.measure.measured import load_measured

ROBOT = Robot(180, 9, 8, 12)
PHI = [30, 30, 30, 30, 0, -30, -30, -30, -30]
ROUTING = ROBOT.routing(PHI)
YAML = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"


def rotation(axis, degrees):
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.radians(degrees)
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


def synthetic(path, pulls, scale=1.0, offset=0.0, noise=0.0, rot=np.eye(3), shift=np.zeros(3), cable=True, seed=1):
    sweep = solve_pulls(ROBOT, ROUTING, np.maximum(0, scale * np.array(pulls) - offset))
    rng = np.random.default_rng(seed)
    head = "pull_mm,disk,x_mm,y_mm,z_mm" + (",cable_x_mm,cable_y_mm,cable_z_mm" if cable else "")
    lines = [head]
    for i, pull in enumerate(pulls):
        for disk in range(10):
            p = rot @ sweep.points[i, disk] + shift + rng.normal(0, noise, 3)
            cells = [pull, disk, *p]
            if cable:
                cells += list(rot @ sweep.holes[i, disk] + shift + rng.normal(0, noise, 3))
            lines.append(",".join(repr(float(c)) if j != 1 else str(c) for j, c in enumerate(cells)))
    path.write_text("\n".join(lines) + "\n")
    return path


def test_exact_measurements_have_no_error(tmp_path):
    m = load_measured(synthetic(tmp_path / "m.csv", [0, 5, 10]), ["cable"])
    report = compare(Spec.of(ROBOT, ROUTING), m)
    assert report.nominal.max_error_mm < 1e-9
    assert report.nominal.summary()["points"] == 60


def test_errors_are_the_distances_and_the_figure_of_merit(tmp_path):
    m = load_measured(synthetic(tmp_path / "m.csv", [0, 10], shift=np.array([0.0, 0.0, 2.0]), cable=False), ["cable"])
    c = compare(Spec.of(ROBOT, ROUTING), m).nominal
    np.testing.assert_allclose(c.errors, 2.0, atol=1e-9)  # every point 2 mm off
    deflection = np.linalg.norm(solve_pulls(ROBOT, ROUTING, [10]).tip[0] - [0, 0, 180])
    assert c.max_error_pct_deflection == pytest.approx(100 * 2.0 / deflection)


def test_fit_recovers_the_effective_pull_law(tmp_path):
    m = load_measured(synthetic(tmp_path / "m.csv", [0, 4, 8, 12, 16], scale=0.9, offset=0.8, noise=0.05), ["cable"])
    report = compare(Spec.of(ROBOT, ROUTING), m, fit=True)
    law = report.fitted.law
    assert law.scale == pytest.approx(0.9, abs=2e-3)
    assert law.offset_mm == pytest.approx(0.8, abs=2e-2)
    assert report.fitted.rms_error_mm < 0.08 < report.nominal.rms_error_mm


def test_register_recovers_a_known_rotation_and_shift(tmp_path):
    rot, shift = rotation([1, -2, 0.5], 12.0), np.array([35.0, -12.0, 410.0])
    m = load_measured(synthetic(tmp_path / "m.csv", [0, 6, 12], rot=rot, shift=shift), ["cable"])
    report = compare(Spec.of(ROBOT, ROUTING), m, register=True)
    reg = report.registration
    assert reg.basis == "all 60 points" and all(reg.observable.values()) and not reg.warnings
    np.testing.assert_allclose(reg.rotation, rot.T, atol=1e-9)  # camera -> model is the inverse
    np.testing.assert_allclose(reg.translation_mm, -rot.T @ shift, atol=1e-7)
    assert report.nominal.max_error_mm < 1e-7


def test_register_and_fit_together_with_noise(tmp_path):
    rot, shift = rotation([0, 1, 1], -20.0), np.array([-5.0, 80.0, 250.0])
    m = load_measured(
        synthetic(tmp_path / "m.csv", [0, 5, 10, 15], scale=0.93, offset=0.5, noise=0.1, rot=rot, shift=shift),
        ["cable"],
    )
    report = compare(Spec.of(ROBOT, ROUTING), m, register=True, fit=True)
    assert report.registration.angle_deg == pytest.approx(20.0, abs=0.1)
    assert report.fitted.law.scale == pytest.approx(0.93, abs=5e-3)
    assert report.fitted.law.offset_mm == pytest.approx(0.5, abs=5e-2)


def test_rigid_transform_is_exact_on_a_random_cloud():
    rng = np.random.default_rng(3)
    cloud = rng.normal(size=(20, 3)) * 30
    rot, shift = rotation([3, 1, -1], 77.0), np.array([1.0, 2.0, 3.0])
    r, t = rigid_transform(cloud, cloud @ rot.T + shift)
    np.testing.assert_allclose(r, rot, atol=1e-12)
    np.testing.assert_allclose(t, shift, atol=1e-10)


BROKEN = [
    ("pull_mm,disk,x_mm,y_mm\n0,0,0,0\n", ":1: missing column z_mm (the header needs pull_mm,disk,x_mm,y_mm,z_mm)"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,0,0,0,zero\n", ":2: z_mm: 'zero' is not a number"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,0,0,0,0\n0,12,0,0,0\n", ":3: disk: 12 is not a disk of this robot (0 to 9)"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n-1,0,0,0,0\n", ":2: pull_mm: -1 mm is negative: a cable can pull, not push"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,1.5,0,0,0\n", ":2: disk: 1.5 is not a disk index (a whole number)"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,1,0,nan,0\n", ":2: y_mm: nan is not a finite number"),
    ("pull_mm,disk,x_mm,y_mm,z_mm,cable_x_mm\n0,1,0,0,0,1\n", ":1: give all three cable columns"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n", ":1: no measurements (only a header)"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,1,0,0\n", ":2: 4 values, the header has 5"),
    # the rule of the options: plain ASCII numbers (float() reads 1_0 as 10 and full-width digits)
    ("pull_mm,disk,x_mm,y_mm,z_mm\n1_0,9,0,0,180\n", ":2: pull_mm: '1_0' is not a number"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,9,0,0,\uff11\uff18\uff10\n", ":2: z_mm: '\uff11\uff18\uff10' is not a number"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,\u0669,0,0,180\n", ":2: disk: '\u0669' is not a number"),  # Arabic-Indic 9
    ("pull_mm,disk,x_mm,y_mm,z_mm,x_mm\n0,9,0,0,180,55\n", ":1: column x_mm is given twice"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,9,0,0,180\n0,9,0,0,180,1,2,3\n", ":3: 8 values, the header has 5"),
    ('pull_mm,disk,x_mm,y_mm,z_mm\n0,9,0,0,180\n0,9,0,0,"1\n2"\n', ":3: z_mm: '1\\n2' is not a number"),
    ("pull_mm,disk,x_mm,y_mm,z_mm\n0,9,0," + "1" * 70_000 + ",180\n", ":2: the line is longer than 64 KiB"),
    # a misspelled or unknown column was left out without a word (the holes not compared)
    (
        "pull_mm,disk,x_mm,y_mm,z_mm,cabel_x_mm,cabel_y_mm,cabel_z_mm\n0,9,0,0,180,8,0,180\n",
        ":1: unknown column 'cabel_x_mm'; did you mean 'cable_x_mm'?",
    ),
    ("pull_mm,disk,x_mm,y_mm,Z_mm\n0,9,0,0,180\n", ":1: unknown column 'Z_mm'; did you mean 'z_mm'?"),
    ("pull_mm,disk,X_mm,y_mm,z_mm\n0,9,0,0,180\n", ":1: unknown column 'X_mm'; did you mean 'x_mm'?"),
    ("pull_mm,disk,x_mm,y_mm,z_mm,\n0,9,0,0,180,\n", ":1: column 6 has no name (a comma at the end of the header?)"),
    # another cable's holes are accepted (not read) as a whole triple only
    (
        "pull_mm,disk,x_mm,y_mm,z_mm,B_x_mm,B_y_mm\n0,9,0,0,180,8,0\n",
        ":1: unknown column 'B_x_mm' (a cable's holes are three columns: B_x_mm, B_y_mm, B_z_mm)",
    ),
]


@pytest.mark.parametrize("text,message", BROKEN)
def test_broken_measurement_files(tmp_path, text, message):
    path = tmp_path / "m.csv"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        compare(Spec.of(ROBOT, ROUTING), load_measured(path, ["cable"]))
    assert str(info.value).startswith(str(path) + message)
    (tmp_path / "r.yaml").write_text(YAML)
    r = CliRunner().invoke(app, ["compare", str(tmp_path / "r.yaml"), str(path), "-o", str(tmp_path / "out")])
    assert r.exit_code == 2 and message in r.stderr and not (tmp_path / "out").exists()


def test_compare_command(tmp_path):
    (tmp_path / "r.yaml").write_text(YAML)
    synthetic(tmp_path / "m.csv", [0, 5, 10], scale=0.9, offset=0.5, noise=0.05)
    r = CliRunner().invoke(
        app,
        ["compare", str(tmp_path / "r.yaml"), str(tmp_path / "m.csv"), "--fit", "--json", "-o", str(tmp_path / "out")],
    )
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    for key in ("max_error_mm", "rms_error_mm", "max_deflection_mm", "max_error_pct_deflection", "points", "pulls"):
        assert key in doc
    assert set(doc["fit"]) >= {"pull_scale", "pull_offset_mm", "max_error_mm", "rms_error_mm"}
    assert doc["points"] == 60 and len(doc["pulls"]) == 3
    lines = (tmp_path / "out" / "compare.csv").read_text().splitlines()
    assert lines[0].startswith("pull_mm,disk,point,x_mm,y_mm,z_mm,model_x_mm,model_y_mm,model_z_mm,error_mm")
    assert len(lines) == 61 and ",cable," in lines[-1]
    assert (tmp_path / "out" / "compare.png").read_bytes()[:4] == b"\x89PNG"


def test_a_file_with_no_line_break_is_refused_in_bounded_memory(tmp_path):
    """A path to /dev/zero (no newline, no end) was read whole: all memory, then the OOM killer.
    Run in a child with a 1 GiB address-space limit and a timeout, so a regression fails here
    instead of taking the machine."""
    import subprocess
    import sys

    (tmp_path / "r.yaml").write_text(YAML)
    os.symlink("/dev/zero", tmp_path / "zero.csv")
    limit = "import resource; resource.setrlimit(resource.RLIMIT_AS, (2**30, 2**30)); "
    for args in (["compare", "r.yaml", "zero.csv", "-o", "cz"], ["design", "r.yaml", "--target", "zero.csv"]):
        code = limit + f"import sys; sys.argv = ['cablebot', *{args!r}]; from cablebot.cli import main; main()"
        r = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, r.stderr[-2000:]
        assert r.stderr.splitlines() == ["error: zero.csv:1: no line break in the first 64 KiB: not a CSV table"]
    assert not (tmp_path / "cz").exists()


def test_a_file_past_the_size_bound_is_refused(tmp_path, monkeypatch):
    import cablebot.measure.measured as measured

    monkeypatch.setattr(measured, "MAX_FILE_BYTES", 1000)
    path = tmp_path / "m.csv"
    path.write_text("pull_mm,disk,x_mm,y_mm,z_mm\n" + "0,9,0,0,180\n" * 100)
    with pytest.raises(InputError, match=r"m\.csv: is larger than "):
        load_measured(path, ["cable"])
    path.write_text("pull_mm,disk,x_mm,y_mm,z_mm\n" + "0,9,0,0,180\n" * 50)
    assert len(load_measured(path, ["cable"]).disks) == 50


@pytest.mark.slow
def test_the_help_example_registers_and_unregistered_looking_errors_are_warned(tmp_path):
    """compare --help's example ran without --register: 306 mm errors on a 180 mm robot, exit 0,
    no word about it. The example now registers; without --register such errors are warned."""
    import re
    from pathlib import Path

    root = Path(__file__).parents[1]
    shown = CliRunner().invoke(app, ["compare", "--help"]).stdout
    paragraph = re.split(r"\n\s*\n", shown.split("Example: cablebot ")[1])[0]  # up to the blank line
    example = paragraph.split()
    assert "--register" in example
    args = [str(root / a) if a.endswith((".yaml", ".csv")) else a for a in example[1:]]
    warned = "add --register"
    r = CliRunner().invoke(app, ["compare", *args, "-o", str(tmp_path / "a")])
    assert r.exit_code == 0 and warned not in r.stderr, r.stderr
    unregistered = [a for a in args if a != "--register"]
    r = CliRunner().invoke(app, ["compare", *unregistered, "-o", str(tmp_path / "b")])
    assert r.exit_code == 0 and warned in r.stderr
    assert re.search(r"warning: the RMS error \(\d+ mm\) is more than 25% of the robot's length \(180 mm\)", r.stderr)


@pytest.mark.parametrize(
    "text,message",
    [
        ("disk,x_mm,y_mm,z_mm\n0,0,0,0\n1,0,0,2_0\n", ":3: z_mm: '2_0' is not a number"),
        ("disk,x_mm,y_mm,z_mm,z_mm\n0,0,0,0,1\n", ":1: column z_mm is given twice"),
        ("disk,x_mm,y_mm,z_mm\n0,0,0,0,7\n", ":2: 5 values, the header has 4"),
    ],
)
def test_target_profiles_follow_the_same_rules(tmp_path, text, message):
    from cablebot.measure.measured import load_target_profile

    path = tmp_path / "t.csv"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_target_profile(path, 1)
    assert str(info.value).startswith(str(path) + message)


def test_what_cablebot_writes_is_read_back_and_nothing_else(tmp_path):
    """A sweep's profiles.csv (with the disk normals) is a valid measured file; a solve -o profile of
    two cables (each cable's holes) a valid target profile; a column cablebot does not know in
    either is refused (G12)."""
    from cablebot.measure.measured import load_target_profile

    (tmp_path / "r.yaml").write_text(YAML)
    run = CliRunner().invoke
    assert (
        run(
            app,
            ["sweep", str(tmp_path / "r.yaml"), "--start", "0", "--stop", "4", "--num", "3", "-o", str(tmp_path / "s")],
        ).exit_code
        == 0
    )
    measured = load_measured(tmp_path / "s" / "profiles.csv", ["cable"])
    assert set(measured.holes) == {"cable"} and len(measured.disks) == 30
    report = compare(Spec.of(ROBOT, ROUTING), measured)
    assert report.nominal.max_error_mm < 1e-9  # the model against itself, holes included
    two = tmp_path / "two.csv"
    r = run(app, ["solve", "routings/two_cables.yaml", "-d", "A=3", "-o", str(two)])
    assert r.exit_code == 0, r.stderr
    header = two.read_text().splitlines()[0]
    assert "A_x_mm" in header and "B_z_mm" in header
    target = load_target_profile(two, 9)
    np.testing.assert_allclose(target, np.loadtxt(two, delimiter=",", skiprows=1)[:, 1:4])
    lines = two.read_text().splitlines()
    two.write_text("\n".join([lines[0].replace("B_y_mm", "B_yy_mm"), *lines[1:]]) + "\n")
    with pytest.raises(InputError, match=r"two\.csv:1: unknown column 'B_x_mm'"):  # B's triple is incomplete
        load_target_profile(two, 9)


@pytest.mark.parametrize(
    "make",
    [
        # several cables: every cable's holes (A_x_mm...), the pulled cable's compared as the backbone
        [
            "sweep",
            "routings/two_cables.yaml",
            "--cable",
            "B",
            "-d",
            "A=4",
            "--start",
            "0",
            "--stop",
            "6",
            "--step",
            "3",
        ],
        # the rod with friction writes the one cable's tension as tension_EI_per_mm2
        [
            "sweep",
            "routings/paper_mixed.yaml",
            "--model",
            "mechanics",
            "--start",
            "0",
            "--stop",
            "6",
            "--num",
            "3",
            "--friction",
            "0.2",
        ],
        [
            "sweep",
            "routings/two_section.yaml",
            "--cable",
            "s2b",
            "--model",
            "mechanics",
            "--start",
            "0",
            "--stop",
            "2",
            "--num",
            "2",
        ],
    ],
)
def test_the_profiles_cablebot_writes_are_measured_files_it_reads(tmp_path, make):
    # the column check (G12) refused these at first (A_x_mm, cable_tension_EI_per_mm2 unknown)
    # every cable's hole columns are now read as that cable's holes (NAME_x_mm...)
    import cablebot

    r = CliRunner().invoke(app, [*make, "-o", str(tmp_path / "s"), "-q"])
    assert r.exit_code == 0, r.output
    spec = cablebot.load(make[1])
    pulled = make[make.index("--cable") + 1] if "--cable" in make else None
    path = tmp_path / "s" / "profiles.csv"
    if "s2b" in make:  # the rod's NAME_tension_N columns are inputs in a measured file: s2b both pulled and tensioned
        with pytest.raises(InputError, match=r"profiles\.csv:1: s2b_tension_N: cable s2b is both held at a pull"):
            load_measured(path, spec.names, pulled)
        return
    measured = load_measured(path, spec.names, pulled)
    assert set(measured.holes) == set(spec.names) and len(measured.configurations) == 3
    held = {"A": 4.0} if "A=4" in make else {}
    if "--friction" in make:
        spec = spec.with_friction(float(make[make.index("--friction") + 1]))
    model = "mechanics" if "mechanics" in make else "kinematic"
    report = compare(spec, measured, inputs=Inputs(held=held, model=model))
    assert report.nominal.max_error_mm < 1e-6  # the model against itself, holes included


def test_columns_like_no_known_name_are_not_read_and_said(tmp_path):
    # a camera's frame number and time: not misspellings, so read past with a warning, not refused
    (tmp_path / "m.csv").write_text("frame,pull_mm,disk,x_mm,y_mm,z_mm,time_s\n1,0,9,0,0,180,0.5\n")
    measured = load_measured(tmp_path / "m.csv", ["cable"])
    assert measured.ignored == ("frame", "time_s") and measured.points.tolist() == [[0, 0, 180]]
    (tmp_path / "r.yaml").write_text(YAML)
    r = CliRunner().invoke(
        app, ["compare", str(tmp_path / "r.yaml"), str(tmp_path / "m.csv"), "-o", str(tmp_path / "out")]
    )
    assert r.exit_code == 0, r.stderr
    assert f"warning: {tmp_path / 'm.csv'}:1: columns not read: frame, time_s" in " ".join(r.stderr.split())


def test_the_fit_is_calibrates_pull_law_with_intervals_and_flags(tmp_path):
    """compare --fit is calibrate's pull-law case: intervals that hold the truth, and a law the
    pulls cannot determine (two pulls: 0 and 5 mm, the issue's 1.305 and 2.559) flagged."""
    spec = Spec.of(ROBOT, ROUTING)
    several = load_measured(synthetic(tmp_path / "m.csv", [0, 3, 6, 9, 12], 0.92, 0.6, noise=0.02), ["cable"])
    report = compare(spec, several, fit=True)
    found = report.calibration["parameters"]
    for name, truth in (("pull_scale", 0.92), ("pull_offset", 0.6)):
        low, high = found[name]["ci95"]
        assert found[name]["identifiable"] and low <= truth <= high, (name, found[name])
    assert report.fitted.law.scale == pytest.approx(found["pull_scale"]["value"])
    two = load_measured(synthetic(tmp_path / "two.csv", [0, 5], 0.92, 0.6, noise=0.02), ["cable"])
    report = compare(spec, two, fit=True)
    assert not report.calibration["identifiable"]
    assert all(p["value"] is None for p in report.calibration["parameters"].values())
    assert any("do not determine" in w for w in report.warnings)


def test_a_fitted_pull_law_replaces_the_files_own(tmp_path):
    """A file that already has a pull law: the fitted law is the whole law (its values are
    absolute), so the fitted model is solved with it alone, not on top of the file's."""
    spec = Spec.of(ROBOT, ROUTING)
    measured = load_measured(synthetic(tmp_path / "m.csv", [0, 3, 6, 9, 12], 0.92, 0.6, noise=0.0), ["cable"])
    with_law = replace(spec, cables=(replace(spec.cables[0], pull_scale=0.8, pull_offset_mm=0.3),))
    report = compare(with_law, measured, fit=True)
    assert report.fitted.law.scale == pytest.approx(0.92, abs=1e-6)
    assert report.fitted.law.offset_mm == pytest.approx(0.6, abs=1e-5)
    assert report.fitted.errors.max() < 1e-5
    assert report.nominal.errors.max() > 0.1  # the file's own law is what nominal solves
