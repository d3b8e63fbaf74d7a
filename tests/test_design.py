"""Inverse problems: reach finds the pull of a known profile; design recovers known routings."""

import json
import os

import numpy as np
import pytest

os.environ["_TYPER_FORCE_DISABLE_TERMINAL"] = "1"
from typer.testing import CliRunner  # noqa: E402

from cablebot import InputError, Robot, solve  # noqa: E402
from cablebot.cli import app  # noqa: E402
from cablebot.design import allowed_angles, design, reach  # noqa: E402
from cablebot.routing_file import load_routing_file  # noqa: E402

PAPER = Robot(180, 9, 8, 12)
SMALL = Robot(100, 5, 8, 8)  # 7^5 = 16,807 routings


@pytest.mark.parametrize("phi,pull", [([30, 30, 30, 30, 0, -30, -30, -30, -30], 12.345), ([60] * 9, 7.5), (0, 3.0)])
def test_reach_finds_the_pull_of_a_known_profile(phi, pull):
    routing = PAPER.routing(phi)
    target = solve(PAPER, routing, pull).tip
    found, profile, distance = reach(PAPER, routing, target)
    assert found == pytest.approx(pull, abs=1e-5)
    assert distance < 1e-6


def test_reach_of_an_unreachable_point_is_the_closest():
    routing = PAPER.routing(0)
    pull, profile, distance = reach(PAPER, routing, np.array([0.0, 0.0, 500.0]))
    assert pull == pytest.approx(0.0, abs=1e-6) and distance == pytest.approx(320.0, abs=1e-6)


def test_allowed_angles():
    assert list(allowed_angles(PAPER)) == [-150, -120, -90, -60, -30, 0, 30, 60, 90, 120, 150]
    assert list(allowed_angles(PAPER, 60)) == [-60, -30, 0, 30, 60]
    assert list(allowed_angles(Robot(100, 5, 8, 4))) == [-90, 0, 90]


@pytest.mark.parametrize("phi,pull", [([45, 45, -45, 0, 90], 6.0), ([0, 90, 90, -135, 45], 9.0)])
def test_design_recovers_a_known_tip(phi, pull):
    target = solve(SMALL, SMALL.routing(phi), pull).tip
    result = design(SMALL, tip=target, top=3)
    best = result.candidates[0]
    assert best.tip_error_mm < 0.01
    # every reported candidate is an ordinary solve of its own routing at its pull
    again = solve(SMALL, best.routing, best.pull_mm)
    assert np.linalg.norm(again.tip - target) == pytest.approx(best.tip_error_mm, abs=1e-9)
    assert len({c.routing.phi_deg for c in result.candidates}) == 3


def test_design_recovers_the_routing_of_a_target_profile():
    phi, pull = [45, -90, 0, 135, -45], 7.0
    target = solve(SMALL, SMALL.routing(phi), pull).points
    result = design(SMALL, target_profile=target, top=2)
    best = result.candidates[0]
    assert best.routing.phi_deg == tuple(float(p) for p in phi)
    assert best.pull_mm == pytest.approx(pull, abs=1e-4)
    assert best.profile_rms_mm < 1e-5


def test_design_respects_max_phi():
    target = solve(SMALL, SMALL.routing([45, 45, -45, 0, 90]), 6.0).tip
    result = design(SMALL, tip=target, top=2, max_phi_deg=45)
    assert all(abs(p) <= 45 for c in result.candidates for p in c.routing.phi_deg)


def test_design_needs_one_target():
    with pytest.raises(InputError, match="not both"):
        design(SMALL)
    with pytest.raises(InputError, match="the target profile has 3 disks, the robot has 6"):
        design(SMALL, target_profile=np.zeros((3, 3)))


def test_design_and_reach_commands(tmp_path):
    (tmp_path / "robot.yaml").write_text("robot:\n  L0: 100\n  n: 5\n  a: 8\n  holes: 8\n")
    target = solve(SMALL, SMALL.routing([45, 45, -45, 0, 90]), 6.0)
    r = CliRunner().invoke(app, ["design", str(tmp_path / "robot.yaml"), "--tip", *map(str, target.tip), "--top", "2",
                                 "--json", "-o", str(tmp_path / "des")])
    assert r.exit_code == 0, r.stderr
    found = json.loads(r.stdout)["designs"]
    assert len(found) == 2 and {"phi", "pull_mm", "tip_error_mm", "file"} <= set(found[0])
    spec = load_routing_file(found[0]["file"])  # what `cablebot solve` reads
    assert list(spec.routing.phi_deg) == found[0]["phi"]
    r2 = CliRunner().invoke(app, ["solve", found[0]["file"], "-d", str(found[0]["pull_mm"]), "--json", "-o",
                                  str(tmp_path / "p.csv")])
    tip = json.loads(r2.stdout)["tip_mm"]
    assert np.linalg.norm(np.array(tip) - target.tip) == pytest.approx(found[0]["tip_error_mm"], abs=1e-6)
    # a target profile with the wrong number of disks
    (tmp_path / "t.csv").write_text("disk,x_mm,y_mm,z_mm\n0,0,0,0\n1,0,0,20\n")
    r = CliRunner().invoke(app, ["design", str(tmp_path / "robot.yaml"), "--target", str(tmp_path / "t.csv")])
    assert r.exit_code == 2 and "2 disks given, the robot has 6" in r.stderr
    r = CliRunner().invoke(app, ["design", str(tmp_path / "robot.yaml"), "--tip", "1", "x", "3"])
    assert r.exit_code == 2
    # reach writes the profile like solve
    (tmp_path / "r.yaml").write_text("robot:\n  L0: 100\n  n: 5\n  a: 8\n  holes: 8\n"
                                     "routing:\n  phi: [45, 45, -45, 0, 90]\n")
    r = CliRunner().invoke(app, ["reach", str(tmp_path / "r.yaml"), "--tip", *map(str, target.tip), "--json",
                                 "-o", str(tmp_path / "reach.csv")])
    doc = json.loads(r.stdout)
    assert doc["pull_mm"] == pytest.approx(6.0, abs=1e-5) and doc["distance_mm"] < 1e-6
    assert (tmp_path / "reach.csv").read_text().startswith("disk,x_mm,")
