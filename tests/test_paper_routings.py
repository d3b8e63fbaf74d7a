"""The paper's three routings (and straight routing) as shipped in routings/, guarded two ways:
against docs/model.md's checkpoints (an independent solver) and against committed golden profiles
(tests/golden/, made by tests/golden/regenerate.py)."""

from pathlib import Path

import numpy as np
import pytest

from cablebot import solve, solve_pulls
from cablebot.files.routing_file import load_routing_file

ROOT = Path(__file__).parents[1]
GOLDEN = Path(__file__).parent / "golden"


def load(stem):
    return load_routing_file(ROOT / "routings" / f"{stem}.yaml")


@pytest.mark.parametrize(
    "stem,pull,tip,tip_hole",
    [
        ("straight", 15, (125.0672, 0.0000, 91.4937), (122.6449, 0.0000, 83.8692)),
        ("paper_phi30", 10, (10.0187, 57.5474, 163.9981), (10.2201, 49.8588, 166.1992)),
        ("paper_phi60", 10, (5.6875, 27.9407, 176.0176), (-2.1154, 29.6833, 175.7369)),
        ("paper_mixed", 10, (34.4584, 77.6923, 147.9473), (41.8066, 76.2227, 145.1466)),
        ("paper_mixed", 15, (43.7484, 103.1470, 113.1978), (50.5444, 100.3083, 110.0744)),
    ],
)
def test_shipped_routings_meet_the_checkpoints(stem, pull, tip, tip_hole):
    spec = load(stem)
    profile = solve(spec.robot, spec.routing, pull)
    assert np.abs(profile.points[-1] - tip).max() < 1.5e-4
    assert np.abs(profile.holes[-1] - tip_hole).max() < 1.5e-4


def test_the_files_are_the_papers_prototype_and_routings():
    for stem, phi in [
        ("paper_phi30", [30] * 9),
        ("paper_phi60", [60] * 9),
        ("paper_mixed", [30, 30, 30, 30, 0, -30, -30, -30, -30]),
        ("straight", [0] * 9),
    ]:
        spec = load(stem)
        r = spec.robot
        assert (r.L0, r.n, r.a, r.holes, r.disk_thickness) == (180, 9, 8, 12, 2)
        assert list(spec.routing.phi_deg) == phi


GOLDEN_FILES = sorted(GOLDEN.glob("*.csv"))


def test_golden_files_exist():
    assert len(GOLDEN_FILES) == 20


@pytest.mark.parametrize("stem", ["paper_phi30", "paper_phi60", "paper_mixed", "straight"])
def test_profiles_match_the_golden_files(stem):
    files = sorted(GOLDEN.glob(f"{stem}_d*.csv"))
    pulls = [float(f.stem.split("_d")[-1]) for f in files]
    spec = load(stem)
    sweep = solve_pulls(spec.robot, spec.routing, pulls)
    for i, path in enumerate(files):
        table = np.loadtxt(path, delimiter=",", skiprows=1)
        now = np.hstack([sweep.points[i], sweep.holes[i], sweep.normals[i]])
        assert np.abs(table[:, 1:] - now).max() < 1e-6, path.name
        assert np.isfinite(table).all()
