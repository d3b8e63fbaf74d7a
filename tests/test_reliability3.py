"""Reliability, round 3 (issue 31, points 2, 3, 5-11): each hostile case with its exit code, its
one-line message and the files left behind."""

import contextlib
import io
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot.cli import app
from cablebot.files.routing_file import load_routing_file
from cablebot.kinematic.forward import max_pull, solve
from cablebot.kinematic.physical import check_shapes
from cablebot.output import file_target
from cablebot.output.streams import _WholeWrites
from tests.marks import first_fast

ROUTINGS = Path(__file__).resolve().parent.parent / "routings"
MIXED = ROUTINGS / "paper_mixed.yaml"
#: A robot of 10,000 disks: its profile CSV (about 1 MB) is far more than a pipe holds.
LONG = "name: long\nrobot:\n  L0: 10000\n  n: 10000\n  a: 8\n  holes: 12\nrouting:\n  phi: 0\n"
#: Holes as wide as the robot is short: the largest pull is the whole cable, 20 mm.
WIDE = "name: wide\nrobot:\n  L0: 20\n  n: 2\n  a: 8\n  holes: 12\nrouting:\n  phi: 0\n"
TWO = (
    "robot: {L0: 180, n: 9, a: 8, holes: 12}\ncables:\n  - name: A\n    start_hole: 0\n    phi: 0\n"
    "  - name: B\n    start_hole: 3\n    phi: [0, 30, 0, -30, 0, 30, 0, 0, 0]\n"
)
ROD = "robot: {L0: 180, n: 9, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}\nrouting:\n  phi: 0\n"
MEASURED = "pull_mm,disk,x_mm,y_mm,z_mm\n" + "".join(f"0,{k},0,0,{20 * k}\n" for k in range(10))
NOBODY = 65534


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def files(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "wide.yaml").write_text(WIDE)
    (tmp_path / "two.yaml").write_text(TWO)
    (tmp_path / "rod.yaml").write_text(ROD)
    (tmp_path / "m.csv").write_text(MEASURED)
    return tmp_path


# 2. A reader that leaves in the middle of a write larger than the pipe holds: 141, silently.
#    Under PYTHONUNBUFFERED (or -u) stdout's binary layer is the raw file, whose short count the
#    text layer and savefig dropped: the run went on and ended with exit 0.


@pytest.mark.parametrize(
    "args, unbuffered",
    first_fast(
        [
            (["solve", "long.yaml", "-d", "5", "-o", "-"], "1"),
            (["plot", str(MIXED), "-d", "5", "-o", "-"], "1"),
            (["solve", "long.yaml", "-d", "5", "-o", os.devnull, "--json"], "1"),
            (["solve", "long.yaml", "-d", "5", "-o", "-"], ""),
        ],
        fast=2,
    ),
)
def test_a_reader_gone_mid_write_is_141_and_silent(tmp_path, args, unbuffered):
    (tmp_path / "long.yaml").write_text(LONG)
    env = {**os.environ, "PYTHONUNBUFFERED": unbuffered}
    p = subprocess.Popen(
        [sys.executable, "-m", "cablebot", *args], cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE
    )
    head = p.stdout.read(20)  # as `| head -c 20`: some of it read, then the pipe closed
    p.stdout.close()
    err = p.stderr.read()
    assert (p.wait(timeout=120), err) == (141, b"") and len(head) == 20
    assert files(tmp_path) == {"long.yaml"}


def test_whole_writes_write_on_after_a_short_count():
    class Short(io.RawIOBase):  # a pipe that takes at most 7 bytes a write
        def __init__(self):
            self.got = b""

        def writable(self):
            return True

        def write(self, data):
            self.got += bytes(data[:7])
            return min(len(data), 7)

    raw = Short()
    assert _WholeWrites(raw).write(b"x" * 100) == 100 and raw.got == b"x" * 100


# 3. A write-protected file (0444) in the user's own folder, as a user who is not root.


@contextlib.contextmanager
def as_nobody():
    """This process's effective user and group nobody's until the block ends (needs root)."""
    os.setegid(NOBODY)
    os.seteuid(NOBODY)
    try:
        yield
    finally:
        os.seteuid(0)
        os.setegid(0)


@contextlib.contextmanager
def users_folder():
    """A folder of the user running the checks (nobody's when this runs as root)."""
    folder = Path(tempfile.mkdtemp(prefix="cablebot-ro-"))
    try:
        os.chmod(folder, 0o755)
        if os.geteuid() == 0:
            os.chown(folder, NOBODY, NOBODY)
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)


def as_user():
    return as_nobody() if os.geteuid() == 0 else contextlib.nullcontext()


def nobodys_routing(folder: Path) -> Path:
    """The paper's mixed routing and the robot file it names, copied into the user's folder: the
    checkout may be closed to nobody (a clone under /root, or a copy in pytest's temporary folder,
    which only root may enter)."""
    for name, source in (("mixed.yaml", MIXED), ("paper_robot.yaml", ROUTINGS / "paper_robot.yaml")):
        (folder / name).write_text(source.read_text())
        (folder / name).chmod(0o644)  # whatever the umask
    return folder / "mixed.yaml"


def test_the_write_protection_check(monkeypatch):
    """file_target refuses a 0444 file the user may not write, unless --force is in effect;
    a file they may write and a new name pass."""
    from cablebot.errors import InputError
    from cablebot.output.files import replace_protected

    with users_folder() as folder, as_user():
        ro, rw = folder / "ro.csv", folder / "rw.csv"
        ro.write_text("old\n")
        rw.write_text("old\n")
        ro.chmod(0o444)
        with pytest.raises(InputError, match=r"ro\.csv is write-protected \(Permission denied\); give --force"):
            file_target(ro)
        assert file_target(rw) == rw.resolve() and file_target(folder / "new.csv") == (folder / "new.csv").resolve()
        token = replace_protected.set(True)
        try:
            assert file_target(ro) == ro.resolve()
        finally:
            replace_protected.reset(token)
        assert ro.read_text() == "old\n"


SWEEP = ["sweep", "mixed.yaml", "--start", "0", "--stop", "4", "--num", "3"]


@pytest.mark.parametrize(
    "args, target, code, message, after",
    [
        (["solve", "mixed.yaml", "-d", "5"], "ro.csv", 2, "ro.csv is write-protected (Permission denied)", "old\n"),
        (["solve", "mixed.yaml", "-d", "5", "--force"], "ro.csv", 0, "wrote", "disk,"),
        (["plot", "mixed.yaml", "-d", "5"], "ro.png", 2, "ro.png is write-protected (Permission denied)", "old\n"),
        (SWEEP, "sw", 2, "sw is write-protected (Permission denied)", "old\n"),
        ([*SWEEP, "--force"], "sw", 0, "wrote", "pull_mm,"),
    ],
)
def test_a_write_protected_output_is_kept_unless_forced(args, target, code, message, after, monkeypatch):
    """As a user who is not root (nobody, by the effective ids, when the tests run as root)."""
    import rich.console  # noqa: F401  # (imported before the ids change: nobody cannot read root's Python)
    import rich.markup  # noqa: F401

    with users_folder() as folder:
        nobodys_routing(folder)
        monkeypatch.chdir(folder)  # the arguments name mixed.yaml
        warm = folder / f"warm{Path(target).suffix}"
        r = run(*args, "-o", warm, "-q")  # every module the command imports, imported as root
        assert r.exit_code == 0, r.stderr
        shutil.rmtree(warm) if warm.is_dir() else warm.unlink()
        path = folder / target
        with as_user():
            if target == "sw":
                path.mkdir()
                (path / "tip.csv").write_text("old\n")
                path.chmod(0o555)
            else:
                path.write_text("old\n")
                path.chmod(0o444)
            r = run(*args, "-o", path)
            kept = (path / "tip.csv" if target == "sw" else path).read_bytes()
        assert r.exit_code == code and message in r.stderr, r.stderr
        assert kept.decode("latin-1").startswith(after)
        assert r.stderr.count("\n") == 1 or code == 0
        assert not [n for n in os.listdir(folder) if n.startswith(".cablebot")]


def _user_command():
    """A command line that runs a program as nobody, if this machine has one that works."""
    if os.geteuid() != 0:
        return []
    for tool in (["setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups"], ["runuser", "-u", "nobody", "--"]):
        if shutil.which(tool[0]) is None:
            continue
        try:
            ok = subprocess.run([*tool, sys.executable, "-c", "import cablebot.cli"], capture_output=True, timeout=60)
        except (OSError, subprocess.SubprocessError):
            continue
        if ok.returncode == 0:
            return tool
    return None


def test_the_command_as_another_user_keeps_a_write_protected_file():
    tool = _user_command()
    if tool is None:
        pytest.skip("no way to run this Python as nobody here (setpriv/runuser, or root's Python unreadable)")
    with users_folder() as folder:
        ro = folder / "ro.csv"
        ro.write_text("old\n")
        ro.chmod(0o444)
        if os.geteuid() == 0:
            os.chown(ro, NOBODY, NOBODY)
        routing = nobodys_routing(folder)
        line = [*tool, sys.executable, "-m", "cablebot", "solve", str(routing), "-d", "5", "-o", str(ro)]
        r = subprocess.run(line, capture_output=True, text=True, timeout=120, cwd=folder)
        assert r.returncode == 2 and "write-protected (Permission denied)" in r.stderr and ro.read_text() == "old\n"
        r = subprocess.run([*line, "--force"], capture_output=True, text=True, timeout=120, cwd=folder)
        assert r.returncode == 0 and ro.read_text().startswith("disk,")


#: The checks of this section that run as nobody.
AS_NOBODY = (
    "test_the_write_protection_check",
    "test_a_write_protected_output_is_kept_unless_forced",
    "test_the_command_as_another_user_keeps_a_write_protected_file",
)


@pytest.mark.slow
def test_the_checks_as_nobody_pass_from_a_checkout_only_root_may_enter(tmp_path):
    """The README's test command, run by tests/test_readme.py, runs the suite from a copy in
    pytest's temporary folder, which only its user may enter (0700), as a clone under /root: the
    checks above pass there too."""
    if os.geteuid() != 0:
        pytest.skip("the checks run as nobody only when the tests run as root")
    root = Path(__file__).resolve().parents[1]
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o700)
    ignore = shutil.ignore_patterns(
        ".git", ".venv", "outputs", "__pycache__", ".*_cache", ".hypothesis", "build", "dist"
    )
    copy = shutil.copytree(root, locked / "cablebot", ignore=ignore)
    nodes = [f"tests/test_reliability3.py::{name}" for name in AS_NOBODY]
    r = subprocess.run(
        [sys.executable, "-m", "pytest", "-p", "no:cacheprovider", "-n", "0", "-q", *nodes],
        cwd=copy,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stdout[-3000:]
    assert " passed" in r.stdout.splitlines()[-1], r.stdout[-3000:]


# 5. User text printed literally: no emoji for :x:, no markup swallowed.

NAMED = "name: '[bold]mixed[/bold] :x:'\nrobot: {L0: 180, n: 9, a: 8, holes: 12}\nrouting:\n  phi: 30\n"
CABLES = (
    "robot: {L0: 180, n: 9, a: 8, holes: 12}\ncables:\n  - name: '[red]A:x:'\n    start_hole: 0\n    phi: 0\n"
    "  - name: B\n    start_hole: 3\n    phi: 0\n"
)


@pytest.mark.parametrize(
    "args, code, shown, stream",
    [
        (["info", "[i]:x:/r.yaml"], 0, "[bold]mixed[/bold] :x:", "stdout"),
        (["solve", "[i]:x:/r.yaml", "-d", "3", "-o", "[i]:x:/o[b].csv"], 0, "[i]:x:/r.yaml: pull 3 mm", "stderr"),
        (["solve", "[i]:x:/r.yaml", "-d", "3", "-o", "[i]:x:/o[b].csv"], 0, "wrote [i]:x:/o[b].csv", "stderr"),
        (["solve", "[i]:x:/missing[b].yaml", "-d", "3"], 2, "error: [i]:x:/missing[b].yaml: no such file", "stderr"),
        (["solve", "[i]:x:/c.yaml", "-d", "A=1"], 2, "cables[0].name: '[red]A:x:' is not a cable name", "stderr"),
        (["compare", "[i]:x:/r.yaml", "[i]:x:/m.csv", "-o", "c", "-q"], 0, "columns not read: [b]:x:, :y:", "stderr"),
        (["compare", "[i]:x:/r.yaml", "[i]:x:/m.csv", "-o", "c"], 0, "[i]:x:/m.csv: model at the measured", "stderr"),
    ],
)
def test_user_text_is_printed_literally(work, args, code, shown, stream):
    folder = work / "[i]:x:"
    folder.mkdir()
    (folder / "r.yaml").write_text(NAMED)
    (folder / "c.yaml").write_text(CABLES)
    extra = "pull_mm,disk,x_mm,y_mm,z_mm,[b]:x:,:y:\n" + "".join(f"0,{k},0,0,{20 * k},1,2\n" for k in range(10))
    (folder / "m.csv").write_text(extra)
    r = run(*args)
    text = getattr(r, stream)
    assert r.exit_code == code, r.stderr
    assert shown in text and "\u274c" not in r.stdout + r.stderr  # (Rich's emoji for :x:)


# 6. Errors in a file name the line and the field.


@pytest.mark.parametrize(
    "text, message",
    [
        (WIDE.replace("phi: 0", "phi: 0\0"), "x.yaml:8: routing.phi: character #x0000 is not allowed in YAML text"),
        ("\x01" + WIDE, "x.yaml:1: character #x0001 is not allowed in YAML text"),
        (WIDE.replace("name: wide", 'name: "a\x07b"'), "x.yaml:1: name: character #x0007 is not allowed"),
        (WIDE.replace("L0: 20", "L0: 2\xff"), None),  # (not UTF-8: the bytes are written below)
        (
            ROD + "loads:\n  tip_force_N: [0, 1e308, 0]\n",
            "x.yaml:5: loads.tip_force_N[1]: 1e+308 is past the largest load cablebot takes",
        ),
        (
            ROD + "loads:\n  tip_force_N:\n    - 0\n    - 1e308\n    - 0\n",
            "x.yaml:7: loads.tip_force_N[1]: 1e+308 is past the largest load cablebot takes",
        ),
    ],
)
def test_file_errors_name_the_line_and_the_field(work, text, message):
    if message is None:
        (work / "x.yaml").write_bytes(WIDE.replace("L0: 20", "L0: 2_BAD").encode().replace(b"_BAD", b"\xff"))
        message = "x.yaml:3: byte 0xff is not UTF-8 text"
    else:
        (work / "x.yaml").write_text(text, encoding="utf-8")
    r = run("solve", "x.yaml", "-d", "0", "--model", "mechanics", "-o", "out.csv")
    assert r.exit_code == 2 and r.stderr.startswith(f"error: {message}") and r.stderr.count("\n") == 1, r.stderr
    assert not (work / "out.csv").exists()


# 7. A trailing slash means a folder.


@pytest.mark.parametrize(
    "args",
    [
        ["solve", "wide.yaml", "-d", "1"],
        ["plot", "wide.yaml", "-d", "1"],
        ["reach", "wide.yaml", "--tip", "1", "0", "19"],
        ["init", "starter"],
    ],
)
def test_a_file_output_ending_in_a_slash_is_refused(work, args):
    before = files(work)
    r = run(*args, "-o", "missing/folder/")
    assert r.exit_code == 2 and r.stderr == (
        "error: option -o: missing/folder/ is a folder (it ends in /); give a file name (for example "
        "missing/folder/out.csv)\n"
    )
    assert files(work) == before


def test_a_folder_output_ending_in_a_slash_is_that_folder(work):
    r = run("sweep", "wide.yaml", "--start", "0", "--stop", "1", "--num", "2", "-o", "missing/folder/", "-q")
    assert r.exit_code == 0 and {"tip.csv", "profiles.csv"} <= set(os.listdir(work / "missing" / "folder"))


# 8. --jacobian at the largest pull: the one-sided derivative, checked against the solved tips.


def test_the_jacobian_at_the_largest_pull_is_the_one_sided_derivative(work):
    spec = load_routing_file(work / "wide.yaml")
    top = max_pull(spec.robot, spec.routing)
    assert top == 20.0
    r = run("solve", "wide.yaml", "-d", "20", "--jacobian", "--json", "-o", "j.csv")
    assert r.exit_code == 0 and (work / "j.csv").exists(), r.stderr
    d = np.array(json.loads(r.stdout)["tip_jacobian_mm_per_mm"]["cable"])
    h = 1e-4  # a second-order backward difference of the tip itself, an independent route
    tips = [solve(spec.robot, spec.routing, top - k * h).tip for k in range(3)]
    backward = (3 * tips[0] - 4 * tips[1] + tips[2]) / (2 * h)
    assert np.abs(d - backward).max() < 1e-6


# 9. Options with nothing to act on.


@pytest.mark.parametrize(
    "args, message",
    [
        (
            ["reach", str(MIXED), "--tip", "20", "0", "170", "--weight", "2", "-o", "w.csv"],
            "option --weight: --weight is for --normal, which is not asked for",
        ),
        (
            ["design", str(ROUTINGS / "paper_robot.yaml"), "--tip", "20", "0", "170", "--candidates", "3", "-o", "d"],
            "option --candidates: --candidates is for --model mechanics, which is not asked for",
        ),
        (
            ["design", str(ROUTINGS / "paper_robot.yaml"), "--tip", "20", "0", "170", "--weight", "3", "-o", "d"],
            "option --weight: --weight is for --normal",
        ),
        (
            ["sweep", "rod.yaml", "--start", "0", "--stop", "2", "--num", "3", "--model", "mechanics"]
            + ["--friction", "0.1", "--return", "--unloading", "-o", "sw"],
            "option --unloading: --return sweeps both branches",
        ),
        (
            ["compare", str(MIXED), "m.csv", "--figure", "c.svg", "--dpi", "100", "-o", "c"],
            "option --dpi: --dpi is for a PNG figure, which is not asked for",
        ),
        (
            ["compare", str(MIXED), "m.csv", "--fit", "--friction", "0.1", "-o", "c"],
            "option --friction: --friction is for --model mechanics, which is not asked for",
        ),
        (
            ["reach", "two.yaml", "--tip", "20", "0", "170", "--cables", "A,", "-o", "r.csv"],
            "option --cables: 'A,' has an empty",
        ),
    ],
)
def test_an_option_with_nothing_to_act_on_is_refused(work, args, message):
    before = files(work)
    r = run(*args)
    assert r.exit_code == 2 and r.stderr.startswith(f"error: {message}") and r.stderr.count("\n") == 1, r.stderr
    assert files(work) == before


# 10. -q silences summaries, never warnings; the profile CSV says whether the shape is physical.


def test_quiet_keeps_the_warnings(work):
    r = run("solve", MIXED, "-d", "100", "-q", "-o", "p.csv")
    lines = r.stderr.splitlines()
    assert r.exit_code == 0 and lines and all(line.startswith("  warning: ") for line in lines), r.stderr
    assert "below the base plane" in r.stderr and "tip" not in r.stderr


@pytest.mark.parametrize("pull", [5, 100])
def test_the_profile_csv_has_the_physical_column_of_tip_csv(work, pull):
    r = run("solve", MIXED, "-d", pull, "-q", "-o", "p.csv")
    header, *rows = (work / "p.csv").read_text().splitlines()
    assert r.exit_code == 0 and header.split(",")[-1] == "physical"
    flags = {row.split(",")[-1] for row in rows}
    r = run("sweep", MIXED, "--start", pull, "--stop", pull, "--num", "1", "-q", "-o", "sw")
    tip_header, tip_row = (work / "sw" / "tip.csv").read_text().splitlines()
    assert tip_header.split(",")[-1] == "physical" and flags == {tip_row.split(",")[-1]} == {"1" if pull == 5 else "0"}


# 11. Smaller: rounding is not a crossing, nor a negative tension; messages that read right.


def test_disks_that_only_touch_the_base_plane_are_physical(work):
    """The wide robot at 16 mm: each segment bent 60 degrees, disk 1's rim exactly on the base
    plane and disks 0, 1, 2 exactly touching (z = -3.6e-15 mm of rounding); 0.01 mm more crosses."""
    spec = load_routing_file(work / "wide.yaml")
    at = {p: solve(spec.robot, spec.routing, p) for p in (16.0, 16.01)}
    assert check_shapes(spec.robot, at[16.0].points, at[16.0].frames).valid[0]
    assert not check_shapes(spec.robot, at[16.01].points, at[16.01].frames).valid[0]
    r = run("solve", "wide.yaml", "-d", "16", "-o", "a.csv")
    assert r.exit_code == 0 and "warning" not in r.stderr, r.stderr
    r = run("solve", "wide.yaml", "-d", "16.01", "-o", "b.csv")
    assert r.exit_code == 0 and "warning: disk(s) 1, 2 cross the base plane" in r.stderr


def test_a_return_sweep_has_no_negative_tension_at_pull_0(work):
    r = run(
        "sweep", "rod.yaml", "--start", "0", "--stop", "4", "--num", "3", "--return", "--model", "mechanics",
        "--friction", "0.1", "--elements", "4", "-q", "-o", "sw",
    )  # fmt: skip
    assert r.exit_code == 0, r.stderr
    table = np.loadtxt(work / "sw" / "tip.csv", delimiter=",", skiprows=1, usecols=range(8))
    assert (table[:, 6] >= 0).all() and table[-1, 0] == 0 and table[-1, 6] == 0


def test_messages_read_right(work):
    (work / "long.yaml").write_text(LONG)
    r = run("solve", "long.yaml", "--model", "mechanics", "--elements", "1", "-d", "1")
    assert r.exit_code == 2 and "1 element per segment makes a rod of 10,000 elements" in r.stderr
    assert "at most 0" not in r.stderr and "even 1 per segment is too many" in r.stderr
    from cablebot.rod.solve import _no_equilibrium

    said = str(_no_equilibrium(lambda s: "the unloaded robot" if s == 0 else f"{s:g}", 0.0))
    assert said.startswith("the rod found no equilibrium at any step from the unloaded robot;")


@pytest.mark.parametrize(
    "args, said",
    [
        (["solve", "wide.yaml", "--jacobain"], "no such option: --jacobain; did you mean --jacobian?"),
        (["solve", "wide.yaml", "--outptu", "x"], "no such option: --outptu; did you mean --output?"),
        (["sweep", "wide.yaml", "--retrun"], "no such option: --retrun; did you mean --return?"),
        (["solve", "wide.yaml", "--bogus"], "no such option: --bogus (see"),
        (["solv", "wide.yaml"], "no such command 'solv'; did you mean solve?"),
        (["bogus"], "no such command 'bogus' (see"),
    ],
)
def test_suggestions_are_close_names_only(work, args, said):
    r = run(*args)
    assert r.exit_code == 2 and r.stderr.startswith(f"error: {said}") and r.stderr.count("\n") == 1, r.stderr
