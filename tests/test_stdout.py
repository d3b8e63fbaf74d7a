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
        return subprocess.run([sys.executable, "-m", "cablebot", *args], stdout=out, stderr=stderr,
                              env={**os.environ, **(env or {})}, preexec_fn=closing, timeout=120)
    finally:
        if stdout:
            out.close()


@pytest.mark.skipif(not os.path.exists(FULL), reason="needs /dev/full")
@pytest.mark.parametrize("args", [
    ["solve", MIXED, "-d", "5", "-o", "-"],
    ["solve", MIXED, "-d", "5", "-o", os.devnull, "--json"],
    ["info", MIXED],
    ["plot", MIXED, "-d", "5", "-o", "-"],
    ["--help"],
])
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
    r = run(["info", str(tmp_path / "uni.yaml")], stdout=str(tmp_path / "out.txt"),
            env={"LANG": "C", "LC_ALL": "C", "PYTHONIOENCODING": "ascii"})
    assert r.returncode == 2
    assert r.stderr.decode().strip().startswith("error: stdout: cannot write (its encoding ascii cannot show")


def test_a_closed_stderr_keeps_a_good_run_good(tmp_path):
    r = run(["solve", MIXED, "-d", "5", "-o", str(tmp_path / "p.csv")], stderr=None, close=(2,))
    assert r.returncode == 0
    assert (tmp_path / "p.csv").read_text().startswith("disk,")
    r = run(["solve", MIXED, "-d", "500", "-o", str(tmp_path / "q.csv")], stderr=None, close=(2,))
    assert r.returncode == 3  # and a bad one keeps its code
