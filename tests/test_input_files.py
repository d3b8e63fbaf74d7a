"""Every file a command reads is an input no output may be (hostile test 2, G3): the routing
file and the robot file it names (``robot: paper_robot.yaml``), by path, link and inode."""

import os
from pathlib import Path

import pytest
from click.testing import CliRunner

from cablebot.cli import app
from cablebot.files.routing_file import load_routing_file

ROUTINGS = Path(__file__).resolve().parent.parent / "routings"


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    robot = (ROUTINGS / "paper_robot.yaml").read_text()
    (tmp_path / "paper_robot.yaml").write_text(robot)
    (tmp_path / "robot.png").write_text(robot)  # a robot file whose name is a figure's
    mixed = (ROUTINGS / "paper_mixed.yaml").read_text()
    (tmp_path / "mixed.yaml").write_text(mixed)
    (tmp_path / "png.yaml").write_text(mixed.replace("robot: paper_robot.yaml", "robot: robot.png"))
    return tmp_path


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_the_spec_names_the_files_it_read(work):
    spec = load_routing_file("mixed.yaml")
    assert len(spec.files) == 2
    assert os.path.samefile(spec.files[0], work / "mixed.yaml")
    assert os.path.samefile(spec.files[1], work / "paper_robot.yaml")


@pytest.mark.parametrize(
    "make,args",
    [
        (None, ["solve", "mixed.yaml", "-d", "5", "-o", "paper_robot.yaml"]),
        (None, ["reach", "mixed.yaml", "--tip", "30", "70", "150", "-o", "paper_robot.yaml"]),
        ("symlink", ["solve", "mixed.yaml", "-d", "5", "-o", "alias.csv"]),
        ("hardlink", ["solve", "mixed.yaml", "-d", "5", "-o", "alias.csv"]),
        (None, ["plot", "png.yaml", "-d", "5", "-o", "robot.png"]),
        (None, ["sweep", "png.yaml", "--start", "0", "--stop", "1", "--num", "2", "-o", "s", "--figure", "ROBOT_PNG"]),
    ],
)
def test_the_robot_file_is_never_overwritten(work, make, args):
    if make == "symlink":
        (work / "alias.csv").symlink_to("paper_robot.yaml")
    elif make == "hardlink":
        os.link(work / "paper_robot.yaml", work / "alias.csv")
    args = [str(work / "robot.png") if a == "ROBOT_PNG" else a for a in args]
    before = {n: (work / n).read_bytes() for n in ("paper_robot.yaml", "robot.png")}
    result = run(*args)
    assert result.exit_code == 2, result.output
    assert "is the input file" in result.output and "Traceback" not in result.output
    assert {n: (work / n).read_bytes() for n in before} == before
