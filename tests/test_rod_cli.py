"""The rod model on the command line: -t, loads, several cables, their JSON keys and exits."""

import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot.cli import app

TWO = Path(__file__).parent.parent / "routings" / "two_section.yaml"


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_tension_and_pull_on_the_two_section_robot(tmp_path):
    r = run("solve", TWO, "--model", "mechanics", "-t", "s1a=1", "-d", "s2b=3", "--json", "-o", tmp_path / "p.csv")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    cables = doc["cables"]
    assert set(cables) == {"s1a", "s1b", "s1c", "s2a", "s2b", "s2c"}
    assert set(cables["s1a"]) >= {"pull_mm", "tension_N", "segment_tensions_N", "slack_mm"}
    assert cables["s1a"]["tension_N"] == pytest.approx(1.0, rel=1e-12)
    assert len(cables["s1a"]["segment_tensions_N"]) == 5 and len(cables["s2b"]["segment_tensions_N"]) == 10
    assert cables["s2b"]["pull_mm"] == 3.0 and cables["s2b"]["tension_N"] > 0
    assert doc["loads"] == {"tip_force_N": [0, 0, -0.02]}
    # the pull that -t made, given back with -d, gives the tension back
    pull = cables["s1a"]["pull_mm"]
    r = run(
        "solve", TWO, "--model", "mechanics", "-d", f"s1a={pull!r}", "-d", "s2b=3", "--json", "-o", tmp_path / "q.csv"
    )
    assert json.loads(r.stdout)["cables"]["s1a"]["tension_N"] == pytest.approx(1.0, rel=1e-9)
    assert "s1a_tension_N" in (tmp_path / "q.csv").read_text().splitlines()[0]


def test_one_cable_json_names_the_cable_cable(tmp_path):
    (tmp_path / "r.yaml").write_text("robot: {L0: 180, n: 9, a: 8, holes: 12}\nrouting:\n  phi: 30\n")
    r = run("solve", tmp_path / "r.yaml", "-d", "5", "--model", "mechanics", "--json", "-o", tmp_path / "p.csv")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    cable = doc["cables"]["cable"]  # no E: the tension in EI/mm^2 (docs/json-schema.md), none in newtons
    assert list(doc["cables"]) == ["cable"] and cable["tension_unit"] == "EI/mm^2" and cable["tension"] > 0
    assert cable["tension_N"] is None
    assert doc["loads"] == {}


def test_loads_alone_need_no_cable_named(tmp_path):
    r = run("solve", TWO, "--model", "mechanics", "--json", "-o", tmp_path / "p.csv")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)  # an axial payload far below Euler's load: the robot stays straight
    assert doc["tip_mm"] == pytest.approx([0, 0, 200], abs=1e-12)
    assert all(c["tension_N"] == 0 and c["pull_mm"] is None for c in doc["cables"].values())


@pytest.mark.parametrize(
    "args,code,message",
    [
        (["-d", "s1a=2"], 2, "loads: the kinematic model has no forces: a file with loads needs --model mechanics"),
        (["-t", "s1a=2", "--model", "mechanics", "-t", "s1a=3"], 2, "cable 's1a' is given twice"),
        (["-t", "s1a=-1", "--model", "mechanics"], 2, "a cable cannot push"),
        (["-t", "s1a=1", "-d", "s1a=1", "--model", "mechanics"], 2, "given both a pull and a tension"),
        (["-d", "s2a=0", "--model", "mechanics", "-t", "s2b=20000"], 1, "no equilibrium at any step from"),
    ],
)
def test_mistakes_and_failures_exit_with_one_line(tmp_path, args, code, message):
    r = run("solve", TWO, *args, "-o", tmp_path / "p.csv")
    assert r.exit_code == code, r.stderr
    assert message in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "p.csv").exists()


def test_tension_needs_the_stiffness_and_the_kinematic_model_has_none(tmp_path):
    (tmp_path / "r.yaml").write_text("robot: {L0: 180, n: 9, a: 8, holes: 12}\nrouting:\n  phi: 30\n")
    r = run("solve", tmp_path / "r.yaml", "-t", "1", "--model", "mechanics", "-o", tmp_path / "p.csv")
    assert r.exit_code == 2 and "E (MPa) and backbone_diameter (mm)" in r.stderr
    r = run("solve", tmp_path / "r.yaml", "-t", "1", "-o", tmp_path / "p.csv")
    assert r.exit_code == 2 and "-t needs --model mechanics" in r.stderr


def test_a_mechanics_sweep_of_the_two_section_robot(tmp_path):
    r = run(
        "sweep",
        TWO,
        "--model",
        "mechanics",
        "--cable",
        "s2a",
        "--start",
        "0",
        "--stop",
        "4",
        "--num",
        "3",
        "-t",
        "s1b=0.5",
        "-o",
        tmp_path / "s",
    )
    assert r.exit_code == 0, r.stderr
    header = (tmp_path / "s" / "tip.csv").read_text().splitlines()[0]
    assert "s2a_tension_N" in header and "s1b_tension_N" in header


@pytest.mark.slow
def test_plot_draws_the_rod_with_the_files_loads_and_cables(tmp_path):
    """plot --model mechanics takes what solve takes: several cables, and a one-cable file's loads
    (the rod drawn is the loaded one, not the unloaded one-cable rod); the kinematic model refuses
    the loads rather than drawing without them."""
    import cablebot

    one = tmp_path / "one.yaml"
    one.write_text(
        "robot: {L0: 200, n: 10, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}\nrouting: {phi: 0}\n"
        "loads: {gravity_m_s2: [-9.81, 0, 0], backbone_mass_g: 3.0}\n"
    )
    r = run("solve", one, "--model", "mechanics", "-d", "3", "--json", "-o", tmp_path / "p.csv")
    tip = json.loads(r.stdout)["tip_mm"]
    drawn = cablebot.load(one).sweep(pulls=[0.0, 3.0], model="mechanics")
    assert drawn[1].tip.tolist() == pytest.approx(tip, abs=1e-9)
    r = run("solve", one, "--model", "mechanics", "-d", "0", "--json", "-o", tmp_path / "p0.csv")
    sag = json.loads(r.stdout)["tip_mm"]  # unpulled (the cable held at 0), it sags under its weight
    assert drawn[0].tip.tolist() == pytest.approx(sag, abs=1e-9) and sag[0] < -0.5
    for args in (["-d", "3"], ["-d", "3", "--model", "both"]):
        assert run("plot", one, *args, "-o", tmp_path / "k.png").exit_code == 2
    assert not (tmp_path / "k.png").exists()
    assert run("plot", one, "-d", "3", "--model", "mechanics", "-o", tmp_path / "m.png").exit_code == 0
    r = run("plot", TWO, "-d", "s2a=3", "--model", "mechanics", "-o", tmp_path / "two.png")
    assert r.exit_code == 0, r.stderr


def test_a_free_cable_is_said_to_be_drawn_out_or_to_spare_by_its_path_change():
    # a free cable slides through the base with no tension: it is never "slack by -1.5 mm"; its
    # path, measured here from the holes, is longer (drawn out) or shorter (to spare) than L0
    from cablebot.cli.rod import summary_lines
    from cablebot.files.routing_file import load_routing_file
    from cablebot.rod import solve_rod_cables

    spec = load_routing_file(TWO)
    rod = solve_rod_cables(spec.robot, spec.cables, {"s1a": 3.0}, loads=spec.loads)
    lines = {line.split(":")[0].split()[-1]: line for line in summary_lines(rod) if line.startswith("  cable")}
    seen = set()
    for cable in spec.cables[1:]:
        last = cable.last_disk(spec.robot)
        path = np.linalg.norm(np.diff(rod.holes[cable.name][: last + 1], axis=0), axis=1).sum()
        change = path - last * spec.robot.L0 / spec.robot.n  # minus the straight robot's
        word = "longer" if change > 0 else "shorter"
        seen.add(word)
        assert f"its path is {abs(change):.4f} mm {word} than unloaded" in lines[cable.name]
        assert ("drawn out of the base" if change > 0 else "to spare at the base") in lines[cable.name]
        assert "slack" not in lines[cable.name]
    assert seen == {"longer", "shorter"}
