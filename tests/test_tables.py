"""CSV tables: every number written reads back as the same float (so the cable-length
constraints hold recomputed from a written file, at any accepted robot size), and a sweep
written chunk by chunk is the same bytes as one table written at once."""

import csv
import io

import numpy as np
import pytest

from cablebot import Robot, max_pull, solve_pulls
from cablebot.api import Spec
from cablebot.cli import app
from cablebot.output import SweepRows, SweepTables, csv_text, profile_csv, profiles_csv


def hard_values(rows):
    """Floats that a fixed number of digits rounds: every magnitude, -0.0, near-ties, 1/3."""
    rng = np.random.default_rng(5)
    values = rng.standard_normal((rows, 6)) * 10.0 ** rng.integers(-300, 300, (rows, 6))
    values.flat[::7] = 0.0
    values.flat[1::11] = -0.0
    values.flat[2::13] = np.round(values.flat[2::13], 3)
    values[:, 0] = np.arange(rows)
    values[5] = [5, 1e-5, 123456789012.5, 1e12, -9.99999999999995e-5, 1 / 3]
    values[6] = [6, np.nextafter(1.0, 2.0), np.nextafter(2000.0, 0.0), 1e6 + 1e-9, 5e-324, 9999.999999999999]
    return values


def significant_digits(cell):
    mantissa = cell.lower().split("e")[0].lstrip("-").replace(".", "")
    return len(mantissa.strip("0")) if mantissa.strip("0") else 0


def assert_written_by_the_rule(cell, value):
    """The module's rule: below 1e4 the same float or within half a unit of the 14th significant
    digit (written with 14 digits at most), from 1e4 on the same float exactly."""
    back = float(cell)
    if abs(value) >= 1e4 or back == value:
        assert back == value, (cell, value)
    else:
        assert abs(back - value) <= 5e-14 * abs(value) * (1 + 1e-12), (cell, value)
        assert significant_digits(cell) <= 14, cell


@pytest.mark.parametrize("bulk", [True, False], ids=["array", "rows"])
@pytest.mark.parametrize("scale", [1.0, 1e-3, 1e6], ids=["mm", "small", "large"])
def test_every_cell_reads_back_by_the_stated_rule(bulk, scale):
    values = hard_values(3000)
    values[:, 1:] *= scale
    if scale == 1.0:  # magnitudes under 1e4 only: every cell in the 14-digit regime
        values[:, 1:] = np.where(np.abs(values[:, 1:]) < 1e4, values[:, 1:], 1 / 7)
    columns = [f"c{i}" for i in range(6)]
    text = csv_text(columns, values if bulk else values.tolist(), 0)
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == columns and len(rows) == len(values) + 1
    assert [row[0] for row in rows[1:]] == [str(k) for k in range(len(values))]  # the whole-number column
    for row, expected in zip(rows[1:], values.tolist(), strict=True):
        for cell, value in zip(row[1:], expected[1:], strict=True):
            assert_written_by_the_rule(cell, value)
    cells = [c for row in rows[1:] for c in row[1:]]
    assert not any(c.startswith("-0") and float(c) == 0 for c in cells)  # -0.0 is written as zero


def target_lengths(robot, phi_deg, pull):
    """docs/model.md: segment k's cable is la_k (1 - d / La) long, la_k the straight robot's chord."""
    la = np.sqrt(robot.l0**2 + (2 * robot.a * np.sin(np.radians(phi_deg) / 2)) ** 2)
    return la * (1 - pull / la.sum())


def worst_constraint(table, robot, phi_deg, pull):
    """The largest cable-length error recomputed from a profile table's cable columns (4:7)."""
    lengths = np.linalg.norm(np.diff(table[:, 4:7], axis=0), axis=1)
    return np.abs(lengths - target_lengths(robot, phi_deg, pull)).max()


# 12 significant digits broke these: 5.5e-9 mm at L0 2 m, 8.8e-9 at 5 m, 4.7e-7 mm at 900 m
BIG = [
    Robot(2000, 9, 80, 12),
    Robot(5000, 9, 80, 12),
    Robot(9999, 9, 800, 12),
    Robot(900_000, 9, 80, 12),
    Robot(1e6, 9, 5e4, 12),
]


@pytest.mark.parametrize("robot", BIG, ids=lambda r: f"L0={r.L0:g}")
def test_cable_lengths_hold_to_1e_9_mm_from_the_written_files(robot):
    phi = robot.routing([30, 30, 30, 30, 0, -30, -30, -30, -30]).phi_deg
    pulls = np.array([0.1, 0.5, 0.99]) * max_pull(robot, robot.routing(phi))
    for pull in pulls:
        table = np.loadtxt(
            io.StringIO(profile_csv(Spec.of(robot, robot.routing(phi)).solve(pull))), delimiter=",", skiprows=1
        )
        assert worst_constraint(table, robot, phi, pull) <= 1e-9
    sweep = solve_pulls(robot, robot.routing(phi), pulls)
    table = np.loadtxt(
        io.StringIO(profiles_csv(pulls, sweep.points, {"cable": sweep.holes}, sweep.normals)), delimiter=",", skiprows=1
    )
    assert len(table) == len(pulls) * (robot.n + 1)
    for k, pull in enumerate(pulls):
        rows = table[k * (robot.n + 1) : (k + 1) * (robot.n + 1), 1:]
        assert worst_constraint(rows, robot, phi, pull) <= 1e-9


def test_solve_writes_a_file_that_holds_the_constraints(tmp_path, monkeypatch):
    from click.testing import CliRunner

    monkeypatch.chdir(tmp_path)
    (tmp_path / "m2.yaml").write_text("robot: {L0: 2000, n: 9, a: 80, holes: 12}\nrouting: {phi: 30}\n")
    r = CliRunner().invoke(app, ["solve", "m2.yaml", "-d", "100", "-o", "m2.csv"])
    assert r.exit_code == 0, r.output
    table = np.loadtxt(tmp_path / "m2.csv", delimiter=",", skiprows=1)
    assert worst_constraint(table, Robot(2000, 9, 80, 12), [30.0] * 9, 100.0) <= 1e-9


def sweep_text(folder, pulls, points, holes, normals, fail_after=None):
    seen = []
    with open(folder / "tip.csv", "w") as tip, open(folder / "profiles.csv", "w") as profiles:
        t = SweepTables(tip, profiles, ["cable"], [], ["physical"], on_written=seen.append)
        for first in range(0, len(pulls), 700):
            part = slice(first, first + 700)
            t.add(
                SweepRows(
                    pulls[part],
                    points[part],
                    {"cable": holes[part]},
                    normals[part],
                    np.zeros(len(pulls[part])),
                    np.ones(len(pulls[part])),
                    flags={"physical": np.ones(len(pulls[part]), bool)},
                )
            )
            if fail_after is not None and first >= fail_after:
                raise KeyboardInterrupt
    return (folder / "tip.csv").read_text(), (folder / "profiles.csv").read_text(), seen


def test_a_sweep_written_chunk_by_chunk_is_the_table_written_at_once(tmp_path):
    rng = np.random.default_rng(1)
    n = 5000
    pulls, points, holes, normals = (
        np.linspace(0, 20, n),
        rng.uniform(-180, 180, (n, 10, 3)),
        rng.uniform(-180, 180, (n, 10, 3)),
        rng.uniform(-1, 1, (n, 10, 3)),
    )
    tip, profiles, seen = sweep_text(tmp_path, pulls, points, holes, normals)
    lines = profiles.splitlines()
    assert lines[0] == "pull_mm,disk,x_mm,y_mm,z_mm,cable_x_mm,cable_y_mm,cable_z_mm,normal_x,normal_y,normal_z"
    expected = [
        ",".join([f"{pulls[k]:.14g}", str(j), *(f"{v:.14g}" for a in (points, holes, normals) for v in a[k, j])])
        for k in range(n)
        for j in range(10)
    ]
    assert lines[1:] == expected
    assert seen == list(range(700, n, 700)) + [n]
    with pytest.raises(KeyboardInterrupt):
        sweep_text(tmp_path, pulls, points, holes, normals, fail_after=1400)


def test_text_and_truth_cells_in_row_tables():
    text = csv_text(["name", "flag", "mm"], [["a", True, 0.1], ["b", False, -0.0]])
    assert text == "name,flag,mm\na,1,0.1\nb,0,0\n"
