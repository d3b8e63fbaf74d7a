"""design --workers / --scheduler: the same answer and certificate however the search is run."""

import json
import threading

import pytest
from click.testing import CliRunner

from cablebot.cli import app
from cablebot.inverse.design import GRID_CHUNK

ROBOT = "robot:\n  L0: 80\n  n: 4\n  a: 8\n  holes: 8\n"
# a target between the routings' shapes: the branch and bound needs rounds past the first grid
TIP = ("-15", "25", "65")


def _json(tmp_path, name, *extra):
    path = tmp_path / "robot.yaml"
    path.write_text(ROBOT)
    r = CliRunner().invoke(
        app, ["design", str(path), "--tip", *TIP, "--top", "3", "--json", "-o", str(tmp_path / name), *extra]
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    doc.pop("timing", None)
    for d in doc["designs"]:  # each run writes its own folder
        d.pop("file")
    return doc


@pytest.mark.slow  # two runs, one of them starting two processes
def test_two_workers_give_the_one_worker_json(tmp_path):
    one = _json(tmp_path, "one")
    # several chunks of the first grid, and branch and bound rounds past it (routings searched
    # one by one), settled before any budget: the split is really exercised
    assert one["search"]["ratios"] > 2 * GRID_CHUNK
    assert one["search"]["routings_searched_one_by_one"] > 0
    assert one["search"]["certified"] and one["search"]["stopped_by"] is None
    assert _json(tmp_path, "two", "--workers", "2") == one


@pytest.mark.slow  # two runs, one of them starting two processes
def test_two_workers_give_the_one_worker_json_when_the_work_budget_stops_it(tmp_path):
    """A budget that runs out in the first round of chunks: the intervals left, their final
    family bounds and the gap must not depend on the worker count either."""
    one = _json(tmp_path, "one", "--work", "110")
    assert one["search"]["stopped_by"] == "work" and not one["search"]["certified"]
    assert one["search"]["routings_searched_one_by_one"] > 0  # the branch and bound began
    assert _json(tmp_path, "two", "--work", "110", "--workers", "2") == one


@pytest.mark.parametrize("work", ["0", "-1", "1.5", "abc", "nan", "1e400"])
def test_a_work_budget_that_is_not_a_positive_whole_number_is_one_line(tmp_path, work):
    path = tmp_path / "robot.yaml"
    path.write_text(ROBOT)
    r = CliRunner().invoke(app, ["design", str(path), "--tip", *TIP, f"--work={work}", "-o", str(tmp_path / "d")])
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and "--work" in lines[0] and "Traceback" not in r.output
    assert not (tmp_path / "d").exists()


def test_the_work_budget_is_not_passed_by_a_unit_per_chunk():
    """One unit of work left after the first grid (14 passes here) and several chunks open: the
    budget pays for one chunk, not one unit each (which made 22 units of a budget of 15)."""
    from cablebot import Robot
    from cablebot.inverse.design import design

    result = design(Robot(80, 4, 8, 8), [float(t) for t in TIP], top=1, ratios=8, max_passes=15)
    assert result.ratios == 14 and result.stopped_by == "work"
    assert result.work == 15


def test_budget_must_be_positive(tmp_path):
    path = tmp_path / "robot.yaml"
    path.write_text(ROBOT)
    r = CliRunner().invoke(app, ["design", str(path), "--tip", *TIP, "--budget", "0", "-o", str(tmp_path / "d")])
    assert r.exit_code == 2
    assert "--budget" in r.output and "Traceback" not in r.output
    assert not (tmp_path / "d").exists()


def test_a_tiny_wall_clock_budget_says_it_stopped_the_search(tmp_path):
    doc = _json(tmp_path, "cap", "--budget", "1e-9")
    assert doc["search"]["certified"] is False
    assert doc["search"]["stopped_by"] == "seconds"


@pytest.mark.slow  # a Dask cluster of two processes
def test_a_dask_cluster_gives_the_one_process_json(tmp_path):
    distributed = pytest.importorskip("distributed")
    one = _json(tmp_path, "one")
    with distributed.LocalCluster(
        host="127.0.0.1", n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None
    ) as cluster:
        done: list = []
        worker = threading.Thread(
            target=lambda: done.append(_json(tmp_path, "dask", "--scheduler", cluster.scheduler_address)), daemon=True
        )
        worker.start()
        worker.join(timeout=180)  # a cluster that never answers fails the test, not the suite
        assert done, "the run on the cluster did not finish in 180 s"
    assert done[0] == one


def test_the_gap_reported_while_searching_closes_to_the_result_s():
    from cablebot import Robot
    from cablebot.inverse.design import design

    gaps: list[float] = []
    result = design(Robot(80, 4, 8, 8), [float(t) for t in TIP], top=1, on_gap=gaps.append)
    assert len(gaps) > 2 and all(g >= 0 for g in gaps)
    assert gaps[0] > 1e-3  # open at first: the search had work to do
    assert result.certified and gaps[-1] == result.gap_mm <= result.tol_mm
