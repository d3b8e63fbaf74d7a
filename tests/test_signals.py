"""Ctrl-C (SIGINT) and SIGTERM at any moment, the first tenths of a second included (while numpy,
Click and the commands import): one ``error:`` line and exit 130 (143), never a traceback.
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
SWEEP = ["sweep", "mixed.yaml", "--start", "0", "--stop", "20", "--num", "50000", "-o", "sw"]


def launcher(before: str = "") -> str:
    """What the installed ``cablebot`` script runs (its entry point, from pyproject.toml), after
    ``before``; it says ``go`` on stdout once the entry point's module is imported (a millisecond
    of start-up, like the interpreter's own before it, which the delays do not count)."""
    module, _, function = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"][
        "cablebot"
    ].partition(":")
    return f"{before}from {module} import {function}; print('go', flush=True); {function}()"


#: Sends the process ``SIG`` when it starts importing module ``NAME``: the signal lands in that
#: import, every time, whatever the machine's load.
SIGNAL_ON_IMPORT = """import os, sys
class Stop:
    def find_spec(self, name, path=None, target=None):
        if name == NAME:
            sys.meta_path.remove(self)
            os.kill(os.getpid(), SIG)
sys.meta_path.insert(0, Stop())
"""


def stopped(tmp_path, sig, delay):
    (tmp_path / "mixed.yaml").write_text(MIXED)
    p = subprocess.Popen(
        [sys.executable, "-c", launcher(), *SWEEP],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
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
        caught = next(
            line for line in Path(f"/proc/{pid}/status").read_text().splitlines() if line.startswith("SigCgt:")
        )
        if int(caught.split()[1], 16) >> (sig - 1) & 1:
            return
        time.sleep(0.001)


@pytest.mark.parametrize("sig,code,said", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_a_signal_in_the_first_tenths_of_a_second_is_one_line(tmp_path, sig, code, said):
    delays = (0.02, 0.05, 0.08, 0.12, 0.2, 0.3) if sig == signal.SIGINT else (0.02, 0.08, 0.2)
    for delay in delays:
        returncode, err = stopped(tmp_path, sig, delay)
        assert (returncode, err) == (code, f"error: {said}: no file was left half-written\n"), delay


@pytest.mark.parametrize("sig,code,said", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
@pytest.mark.parametrize("module", ["numpy", "click", "cablebot.cli.shape", "cablebot.files.routing_file"])
def test_a_signal_while_a_module_imports_is_one_line(tmp_path, module, sig, code, said):
    before = SIGNAL_ON_IMPORT.replace("NAME", repr(module)).replace("SIG", str(int(sig)))
    (tmp_path / "mixed.yaml").write_text(MIXED)
    r = subprocess.run(
        [sys.executable, "-c", launcher(before), "solve", "mixed.yaml", "-d", "5", "-o", "p.csv"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert (r.returncode, r.stderr) == (code, f"error: {said}: no file was left half-written\n")
    assert not (tmp_path / "p.csv").exists()


def test_ctrl_c_while_click_parses_is_one_line_not_clicks_abort(tmp_path):
    """Click turns a KeyboardInterrupt in its parsing into 'Aborted!' and exit 1; cablebot's stays one."""
    patch = "import click\ndef interrupted(*a, **k): raise KeyboardInterrupt\nclick.Command.parse_args = interrupted\n"
    (tmp_path / "mixed.yaml").write_text(MIXED)
    r = subprocess.run(
        [sys.executable, "-c", launcher(patch), "solve", "mixed.yaml", "-d", "5"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert (r.returncode, r.stderr) == (130, "error: interrupted: no file was left half-written\n")


def test_ctrl_c_once_the_run_is_over_changes_nothing(tmp_path):
    """While the interpreter shuts down (here: in an exit handler), the run's files and code stand."""
    before = (
        "import atexit, os, signal, time\n"
        "atexit.register(lambda: (os.kill(os.getpid(), signal.SIGINT), time.sleep(0.05)))\n"
    )
    (tmp_path / "mixed.yaml").write_text(MIXED)
    r = subprocess.run(
        [sys.executable, "-c", launcher(before), "solve", "mixed.yaml", "-d", "5", "-o", "p.csv"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0 and "wrote p.csv" in r.stderr and "Traceback" not in r.stderr, r.stderr
