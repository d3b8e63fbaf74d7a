"""design --model mechanics: each candidate's rod pull searched over the rod's own range."""

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from cablebot import Robot
from cablebot.api.spec import Spec
from cablebot.errors import SolverError
from cablebot.inverse import rerank as rerank_module
from cablebot.inverse.design import design
from cablebot.inverse.reach import Target
from cablebot.inverse.rerank import rerank
from cablebot.kinematic.forward import max_pull

ROBOT = Robot(80, 4, 8, 8)
TIP = np.array([-15.0, 25.0, 65.0])


def _dense_rod_best(robot, routing, target, count=80):
    """The rod's best error over its pulls: a dense grid up to the first pull it cannot solve,
    then a bounded golden-section search around the best grid pull."""
    spec = Spec.of(robot, routing)

    def error(pull):
        try:
            shape = spec.solve(float(pull), model="mechanics")
        except SolverError:
            return np.inf
        return float(target.error(shape.points, shape.frames))

    grid = np.linspace(0.0, max_pull(robot, routing) * (1 - 1e-9), count)
    errors = []
    for pull in grid:
        errors.append(error(pull))
        if not np.isfinite(errors[-1]):
            break
    j = int(np.argmin(errors))
    lo, hi = grid[max(j - 1, 0)], grid[min(j + 1, len(errors) - 1)]
    found = minimize_scalar(error, bounds=(lo, hi), method="bounded", options={"xatol": 1e-4})
    return min(found.fun, errors[j])


@pytest.mark.slow
def test_the_rod_reranking_is_a_dense_rod_search_of_each_candidate():
    """The issue's case: a window of 1.5 x the kinematic pull + 2 mm overstated three
    candidates' errors by up to 5.7 mm (true rod optima 13.21, 13.71 and 15.64 mm)."""
    target = Target(tip_mm=TIP)
    candidates = design(ROBOT, TIP, top=5).candidates
    result = rerank(ROBOT, candidates, target)
    assert not result.dropped and len(result.candidates) == 5
    for c in result.candidates:
        dense = _dense_rod_best(ROBOT, c.candidate.routing, target)
        assert c.rod_error_mm == pytest.approx(dense, abs=1e-3), c.candidate.routing.phi_deg
    errors = [c.rod_error_mm for c in result.candidates]
    assert errors == sorted(errors)
    assert any(abs(e - 13.2139) < 1e-3 for e in errors) and any(abs(e - 15.6410) < 1e-3 for e in errors)


def test_a_candidate_the_rod_cannot_solve_is_dropped_and_named(monkeypatch):
    target = Target(tip_mm=TIP)
    candidates = design(ROBOT, TIP, top=2).candidates
    bad = candidates[0].routing.phi_deg
    solve = Spec.solve

    def failing(self, *args, **kwargs):
        if self.cables[0].routing.phi_deg == bad:
            raise SolverError("the rod found no equilibrium at any step")
        return solve(self, *args, **kwargs)

    monkeypatch.setattr(Spec, "solve", failing)
    monkeypatch.setattr(rerank_module, "_GRID", 3)  # a quick search of the other candidate
    result = rerank(ROBOT, candidates, target)
    assert result.dropped == [bad]
    assert [c.candidate.routing.phi_deg for c in result.candidates] == [candidates[1].routing.phi_deg]


@pytest.mark.slow
def test_design_goes_on_past_a_candidate_the_rod_cannot_reach(tmp_path):
    """The issue's case that ended the command with exit 1 ("no equilibrium past cable = 56.2 mm")."""
    robot = tmp_path / "r.yaml"
    robot.write_text("robot:\n  L0: 80\n  n: 4\n  a: 30\n  holes: 10\n")
    r = subprocess.run(
        [sys.executable, "-m", "cablebot", "design", str(robot), "--tip", "30", "20", "50", "--model", "mechanics",
         "--candidates", "5", "-o", str(tmp_path / "d"), "--json"],
        capture_output=True, text=True, timeout=1800,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    designs = json.loads(r.stdout)["designs"]
    assert designs and all(d["rod_error_mm"] is not None for d in designs)


@pytest.mark.slow  # about 8 s
def test_design_with_the_rod_claims_no_bound_for_the_rod(tmp_path):
    """The lower bound is the kinematic model's: with a load the rod's shapes are other shapes,
    so the output says what the bound is of, not "the target is not met"."""
    robot = tmp_path / "r.yaml"
    robot.write_text(
        "robot:\n  L0: 80\n  n: 4\n  a: 8\n  holes: 8\n  E: 54000\n  backbone_diameter: 1.4\n"
        "loads:\n  tip_force_N: [0, 0, -0.02]\n"
    )
    r = subprocess.run(
        [sys.executable, "-m", "cablebot", "design", str(robot), "--tip", "-15", "25", "65", "--top", "1",
         "--model", "mechanics", "--candidates", "1", "-o", str(tmp_path / "d")],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "the target is not met" not in r.stderr
    assert "the kinematic model cannot meet the target" in r.stderr and "the rod's closest design" in r.stderr
