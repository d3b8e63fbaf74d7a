"""sweep --inputs: a table of inputs, each row solved from the shape before.

References: ``Spec.solve`` row by row (the one path), and with friction ``sweep --return``,
whose branches are set by the sweep's turn, not by each cable's direction of change.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.cli import app
from cablebot.measure.measured import load_inputs


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def table(path, header, rows):
    path.write_text(",".join(header) + "\n" + "".join(",".join(map(str, r)) + "\n" for r in rows))
    return path


def tips(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return rows, np.array([[float(r[f"tip_{a}_mm"]) for a in "xyz"] for r in rows])


def test_kinematic_rows_equal_solves(tmp_path):
    rows = [(0, 0), (2, 1), (4, 1), (1, 3), (0, 0)]
    path = table(tmp_path / "in.csv", ["A_pull_mm", "B_pull_mm"], rows)
    result = run("sweep", "routings/two_cables.yaml", "--inputs", path, "-o", tmp_path / "out")
    assert result.exit_code == 0, result.output
    written, tip = tips(tmp_path / "out" / "tip.csv")
    spec = cablebot.load("routings/two_cables.yaml")
    profiles = np.loadtxt(tmp_path / "out" / "profiles.csv", delimiter=",", skiprows=1)
    for i, (a, b) in enumerate(rows):
        shape = spec.solve({"A": a, "B": b})
        assert written[i]["row"] == str(i + 1) and float(written[i]["A_pull_mm"]) == a
        assert np.abs(tip[i] - shape.tip).max() < 1e-9
        assert np.abs(profiles[profiles[:, 0] == i + 1][:, 2:5] - shape.points).max() < 1e-9


def test_one_cable_pull_mm_and_npz(tmp_path):
    path = table(tmp_path / "in.csv", ["pull_mm"], [(0,), (5,), (2.5,)])
    result = run("sweep", "routings/paper_phi30.yaml", "--inputs", path, "-o", tmp_path / "out", "--format", "npz")
    assert result.exit_code == 0, result.output
    npz = np.load(tmp_path / "out" / "sweep.npz")
    assert npz["row"].tolist() == [1, 2, 3]
    spec = cablebot.load("routings/paper_phi30.yaml")
    assert np.abs(npz["points_mm"][1] - spec.solve(5.0).points).max() < 1e-9


def test_rod_rows_equal_solves(tmp_path):
    rows = [(0.1, 0.3), (0.3, 0.3), (0.2, 0.1)]
    path = table(tmp_path / "in.csv", ["s1a_tension_N", "s2b_tension_N"], rows)
    args = ("--model", "mechanics", "--elements", 4)
    result = run("sweep", "routings/two_section.yaml", "--inputs", path, "-o", tmp_path / "out", *args)
    assert result.exit_code == 0, result.output
    _, tip = tips(tmp_path / "out" / "tip.csv")
    spec = cablebot.load("routings/two_section.yaml")
    for i, (a, b) in enumerate(rows):
        shape = spec.solve(tensions={"s1a": a, "s2b": b}, model="mechanics", elements=4)
        assert np.abs(tip[i] - shape.tip).max() < 1e-9


def test_with_friction_there_and_back_equals_sweep_return(tmp_path):
    pulls = [0, 2, 4, 6, 8, 10, 8, 6, 4, 2, 0]
    path = table(tmp_path / "in.csv", ["pull_mm"], [(p,) for p in pulls])
    args = ("--model", "mechanics", "--elements", 4, "--friction", 0.1)
    mine = run("sweep", "routings/paper_phi30.yaml", "--inputs", path, "-o", tmp_path / "a", *args)
    assert mine.exit_code == 0, mine.output
    ref = run("sweep", "routings/paper_phi30.yaml", "--start", 0, "--stop", 10, "--step", 2, "--return",
              "-o", tmp_path / "b", *args)  # fmt: skip
    assert ref.exit_code == 0, ref.output
    got_rows, got = tips(tmp_path / "a" / "tip.csv")
    want_rows, want = tips(tmp_path / "b" / "tip.csv")
    keep = [i for i in range(len(want_rows)) if i != 6]  # --return solves the turning pull on both branches
    assert np.abs(got - want[keep]).max() < 1e-9
    assert [r["cable_branch"] for r in got_rows] == [want_rows[i]["branch"] for i in keep]
    assert np.abs(got[4] - got[6]).max() > 1e-3  # friction matters: 8 mm out and back differ


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("A_pull_mm,B_pull_mm\n1,2\n3,x\n", "in.csv:3: B_pull_mm: 'x' is not a number"),
        ("A_pull_mm,B_pull_mm\n1,-2\n", "in.csv:2: B_pull_mm: -2 is below 0"),
        ("A_pull_mm,C_pull_mm\n1,2\n", "in.csv:1: unknown column 'C_pull_mm': no cable named 'C'"),
        ("A_pull_mm,tip_x_mm\n1,2\n", "in.csv:1: unknown column 'tip_x_mm'"),
        ("A_pull_mm\n", "in.csv:2: no rows"),
        ("pull_mm\n1\n", "in.csv:1: pull_mm: this robot has cables A, B"),
    ],
)
def test_bad_tables(tmp_path, text, message):
    path = tmp_path / "in.csv"
    path.write_text(text)
    result = run("sweep", "routings/two_cables.yaml", "--inputs", path, "-o", tmp_path / "out")
    assert result.exit_code == 2
    assert message in result.stderr and "Traceback" not in result.output
    assert not (tmp_path / "out").exists()


def test_grid_options_refused(tmp_path):
    path = table(tmp_path / "in.csv", ["A_pull_mm"], [(1,)])
    result = run("sweep", "routings/two_cables.yaml", "--inputs", path, "--start", 0, "-o", tmp_path / "out")
    assert result.exit_code == 2 and "--start does not go with --inputs" in result.stderr
    result = run("sweep", "routings/two_cables.yaml", "--inputs", path, "--workers", 2, "-o", tmp_path / "out")
    assert result.exit_code == 2 and "--workers does not go with --inputs" in result.stderr
    result = run("sweep", "routings/two_cables.yaml", "-o", tmp_path / "out")
    assert result.exit_code == 2 and "--start" in result.stderr


def test_input_columns_read_as_a_measured_file(tmp_path):
    spec = cablebot.load("routings/two_section.yaml")
    path = table(tmp_path / "in.csv", ["row", "s1a_pull_mm", "s2b_tension_N"], [(1, 1, 0.2), (2, 1.5, 0.2)])
    read = load_inputs(path, spec.names)
    assert read.cables == ("s1a", "s2b") and read.steps()[0] == ({"s1a": 1.0}, {"s2b": 0.2})
