"""A folder of results is one set (issue 12 point 3): whatever stops a run (SIGINT, SIGTERM,
kill -9, at random moments, repeated), the folder holds the complete old set or the complete
new one; SIGINT and SIGTERM leave nothing else behind, and the next run cleans up after kill -9.
Real processes, real signals."""

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cablebot.errors import OutputError
from cablebot.output import folders

MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
OLD = ["--start", "0", "--stop", "1", "--num", "3"]
NEW = ["--start", "0", "--stop", "20", "--num", "22000"]  # about half a second
#: compare's figure as one 2D panel: these tests are about which files a set holds, and the 3D
#: view's label placement is most of a compare's time
ONE_PANEL = ["--panels", "xz"]


def sweep(work, args, **kw):
    return subprocess.Popen(
        [sys.executable, "-m", "cablebot", "sweep", "mixed.yaml", *args, "-o", "sw"],
        cwd=work,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        **kw,
    )


def snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())} if folder.exists() else {}


@pytest.fixture(scope="module")
def sets(tmp_path_factory):
    """The old set and the complete new set, each made by an uninterrupted run."""
    work = tmp_path_factory.mktemp("sets")
    (work / "mixed.yaml").write_text(MIXED)
    found = {}
    for name, args in (("new", NEW), ("old", OLD)):
        p = sweep(work, args)
        assert p.wait(timeout=120) == 0, p.stderr.read()
        found[name] = snapshot(work / "sw")
    for s in found.values():  # run.json names the command line, which differs; the rest must match exactly
        s.pop("run.json")
    return found


def fresh(tmp_path, sets):
    work = tmp_path / f"w{random.randrange(10**9)}"
    (work / "sw").mkdir(parents=True)
    (work / "mixed.yaml").write_text(MIXED)
    for name, data in sets["old"].items():
        (work / "sw" / name).write_bytes(data)
    return work


def check_set(work, sets):
    now = snapshot(work / "sw")
    now.pop("run.json", None)
    assert now in (sets["old"], sets["new"]), sorted(now)
    return "new" if now == sets["new"] else "old"


def wait_until_writing(work, p, timeout=60):
    """Until the run has made its temporary folder beside sw (it is past start-up)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end and p.poll() is None:
        if any(n.startswith(".cablebot-") for n in os.listdir(work)):
            return
        time.sleep(0.01)


@pytest.mark.parametrize("sig,code,said", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_sigint_and_sigterm_leave_the_old_set_and_nothing_else(tmp_path, sets, sig, code, said):
    rng = random.Random(sig)
    for _ in range(1):
        work = fresh(tmp_path, sets)
        p = sweep(work, NEW)
        wait_until_writing(work, p)
        time.sleep(rng.uniform(0, 0.3))
        p.send_signal(sig)
        out, err = p.communicate(timeout=60)
        assert p.returncode in (code, 0), err  # 0: it finished first
        assert "Traceback" not in err and "Warning" not in err
        if p.returncode == code:
            assert f"{said}: no file was left half-written" in err
        state = check_set(work, sets)
        assert state == ("new" if p.returncode == 0 else "old")
        assert sorted(os.listdir(work)) == ["mixed.yaml", "sw"]  # no temporary left beside


@pytest.mark.slow  # kill -9 runs: the slow set (.ci/run)
def test_kill_9_at_random_moments_leaves_one_complete_set(tmp_path, sets):
    rng = random.Random(9)
    seen = set()
    for _ in range(4):
        work = fresh(tmp_path, sets)
        p = sweep(work, NEW)
        wait_until_writing(work, p)
        time.sleep(rng.uniform(0, 0.3))
        p.kill()
        p.wait(timeout=60)
        seen.add(check_set(work, sets))
        left = [n for n in os.listdir(work) if n not in ("mixed.yaml", "sw")]
        assert all(n.startswith(".cablebot-") for n in left), left  # only hidden temporaries, beside the folder
        again = sweep(work, NEW)  # the next run finishes, and removes what the killed one left
        assert again.wait(timeout=120) == 0
        assert check_set(work, sets) == "new"
        assert sorted(os.listdir(work)) == ["mixed.yaml", "sw"]
    assert "old" in seen  # the kills did land while the run was writing


def test_a_run_cut_between_the_two_renames_is_recovered(tmp_path):
    """The swap is two renames (old aside, new in): a run killed between them leaves the old set
    beside the folder, and the next run puts it back before anything else."""
    target = tmp_path / "sw"
    target.mkdir()
    (target / "tip.csv").write_text("old")
    with folders.output_folder(target, ("tip.csv",)) as out:
        out.write_text("tip.csv", "new")
    assert (target / "tip.csv").read_text() == "new" and sorted(os.listdir(tmp_path)) == ["sw"]
    dead = subprocess.Popen(["true"])  # a process now dead, cut between its two renames
    dead.wait()
    os.rename(target, tmp_path / folders.temp_name("sw", "old", dead.pid))
    assert not target.exists()
    folders.recover(target)
    assert (target / "tip.csv").read_text() == "new" and sorted(os.listdir(tmp_path)) == ["sw"]
    with folders.output_folder(target, ("tip.csv",)) as out:
        out.write_text("tip.csv", "newer")
    assert (target / "tip.csv").read_text() == "newer" and sorted(os.listdir(tmp_path)) == ["sw"]


def test_a_failed_second_rename_puts_the_old_set_back(tmp_path, monkeypatch):
    target = tmp_path / "sw"
    target.mkdir()
    (target / "tip.csv").write_text("old")
    rename = os.rename

    def failing(a, b):
        if Path(a).name.endswith(".part"):
            raise OSError(5, "Input/output error")
        rename(a, b)

    monkeypatch.setattr(folders.os, "rename", failing)
    with pytest.raises(OutputError, match="Input/output error"):
        with folders.output_folder(target, ("tip.csv",)) as out:
            out.write_text("tip.csv", "new")
    assert (target / "tip.csv").read_text() == "old" and sorted(os.listdir(tmp_path)) == ["sw"]


def test_an_error_while_building_leaves_the_old_set(tmp_path):
    target = tmp_path / "sw"
    target.mkdir()
    (target / "tip.csv").write_text("old")
    with pytest.raises(ZeroDivisionError):
        with folders.output_folder(target, ("tip.csv",)) as out:
            out.write_text("tip.csv", "half")
            raise ZeroDivisionError
    assert (target / "tip.csv").read_text() == "old" and sorted(os.listdir(tmp_path)) == ["sw"]


def cli(work, *args):
    r = run_code(work, *args)
    assert r.exit_code == 0, r.output
    return r


def test_a_new_set_drops_the_previous_runs_figure_of_another_name_not_the_users_files(tmp_path):
    """A sweep with --figure fig.svg, then one without: the 0..20 mm figure must not stay beside
    the 0..1 mm tables; a note of the user's stays, and so does a file of the previous run's set
    that was changed after that run (it is the user's now)."""
    (tmp_path / "mixed.yaml").write_text(MIXED)
    cli(tmp_path, "sweep", "mixed.yaml", *OLD, "-o", "sw", "--plot", "--figure", "fig.svg")
    record = json.loads((tmp_path / "sw" / "run.json").read_text())
    assert record["files"] == ["tip.csv", "profiles.csv", "fig.svg", "run.json"]
    (tmp_path / "sw" / "note.txt").write_text("mine")
    cli(tmp_path, "sweep", "mixed.yaml", *OLD, "-o", "sw")
    assert sorted(os.listdir(tmp_path / "sw")) == ["note.txt", "profiles.csv", "run.json", "tip.csv"]
    assert json.loads((tmp_path / "sw" / "run.json").read_text())["files"] == ["tip.csv", "profiles.csv", "run.json"]

    cli(tmp_path, "sweep", "mixed.yaml", *OLD, "-o", "sw", "--plot", "--figure", "kept.svg")
    kept = tmp_path / "sw" / "kept.svg"
    later = (tmp_path / "sw" / "run.json").stat().st_mtime_ns + 10**9
    os.utime(kept, ns=(later, later))  # edited by the user after the run
    cli(tmp_path, "sweep", "mixed.yaml", *OLD, "-o", "sw")
    assert sorted(os.listdir(tmp_path / "sw")) == ["kept.svg", "note.txt", "profiles.csv", "run.json", "tip.csv"]


def test_compare_drops_its_previous_figure_too(tmp_path):
    (tmp_path / "mixed.yaml").write_text(MIXED)
    (tmp_path / "m.csv").write_text("pull_mm,disk,x_mm,y_mm,z_mm\n0,9,0,0,180\n")
    cli(tmp_path, "compare", "mixed.yaml", "m.csv", "-o", "c", "--figure", "mine.svg", *ONE_PANEL)
    cli(tmp_path, "compare", "mixed.yaml", "m.csv", "-o", "c", *ONE_PANEL)
    assert sorted(os.listdir(tmp_path / "c")) == ["compare.csv", "compare.png", "run.json"]


def run_code(work, *args):
    from click.testing import CliRunner

    from cablebot.cli import app

    cwd = os.getcwd()
    os.chdir(work)
    try:
        r = CliRunner().invoke(app, [str(a) for a in args])
    finally:
        os.chdir(cwd)
    return r


@pytest.mark.parametrize(
    "command,folder",
    [
        (("sweep", "mixed.yaml", *OLD), "sweep.data"),
        (("compare", "mixed.yaml", "m.csv"), "compare.d"),
        (("contrast", "mixed.yaml", "-d", "1", "--elements", "4"), "contrast.x"),
    ],
)
def test_a_subfolder_named_like_an_output_is_refused_not_deleted(tmp_path, command, folder):
    """G1: a subfolder is never the command's, whatever its name: refused (exit 2), kept."""
    (tmp_path / "mixed.yaml").write_text(MIXED)
    (tmp_path / "m.csv").write_text("pull_mm,disk,x_mm,y_mm,z_mm\n0,9,0,0,180\n")
    (tmp_path / "out" / folder).mkdir(parents=True)
    (tmp_path / "out" / folder / "run1.csv").write_text("irreplaceable")
    r = run_code(tmp_path, *command, "-o", "out")
    assert r.exit_code == 2, r.output
    assert "did not write" in r.output
    assert (tmp_path / "out" / folder / "run1.csv").read_text() == "irreplaceable"


def test_design_refuses_a_subfolder_named_like_its_files(tmp_path):
    from cablebot.cli.inverse import DESIGN_FILES
    from cablebot.errors import InputError

    (tmp_path / "DD" / "design_old.yaml").mkdir(parents=True)
    with pytest.raises(InputError, match="design_old.yaml, which cablebot did not write"):
        folders.folder_target(tmp_path / "DD", DESIGN_FILES)
    with pytest.raises(InputError, match="did not write"), folders.output_folder(tmp_path / "DD", DESIGN_FILES):
        pass
    assert (tmp_path / "DD" / "design_old.yaml").is_dir()


def test_the_users_files_named_like_outputs_are_kept(tmp_path):
    """G2: sweep.* claims no file cablebot did not write: not in a folder it never wrote (no
    run.json), nor one it wrote; its own figure of the previous run still goes."""
    (tmp_path / "mixed.yaml").write_text(MIXED)
    mine = {"sweep.png": "mine", "sweep.pdf": "mine", "sweep.md": "my notes", "sweep.tar.gz": "x", "notes.txt": "n"}
    (tmp_path / "sw").mkdir()
    for name, text in mine.items():
        (tmp_path / "sw" / name).write_text(text)
    cli(tmp_path, "sweep", "mixed.yaml", *OLD, "-o", "sw")
    assert {n: (tmp_path / "sw" / n).read_text() for n in mine} == mine
    cli(tmp_path, "sweep", "mixed.yaml", *OLD, "-o", "sw")
    assert {n: (tmp_path / "sw" / n).read_text() for n in mine} == mine
    assert sorted(os.listdir(tmp_path / "sw")) == sorted([*mine, "tip.csv", "profiles.csv", "run.json"])

    (tmp_path / "s2").mkdir()
    cli(tmp_path, "sweep", "mixed.yaml", *OLD, "-o", "s2", "--plot", "--figure", "sweep.svg")
    (tmp_path / "s2" / "sweep.png").write_text("mine")
    cli(tmp_path, "sweep", "mixed.yaml", *OLD, "-o", "s2")
    assert sorted(os.listdir(tmp_path / "s2")) == ["profiles.csv", "run.json", "sweep.png", "tip.csv"]


def test_compare_keeps_the_users_compare_file(tmp_path):
    (tmp_path / "mixed.yaml").write_text(MIXED)
    (tmp_path / "m.csv").write_text("pull_mm,disk,x_mm,y_mm,z_mm\n0,9,0,0,180\n")
    (tmp_path / "c").mkdir()
    (tmp_path / "c" / "compare.png").write_text("mine")
    cli(tmp_path, "compare", "mixed.yaml", "m.csv", "-o", "c", "--figure", "c.svg", *ONE_PANEL)
    assert (tmp_path / "c" / "compare.png").read_text() == "mine"


def test_design_keeps_the_users_edited_design_file(tmp_path):
    from cablebot.cli.inverse import DESIGN_FILES

    def design(names):
        with folders.output_folder(tmp_path / "DD", DESIGN_FILES) as out:
            for name in names:
                out.write_text(name, "design\n")
            out.write_text("run.json", "{}")

    design(["design_1.yaml", "design_2.yaml", "design_3.yaml"])
    (tmp_path / "DD" / "design_final.yaml").write_text("design\n# my edits\n")
    design(["design_1.yaml", "design_2.yaml"])
    assert sorted(os.listdir(tmp_path / "DD")) == ["design_1.yaml", "design_2.yaml", "design_final.yaml", "run.json"]
    assert (tmp_path / "DD" / "design_final.yaml").read_text().endswith("# my edits\n")


@pytest.mark.parametrize("mode", [0o700, 0o2775, 0o750])
def test_the_new_set_keeps_the_folders_mode_and_group(tmp_path, mode):
    """G15: the swapped-in folder was made with the umask: a private (700) folder became 755."""
    target = tmp_path / "sw"
    target.mkdir()
    if os.geteuid() == 0:
        os.chown(target, -1, 1)  # another group (daemon): root may give it
    os.chmod(target, mode)
    group = target.stat().st_gid
    if mode & 0o2000 and not target.stat().st_mode & 0o2000:
        pytest.skip("setgid not kept on this file system")
    for _ in range(2):
        with folders.output_folder(target, ("tip.csv",)) as out:
            out.write_text("tip.csv", "new")
        assert (target.stat().st_mode & 0o7777, target.stat().st_gid) == (mode, group)
    assert (target / "tip.csv").read_text() == "new"


def test_the_new_set_keeps_the_folders_owner_when_run_as_root(tmp_path):
    """G18: run as root (sudo cablebot sweep -o ~/results) the swapped-in folder became root's, so
    its owner could no longer write in it; the set, and the files root wrote into it, are the
    folder owner's again. Kept files keep theirs."""
    import pwd

    if os.geteuid() != 0:
        pytest.skip("only root can give a folder to another user")
    try:
        nobody = pwd.getpwnam("nobody")
    except KeyError:
        pytest.skip("no user nobody on this machine")
    target = tmp_path / "P9"
    target.mkdir()
    (target / "mine.txt").write_text("kept")
    os.chown(target, nobody.pw_uid, nobody.pw_gid)
    os.chmod(target, 0o750)
    for _ in range(2):
        with folders.output_folder(target, ("tip.csv",)) as out:
            out.write_text("tip.csv", "new")
        st = target.stat()
        assert (st.st_uid, st.st_gid, st.st_mode & 0o7777) == (nobody.pw_uid, nobody.pw_gid, 0o750)
        tip = (target / "tip.csv").stat()
        assert (tip.st_uid, tip.st_gid) == (nobody.pw_uid, nobody.pw_gid)
    assert (target / "mine.txt").stat().st_uid == 0 and (target / "mine.txt").read_text() == "kept"
