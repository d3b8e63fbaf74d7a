"""design --target: a profile made by a routing of the search space is found (hostile F4), the
output never says "not met" without a bound above zero, and searches too big for time or memory
are refused before any work (hostile F13)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import InputError, Robot, solve
from cablebot.cli import app
from cablebot.inverse.design import design
from cablebot.inverse.halves import check_size
from cablebot.inverse.reach import Target

PAPER = Robot(180, 9, 8, 12, disk_radius=10, disk_thickness=2)  # routings/paper_robot.yaml


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.mark.parametrize(
    "phi,pull",
    [
        ([30] * 9, 12.0),  # the README's example
        ([90, -30, 0, 150, -60, 30, 120, -90, 0], 25.0),  # an irregular routing at a large pull
    ],
)
def test_a_profile_of_a_known_routing_is_met(phi, pull):
    target = solve(PAPER, PAPER.routing(phi), pull).points
    found = design(PAPER, target=Target(profile_mm=target), top=2)
    best = found.candidates[0]
    # checked on the model, not on design's own error: the written routing at its pull gives the target
    again = solve(PAPER, PAPER.routing(list(best.routing.phi_deg)), best.pull_mm).points
    assert np.sqrt(((again - target) ** 2).sum(axis=1).mean()) <= 1e-6
    assert list(best.routing.phi_deg) == phi and best.pull_mm == pytest.approx(pull, abs=1e-5)
    assert found.certified and found.gap_mm <= 1e-6


def test_an_unmet_profile_without_a_bound_is_not_called_unreachable(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "robot.yaml").write_text("robot: {L0: 180, n: 9, a: 8, holes: 12}\n")
    target = solve(PAPER, PAPER.routing([30] * 9), 12.0).points
    target[5:] += [3.0, 0.0, 0.0]  # a kink no routing makes
    rows = "\n".join(f"{k},{p[0]:.17g},{p[1]:.17g},{p[2]:.17g}" for k, p in enumerate(target))
    (tmp_path / "t.csv").write_text("disk,x_mm,y_mm,z_mm\n" + rows + "\n")
    r = run("design", "robot.yaml", "--target", "t.csv", "--top", 1, "--json", "-o", "d")
    assert r.exit_code == 0, r.stderr
    search = json.loads(r.stdout)["search"]
    assert search["lower_bound_mm"] == 0.0 and not search["certified"]
    said = " ".join(r.stderr.split())
    assert "the target is not met" not in said  # F4: it does not know that
    assert "no design found that meets the target" in said and "lower bound is 0 mm" in said


@pytest.mark.parametrize("n", [1, 2])
def test_thousands_of_holes_are_refused_before_any_work(tmp_path, monkeypatch, n):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "r.yaml").write_text(f"robot: {{L0: 100, n: {n}, a: 5, holes: 3600}}\n")
    r = run("design", "r.yaml", "--tip", 10, 0, 95)
    assert r.exit_code == 2
    assert "3599 allowed angles need about" in r.stderr and "the limit is 100,000" in r.stderr
    assert not (tmp_path / "outputs").exists()


def test_the_size_check_counts_the_segment_tables():
    robot = Robot(100, 1, 5, 3600)
    with pytest.raises(InputError, match="allow at most 130 angles"):
        check_size(robot, 3599, Target(tip_mm=[10, 0, 95]), 96)
    check_size(robot, 130, Target(tip_mm=[10, 0, 95]), 96)  # the limit it names passes


def test_certified_says_on_what_it_rests(tmp_path, monkeypatch):
    # audit C8: the curvature and displacement bounds are estimated, not proved: every
    # "certified" the user reads says so, except a target met exactly (no error is below 0)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "m.yaml").write_text("robot: {L0: 180, n: 9, a: 8, holes: 12}\nrouting: {phi: 30}\n")
    r = run("reach", "m.yaml", "--tip", 30, 70, 150, "-o", "r.csv")
    assert r.exit_code == 0 and "certified given the estimated bounds: no pull does better than" in r.stderr
    for command in ("reach", "design"):
        assert "given an estimated" in " ".join(
            run(command, "--help").stdout.split()
        ) or "given the estimated bounds" in " ".join(run(command, "--help").stdout.split())


@pytest.mark.slow
def test_a_profile_of_a_robot_too_big_for_halves_is_fitted_and_its_file_solves(tmp_path, monkeypatch):
    """n 12 with 12 holes: halves that would not fit in memory, but the disk-by-disk fit builds
    none, so the profile target is searched (it was refused by the halves' estimate); each
    written file's 'try:' line is a command that runs as written and gives the target."""
    import shlex

    monkeypatch.chdir(tmp_path)
    (tmp_path / "r12.yaml").write_text("robot: {L0: 240, n: 12, a: 8, holes: 12}\nrouting: {phi: 30}\n")
    assert run("solve", "r12.yaml", "-d", 10, "-o", "p12.csv").exit_code == 0
    r = run("design", "r12.yaml", "--target", "p12.csv", "-o", "d", "--top", 1)
    assert r.exit_code == 0, r.stderr
    line = next(t for t in (tmp_path / "d" / "design_1.yaml").read_text().splitlines() if "try:" in t)
    command = shlex.split(line.split("try:", 1)[1])
    assert command[:2] == ["cablebot", "solve"]
    again = run(*command[1:], "-o", "again.csv")
    assert again.exit_code == 0, again.stderr
    target = np.loadtxt(tmp_path / "p12.csv", delimiter=",", skiprows=1)[:, 1:4]
    got = np.loadtxt(tmp_path / "again.csv", delimiter=",", skiprows=1)[:, 1:4]
    assert np.abs(got - target).max() < 1e-6
