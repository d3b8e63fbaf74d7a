"""The command line end to end, on files in a temporary folder."""

import json
import os

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import Robot, max_pull, solve
from cablebot.cli import app

MIXED_ROBOT = Robot(180, 9, 8, 12)
MIXED_ROUTING = MIXED_ROBOT.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])
MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mixed.yaml").write_text(MIXED)
    return tmp_path


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def read_profile(path):
    return np.loadtxt(path, delimiter=",", skiprows=1)


def test_solve_writes_the_profile_to_the_default_file(work):
    r = run("solve", "mixed.yaml", "-d", 15)
    assert r.exit_code == 0, r.stderr
    assert r.stdout == ""  # data in the file, the summary on stderr
    assert "outputs/mixed_d15.csv" in r.stderr and "pull 15 mm" in r.stderr
    path = work / "outputs" / "mixed_d15.csv"
    header = path.read_text().splitlines()[0]
    assert header == "disk,x_mm,y_mm,z_mm,cable_x_mm,cable_y_mm,cable_z_mm,normal_x,normal_y,normal_z,physical"
    table = read_profile(path)
    robot = Robot(180, 9, 8, 12)
    profile = solve(robot, robot.routing([30, 30, 30, 30, 0, -30, -30, -30, -30]), 15)
    assert table.shape == (10, 11) and (table[:, 10] == (not profile.warnings)).all()
    np.testing.assert_array_equal(table[:, 0], np.arange(10))
    # at least 10 significant digits survive the file
    np.testing.assert_allclose(table[:, 1:4], profile.points, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(table[:, 4:7], profile.holes, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(table[:, 7:10], profile.normals, rtol=1e-10, atol=1e-10)
    assert not list((work / "outputs").glob(".*"))  # no temporary files left


def test_shell_loop_writes_distinct_files_and_nothing_on_stdout(work):
    for d in (5, 10, 2.5):
        r = run("solve", "mixed.yaml", "-d", d)
        assert r.exit_code == 0 and r.stdout == ""
    assert sorted(p.name for p in (work / "outputs").iterdir()) == ["mixed_d10.csv", "mixed_d2.5.csv", "mixed_d5.csv"]


def test_solve_to_stdout_and_json(work):
    r = run("solve", "mixed.yaml", "--pull", 10, "-o", "-")
    assert r.exit_code == 0 and r.stdout.startswith("disk,x_mm,")
    assert len(r.stdout.strip().splitlines()) == 11
    r = run("solve", "mixed.yaml", "-d", 10, "--json", "-o", "p.csv")
    doc = json.loads(r.stdout)
    assert doc["output"] == "p.csv" and (work / "p.csv").exists()
    assert doc["tip_mm"] == pytest.approx([34.4584, 77.6923, 147.9473], abs=1e-4)  # docs/model.md
    assert doc["max_cable_residual_mm"] < 1e-9
    assert {"pulls_mm", "max_pull_mm", "tip_deflection_mm", "tip_bend_deg", "timing"} <= set(doc)


@pytest.mark.parametrize(
    "args,code,message",
    [
        (["-d", "-3"], 2, "pull: -3 mm is negative: a cable can pull, not push"),
        (["-d", "abc"], 2, "option -d/--pull: 'abc' is not a number of mm"),
        (
            ["-d", "500"],
            3,
            "a pull of 500 mm cannot be reached: the largest reachable pull for this robot "
            f"and routing is {max_pull(MIXED_ROBOT, MIXED_ROUTING)!r} mm",
        ),
        (["-d", "5", "--json", "-o", "-"], 2, "--json prints JSON on stdout"),
    ],
)
def test_bad_options_exit_cleanly_and_write_nothing(work, args, code, message):
    r = run("solve", "mixed.yaml", *args)
    assert r.exit_code == code
    assert message in " ".join(r.stderr.split())
    assert "Traceback" not in r.stderr and r.stdout == ""
    assert not (work / "outputs").exists()


def test_bad_file_and_missing_file(work):
    (work / "bad.yaml").write_text(MIXED.replace("a: 8", "a: -8"))
    r = run("solve", "bad.yaml", "-d", 5)
    assert r.exit_code == 2
    assert "bad.yaml:4: robot.a: -8 is not positive" in r.stderr
    r = run("solve", "missing.yaml", "-d", 5)
    assert r.exit_code == 2 and "missing.yaml: no such file" in r.stderr
    r = run("solve", "mixed.yaml")
    assert r.exit_code == 2  # -d is required
    assert not (work / "outputs").exists()


def test_interrupted_write_leaves_no_file(work, monkeypatch):
    import cablebot.output.files as files

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    real_replace = os.replace
    monkeypatch.setattr(files.os, "replace", interrupted)
    r = run("solve", "mixed.yaml", "-d", 5)
    monkeypatch.setattr(files.os, "replace", real_replace)
    assert r.exit_code == 130 and "interrupted" in r.stderr
    assert list((work / "outputs").iterdir()) == []


def test_info(work):
    r = run("info", "mixed.yaml")
    assert r.exit_code == 0
    assert "La (cable inside the robot): 183.393757 mm" in r.stdout  # docs/model.md: 183.3938
    doc = json.loads(run("info", "mixed.yaml", "--json").stdout)
    assert doc["cables"]["cable"]["La_mm"] == pytest.approx(183.3938, abs=1e-4)
    assert len(doc["cables"]["cable"]["segment_cable_mm"]) == 9


def test_version_and_help_with_an_example_for_every_command():
    from cablebot import __version__

    r = run("--version")
    assert r.exit_code == 0 and __version__ in r.stdout
    group = app
    commands = group.list_commands(None)
    assert {"solve", "info"} <= set(commands)
    for name in commands:
        r = run(name, "--help")
        assert r.exit_code == 0 and "Example: cablebot " + name in " ".join(r.stdout.split()), name


def test_python_dash_m(work):
    import subprocess
    import sys

    r = subprocess.run(
        [sys.executable, "-m", "cablebot", "solve", "mixed.yaml", "-d", "3", "-o", "-"],
        capture_output=True,
        text=True,
        cwd=work,
    )
    assert r.returncode == 0 and r.stdout.startswith("disk,")


def test_solve_imports_neither_scipy_nor_matplotlib(work):
    import subprocess
    import sys

    code = (
        "import sys; from cablebot.cli import app\n"
        "try:\n    app(['solve', 'mixed.yaml', '-d', '5'])\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in ('scipy', 'matplotlib') if m in sys.modules))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=work)
    assert r.stdout.strip() == "[]", r.stderr


def png_size(path):
    import struct

    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_sweep_writes_tip_and_profiles(work):
    r = run("sweep", "mixed.yaml", "--start", 0, "--stop", 10, "--step", 0.5)
    assert r.exit_code == 0, r.stderr
    assert r.stdout == ""
    folder = work / "outputs" / "mixed_sweep"
    tip_lines = (folder / "tip.csv").read_text().splitlines()
    assert tip_lines[0] == "pull_mm,tip_x_mm,tip_y_mm,tip_z_mm,deflection_mm,tip_bend_deg,physical"
    tip = np.loadtxt(folder / "tip.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(tip[:, 0], np.arange(21) * 0.5)
    np.testing.assert_allclose(tip[:, 4], np.linalg.norm(tip[:, 1:4] - [0, 0, 180], axis=1), atol=1e-9)
    profiles_header = (folder / "profiles.csv").read_text().splitlines()[0]
    assert profiles_header == "pull_mm,disk,x_mm,y_mm,z_mm,cable_x_mm,cable_y_mm,cable_z_mm,normal_x,normal_y,normal_z"
    table = np.loadtxt(folder / "profiles.csv", delimiter=",", skiprows=1)
    assert table.shape == (21 * 10, 11)
    robot = Robot(180, 9, 8, 12)
    at_10 = solve(robot, robot.routing([30, 30, 30, 30, 0, -30, -30, -30, -30]), 10)
    rows = table[table[:, 0] == 10]
    np.testing.assert_allclose(rows[:, 2:5], at_10.points, atol=1e-9)
    np.testing.assert_allclose(tip[20, 1:4], at_10.tip, atol=1e-9)
    # the tip disk's bend: angle between its normal and z
    w = at_10.normals[-1]
    assert tip[20, 5] == pytest.approx(np.degrees(np.arccos(w[2])), abs=1e-7)


def test_sweep_by_count_and_plot(work):
    r = run("sweep", "mixed.yaml", "--start", 2, "--stop", 10, "--num", 5, "-o", "sw", "--plot")
    assert r.exit_code == 0, r.stderr
    tip = np.loadtxt(work / "sw" / "tip.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(tip[:, 0], [2, 4, 6, 8, 10])
    assert png_size(work / "sw" / "sweep.png") >= (1600, 1000)


def test_sweep_past_the_largest_pull_writes_what_it_solved_and_exits_3(work):
    r = run("sweep", "mixed.yaml", "--start", 138, "--stop", 146, "--step", 2, "-o", "sw")
    assert r.exit_code == 3
    assert "a pull of 144 mm cannot be reached" in r.stderr
    assert f"{max_pull(MIXED_ROBOT, MIXED_ROUTING)!r} mm" in r.stderr
    tip = np.loadtxt(work / "sw" / "tip.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(tip[:, 0], [138, 140, 142])


@pytest.mark.parametrize(
    "args,message",
    [
        (["--start", 0, "--stop", 5, "--step", 1, "--num", 3], "give exactly one of --step and --num"),
        (["--start", 0, "--stop", 5], "give exactly one of --step and --num"),
        (["--start", 5, "--stop", 1, "--step", 1], "--stop 1 is below --start 5"),
        (["--start", -2, "--stop", 1, "--step", 1], "-2 mm is negative"),
        (["--start", 0, "--stop", 1, "--step", 0], "0 is not a positive step"),
    ],
)
def test_bad_sweeps_exit_2_and_write_nothing(work, args, message):
    r = run("sweep", "mixed.yaml", *args)
    assert r.exit_code == 2 and message in r.stderr
    assert not (work / "outputs").exists()


def test_plot_writes_a_large_png(work):
    r = run("plot", "mixed.yaml", "-d", 5, "-d", 10)
    assert r.exit_code == 0, r.stderr
    assert r.stdout == ""
    width, height = png_size(work / "outputs" / "mixed.png")
    assert width >= 1600 and height >= 1000
    r = run("plot", "mixed.yaml", "-d", 5, "-d", 400, "-o", "x.png")
    assert r.exit_code == 3 and not (work / "x.png").exists()
