"""The chunked runner: chunks and seeds fixed by the work alone, a lost worker's chunk run again,
a chunk lost twice reported; a frictionless rod sweep the same in chunks and on two workers."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.cli import app
from cablebot.parallel import ChunkError, run_chunks, split

sys.path.insert(0, str(Path(__file__).resolve().parent))
import parallel_tasks  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = ROOT / "routings" / "two_section.yaml"


def test_chunks_and_their_seeds_depend_on_the_work_alone():
    chunks = split(10, 4, seed=3)
    assert [(c.start, c.stop) for c in chunks] == [(0, 4), (4, 8), (8, 10)]
    again = split(10, 4, seed=3)
    assert [c.rng().random() for c in chunks] == [c.rng().random() for c in again]
    draws = [c.rng().random() for c in chunks]
    assert len(set(draws)) == 3  # each chunk its own stream
    assert split(10, 4, seed=4)[0].rng().random() != draws[0]


def test_one_process_runs_in_order():
    assert run_chunks(parallel_tasks.square, [1, 2, 3]) == [1, 4, 9]


@pytest.mark.slow  # spawns worker processes
def test_a_lost_worker_is_retried_once_and_twice_is_reported(tmp_path):
    tasks = [(None, 0), (str(tmp_path / "m"), 1), (None, 2), (None, 3)]
    assert run_chunks(parallel_tasks.lost_once, tasks, workers=2) == [1, 2, 3, 4]
    assert (tmp_path / "m").exists()  # chunk 1 did lose its worker once
    with pytest.raises(ChunkError, match="failed 2 times"):
        run_chunks(parallel_tasks.always_lost, [1, 2], workers=2)


@pytest.mark.slow  # 150 rod steps, twice, and two worker processes
def test_a_rod_sweep_in_chunks_is_the_whole_sweep_and_the_same_on_two_workers(tmp_path):
    base = ["sweep", str(SECTIONS), "--model", "mechanics", "--cable", "s2a", "--start", "0", "--stop", "6"]
    base += ["--num", "150"]
    one = CliRunner().invoke(app, [*base, "-o", str(tmp_path / "one")])
    two = CliRunner().invoke(app, [*base, "--workers", "2", "-o", str(tmp_path / "two")])
    assert one.exit_code == 0 and two.exit_code == 0, one.output + two.output
    for name in ("tip.csv", "profiles.csv"):
        assert (tmp_path / "one" / name).read_text() == (tmp_path / "two" / name).read_text()
    # a chunk started from the straight robot finds the shape continuation finds (no friction)
    spec = cablebot.load(SECTIONS)
    pulls = np.linspace(0, 6, 150)
    whole = spec.sweep_steps([({"s2a": float(p)}, {}) for p in pulls], "mechanics")
    tips = np.loadtxt(tmp_path / "one" / "tip.csv", delimiter=",", skiprows=1, usecols=(1, 2, 3))
    assert np.abs(whole.tip - tips).max() < 1e-8


def test_a_friction_sweep_refuses_to_be_split(tmp_path):
    r = CliRunner().invoke(
        app,
        ["sweep", str(SECTIONS), "--model", "mechanics", "--cable", "s2a", "--start", "0", "--stop", "2",
         "--num", "3", "--friction", "0.1", "--workers", "2", "-o", str(tmp_path / "s")],
    )  # fmt: skip
    assert r.exit_code == 2 and "cannot be split" in r.stderr and "Traceback" not in r.output
    assert not (tmp_path / "s").exists()
