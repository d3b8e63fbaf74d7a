"""Large rotations and the rod solver's budget: a tip twist ramped in by a few continuation steps
(the closed form of a free twist, and the held-cable case of issue 31 in a few iterations), the
iteration and time budget (RodSettings, --max-iterations) with its one-line message, and Ctrl-C
answered within a second during a long solve."""

import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from cablebot import InputError, Robot, SolverError
from cablebot.kinematic.cables import Cable
from cablebot.robot.loads import Loads
from cablebot.rod import RodSettings, solve_rod_cables

ROBOT = Robot(200, 10, 8, 12, E=54000, backbone_diameter=1.4)
CABLE = (Cable("cable", 0, ROBOT.routing(0)),)
GJ = ROBOT.bending_stiffness / (1 + ROBOT.nu)
#: Elements per segment of the library tests: fewer than the default 20 (the dense eigenvalues of
#: the stability test with a tip moment cost the cube of the count), the same iterations.
ELEMENTS = 8
TWIST = """robot: {L0: 200, n: 10, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}
routing: {phi: 0}
loads: {tip_moment_Nmm: [0, 0, MOMENT]}
"""


def twist(moment):
    return Loads(tip_moment_Nmm=(0, 0, moment))


@pytest.mark.parametrize("moment", [50.0, 2000.0])
def test_a_free_tip_twist_turns_every_disk_by_m_s_over_gj_and_leaves_the_axis_straight(moment):
    # no cable carries anything: u = (0, 0, M / GJ) exactly, and the discrete frames are products
    # of exact rotations about the axis; 2000 N mm turns the tip by 53 rad, in one step
    rod = solve_rod_cables(ROBOT, CABLE, loads=twist(moment), elements_per_segment=4)
    s = np.linspace(0, ROBOT.L0, ROBOT.n + 1)
    assert np.abs(rod.points - np.stack([0 * s, 0 * s, s], axis=1)).max() < 1e-9
    angle = moment * s / GJ
    turned = np.stack(
        [np.cos(angle), np.sin(angle), 0 * s, -np.sin(angle), np.cos(angle), 0 * s, 0 * s, 0 * s, 1 + 0 * s], axis=1
    ).reshape(-1, 3, 3)
    assert np.abs(rod.frames - np.swapaxes(turned, 1, 2)).max() < 1e-9
    assert rod.iterations <= 3


def test_a_tip_twist_with_a_held_cable_takes_a_few_iterations_and_stays_near_the_axis():
    # issue 31: 516 Newton iterations, a step limited to a quarter radian of the frames' turn;
    # a twist the step's predictor foresees to a tenth of its length is one step now
    rod = solve_rod_cables(ROBOT, CABLE, {"cable": 0.0}, loads=twist(2000.0), elements_per_segment=ELEMENTS)
    assert rod.iterations <= 20
    cable = rod.cables["cable"]
    assert cable.slack_mm == 0 and cable.tension > 0  # the held cable resists the twist
    # the twist lengthens the cable's chords: held, they pull the backbone off the axis a little
    assert np.hypot(*rod.points[-1, :2]) < 0.05 * ROBOT.L0
    assert np.abs(rod.length_residual_mm) < 1e-9


@pytest.mark.slow
def test_the_long_step_lands_where_short_steps_go(monkeypatch):
    # the 2000 N mm twist with every step held to the fixed bound of a quarter radian (the rule
    # before long steps were accepted, 516 iterations): the same shape (the stability test, the
    # same on both, left out: it is most of the time)
    import cablebot.rod.solve as solve

    monkeypatch.setattr(solve, "diverges", lambda state, budget=None: False)
    direct = solve_rod_cables(ROBOT, CABLE, {"cable": 0.0}, loads=twist(2000.0))
    monkeypatch.setattr(solve, "_SHARE", 0.0)
    careful = solve_rod_cables(ROBOT, CABLE, {"cable": 0.0}, loads=twist(2000.0))
    assert careful.iterations > 20 * direct.iterations
    assert np.abs(careful.points - direct.points).max() < 1e-8
    assert np.abs(careful.frames - direct.frames).max() < 1e-9
    assert careful.tension == pytest.approx(direct.tension, rel=1e-9)


def test_the_iteration_budget_stops_the_solve_saying_how_far_it_got():
    with pytest.raises(SolverError) as e:
        solve_rod_cables(ROBOT, CABLE, {"cable": 0.0}, loads=twist(2000.0), settings=RodSettings(max_iterations=3))
    text = str(e.value)
    assert "\n" not in text
    assert "its budget of 3 Newton iterations, 0% of the way from the unloaded robot" in text
    assert "residual on the step past it" in text and "allow more max_iterations" in text and "--" not in text


def test_the_time_limit_stops_a_long_solve_within_a_fraction_of_a_second_more():
    # 5000 N mm: the path passes the twist of a full turn per segment, where the held cable is
    # straight again; past a second the limit stops it, within one Newton step or eigenvalue wait
    start = time.monotonic()
    with pytest.raises(SolverError, match=r"its time limit of 1 s, [0-9.]+% of the way"):
        solve_rod_cables(ROBOT, CABLE, {"cable": 0.0}, loads=twist(5000.0), settings=RodSettings(time_limit_s=1))
    assert time.monotonic() - start < 3


@pytest.mark.parametrize(
    "settings, said",
    [
        ({"max_iterations": 0}, "0 is not a whole number from 1 to 1e9"),
        ({"max_iterations": 2.5}, "2.5 is not a whole number"),
        ({"max_iterations": True}, "True is not a whole number"),
        ({"time_limit_s": 0}, "0 is not a time in seconds"),
        ({"time_limit_s": math.inf}, "inf is not a time in seconds"),
    ],
)
def test_settings_that_are_no_budget_are_refused(settings, said):
    with pytest.raises(InputError, match=said):
        RodSettings(**settings)


def _cli(*args, **kw):
    return subprocess.run([sys.executable, "-m", "cablebot", *args], capture_output=True, text=True, **kw)


@pytest.mark.parametrize(
    "command",
    [
        ["solve", "FILE", "--model", "mechanics", "-d", "0", "-o", "OUT.csv"],
        ["sweep", "FILE", "--model", "mechanics", "--start", "0", "--stop", "1", "--step", "1", "-o", "OUT.csv"],
        ["plot", "FILE", "--model", "mechanics", "-d", "0", "-o", "OUT.png"],
    ],
)
def test_max_iterations_on_the_command_line_is_exit_1_with_one_line_and_no_file(tmp_path, command):
    path = tmp_path / "twist.yaml"
    path.write_text(TWIST.replace("MOMENT", "2000"))
    out = [a.replace("FILE", str(path)).replace("OUT", str(tmp_path / "out")) for a in command]
    run = _cli(*out, "--max-iterations", "3", cwd=tmp_path)
    assert run.returncode == 1, run.stderr
    lines = run.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: the rod stopped at its budget of 3 Newton iterations")
    assert "allow more --max-iterations or ask for less" in lines[0]
    assert not list(tmp_path.glob("out*"))


def test_max_iterations_that_is_no_count_is_exit_2(tmp_path):
    path = tmp_path / "twist.yaml"
    path.write_text(TWIST.replace("MOMENT", "2000"))
    for value in ("0", "2e9"):
        run = _cli("solve", str(path), "--model", "mechanics", "-d", "0", "--max-iterations", value, cwd=tmp_path)
        assert run.returncode == 2 and run.stderr.count("\n") == 1 and "--max-iterations" in run.stderr


def test_ctrl_c_during_a_long_rod_solve_answers_within_a_second(tmp_path):
    path = tmp_path / "twist.yaml"
    path.write_text(TWIST.replace("MOMENT", "5000"))
    proc = subprocess.Popen(
        [sys.executable, "-m", "cablebot", "solve", str(path), "--model", "mechanics", "-d", "0", "-o", "x.csv"],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=os.environ | {"COLUMNS": "200"},
    )
    time.sleep(1.5)
    assert proc.poll() is None, proc.communicate()
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert time.monotonic() - sent < 1.5
    assert proc.returncode == 130 and err.strip() == "error: interrupted: no file was left half-written"
    assert not (tmp_path / "x.csv").exists()
