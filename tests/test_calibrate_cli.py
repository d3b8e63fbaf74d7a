"""cablebot calibrate end to end: its files, the issue's JSON keys, the calibrated routing file
solved back, and bad input as one line with nothing written."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from synthetic import csv_text, measure, truth_spec
from test_json_schema import check_document

import cablebot
from cablebot.cli import app

ROOT = Path(__file__).resolve().parents[1]
PHI30 = ROOT / "routings" / "paper_phi30.yaml"
PULLS = [0.0, 3.0, 6.0, 9.0, 12.0]
NOISE = 0.02


def _run(args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.mark.slow  # about 6 s: the figure and the imports
def test_command_writes_its_files_and_the_issues_json(tmp_path):
    spec = cablebot.load(PHI30)
    data = measure(truth_spec(spec), "cable", PULLS, scale=0.95, offset=0.3, noise=NOISE, seed=3)
    measured = tmp_path / "m.csv"
    measured.write_text(csv_text(data.rows))
    out = tmp_path / "cal"
    result = _run(["calibrate", PHI30, measured, "--fit", "pull_scale,pull_offset", "--register", "-o", out, "--json"])
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    check_document(doc, "calibrate")
    for key in ("parameters", "correlation", "identifiable", "warnings", "rms_error_mm", "max_error_mm", "nominal",
                "holdout", "registration", "files"):  # fmt: skip
        assert key in doc
    entry = doc["parameters"]["pull_offset"]
    assert set(entry) == {"value", "sd", "ci95", "initial", "unit", "identifiable"}
    assert entry["ci95"][0] <= 0.3 <= entry["ci95"][1] and entry["unit"] == "mm"
    assert doc["correlation"]["pull_scale"]["pull_scale"] == 1.0
    assert set(doc["nominal"]) == {"rms_error_mm", "max_error_mm"}
    assert json.loads((out / "calibration.json").read_text())["parameters"] == doc["parameters"]
    assert sorted(p.name for p in out.iterdir()) == [
        "calibrated.yaml",
        "calibration.json",
        "calibration.png",
        "residuals.csv",
        "run.json",
    ]
    table = (out / "residuals.csv").read_text().splitlines()
    assert table[0].startswith("configuration,inputs,disk,point,held_out,line,x_mm")
    assert len(table) == 1 + 2 * len(data.rows)


@pytest.mark.slow  # about 5 s: a calibration and five solve commands
def test_calibrated_file_reproduces_the_fitted_model(tmp_path):
    """solve calibrated.yaml -d PULL at each measured pull gives the fitted model's points."""
    spec = cablebot.load(PHI30)
    data = measure(truth_spec(spec, a=8.2), "cable", PULLS, scale=0.95, offset=0.3, noise=NOISE, seed=3)
    measured = tmp_path / "m.csv"
    measured.write_text(csv_text(data.rows))
    out = tmp_path / "cal"
    result = _run(
        ["calibrate", PHI30, measured, "--fit", "a,pull_scale,pull_offset", "--register", "-o", out, "--json"]
    )
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    text = (out / "calibrated.yaml").read_text()
    assert "95% CI" in text
    calibrated = cablebot.load(out / "calibrated.yaml")
    assert calibrated.robot.a == pytest.approx(doc["parameters"]["a"]["value"], rel=1e-15)
    rows = [line.split(",") for line in (out / "residuals.csv").read_text().splitlines()[1:]]
    for pull in PULLS:
        solved = _run(["solve", out / "calibrated.yaml", "-d", str(pull), "--json"])
        shape = json.loads(solved.stdout)
        points = np.array(shape["points_mm"])
        mine = [r for r in rows if r[1] == f"cable={pull:g}mm" and r[3] == "backbone"]
        assert mine
        for r in mine:
            x = np.array([float(v) for v in r[6:9]])
            after = np.array([float(v) for v in r[13:16]])  # model - registered measured
            model = after + (np.array(doc["registration"]["rotation"]) @ x + doc["registration"]["translation_mm"])
            assert np.abs(points[int(r[2])] - model).max() < 1e-9


def test_command_errors_are_one_line_and_write_nothing(tmp_path):
    measured = tmp_path / "m.csv"
    spec = cablebot.load(PHI30)
    measured.write_text(csv_text(measure(spec, "cable", PULLS).rows))
    out = tmp_path / "cal"
    for args, message in (
        (["--fit", "E"], "--model mechanics"),
        (["--fit", "pull_offset:x"], "no cable named 'x'"),
        (["--fit", "a", "--holdout", "1"], "--holdout"),
        (["--fit", "a", "--bootstrap", "-1"], "--bootstrap"),
    ):
        result = _run(["calibrate", PHI30, measured, "-o", out, *args])
        assert result.exit_code == 2, result.output
        assert message in result.stderr and "Traceback" not in result.output
        assert len(result.stderr.strip().splitlines()) == 1, result.stderr
        assert not out.exists()


@pytest.mark.slow  # about 20 s: the several-cables kinematic solver takes 0.8 s a sweep of 9
def test_several_cables_each_with_its_own_pull_law(tmp_path):
    """Two cables pulled together (A_pull_mm, B_pull_mm, both cables' holes), each with its own
    law: A 0.95 p - 0.3, B p - 0.5; the camera turned 10 degrees. All three inside their
    intervals, and calibrated.yaml carries each law on its own cable."""
    from synthetic import CAMERA, SHIFT_MM

    spec = cablebot.load(ROOT / "routings" / "two_cables.yaml")
    configs = [(a, b) for a in (0.0, 2.0, 4.0) for b in (0.0, 3.0, 6.0)]
    law = {"A": (0.95, 0.3), "B": (1.0, 0.5)}
    steps = [({n: max(0.0, law[n][0] * p - law[n][1]) for n, p in zip("AB", c, strict=True)}, {}) for c in configs]
    shapes = spec.sweep_steps(steps)
    rng = np.random.default_rng(0)
    lines = ["A_pull_mm,B_pull_mm,disk,x_mm,y_mm,z_mm,A_x_mm,A_y_mm,A_z_mm,B_x_mm,B_y_mm,B_z_mm"]
    for i, (a, b) in enumerate(configs):
        for d in range(1, 10):
            xyz = [shapes.points[i, d], shapes.holes["A"][i, d], shapes.holes["B"][i, d]]
            seen = [(x - SHIFT_MM) @ CAMERA + rng.normal(0, NOISE, 3) for x in xyz]
            lines.append(f"{a:g},{b:g},{d}," + ",".join(f"{v:.6f}" for v in np.concatenate(seen)))
    measured = tmp_path / "m.csv"
    measured.write_text("\n".join(lines) + "\n")
    out = tmp_path / "cal"
    fit = "pull_scale:A,pull_offset:A,pull_offset:B"
    result = _run(["calibrate", ROOT / "routings" / "two_cables.yaml", measured, "--fit", fit, "--register", "-o", out,
                   "--json"])  # fmt: skip
    assert result.exit_code == 0, result.output
    doc = json.loads(result.stdout)
    for name, truth in (("pull_scale:A", 0.95), ("pull_offset:A", 0.3), ("pull_offset:B", 0.5)):
        low, high = doc["parameters"][name]["ci95"]
        assert low <= truth <= high, (name, low, high)
    calibrated = cablebot.load(out / "calibrated.yaml")
    a, b = calibrated.cables
    assert (a.pull_offset_mm, b.pull_offset_mm) == (doc["parameters"]["pull_offset:A"]["value"],
                                                    doc["parameters"]["pull_offset:B"]["value"])  # fmt: skip
    assert b.pull_scale == 1.0 and a.pull_scale == doc["parameters"]["pull_scale:A"]["value"]
