"""Output targets (issue 12 point 2): what every kind of target gets, as a table of cases, each
with its exit code, its one-line message and the files left behind."""

import os
import stat
import threading
from pathlib import Path

import pytest
from click.testing import CliRunner

from cablebot.cli import app

MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
SWEEP = ["--start", "0", "--stop", "2", "--step", "1"]


@pytest.fixture
def work(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mixed.yaml").write_text(MIXED)
    return tmp_path


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def listing(folder):
    """Every entry under ``folder`` (hidden ones too), relative, sorted."""
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


# (setup, command, exit code, message on stderr, files left: name -> what it must be)
def _link(w):
    (w / "real.csv").write_text("old\n")
    os.symlink("real.csv", w / "link.csv")


def _mode(w):
    (w / "p.csv").write_text("old\n")
    os.chmod(w / "p.csv", 0o640)


def _folder(w):
    (w / "somewhere").mkdir()


def _file(w):
    (w / "notafolder").write_text("mine\n")


def _linked_folder(w):
    (w / "real_sweep").mkdir()
    (w / "real_sweep" / "tip.csv").write_text("old\n")
    os.symlink("real_sweep", w / "sw")


def _foreign(w):
    (w / "sw").mkdir()
    (w / "sw" / "notes.txt").write_text("my notes\n")
    (w / "sw" / "tip.csv").write_text("old\n")


def _subfolder(w):
    (w / "sw" / "keep").mkdir(parents=True)


def _input_inside(w):
    (w / "sw").mkdir()
    (w / "sw" / "run.json").write_text(MIXED)


def _nothing(w):
    pass


CASES = {
    "symlink: the file it points to is updated, the link kept": (
        _link,
        ["solve", "mixed.yaml", "-d", 5, "-o", "link.csv"],
        0,
        "wrote link.csv",
        {"link.csv": "symlink", "real.csv": "csv"},
    ),
    "existing file keeps its mode": (
        _mode,
        ["solve", "mixed.yaml", "-d", 5, "-o", "p.csv"],
        0,
        "wrote p.csv",
        {"p.csv": "csv 0o640"},
    ),
    "a folder given as a file": (
        _folder,
        ["solve", "mixed.yaml", "-d", 5, "-o", "somewhere"],
        2,
        "option -o: somewhere is a folder; give a file name",
        {"somewhere": "empty folder"},
    ),
    "-o the input file": (
        _nothing,
        ["solve", "mixed.yaml", "-d", 5, "-o", "mixed.yaml"],
        2,
        "option -o: mixed.yaml is the input file mixed.yaml",
        {},
    ),
    "-o the input file through ./": (
        _nothing,
        ["plot", "mixed.yaml", "-d", 5, "-o", "./mixed.yaml"],
        2,
        "is the input file",
        {},
    ),
    "a folder output refuses -": (
        _nothing,
        ["sweep", "mixed.yaml", *SWEEP, "-o", "-"],
        2,
        "option -o: this command writes a folder of files, not one stream: '-' (stdout) cannot be its output",
        {},
    ),
    "a folder output that is a file": (
        _file,
        ["sweep", "mixed.yaml", *SWEEP, "-o", "notafolder"],
        2,
        "option -o: notafolder is a file; this command writes a folder",
        {"notafolder": "mine"},
    ),
    "the current folder as output folder": (
        _nothing,
        ["sweep", "mixed.yaml", *SWEEP, "-o", "."],
        2,
        "option -o: . is the current folder or holds it",
        {},
    ),
    "a symlink to a folder: the real folder gets the set": (
        _linked_folder,
        ["sweep", "mixed.yaml", *SWEEP, "-o", "sw"],
        0,
        "wrote sw/tip.csv",
        {"sw": "symlink", "real_sweep/tip.csv": "csv", "real_sweep/profiles.csv": "csv", "real_sweep/run.json": "json"},
    ),
    "the user's own file in a sweep folder is kept": (
        _foreign,
        ["sweep", "mixed.yaml", *SWEEP, "-o", "sw"],
        0,
        "wrote sw/tip.csv",
        {"sw/notes.txt": "my notes", "sw/tip.csv": "csv", "sw/profiles.csv": "csv", "sw/run.json": "json"},
    ),
    "a folder holding a subfolder cablebot did not write": (
        _subfolder,
        ["sweep", "mixed.yaml", *SWEEP, "-o", "sw"],
        2,
        "option -o: sw holds the folder keep, which cablebot did not write",
        {"sw/keep": "empty folder"},
    ),
    "an input among the files a folder command writes": (
        _input_inside,
        ["sweep", "sw/run.json", *SWEEP, "-o", "sw"],
        2,
        "the input sw/run.json is one of the files this command writes into sw",
        {"sw/run.json": "mixed"},
    ),
}


def _check(work, name, what):
    path = work / name
    if what == "symlink":
        assert path.is_symlink(), name
    elif what == "empty folder":
        assert path.is_dir() and not any(path.iterdir()), name
    elif what.startswith("csv"):
        assert path.read_text().startswith(("disk,", "pull_mm,")), name
        if what.endswith("0o640"):
            assert stat.S_IMODE(os.stat(path).st_mode) == 0o640
    elif what == "json":
        assert path.read_text().startswith("{"), name
    elif what == "mixed":
        assert path.read_text() == MIXED
    else:
        assert path.read_text() == what + "\n", name


@pytest.mark.parametrize("case", sorted(CASES))
def test_output_target(work, case):
    setup, args, code, message, left = CASES[case]
    setup(work)
    r = run(*args)
    assert r.exit_code == code, r.stderr
    assert message in " ".join(r.stderr.split()), r.stderr
    assert "Traceback" not in r.stderr
    for name, what in left.items():
        _check(work, name, what)
    expected = {"mixed.yaml", *left} | {str(p) for name in left for p in Path(name).parents if str(p) != "."}
    assert set(listing(work)) == expected  # nothing else: no temporaries, no outputs/


def test_a_fifo_is_written_through(work):
    os.mkfifo(work / "pipe")
    got = []
    reader = threading.Thread(target=lambda: got.append((work / "pipe").read_text()))
    reader.start()
    r = run("solve", "mixed.yaml", "-d", 5, "-o", "pipe")
    reader.join(timeout=30)
    assert r.exit_code == 0, r.stderr
    assert stat.S_ISFIFO(os.stat(work / "pipe").st_mode) and got[0].startswith("disk,x_mm")
    assert listing(work) == ["mixed.yaml", "pipe"]


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device node needs root")
def test_a_device_is_written_through_not_replaced(work):
    os.mknod(work / "null", 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # a /dev/null of our own
    r = run("solve", "mixed.yaml", "-d", 5, "-o", "null")
    assert r.exit_code == 0, r.stderr
    assert stat.S_ISCHR(os.stat(work / "null").st_mode)
    assert listing(work) == ["mixed.yaml", "null"]


def test_dash_is_stdout_wherever_one_file_is_written(work):
    r = run("solve", "mixed.yaml", "-d", 5, "-o", "-")
    assert r.exit_code == 0 and r.stdout.startswith("disk,x_mm")
    r = run("reach", "mixed.yaml", "--tip", 30, 70, 150, "-o", "-")
    assert r.exit_code == 0 and r.stdout.startswith("disk,x_mm")
    r = run("plot", "mixed.yaml", "-d", 5, "-o", "-")
    assert r.exit_code == 0, r.stderr
    assert r.stdout_bytes[:8] == b"\x89PNG\r\n\x1a\n"
    assert listing(work) == ["mixed.yaml"]


def test_dead_runs_temporaries_are_removed_by_the_next_write(work):
    import subprocess

    dead = subprocess.Popen(["true"])
    dead.wait()
    from cablebot.output.files import temp_name

    live, other = temp_name("p.csv", "part"), temp_name("other.csv", "part", dead.pid)
    (work / temp_name("p.csv", "part", dead.pid)).write_text("half")
    (work / live).write_text("a live writer's")
    (work / other).write_text("another output's")  # not this run's to judge
    assert run("solve", "mixed.yaml", "-d", 5, "-o", "p.csv").exit_code == 0
    assert listing(work) == sorted([live, other, "mixed.yaml", "p.csv"])


def test_sweep_progress_tracks_solving_and_writing(work, monkeypatch):
    """Issue 12 point 8: the bar advances chunk by chunk, each step after that chunk's rows are
    in profiles.csv, and ends at the total."""
    import cablebot.cli.sweep as shape

    seen = []

    class Recorder:
        def __init__(self, what, total):
            self.total = total

        def __enter__(self):
            def advance(done, total):
                part = next(work.glob(".cablebot-*.part"))
                seen.append((done, total, (part / "profiles.csv").stat().st_size))

            return advance

        def __exit__(self, *exc):
            pass

    monkeypatch.setattr(shape, "progress", Recorder)
    monkeypatch.setattr(shape, "SWEEP_CHUNK", 1000)
    r = run("sweep", "mixed.yaml", "--start", 0, "--stop", 20, "--num", 3500, "-o", "sw")
    assert r.exit_code == 0, r.stderr
    assert [d for d, _, _ in seen] == [1000, 2000, 3000, 3500] and all(t == 3500 for _, t, _ in seen)
    sizes = [s for _, _, s in seen]
    assert sizes == sorted(sizes) and sizes[0] > 1000 * 10 * 100  # the rows of a chunk are written before its step
    assert sizes[-1] == (work / "sw" / "profiles.csv").stat().st_size


@pytest.mark.parametrize("length", [240, 255])
def test_a_name_the_file_system_takes_is_taken(work, length):
    """G7: the temporary beside a 255-byte name is short, so the name is accepted (file and folder)."""
    name = "b" * (length - 4) + ".csv"
    result = run("solve", "mixed.yaml", "-d", 5, "-o", name)
    assert result.exit_code == 0, result.output
    assert (work / name).read_text().startswith("disk,")
    folder = "s" * length
    result = run("sweep", "mixed.yaml", *SWEEP, "-o", folder, "-q")
    assert result.exit_code == 0, result.output
    assert sorted(os.listdir(work / folder)) == ["profiles.csv", "run.json", "tip.csv"]
    assert not [n for n in os.listdir(work) if n.startswith(".")]


@pytest.mark.parametrize("option,suffix", [("--figure", ".png"), ("--animate", ".gif")])
def test_a_figure_name_too_long_names_its_option_before_any_work(work, option, suffix):
    """G8: like -o: the option, the name shortened, and nothing written."""
    name = "a" * 300 + suffix
    result = run("sweep", "mixed.yaml", *SWEEP, "-o", "sL", option, name)
    assert result.exit_code == 2
    line = result.output.strip()
    assert line.startswith(f"error: option {option}: aaaa") and "(304 characters): cannot be a file here (" in line
    assert len(line) < 200 and listing(work) == ["mixed.yaml"]
