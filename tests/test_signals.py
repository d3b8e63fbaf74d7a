"""Ctrl-C (SIGINT) and SIGTERM at any moment, the first tenths of a second included (while numpy,
Typer and the commands import): one ``error:`` line and exit 130 (143), never a traceback.
Real processes, real signals, through the entry point pyproject.toml installs as ``cablebot``."""

import signal
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
#: A run that lasts well past its start-up (about a second), so that every delay lands in it.
SWEEP = ["sweep", "mixed.yaml", "--start", "0", "--stop", "20", "--num", "22000", "-o", "sw"]


def launcher() -> str:
    """What the installed ``cablebot`` script runs, announcing its start on stdout:
    the delays count from the moment the interpreter is up, not from the fork (the interpreter's
    own start-up, before any cablebot code runs, is no test of cablebot)."""
    module, _, function = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]["cablebot"] \
        .partition(":")
    return f"print('go', flush=True); from {module} import {function}; {function}()"


def stopped(tmp_path, sig, delay):
    (tmp_path / "mixed.yaml").write_text(MIXED)
    p = subprocess.Popen([sys.executable, "-c", launcher(), *SWEEP], cwd=tmp_path, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    assert p.stdout.readline() == "go\n"
    if sig == signal.SIGTERM:  # from its handler on (before it, the kernel's default: killed, nothing said)
        handled(p.pid, sig)
    time.sleep(delay)
    p.send_signal(sig)
    out, err = p.communicate(timeout=60)
    return p.returncode, err


def handled(pid, sig, timeout=30.0):
    """Until process ``pid`` catches ``sig`` (Linux: its SigCgt mask in /proc)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        caught = next(line for line in Path(f"/proc/{pid}/status").read_text().splitlines()
                      if line.startswith("SigCgt:"))
        if int(caught.split()[1], 16) >> (sig - 1) & 1:
            return
        time.sleep(0.001)


@pytest.mark.parametrize("sig,code,said", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_a_signal_in_the_first_tenths_of_a_second_is_one_line(tmp_path, sig, code, said):
    delays = (0.02, 0.05, 0.08, 0.12, 0.2, 0.3) if sig == signal.SIGINT else (0.02, 0.08, 0.2)
    for delay in delays:
        returncode, err = stopped(tmp_path, sig, delay)
        assert (returncode, err) == (code, f"error: {said}: no file was left half-written\n"), delay


def test_ctrl_c_while_click_parses_is_one_line_not_clicks_abort(tmp_path):
    """Click turns a KeyboardInterrupt in its parsing into 'Aborted!' and exit 1; cablebot's stays one."""
    patch = ("import typer.core as t; parse = t.TyperCommand.parse_args\n"
             "def interrupted(*a, **k): raise KeyboardInterrupt\n"
             "t.TyperCommand.parse_args = interrupted\n")
    (tmp_path / "mixed.yaml").write_text(MIXED)
    r = subprocess.run([sys.executable, "-c", patch + launcher(), "solve", "mixed.yaml", "-d", "5"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert (r.returncode, r.stderr) == (130, "error: interrupted: no file was left half-written\n")
