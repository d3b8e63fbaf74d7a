"""reach --model mechanics: the rod's inputs for a target tip, with the file's payload.

References: tips made by known inputs (the search must find inputs that reach them), and a
brute force over a grid of inputs within the bound (the search must do at least as well, near
the grid's best).
"""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.cli import app
from cablebot.inverse.reach_rod import reach_rod

ROBOT = "routings/two_section.yaml"  # with its 2 g payload
M = 4  # elements per segment: small, the same in the reference solves


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture(scope="module")
def spec():
    return cablebot.load(ROBOT)


@pytest.mark.slow
def test_reaches_a_tip_made_by_known_tensions(spec):
    known = {"s1a": 0.3, "s2b": 0.2}
    target = spec.solve(tensions=known, model="mechanics", elements=M).tip
    found = reach_rod(spec, ["s1a", "s2b"], target, elements=M)
    assert found.distance_mm < 1e-6
    assert found.scope == "local" and not found.least_norm
    assert all(v >= 0 for v in found.inputs.values())
    again = spec.solve(tensions=found.inputs, model="mechanics", elements=M)  # the answer re-solved cold
    assert np.linalg.norm(again.tip - target) < 1e-6


@pytest.mark.slow
def test_reaches_a_tip_made_by_known_pulls(spec):
    known = {"s1a": 1.5, "s2b": 2.0}
    target = spec.solve(known, model="mechanics", elements=M).tip
    found = reach_rod(spec, ["s1a", "s2b"], target, kind="pull", elements=M)
    assert found.distance_mm < 1e-6
    assert np.linalg.norm(spec.solve(found.inputs, model="mechanics", elements=M).tip - target) < 1e-6


@pytest.mark.slow
def test_more_cables_than_needed_take_the_smallest_tension_norm(spec):
    """s1a and s1c (and s2b, s2c) pull on the same side: reaching with one of each pair is
    enough, and the least-norm inputs can only have a norm no larger than the known ones'."""
    known = {"s1a": 0.3, "s1b": 0.0, "s2b": 0.2, "s2c": 0.05}
    target = spec.solve(tensions=known, model="mechanics", elements=M).tip
    found = reach_rod(spec, list(known), target, elements=M)
    assert found.least_norm and found.distance_mm < 1e-6
    assert found.tension_norm_N <= np.linalg.norm(list(known.values())) + 1e-9


@pytest.mark.slow
def test_bound_holds_and_equals_a_constrained_brute_force(spec):
    target = spec.solve(tensions={"s1a": 0.6, "s2b": 0.2}, model="mechanics", elements=M).tip
    bound = 0.3
    found = reach_rod(spec, ["s1a", "s2b"], target, upper=bound, elements=M)
    assert max(found.inputs.values()) <= bound
    grid = np.linspace(0.0, bound, 7)
    solver = spec.solver(model="mechanics", elements=M)
    best = min(
        (float(np.linalg.norm(solver.step(tensions={"s1a": a, "s2b": b}).tip - target)), a, b)
        for a, b in itertools.product(grid, grid)
    )
    assert found.distance_mm <= best[0] + 1e-9
    assert abs(found.inputs["s1a"] - best[1]) <= grid[1] and abs(found.inputs["s2b"] - best[2]) <= grid[1]
    assert "s1a" in found.at_bound and all(found.inputs[n] >= bound * (1 - 1e-9) for n in found.at_bound)


def test_cli_reports_inputs_jacobian_and_local(tmp_path, spec):
    target = spec.solve(tensions={"s1a": 0.3, "s2b": 0.2}, model="mechanics", elements=M).tip
    out = tmp_path / "r.csv"
    args = ("--model", "mechanics", "--cables", "s1a,s2b", "--elements", M, "-o", out)
    result = run("reach", ROBOT, "--tip", *target, *args, "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["global"] is False and doc["distance_mm"] < 1e-6
    assert set(doc["tensions_N"]) == {"s1a", "s2b"} and set(doc["jacobian_mm_per_N"]) == {"s1a", "s2b"}
    profile = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.abs(profile[-1, 1:4] - target).max() < 1e-6
    text = run("reach", ROBOT, "--tip", *target, *args)
    assert text.exit_code == 0 and "LOCAL" in text.stderr and "d tip / d s1a" in text.stderr


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (("--model", "mechanics", "--cables", "s1a", "--max-pull", 3), "--max-pull bounds held pulls"),
        (("--model", "mechanics", "--cables", "s1a", "--max-tension", -1), "not a bound above 0"),
        (("--model", "mechanics"), "name the cables that act"),
        (("--cables", "s1a", "--max-tension", 1), "--max-tension is for --model mechanics"),
    ],
)
def test_cli_refuses(tmp_path, extra, message):
    result = run("reach", ROBOT, "--tip", 0, 10, 190, *extra, "-o", tmp_path / "r.csv")
    assert result.exit_code == 2 and message in result.stderr, result.output
    assert not (tmp_path / "r.csv").exists()
