"""track: a path made from known inputs is followed waypoint by waypoint.

References: the inputs that made the path (the tips must be met, the inputs change no more
than the path's own steps call for), and sweep --inputs on the written table (its rows must
re-solve to the path).
"""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.cli import app
from cablebot.inverse.track import track

ROBOT = "routings/two_section.yaml"
M = 4


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def write_path(path, tips):
    np.savetxt(path, tips, delimiter=",", header="tip_x_mm,tip_y_mm,tip_z_mm", comments="")
    return path


def rod_path(count):
    spec = cablebot.load(ROBOT)
    s = np.linspace(0.0, 1.0, count)
    known = np.stack([0.1 + 0.3 * s, 0.05 + 0.2 * s], axis=1)
    solver = spec.solver(model="mechanics", elements=M)
    tips = np.array([solver.step(tensions={"s1a": a, "s2b": b}).tip for a, b in known])
    return spec, known, tips


@pytest.mark.slow
def test_library_follows_a_path_of_known_tensions():
    spec, known, tips = rod_path(8)
    found = track(spec, ["s1a", "s2b"], tips, model="mechanics", kind="tension", elements=M)
    assert found.errors_mm.max() < 1e-6 and not found.unreached
    steps = np.abs(np.diff(found.inputs, axis=0)).max()
    assert steps <= 1.5 * np.abs(np.diff(known, axis=0)).max()  # no jump the path does not ask for
    assert np.abs(found.inputs - known).max() < 1e-6  # two cables, three coordinates: these inputs


@pytest.mark.slow
def test_cli_writes_the_tables_and_rows_resolve_to_the_path(tmp_path):
    spec, _known, tips = rod_path(6)
    path = write_path(tmp_path / "path.csv", tips)
    args = ("--model", "mechanics", "--cables", "s1a,s2b", "--elements", M)
    result = run("track", ROBOT, path, *args, "-o", tmp_path / "t", "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["waypoints"] == 6 and doc["unreached"] == [] and doc["max_error_mm"] < 1e-6
    assert sorted(doc["files"]) == sorted(str(tmp_path / "t" / n) for n in ("inputs.csv", "tip.csv", "track.png"))
    with open(tmp_path / "t" / "inputs.csv") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0]) == ["row", "s1a_tension_N", "s2b_tension_N", "error_mm", "reached"]
    again = run("sweep", ROBOT, "--inputs", tmp_path / "t" / "inputs.csv", *args[:2], "--elements", M, "-o",
                tmp_path / "s")  # fmt: skip
    assert again.exit_code == 0, again.output
    swept = np.loadtxt(tmp_path / "s" / "tip.csv", delimiter=",", skiprows=1, usecols=(1, 2, 3))
    assert np.abs(swept - tips).max() < 1e-6


@pytest.mark.slow
def test_unreachable_waypoint_exits_3_after_the_tables(tmp_path):
    spec = cablebot.load("routings/paper_phi30.yaml")
    tips = np.array([spec.solve(p).tip for p in (2.0, 3.0, 4.0, 5.0)])
    tips[2] += [0.0, 0.0, 30.0]  # above the straight robot's tip: no pull reaches it
    path = write_path(tmp_path / "path.csv", tips)
    result = run("track", "routings/paper_phi30.yaml", path, "-o", tmp_path / "t", "--json")
    assert result.exit_code == 3, result.output
    doc = json.loads(result.stdout)
    assert doc["unreached"] == [2] and "row" in result.stderr
    table = np.loadtxt(tmp_path / "t" / "inputs.csv", delimiter=",", skiprows=1)
    assert table[:, -1].tolist() == [1, 1, 0, 1]
    assert np.abs(table[[0, 1, 3], 1] - [2.0, 3.0, 5.0]).max() < 1e-6  # the kinematic one-cable pulls


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("tip_x_mm,tip_y_mm\n1,2\n", "path.csv:1: missing column tip_z_mm"),
        ("tip_x_mm,tip_y_mm,tip_z_mm\n1,2,x\n", "path.csv:2: tip_z_mm: 'x' is not a number"),
        ("tip_x_mm,tip_y_mm,tip_z_mm,normal_x\n1,2,3,1\n", "path.csv:1: give all three normal columns"),
        (
            "tip_x_mm,tip_y_mm,tip_z_mm,normal_x,normal_y,normal_z\n1,2,3,0,0,1\n1,2,3,0,0,0\n",
            "path.csv:3: normal_x: the tip normal is the zero vector",
        ),
        ("tip_x_mm,tip_y_mm,tip_z_mm\n", "path.csv:2: no waypoints"),
    ],
)
def test_bad_paths(tmp_path, text, message):
    (tmp_path / "path.csv").write_text(text)
    result = run("track", "routings/paper_phi30.yaml", tmp_path / "path.csv", "-o", tmp_path / "t")
    assert result.exit_code == 2 and message in result.stderr, result.output
    assert not (tmp_path / "t").exists()


def test_kinematic_refuses_rod_options(tmp_path):
    write_path(tmp_path / "path.csv", np.array([[0.0, 0.0, 150.0]]))
    result = run("track", "routings/paper_phi30.yaml", tmp_path / "path.csv", "--max-tension", 1, "-o", tmp_path / "t")
    assert result.exit_code == 2 and "--model mechanics" in result.stderr


def write_pose_path(path, tips, normals):
    header = "tip_x_mm,tip_y_mm,tip_z_mm,normal_x,normal_y,normal_z"
    np.savetxt(path, np.hstack([tips, normals]), delimiter=",", header=header, comments="")
    return path


@pytest.mark.slow
def test_kinematic_pose_path_of_known_pulls(tmp_path):
    spec = cablebot.load("routings/two_cables.yaml")
    s = np.linspace(0.0, 1.0, 3)
    known = np.stack([1.0 + 2.0 * s, 0.5 + 1.5 * s], axis=1)
    shapes = [spec.solve(pulls={"A": a, "B": b}) for a, b in known]
    tips = np.array([x.tip for x in shapes])
    normals = np.array([2.0 * x.normals[-1] for x in shapes])  # any length: normalised
    path = write_pose_path(tmp_path / "path.csv", tips, normals)
    result = run("track", "routings/two_cables.yaml", path, "--cables", "A,B", "-o", tmp_path / "t", "--json")
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    assert doc["max_error_mm"] < 1e-6 and doc["max_angle_error_deg"] < 1e-6 and doc["weight_mm"] == 10.0
    with open(tmp_path / "t" / "tip.csv") as f:
        rows = list(csv.DictReader(f))
    reached = np.array([[float(r[k]) for k in ("normal_x", "normal_y", "normal_z")] for r in rows])
    unit = normals / np.linalg.norm(normals, axis=1)[:, None]
    angle = np.degrees(np.arccos(np.clip(np.sum(reached * unit, axis=1), -1, 1)))
    assert angle.max() < 1e-5  # arccos of the written 6 digits: the JSON holds the exact figure
    with open(tmp_path / "t" / "inputs.csv") as f:
        table = list(csv.DictReader(f))
    found = np.array([[float(r["A_pull_mm"]), float(r["B_pull_mm"])] for r in table])
    assert np.abs(found - known).max() < 1e-5 and all(float(r["angle_error_deg"]) < 1e-6 for r in table)


def test_weight_needs_normal_columns(tmp_path):
    write_path(tmp_path / "path.csv", np.array([[0.0, 0.0, 150.0]]))
    result = run("track", "routings/paper_phi30.yaml", tmp_path / "path.csv", "--weight", 5, "-o", tmp_path / "t")
    assert result.exit_code == 2 and "normal columns" in result.stderr, result.output
    assert not (tmp_path / "t").exists()


@pytest.mark.slow
def test_rod_pose_path_of_known_tensions():
    spec, known, _tips = rod_path(1)
    s = np.linspace(0.0, 1.0, 4)
    known = np.stack([0.1 + 0.3 * s, 0.05 + 0.2 * s], axis=1)
    solver = spec.solver(model="mechanics", elements=M)
    shapes = [solver.step(tensions={"s1a": a, "s2b": b}) for a, b in known]
    tips = np.array([x.tip for x in shapes])
    normals = np.array([x.normals[-1] for x in shapes])
    found = track(spec, ["s1a", "s2b"], tips, model="mechanics", kind="tension", elements=M, normals=normals)
    assert found.errors_mm.max() < 1e-6 and found.angle_errors_deg.max() < 1e-6 and not found.unreached
    assert np.abs(found.inputs - known).max() < 1e-6


def test_rod_normal_jacobian_against_central_differences():
    spec = cablebot.load(ROBOT)
    x = {"s1a": 0.3, "s2b": 0.15}
    solver = spec.solver(model="mechanics", elements=2)
    solver.step(tensions=x)
    jac = solver.normal_jacobian()
    h = 1e-5
    for name in x:
        ends = [
            spec.solver(model="mechanics", elements=2).step(tensions={**x, name: x[name] + d}).normals[-1]
            for d in (h, -h)
        ]
        central = (ends[0] - ends[1]) / (2 * h)
        assert np.abs(jac[name] - central).max() < 1e-6 * np.abs(central).max() + 1e-9
