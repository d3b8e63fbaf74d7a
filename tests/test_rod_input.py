"""Routing files for the rod's real robots: cables ending at a disk (end_disk) and loads:,
every mistake reported as file:line: field: message."""

import pytest

from cablebot import InputError, Robot
from cablebot.files.routing_file import load_routing_file
from cablebot.kinematic.cables import Cable, check_cables, shared_hole
from cablebot.robot.loads import DiskForce, Loads

ROBOT = "robot: {L0: 200, n: 10, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}\n"
TWO = "cables:\n  - {name: A, start_hole: 0, phi: 0, end_disk: 5}\n  - {name: B, start_hole: 6, phi: 0}\n"


def write(tmp_path, text):
    path = tmp_path / "r.yaml"
    path.write_text(text)
    return path


def test_end_disk_and_loads_are_read(tmp_path):
    spec = load_routing_file(
        write(
            tmp_path,
            ROBOT + TWO + "loads:\n  tip_force_N: [0, 0.05, 0]\n"
            "  tip_moment_Nmm: [0, 0, 5]\n  gravity_m_s2: [0, 0, -9.81]\n"
            "  backbone_mass_g: 3.0\n  disk_mass_g: 0.5\n"
            "  disk_forces_N:\n    - {disk: 5, force: [0, 0, -0.1]}\n",
        )
    )
    assert [c.end_disk for c in spec.cables] == [5, None]
    assert [c.last_disk(spec.robot) for c in spec.cables] == [5, 10]
    assert spec.loads.tip_force_N == (0, 0.05, 0) and spec.loads.tip_moment_Nmm == (0, 0, 5)
    assert spec.loads.disk_forces == (DiskForce(5, (0.0, 0.0, -0.1)),)
    assert spec.loads.summary()["disk_forces_N"] == [{"disk": 5, "force": [0, 0, -0.1]}]
    assert spec.loads.backbone_weight_N() == pytest.approx([0, 0, -3.0 * 9.81e-3])
    assert not spec.loads.empty


def test_a_file_without_loads_has_none(tmp_path):
    spec = load_routing_file(write(tmp_path, ROBOT + TWO))
    assert spec.loads.empty and spec.loads.summary() == {}


CASES = {
    "end disk 0": (
        ROBOT + "cables:\n  - {name: A, start_hole: 0, phi: 0, end_disk: 0}\n",
        ":3: cables[0].end_disk: 0 is not a disk the cable can end at (1 to n = 10)",
    ),
    "end disk past the tip": (
        ROBOT + "cables:\n  - {name: A, start_hole: 0, phi: 0, end_disk: 11}\n",
        ":3: cables[0].end_disk: 11 is not a disk",
    ),
    "end disk fraction": (
        ROBOT + "cables:\n  - {name: A, start_hole: 0, phi: 0, end_disk: 2.5}\n",
        ":3: cables[0].end_disk: 2.5 is not a disk",
    ),
    "end disk text": (
        ROBOT + "cables:\n  - {name: A, start_hole: 0, phi: 0, end_disk: top}\n",
        ":3: cables[0].end_disk: 'top' is not a number",
    ),
    "collision below the end disk": (
        ROBOT + "cables:\n  - {name: A, start_hole: 0, phi: 0, end_disk: 6}\n"
        "  - {name: B, start_hole: 1, phi: [0, 0, 0, 0, 0, -30, 0, 0, 0, 0]}\n",
        ":4: cables: cables 'A' and 'B' both pass through hole 0 of disk 6",
    ),
    "unknown load": (
        ROBOT + TWO + "loads:\n  tip_force: [0, 0, 1]\n",
        ":6: loads.tip_force: unknown key 'tip_force'; did you mean 'tip_force_N'?",
    ),
    "vector of two": (
        ROBOT + TWO + "loads:\n  tip_force_N: [0, 1]\n",
        ":6: loads.tip_force_N: expected a vector of three numbers [x, y, z]",
    ),
    "vector entry": (
        ROBOT + TWO + "loads:\n  tip_moment_Nmm: [0, x, 1]\n",
        ":6: loads.tip_moment_Nmm[1]: 'x' is not a number",
    ),
    "negative mass": (
        ROBOT + TWO + "loads:\n  gravity_m_s2: [0, 0, -9.81]\n  disk_mass_g: -1\n",
        ":7: loads.disk_mass_g: -1 is not a mass in grams (>= 0)",
    ),
    "mass without gravity": (
        ROBOT + TWO + "loads:\n  backbone_mass_g: 3\n",
        ":6: loads.backbone_mass_g: masses are given but no gravity_m_s2",
    ),
    "gravity without mass": (
        ROBOT + TWO + "loads:\n  gravity_m_s2: [0, 0, -9.81]\n",
        ":6: loads.gravity_m_s2: gravity without a mass does nothing",
    ),
    "force on disk 0": (
        ROBOT + TWO + "loads:\n  disk_forces_N:\n    - {disk: 0, force: [0, 0, 1]}\n",
        ":7: loads.disk_forces_N[0].disk: 0 is not a disk a force can act on (1 to n = 10)",
    ),
    "disk force without force": (
        ROBOT + TWO + "loads:\n  disk_forces_N:\n    - {disk: 3}\n",
        ":7: loads.disk_forces_N[0]: a disk force needs disk and force",
    ),
    "disk forces not a list": (
        ROBOT + TWO + "loads:\n  disk_forces_N: 3\n",
        ":6: loads.disk_forces_N: expected a list",
    ),
    "loads not a mapping": (ROBOT + TWO + "loads: 3\n", ":5: loads: expected a mapping of keys"),
    "newtons without E": (
        "robot: {L0: 200, n: 10, a: 8, holes: 12}\n" + TWO + "loads:\n  tip_force_N: [0, 0, 1]\n",
        ":5: loads: loads in newtons need the robot's E (MPa) and backbone_diameter (mm)",
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_every_mistake_gives_one_located_line(tmp_path, name):
    text, expected = CASES[name]
    path = write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_routing_file(path)
    assert str(info.value).startswith(str(path) + expected), str(info.value)
    assert "\n" not in str(info.value)


def test_hole_collisions_count_only_disks_a_cable_passes():
    robot = Robot(200, 10, 8, 12)
    low = Cable("low", 0, robot.routing(0), end_disk=5)
    # hole 0 from disk 6 up: only where "low" no longer passes
    high = Cable("high", 1, robot.routing([0, 0, 0, 0, 0, -30, 0, 0, 0, 0]))
    assert shared_hole(robot, (low, high)) is None
    check_cables(robot, (low, high))
    assert shared_hole(robot, (Cable("low", 0, robot.routing(0), end_disk=6), high)) == (0, 1, 0, 6)
    with pytest.raises(InputError, match=r"cables\[0\].end_disk: 11 is not a disk"):
        check_cables(robot, (Cable("low", 0, robot.routing(0), end_disk=11),))


def test_loads_refuse_what_no_one_can_mean():
    with pytest.raises(InputError, match=r"loads.tip_force_N: 2 numbers given"):
        Loads(tip_force_N=(1, 2))
    with pytest.raises(InputError, match=r"loads.tip_moment_Nmm\[2\]: nan is not a finite number"):
        Loads(tip_moment_Nmm=(0, 0, float("nan")))
    with pytest.raises(InputError, match=r"loads.disk_forces\[0\].disk: 1.5 is not a disk number"):
        Loads(disk_forces=(DiskForce(1.5, (0, 0, 1)),))
    Loads().check(Robot(200, 10, 8, 12))  # no load needs no stiffness


@pytest.mark.parametrize(
    "args,said",
    [
        (["--friction", "1e308"], "option --friction: 1e+308 is not a friction coefficient (0 <= mu <= 10)"),
        (["-t", "s1a=1e308"], "option -t/--tension: 1e+308 N is past the largest load cablebot takes (1e+09 N)"),
    ],
)
def test_forces_and_friction_past_any_robot_are_refused_first(args, said):
    """Numbers past any robot are bad input (exit 2), not a solver overflow (exit 1)."""
    from click.testing import CliRunner

    from cablebot.cli import app

    r = CliRunner().invoke(
        app, ["solve", "routings/two_section.yaml", "--model", "mechanics", "-d", "s2a=1", *args, "-o", "/dev/null"]
    )
    assert r.exit_code == 2 and r.stderr.strip() == f"error: {said}", r.stderr


def test_loads_past_any_robot_are_refused():
    with pytest.raises(InputError, match=r"loads.tip_force_N\[0\]: 1e\+300 is past the largest load"):
        Loads(tip_force_N=(1e300, 0, 0))
    with pytest.raises(InputError, match=r"loads.disk_mass_g: 1e\+12 g is past the largest load"):
        Loads(disk_mass_g=1e12, gravity_m_s2=(0, 0, -9.81))
