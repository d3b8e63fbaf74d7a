"""Hostile options and files (issue 12 points 4, 5, 6 and 10): each case with its exit code,
its one-line message and the files left behind (none, or the complete old set)."""

import os

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import Robot
from cablebot.cli import app
from cablebot.files.routing_file import load_routing_file
from cablebot.kinematic.cables import Cable, solve_cables

MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
TWO = (
    "robot: {L0: 180, n: 9, a: 8, holes: 12}\ncables:\n  - name: A\n    start_hole: 0\n    phi: 0\n"
    "  - name: B\n    start_hole: 3\n    phi: [0, 30, 0, -30, 0, 30, 0, 0, 0]\n"
)
MEASURED = "pull_mm,disk,x_mm,y_mm,z_mm\n" + "".join(f"0,{k},0,0,{20 * k}\n" for k in range(10)) + "5,9,19,42,171\n"
TARGET = "disk,x_mm,y_mm,z_mm\n" + "".join(f"{k},0,0,{20 * k}\n" for k in range(10))
OLD_SET = {"tip.csv": "pull_mm,old\n", "profiles.csv": "pull_mm,old\n"}


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mixed.yaml").write_text(MIXED)
    (tmp_path / "two.yaml").write_text(TWO)
    (tmp_path / "m.csv").write_text(MEASURED)
    (tmp_path / "huge.csv").write_text(MEASURED.replace("5,9,19,42,", "5,9,1e308,42,"))
    (tmp_path / "nan_target.csv").write_text(TARGET.replace("3,0,0,60", "3,0,nan,60"))
    (tmp_path / "sw").mkdir()
    for name, text in OLD_SET.items():
        (tmp_path / "sw" / name).write_text(text)
    return tmp_path


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def left_behind(work):
    """What the case left: the old sweep set untouched, and no other output anywhere."""
    sweep = {p.name: p.read_text() for p in (work / "sw").iterdir()}
    others = sorted(p.name for p in work.iterdir())
    return sweep, others


INPUTS = ["huge.csv", "m.csv", "mixed.yaml", "nan_target.csv", "sw", "two.yaml"]
SWEEP = ["sweep", "mixed.yaml", "-o", "sw", "--start", 0, "--stop", 20]

# (command line, exit code, the message (a part of the one error line))
CASES = {
    # point 4: sizes no one can mean, refused before anything is allocated
    "sweep --step 1e-9": (
        [*SWEEP, "--step", "1e-9"],
        2,
        "pulls: --step 1e-09 from 0 to 20 mm makes 20,000,000,000 pulls: one sweep takes at most 10,000,000",
    ),
    "sweep --num 1e10": (
        [*SWEEP, "--num", "1e10"],
        2,
        "pulls: --num 10,000,000,000: one sweep takes at most 10,000,000 (its CSV files would be about 20.3 TB)",
    ),
    "sweep --step 1e-320": ([*SWEEP, "--step", "1e-320"], 2, "makes more than 1e308 pulls: one sweep takes at most"),
    "sweep over the whole float range": (
        ["sweep", "mixed.yaml", "-o", "sw", "--start", "-1e308", "--stop", "1e308", "--step", "1e300"],
        2,
        "option --start: -1e+308 mm is negative",
    ),
    "rod sweep of 2e6 pulls": (
        [*SWEEP, "--num", "2e6", "--model", "mechanics"],
        2,
        "this sweep holds every shape in memory (the elastic rod, or several cables)",
    ),
    "--elements 1e20": (
        ["solve", "mixed.yaml", "-d", 5, "--model", "mechanics", "--elements", "1e20"],
        2,
        "option --elements: 1e+20 elements per segment make a rod of 9e+20 elements",
    ),
    "contrast --elements 1e5": (
        ["contrast", "mixed.yaml", "-d", 5, "--elements", "100000"],
        2,
        "at most 229 per segment for n = 9 fit in 2.1 GB",
    ),
    "reach --tip nan": (["reach", "mixed.yaml", "--tip", "nan", 0, 0], 2, "option --tip: 'nan' is not a number"),
    "reach --tip 1e308": (
        ["reach", "mixed.yaml", "--tip", "1e308", 0, 0],
        2,
        "option --tip: 1e+308 mm is outside +-1e+09 mm",
    ),
    "design --tip inf": (["design", "mixed.yaml", "--tip", 0, 0, "inf"], 2, "option --tip: 'inf' is not a number"),
    "design --target with nan": (
        ["design", "mixed.yaml", "--target", "nan_target.csv"],
        2,
        "nan_target.csv:5: y_mm: nan is not a finite number of mm",
    ),
    # point 5: what used to hang or warn is refused by a check first
    "compare --register, a 1e308 coordinate": (
        ["compare", "mixed.yaml", "huge.csv", "--register"],
        2,
        "huge.csv:12: x_mm: 1e308 is not a finite number of mm within",
    ),
    # point 6: no silent first cable
    "compare on a file with two cables": (
        ["compare", "two.yaml", "m.csv"],
        2,
        "m.csv:1: pull_mm: this robot has cables A, B: name the cable pull_mm pulls (--cable)",
    ),
    "compare --cable that is not there": (
        ["compare", "two.yaml", "m.csv", "--cable", "C"],
        2,
        "option --cable: no cable named 'C' (cables: A, B)",
    ),
    # point 10: numbers as Python would take them, not as a person means them
    "-d 1_0": (["solve", "mixed.yaml", "-d", "1_0"], 2, "option -d/--pull: '1_0' is not a number of mm"),
    "-d full-width 10": (["solve", "mixed.yaml", "-d", "\uff11\uff10"], 2, "is not a number of mm"),
    "-d nan": (["solve", "mixed.yaml", "-d", "nan"], 2, "option -d/--pull: 'nan' is not a number of mm"),
    "-t 1_0": (
        ["solve", "mixed.yaml", "--model", "mechanics", "-t", "1_0"],
        2,
        "option -t/--tension: '1_0' is not a tension in newtons",
    ),
    "--step 1_0": ([*SWEEP, "--step", "1_0"], 2, "option --step: '1_0' is not a number"),
    "--num full-width 3": ([*SWEEP, "--num", "\uff13"], 2, "option --num: '\uff13' is not a number"),
    "--top 2.5": (
        ["design", "mixed.yaml", "--tip", 1, 2, 170, "--top", "2.5"],
        2,
        "option --top: 2.5 is not a whole number",
    ),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_hostile_option(work, case):
    args, code, message = CASES[case]
    r = run(*args)
    assert r.exit_code == code, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and message in lines[0], r.stderr
    assert "Traceback" not in r.stderr and "Warning" not in r.stderr
    assert left_behind(work) == (OLD_SET, INPUTS)


def test_a_robot_path_to_a_large_file_gives_a_short_message(work):
    (work / "big.txt").write_text("x" * 200_000)
    (work / "r.yaml").write_text("robot: big.txt\nrouting:\n  phi: 0\n")
    r = run("solve", "r.yaml", "-d", 1)
    assert r.exit_code == 2 and "big.txt:1: expected a mapping of keys" in r.stderr
    assert "(200,000 characters)" in r.stderr and len(r.stderr) < 400
    (work / "big.txt").write_text("x: 1\n" * 300_000)
    r = run("solve", "r.yaml", "-d", 1)
    assert r.exit_code == 2 and "big.txt: is larger than 1 MiB: not a routing file" in r.stderr


def test_compare_names_the_cable_and_uses_its_model(work):
    """--cable B: the model is the two-cable robot with B pulled and A free (solved here
    independently with solve_cables), not the first cable's routing."""
    r = run("compare", "two.yaml", "m.csv", "--cable", "B", "-o", "cmp")
    assert r.exit_code == 0, r.stderr
    assert "cable B pulled, the others (A) free" in r.stderr
    table = np.genfromtxt(work / "cmp" / "compare.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    robot = Robot(180, 9, 8, 12)
    cables = (Cable("A", 0, robot.routing(0)), Cable("B", 3, robot.routing([0, 30, 0, -30, 0, 30, 0, 0, 0])))
    at_5 = solve_cables(robot, cables, {"B": 5.0})
    row = table[table["pull_mm"] == 5][0]
    np.testing.assert_allclose([row["model_x_mm"], row["model_y_mm"], row["model_z_mm"]], at_5.points[9], atol=1e-9)


def test_csv_with_a_byte_order_mark_is_read(work):
    (work / "bom.csv").write_text("\ufeff" + MEASURED, encoding="utf-8")
    r = run("compare", "mixed.yaml", "bom.csv", "-o", "cmp")
    assert r.exit_code == 0, r.stderr
    (work / "robot.yaml").write_text("robot:\n  L0: 100\n  n: 4\n  a: 6\n  holes: 4\n")
    (work / "target.csv").write_text("\ufeffdisk,x_mm,y_mm,z_mm\n" + "".join(f"{k},0,0,{25 * k}\n" for k in range(5)))
    r = run("design", "robot.yaml", "--target", "target.csv", "--top", 1, "-o", "des")
    assert r.exit_code == 0, r.stderr


def test_design_files_read_back_exactly_with_seven_holes(work):
    (work / "r7.yaml").write_text("robot:\n  L0: 100\n  n: 4\n  a: 6\n  holes: 7\n")
    r = run("design", "r7.yaml", "--tip", 10, 5, 95, "--top", 2, "--json", "-o", "d7")
    assert r.exit_code == 0, r.stderr
    import json

    doc = json.loads(r.stdout)
    for entry in doc["designs"] if isinstance(doc, dict) else doc:
        spec = load_routing_file(work / "d7" / os.path.basename(entry["file"]))
        assert list(spec.routing.phi_deg) == entry["phi"]  # every digit survives the file
        solved = run("solve", entry["file"], "-d", entry["pull_mm"], "-o", "-")
        assert solved.exit_code == 0, solved.stderr


def test_default_output_names_keep_every_digit_of_the_pull(work):
    for pull in ("1.0000001", "1.0000002", "15"):
        assert run("solve", "mixed.yaml", "-d", pull).exit_code == 0
    assert sorted(p.name for p in (work / "outputs").iterdir()) == [
        "mixed_d1.0000001.csv",
        "mixed_d1.0000002.csv",
        "mixed_d15.csv",
    ]


@pytest.mark.parametrize("command", [("solve", "-d", 5), ("info",), ("sweep", "--start", 0, "--stop", 1, "--num", 2)])
def test_a_deeply_nested_routing_file_is_refused_not_a_traceback(work, command):
    """G14: PyYAML's composer recurses once a level; 500 levels in 1 KB were a RecursionError."""
    (work / "deep.yaml").write_text("robot: " + "[" * 500 + "]" * 500 + "\nrouting: {phi: 0}\n")
    (work / "deepmap.yaml").write_text("robot: " + "{a: " * 5000 + "1" + "}" * 5000 + "\nrouting: {phi: 0}\n")
    (work / "rob.yaml").write_text("L0: " + "[" * 500 + "]" * 500 + "\n")
    (work / "r.yaml").write_text("robot: rob.yaml\nrouting: {phi: 0}\n")
    for name, said in (
        ("deep.yaml", "deep.yaml:1: robot: nested deeper than"),
        ("deepmap.yaml", "deepmap.yaml:1: robot:"),
        ("r.yaml", "rob.yaml:1: L0: nested deeper than"),
    ):
        r = run(command[0], name, *command[1:])
        assert r.exit_code == 2, r.stderr
        assert said in r.stderr and "not a routing file" in r.stderr and "Traceback" not in r.stderr
