"""cablebot tolerance and workspace: the spread of a shape against first-order theory, the same
numbers on any number of workers or a Dask cluster, failed samples kept with their reasons, and
workspace rows that solve back to their tips."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.cli import app
from cablebot.sampling.tolerance import analyse, plan
from cablebot.sampling.tolerances import Tolerance

ROOT = Path(__file__).resolve().parents[1]
PHI30 = ROOT / "routings" / "paper_phi30.yaml"
TWO = ROOT / "routings" / "two_cables.yaml"
SECTIONS = ROOT / "routings" / "two_section.yaml"


def _run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def _tol(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "tol.yaml"
    path.write_text("tolerances:\n" + text)
    return path


def _rows(path: Path) -> list[dict]:
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _tip(spec, **kwargs) -> np.ndarray:
    return spec.solve(**kwargs).points[-1]


def test_pull_tolerance_gives_sigma2_j_jt_and_a_lone_share_of_one():
    spec = cablebot.load(PHI30)
    sigma, pull = 0.05, 10.0
    study = plan(spec, {"cable": pull}, {}, "kinematic", None, (Tolerance("pull_mm", sd=sigma),), 4000, 7)
    doc = analyse(study)["document"]
    h = 1e-3  # J by central differences of Spec.solve, independently of the command's own
    jac = (_tip(spec, pulls=pull + h) - _tip(spec, pulls=pull - h)) / (2 * h)
    expected = sigma**2 * np.outer(jac, jac)
    cov = np.asarray(doc["tip_cov_mm2"])
    assert np.linalg.norm(cov - expected) / np.linalg.norm(expected) < 0.05
    assert doc["shares"] == {"pull_mm": 1.0}
    assert doc["samples"] == doc["solved"] == 4000 and doc["failed"]["count"] == 0
    assert np.allclose(doc["sensitivities"]["cable_pull_mm"], jac, rtol=1e-3)


@pytest.mark.slow  # the command with its figure: about 4 s
def test_command_writes_samples_bands_json_and_figure(tmp_path):
    tol = _tol(tmp_path, "  pull_mm: 0.1\n")
    out = tmp_path / "t"
    r = _run("tolerance", PHI30, "-d", 10, "--tolerances", tol, "--samples", 50, "--seed", 3, "-o", out, "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    for key in ("tip_mean_mm", "tip_sd_mm", "tip_cov_mm2", "tip_ellipsoid_mm", "shares", "samples", "failed", "disks"):
        assert key in doc
    assert json.loads((out / "tolerance.json").read_text()) == doc
    samples = _rows(out / "samples.csv")
    assert len(samples) == 50 and list(samples[0])[:3] == ["sample", "cable_pull_mm", "status"]
    tips = np.array([[float(s[f"tip_{a}_mm"]) for a in "xyz"] for s in samples])
    assert np.allclose(tips.mean(axis=0), doc["tip_mean_mm"], atol=1e-9)
    # each sample's row re-solves to its tip through the one path
    spec = cablebot.load(PHI30)
    assert np.allclose(_tip(spec, pulls=float(samples[4]["cable_pull_mm"])), tips[4], atol=1e-9)
    bands = _rows(out / "bands.csv")
    assert len(bands) == 10 and float(bands[-1]["z_sd_mm"]) == pytest.approx(doc["tip_sd_mm"][2])
    assert (out / "tolerance.png").read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow  # the command with its figure: about 4 s
def test_unreachable_samples_are_counted_with_their_reason_not_dropped(tmp_path):
    spec = cablebot.load(PHI30)
    largest = spec.solve(pulls=0.0).max_pull_mm
    tol = _tol(tmp_path, "  pull_mm: 0.2\n")
    out = tmp_path / "t"
    r = _run("tolerance", PHI30, "-d", largest - 0.1, "--tolerances", tol, "--samples", 60, "-o", out, "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    samples = _rows(out / "samples.csv")
    failed = [s for s in samples if s["status"] != "ok"]
    assert doc["failed"]["count"] == len(failed) > 0 and doc["solved"] + len(failed) == 60
    assert doc["failed"]["reasons"] == {"unreachable": len(failed)}
    assert all(float(s["cable_pull_mm"]) > largest for s in failed)
    assert all(float(s["cable_pull_mm"]) <= largest for s in samples if s["status"] == "ok")
    assert "samples failed" in r.stderr


def test_too_few_solved_samples_for_a_spread_are_refused(tmp_path):
    """One sample, or tolerances so wide that no sample solves: no spread to give, exit 2."""
    tol = _tol(tmp_path, "  pull_mm: 0.1\n")
    r = _run("tolerance", PHI30, "-d", 5, "--tolerances", tol, "--samples", 1, "-o", tmp_path / "t")
    assert r.exit_code == 2 and "1 sample gives no spread: give at least 2" in r.stderr
    wide = _tol(tmp_path, "  spacing_mm: 200\n")
    r = _run("tolerance", PHI30, "-d", 10, "--tolerances", wide, "--samples", 8, "-o", tmp_path / "t")
    assert r.exit_code == 2, r.output
    assert "no sample of 8 solved" in r.stderr and r.stderr.count("\n") == 1
    assert not (tmp_path / "t").exists()


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("  pull: 0.1\n", "tol.yaml:2: tolerances.pull: unknown key 'pull'"),
        ("  pull_mm: -0.1\n", "tol.yaml:2: tolerances.pull_mm: -0.1 is not a standard deviation"),
        ("  pull_mm: [0.2, 0.1]\n", "lo < hi"),
        ("  E: 100\n", "tol.yaml:2: tolerances.E: the kinematic model has no E"),
        ("  tension_N: 0.1\n", "no cable is pulled with a tension"),
    ],
)
def test_bad_tolerances_are_one_line_and_nothing_written(tmp_path, text, words):
    tol = _tol(tmp_path, text)
    r = _run("tolerance", PHI30, "-d", 5, "--tolerances", tol, "-o", tmp_path / "t")
    assert r.exit_code == 2, r.output
    assert words in r.stderr and r.stderr.count("\n") == 1 and "Traceback" not in r.output
    assert not (tmp_path / "t").exists()


def test_scheduler_without_the_extra_names_it(tmp_path, monkeypatch):
    import cablebot.parallel

    monkeypatch.setattr(cablebot.parallel, "cluster_missing", lambda: True)
    tol = _tol(tmp_path, "  pull_mm: 0.1\n")
    for args in (
        ("tolerance", PHI30, "-d", 5, "--tolerances", tol),
        ("workspace", PHI30, "--cables", "cable"),
    ):
        r = _run(*args, "--scheduler", "tcp://127.0.0.1:1", "-o", tmp_path / "t")
        assert r.exit_code == 2 and "pip install 'cablebot[cluster]'" in r.stderr, r.output
        assert not (tmp_path / "t").exists()


def _same_json(a: Path, b: Path) -> None:
    first, second = (json.loads(p.read_text()) for p in (a, b))
    first.pop("files"), second.pop("files")
    assert first == second


@pytest.mark.slow  # spawning two processes: a few seconds
def test_two_workers_give_the_one_process_json(tmp_path):
    tol = _tol(tmp_path, "  pull_mm: 0.1\n")
    base = ("tolerance", PHI30, "-d", 10, "--tolerances", tol, "--samples", 4100, "--seed", 5)
    assert _run(*base, "-o", tmp_path / "one").exit_code == 0
    r = _run(*base, "--workers", 2, "-o", tmp_path / "two")
    assert r.exit_code == 0, r.output
    _same_json(tmp_path / "one" / "tolerance.json", tmp_path / "two" / "tolerance.json")
    assert (tmp_path / "one" / "samples.csv").read_text() == (tmp_path / "two" / "samples.csv").read_text()
    ws = ("workspace", TWO, "--cables", "A,B", "--max-pull", "A=2", "--max-pull", "B=2", "--samples", 8)
    assert _run(*ws, "-o", tmp_path / "w1").exit_code == 0
    assert _run(*ws, "--workers", 2, "-o", tmp_path / "w2").exit_code == 0
    assert (tmp_path / "w1" / "points.csv").read_text() == (tmp_path / "w2" / "points.csv").read_text()


@pytest.mark.slow  # a Dask cluster of two processes
def test_a_dask_cluster_gives_the_one_process_json(tmp_path):
    distributed = pytest.importorskip("distributed")
    tol = _tol(tmp_path, "  pull_mm: 0.1\n")
    base = ("tolerance", PHI30, "-d", 10, "--tolerances", tol, "--samples", 4100, "--seed", 5)
    assert _run(*base, "-o", tmp_path / "one").exit_code == 0
    with distributed.LocalCluster(
        host="127.0.0.1", n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        import threading

        done: list = []
        worker = threading.Thread(
            target=lambda: done.append(_run(*base, "--scheduler", cluster.scheduler_address, "-o", tmp_path / "dask")),
            daemon=True,
        )
        worker.start()
        worker.join(timeout=180)  # a cluster that never answers fails the test, not the suite
        assert done, "the run on the cluster did not finish in 180 s"
    r = done[0]
    assert r.exit_code == 0, r.output
    _same_json(tmp_path / "one" / "tolerance.json", tmp_path / "dask" / "tolerance.json")


@pytest.mark.slow  # 400 rod solves
def test_rod_modulus_spread_is_its_derivative_times_sigma(tmp_path):
    spec = cablebot.load(SECTIONS)
    sigma, tension = 2000.0, {"s2a": 1.0}
    study = plan(spec, {}, tension, "mechanics", None, (Tolerance("E", sd=sigma),), 400, 2)
    doc = analyse(study)["document"]
    import dataclasses

    h = 100.0

    def tip(e):
        return (
            dataclasses.replace(spec, robot=dataclasses.replace(spec.robot, E=e))
            .solve(tensions=tension, model="mechanics")
            .points[-1]
        )

    slope = (tip(spec.robot.E + h) - tip(spec.robot.E - h)) / (2 * h)
    spread = np.sqrt(np.trace(np.asarray(doc["tip_cov_mm2"])))
    assert spread == pytest.approx(np.linalg.norm(slope) * sigma, rel=0.08)
    assert doc["shares"] == {"E": 1.0}


def test_rod_tension_samples_solved_warm_equal_cold_solves():
    """The rod's samples of input tolerances are solved one from the last (the warm solver):
    each drawn row, solved on its own from the straight robot, gives the same tip."""
    spec = cablebot.load(SECTIONS)
    tolerances = (Tolerance("tension_N", sd=0.05),)
    result = analyse(plan(spec, {}, {"s2a": 1.0, "s1b": 0.5}, "mechanics", 2, tolerances, 12, 5))
    assert result["document"]["failed"]["count"] == 0
    for row, tip in zip(result["values"], result["points"][:, -1], strict=True):
        cold = spec.solve(tensions={"s2a": row[0], "s1b": row[1]}, model="mechanics", elements=2).points[-1]
        assert np.abs(cold - tip).max() < 1e-9


@pytest.mark.slow  # 200 rod solves
def test_shares_of_two_tolerances_sum_to_one():
    spec = cablebot.load(SECTIONS)
    tolerances = (Tolerance("E", sd=2000.0), Tolerance("tension_N", sd=0.05))
    doc = analyse(plan(spec, {}, {"s2a": 1.0}, "mechanics", None, tolerances, 100, 4))["document"]
    assert set(doc["shares"]) == {"E", "tension_N"} and sum(doc["shares"].values()) == pytest.approx(1.0)
    assert all(0 < v < 1 for v in doc["shares"].values())


@pytest.mark.slow  # 1,000 kinematic solves of drawn robots
def test_from_calibration_draws_the_fitted_covariance(tmp_path):
    names, values, sd, corr = ["a", "pull_offset"], [8.0, 0.3], [0.05, 0.1], [[1.0, 0.6], [0.6, 1.0]]
    body = {
        "model": "kinematic",
        "parameters": {n: {"value": v, "sd": s} for n, v, s in zip(names, values, sd, strict=True)},
        "correlation": {a: {b: corr[i][j] for j, b in enumerate(names)} for i, a in enumerate(names)},
    }
    cal = tmp_path / "calibration.json"
    cal.write_text(json.dumps(body))
    out = tmp_path / "t"
    r = _run("tolerance", PHI30, "-d", 10, "--from-calibration", cal, "--samples", 1000, "-o", out, "--json")
    assert r.exit_code == 0, r.output
    rows = _rows(out / "samples.csv")
    drawn = np.array([[float(row[n]) for n in names] for row in rows])
    expected = np.asarray(corr) * np.outer(sd, sd)
    assert np.cov(drawn, rowvar=False) == pytest.approx(expected, rel=0.15, abs=1e-5)
    doc = json.loads(r.stdout)
    assert set(doc["shares"]) == set(names) and doc["calibrated"] == names


@pytest.mark.slow  # the command with its figure: about 4 s
def test_one_cable_workspace_is_a_curve_whose_rows_solve_back(tmp_path):
    out = tmp_path / "w"
    r = _run("workspace", PHI30, "--cables", "cable", "--max-pull", "cable=12", "--samples", 15, "-o", out, "--json")
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["hull_volume_mm3"] == 0.0 and "curve" in doc["hull_note"]
    rows = np.loadtxt(out / "points.csv", delimiter=",", skiprows=1)
    assert rows.shape == (15, 4) and rows[:, 0].max() <= 12
    shapes = cablebot.load(PHI30).sweep(pulls=rows[:, 0])
    assert np.abs(shapes.tip - rows[:, 1:]).max() < 1e-9
    # a Latin hypercube: one pull in each fifteenth of the range
    assert sorted((rows[:, 0] // (12 / 15)).astype(int).tolist()) == list(range(15))


@pytest.mark.slow  # the command with its figure: about 4 s
def test_two_cable_workspace_rows_solve_back_and_the_volume_is_scipys_hull(tmp_path):
    from scipy.spatial import ConvexHull

    out = tmp_path / "w"
    r = _run(
        "workspace", TWO, "--cables", "A,B", "--max-pull", "A=2", "--max-pull", "B=2", "--samples", 9,
        "--method", "grid", "-o", out, "--json",
    )  # fmt: skip
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    head = (out / "points.csv").read_text().splitlines()[0]
    assert head == "A_pull_mm,B_pull_mm,tip_x_mm,tip_y_mm,tip_z_mm,slack_cables"
    rows = np.loadtxt(out / "points.csv", delimiter=",", skiprows=1, usecols=range(5))
    assert doc["slack"] == 0  # two opposite cables: both held at every point
    assert len(rows) + doc["skipped"]["count"] == doc["points"] == 9
    spec = cablebot.load(TWO)
    shapes = spec.sweep_steps([({"A": a, "B": b}, {}) for a, b in rows[:, :2].tolist()])
    assert np.abs(shapes.tip - rows[:, 2:]).max() < 1e-9
    assert doc["hull_volume_mm3"] == pytest.approx(ConvexHull(rows[:, 2:]).volume, rel=1e-15)
    assert doc["hull_volume_mm3"] > 0 and "surface" in doc["hull_note"]


def test_geometry_tolerances_draw_each_disk_and_their_shares_sum_to_one():
    spec = cablebot.load(PHI30)
    tolerances = (Tolerance("a", sd=0.05), Tolerance("hole_angle_deg", sd=0.5), Tolerance("spacing_mm", sd=0.1))
    study = plan(spec, {"cable": 10.0}, {}, "kinematic", None, tolerances, 12, 1)
    assert study.columns[:2] == ["a_0_mm", "a_1_mm"] and "hole_angle_9_deg" in study.columns
    assert study.columns[-1] == "spacing_9_mm" and len(study.columns) == 10 + 10 + 9
    result = analyse(study)
    doc = result["document"]
    assert doc["failed"]["count"] == 0 and set(doc["shares"]) == {"a", "hole_angle_deg", "spacing_mm"}
    assert sum(doc["shares"].values()) == pytest.approx(1.0)
    # a sample's row, built as a per-disk robot by hand, solves to its tip
    import dataclasses

    row = result["values"][3]
    robot = dataclasses.replace(
        spec.robot, a=tuple(row[:10]), hole_offset_deg=tuple(row[10:20]), spacing_mm=tuple(row[20:]), L0=None
    )
    tip = dataclasses.replace(spec, robot=robot).solve(pulls=10.0).points[-1]
    assert np.abs(tip - result["points"][3, -1]).max() < 1e-9


@pytest.mark.slow  # 600 per-disk robots solved one by one
def test_spacing_tolerance_gives_the_sum_of_each_segments_first_order_covariance():
    import dataclasses

    spec = cablebot.load(PHI30)
    sigma = 0.2
    doc = analyse(plan(spec, {"cable": 10.0}, {}, "kinematic", None, (Tolerance("spacing_mm", sd=sigma),), 600, 3))[
        "document"
    ]
    lengths, h, expected = spec.robot.segment_lengths_mm, 1e-3, np.zeros((3, 3))
    for j in range(spec.robot.n):
        tips = []
        for step in (h, -h):
            changed = lengths.copy()
            changed[j] += step
            robot = dataclasses.replace(spec.robot, spacing_mm=tuple(changed.tolist()), L0=None)
            tips.append(dataclasses.replace(spec, robot=robot).solve(pulls=10.0).points[-1])
        jac = (tips[0] - tips[1]) / (2 * h)
        expected += sigma**2 * np.outer(jac, jac)
    cov = np.asarray(doc["tip_cov_mm2"])
    assert np.linalg.norm(cov - expected) / np.linalg.norm(expected) < 0.15  # 2.5 sd of the estimate at 600


def _calibration(**changes) -> dict:
    """A calibration.json body as calibrate writes it, with some entries changed."""
    body = {
        "model": "kinematic",
        "parameters": {"a": {"value": 8.0, "sd": 0.05}, "pull_offset": {"value": 0.3, "sd": 0.1}},
        "correlation": {"a": {"a": 1.0, "pull_offset": 0.6}, "pull_offset": {"a": 0.6, "pull_offset": 1.0}},
    }
    for where, value in changes.items():
        *path, last = where.split("__")
        node = body
        for key in path:
            node = node[key]
        if value is KeyError:
            del node[last]
        else:
            node[last] = value
    return body


@pytest.mark.parametrize(
    ("changes", "field"),
    [
        ({"parameters__a__sd": None}, "parameters.a.sd: null"),  # calibrate's infinite sd
        ({"parameters__a__sd": KeyError}, "parameters.a.sd: missing"),
        ({"parameters__a__sd": -0.05}, "parameters.a.sd: -0.05 is not a standard deviation"),
        ({"parameters__a__sd": float("nan")}, "parameters.a.sd: nan is not a finite"),
        ({"parameters__a__value": "x"}, "parameters.a.value: 'x' is not a number"),
        ({"correlation__a__pull_offset": None}, "correlation.a.pull_offset: null"),  # a NaN correlation
        ({"correlation__pull_offset": KeyError}, "correlation.pull_offset.a: missing"),
        ({"correlation__a__pull_offset": 3.0}, "correlation: not a correlation matrix"),
        ({"parameters__zzz": {"value": 1.0, "sd": 0.1}}, "parameters: 'zzz' is not a parameter"),
    ],
)
def test_a_broken_calibration_is_one_line_naming_its_field(tmp_path, changes, field):
    cal = tmp_path / "calibration.json"
    cal.write_text(json.dumps(_calibration(**changes)))
    out = tmp_path / "t"
    r = _run("tolerance", PHI30, "-d", 10, "--from-calibration", cal, "--samples", 5, "-o", out)
    assert r.exit_code == 2, r.output
    assert r.output.strip().splitlines() == [r.output.strip()] and f"calibration.json: {field}" in r.output
    assert not out.exists()


def test_a_covariance_that_is_not_positive_semidefinite_is_refused(tmp_path):
    body = _calibration()
    names = ["a", "pull_offset", "pull_scale"]
    body["parameters"]["pull_scale"] = {"value": 1.0, "sd": 0.01}
    rho = {
        ("a", "pull_offset"): 0.9,
        ("a", "pull_scale"): 0.9,
        ("pull_offset", "pull_scale"): -0.9,
    }  # no such three variables
    body["correlation"] = {x: {y: 1.0 if x == y else rho.get((x, y), rho.get((y, x))) for y in names} for x in names}
    cal = tmp_path / "calibration.json"
    cal.write_text(json.dumps(body))
    out = tmp_path / "t"
    r = _run("tolerance", PHI30, "-d", 10, "--from-calibration", cal, "--samples", 5, "-o", out)
    assert r.exit_code == 2, r.output
    assert "correlation: the covariance it gives is not positive semi-definite" in r.output and not out.exists()


def test_a_pull_next_to_the_largest_reachable_one_gets_a_one_sided_sensitivity(tmp_path):
    # the sensitivity's step above -d 142.6 is past the largest reachable pull (142.62 mm): the
    # run must still give its statistics, the derivative from the side that solves
    spec = cablebot.load(PHI30)
    doc = analyse(plan(spec, {"cable": 142.6}, {}, "kinematic", None, (Tolerance("pull_mm", sd=1.0),), 20, 0))[
        "document"
    ]
    assert 0 < doc["failed"]["count"] < 20
    h = 0.1  # the step, 0.1 sd, below
    expected = (np.asarray(spec.solve(pulls=142.6).tip) - np.asarray(spec.solve(pulls=142.6 - h).tip)) / h
    assert doc["sensitivities"]["cable_pull_mm"] == pytest.approx(expected, rel=1e-9)


def test_an_empty_tolerance_file_says_what_it_should_hold(tmp_path):
    path = tmp_path / "tol.yaml"
    path.write_text("# nothing yet\n")
    r = _run("tolerance", PHI30, "-d", 10, "--tolerances", path, "-o", tmp_path / "t")
    assert r.exit_code == 2 and r.output == f"error: {path}:1: the file is empty (expected tolerances:)\n"


@pytest.mark.parametrize(
    ("model", "message"),
    [
        ("kinematic", "the kinematic model has no forces: --max-tension needs --model mechanics"),
        ("mechanics", "tensions in newtons need the robot's E (MPa) and backbone_diameter (mm)"),
    ],
)
def test_a_tension_range_the_model_cannot_take_names_max_tension(tmp_path, model, message):
    out = tmp_path / "w"
    r = _run("workspace", TWO, "--cables", "A", "--max-tension", "A=1", "--model", model, "-o", out)
    assert r.exit_code == 2 and r.output == f"error: option --max-tension: {message}\n" and not out.exists()


#: Three cables on one side, each ending a disk further: held together, they conflict.
ONE_SIDE = """robot: {L0: 60, n: 3, a: 6, holes: 12}
cables:
  - {name: p1, start_hole: 0, phi: 0, end_disk: 1}
  - {name: p2, start_hole: 1, phi: 0, end_disk: 2}
  - {name: p3, start_hole: 2, phi: 0}
"""


@pytest.mark.slow  # conflicting points, each tried with cables slack: about 15 s
def test_workspace_cables_on_one_side_go_slack_and_solve_back(tmp_path):
    (tmp_path / "side.yaml").write_text(ONE_SIDE)
    spec = cablebot.load(tmp_path / "side.yaml")
    names = ["p1", "p2", "p3"]
    with pytest.raises(cablebot.CablebotError, match="no shape satisfies the pulls"):
        spec.solve(pulls={"p1": 0.2, "p2": 0.6, "p3": 0.3})  # held together: a conflict, as solve says
    out = tmp_path / "w"
    maxima = [a for n in names for a in ("--max-pull", f"{n}=1")]
    r = _run(
        "workspace", tmp_path / "side.yaml", "--cables", ",".join(names), *maxima, "--samples", 5, "-o", out, "--json"
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    lines = (out / "points.csv").read_text().splitlines()
    assert lines[0] == "p1_pull_mm,p2_pull_mm,p3_pull_mm,tip_x_mm,tip_y_mm,tip_z_mm,slack_cables"
    assert len(lines) - 1 == doc["solved"] >= 4 and doc["slack"] >= 3
    for line in lines[1:]:
        *numbers, slack_cell = line.split(",")
        pulls = dict(zip(names, map(float, numbers[:3]), strict=True))
        slack = slack_cell.split()
        held = {n: p for n, p in pulls.items() if n not in slack}
        shape = spec.solve(pulls=held)  # the point re-solved: the held cables' pulls, the others free
        assert np.abs(shape.tip - np.array(numbers[3:], dtype=float)).max() < 1e-9
        for n in slack:  # slack: its path at least its pull shorter than the cable
            assert shape.cables[n].mode == "free" and shape.cables[n].slack_mm >= pulls[n]
        if not slack:
            assert shape.cables["p1"].mode == "held"
