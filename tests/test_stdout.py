"""stdout that cannot be written (a full disk, a closed stdout, an ASCII-only stdout) is one
``error: stdout: cannot write (...)`` line and exit 2, never a traceback; a closed stderr loses
the diagnostics but not a good run's exit 0 (hostile test 2, G16). Run as the real command, in
a subprocess, since the streams are the process's own."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROUTINGS = Path(__file__).resolve().parent.parent / "routings"
MIXED = str(ROUTINGS / "paper_mixed.yaml")
FULL = "/dev/full"


def run(args, stdout=None, stderr=subprocess.PIPE, env=None, close=()):
    """``python -m cablebot ARGS``: stdout to ``stdout`` (a path), the descriptors in ``close`` closed."""
    out = open(stdout, "wb") if stdout else subprocess.DEVNULL

    def closing():
        for fd in close:
            os.close(fd)

    try:
        return subprocess.run(
            [sys.executable, "-m", "cablebot", *args],
            stdout=out,
            stderr=stderr,
            env={**os.environ, **(env or {})},
            preexec_fn=closing,
            timeout=120,
        )
    finally:
        if stdout:
            out.close()


@pytest.mark.skipif(not os.path.exists(FULL), reason="needs /dev/full")
@pytest.mark.parametrize(
    "args",
    [
        ["solve", MIXED, "-d", "5", "-o", "-"],
        ["solve", MIXED, "-d", "5", "-o", os.devnull, "--json"],
        ["info", MIXED],
        ["plot", MIXED, "-d", "5", "-o", "-", "--panels", "xz"],  # a PNG all the same, without the 3D view's time
        ["--help"],
    ],
)
def test_a_full_disk_under_stdout_is_one_line(args):
    r = run(args, stdout=FULL)
    assert r.returncode == 2
    assert r.stderr.decode().splitlines()[-1] == "error: stdout: cannot write (No space left on device)"
    assert b"Traceback" not in r.stderr


@pytest.mark.parametrize("args", [["solve", MIXED, "-d", "5", "-o", "-"], ["info", MIXED]])
def test_a_closed_stdout_is_one_line(args):
    r = run(args, close=(1,))
    assert r.returncode == 2
    assert r.stderr.decode().strip() == "error: stdout: cannot write (it is closed)"


def test_an_ascii_stdout_and_a_name_it_cannot_show(tmp_path):
    (tmp_path / "paper_robot.yaml").write_text((ROUTINGS / "paper_robot.yaml").read_text())
    text = (ROUTINGS / "paper_mixed.yaml").read_text(encoding="utf-8")
    (tmp_path / "uni.yaml").write_text(text.replace("name: paper_mixed", 'name: "rob\u00f4t \u2211"'), encoding="utf-8")
    r = run(
        ["info", str(tmp_path / "uni.yaml")],
        stdout=str(tmp_path / "out.txt"),
        env={"LANG": "C", "LC_ALL": "C", "PYTHONIOENCODING": "ascii"},
    )
    assert r.returncode == 2
    assert r.stderr.decode().strip().startswith("error: stdout: cannot write (its encoding ascii cannot show")


def test_a_closed_stderr_keeps_a_good_run_good(tmp_path):
    r = run(["solve", MIXED, "-d", "5", "-o", str(tmp_path / "p.csv")], stderr=None, close=(2,))
    assert r.returncode == 0
    assert (tmp_path / "p.csv").read_text().startswith("disk,")
    r = run(["solve", MIXED, "-d", "500", "-o", str(tmp_path / "q.csv")], stderr=None, close=(2,))
    assert r.returncode == 3  # and a bad one keeps its code


@pytest.mark.parametrize("name", ["/dev/stdout", "/dev/fd/1", "/proc/self/fd/1", "/dev//stdout"])
def test_stdouts_other_names_are_dash(name):
    """G9: a temporary renamed over /dev/stdout's target would replace the file stdout went to."""
    from click.testing import CliRunner

    from cablebot.cli import app

    r = CliRunner().invoke(app, ["solve", MIXED, "-d", "5", "-o", name, "-q"])
    assert r.exit_code == 0 and r.stdout.startswith("disk,"), r.output
    r = CliRunner().invoke(app, ["solve", MIXED, "-d", "5", "-o", name, "--json"])
    assert r.exit_code == 2 and "--json prints JSON on stdout" in r.output
    r = CliRunner().invoke(app, ["reach", MIXED, "--tip", "30", "70", "150", "-o", name, "--json"])
    assert r.exit_code == 2 and "--json prints JSON on stdout" in r.output


def test_json_and_dev_stdout_into_a_file_keep_the_json(tmp_path):
    r = run(["solve", MIXED, "-d", "5", "-o", "/dev/stdout", "--json"], stdout=str(tmp_path / "so.txt"))
    assert r.returncode == 2 and (tmp_path / "so.txt").read_bytes() == b""
    r = run(["solve", MIXED, "-d", "5", "-o", "/dev/stdout", "-q"], stdout=str(tmp_path / "so.txt"))
    assert r.returncode == 0 and (tmp_path / "so.txt").read_text().startswith("disk,")


def test_a_reader_that_stops_reading_ends_the_run_quietly():
    """`cablebot plot -o - | true`: the reader is gone before the figure is written: no error
    line, no traceback, the shell's code for SIGPIPE (141)."""
    args = ["plot", MIXED, "-d", "5", "-o", "-", "--panels", "xz"]
    p = subprocess.Popen([sys.executable, "-m", "cablebot", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    p.stdout.close()  # as `true` does: it never reads
    err = p.stderr.read()
    assert p.wait(timeout=120) == 141 and err == b"", err
