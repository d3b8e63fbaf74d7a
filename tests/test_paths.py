"""Paths no file can have, or that name the wrong kind of file (hostile findings F3, F10): a
routing file's ``robot:`` path, every command's ``-o``, ``--figure`` and ``--animate``. Each is
one ``error:`` line naming the file and line, or the option actually given; exit 2; nothing written."""

import pytest
from click.testing import CliRunner

from cablebot.cli import app

MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
MEASURED = "pull_mm,disk,x_mm,y_mm,z_mm\n" + "".join(f"0,{k},0,0,{20 * k}\n" for k in range(10))
LONG = "a" * 300  # a name longer than any file system's 255 bytes


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mixed.yaml").write_text(MIXED)
    (tmp_path / "m.csv").write_text(MEASURED)
    return tmp_path


def one_error_line(*args, code=2) -> str:
    r = CliRunner().invoke(app, [str(a) for a in args])
    assert r.exit_code == code, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in r.stderr, r.stderr
    return lines[0]


# robot: as written in the file -> the message after "r.yaml:1: robot: "
ROBOT_PATHS = {
    '"a\\0b"': "robot file 'a\\x00b' cannot be a file name (it holds a NUL character)",
    f"{LONG}.yaml": "robot file 'aaaa",
    "/".join(["a"] * 2500) + ".yaml": "(5,004 characters) cannot be read (File name too long)",
    "/tmp": "robot file '/tmp' is a folder, not a file",
    "/dev/zero": "robot file '/dev/zero' is not a regular file (a device, a pipe or a socket)",
    "zero_link": "robot file 'zero_link' is not a regular file",
    "missing.yaml": "robot file 'missing.yaml' does not exist (looked for missing.yaml)",
}


@pytest.mark.parametrize("written", sorted(ROBOT_PATHS))
def test_a_robot_path_that_is_no_robot_file(work, written):
    (work / "zero_link").symlink_to("/dev/zero")
    (work / "r.yaml").write_text(f"robot: {written}\nrouting: {{phi: 0}}\n")
    line = one_error_line("solve", "r.yaml", "-d", 5)
    assert line.startswith("error: r.yaml:1: robot: ") and ROBOT_PATHS[written] in line, line
    assert len(line) < 300  # a 5000-character path is cut, not echoed


@pytest.mark.parametrize(
    "command", [["solve", "mixed.yaml", "-d", 5], ["sweep", "mixed.yaml", "--num", 2, "--start", 0, "--stop", 1]]
)
def test_an_output_below_a_file(work, command):
    line = one_error_line(*command, "-o", "mixed.yaml/out")
    assert line.startswith("error: option -o: mixed.yaml/out: cannot be a ") and line.endswith(
        " here (a folder on its path is a file)"
    ), line


@pytest.mark.parametrize(
    "command",
    [
        ["solve", "mixed.yaml", "-d", 5],
        ["plot", "mixed.yaml", "-d", 5],
        ["reach", "mixed.yaml", "--tip", 40, 0, 160],
        ["init", "x"],
        ["design", "mixed.yaml", "--tip", 40, 0, 160],
        ["sweep", "mixed.yaml", "--start", 0, "--stop", 1, "--num", 2],
        ["compare", "mixed.yaml", "m.csv"],
    ],
)
def test_an_output_name_too_long_for_the_file_system(work, command):
    line = one_error_line(*command, "-o", LONG)
    assert line.startswith("error: option -o: aaaa") and "(300 characters): cannot be a" in line, line
    assert "(File name too long)" in line and len(line) < 200
    assert sorted(p.name for p in work.iterdir()) == ["m.csv", "mixed.yaml"]


SWEEP = ["--start", 0, "--stop", 1, "--num", 2, "-o", "sw"]


@pytest.mark.parametrize(
    "args,option",
    [
        (["sweep", "mixed.png", *SWEEP, "--plot", "--figure", "{input}"], "--figure"),
        (["sweep", "mixed.png", *SWEEP, "--animate", "{input}.gif"], "--animate"),
        (["sweep", "mixed.yaml", *SWEEP, "--animate", "{long}.gif"], "--animate"),
        (["sweep", "mixed.yaml", *SWEEP, "--plot", "--figure", "{long}.png"], "--figure"),
        (["compare", "mixed.png", "m.csv", "-o", "c", "--figure", "{input}"], "--figure"),
        (["contrast", "mixed.yaml", "-d", 5, "-o", "c", "--figure", "{long}.png"], "--figure"),
    ],
)
def test_a_figure_error_names_the_option_given(work, args, option):
    (work / "mixed.png").write_text(MIXED)  # a routing file named like a figure: writing it is refused
    (work / "mixed.png.gif").symlink_to("mixed.png")
    line = one_error_line(*[str(a).format(input=work / "mixed.png", long=work / LONG) for a in args])
    assert line.startswith(f"error: option {option}: "), line
    assert not (work / "sw").exists() and not (work / "c").exists()
