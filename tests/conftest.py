"""What every test runs under, set in this one place.

A FORCE_COLOR from the caller's environment is removed (Rich would colour cablebot's own
stderr), for the session and undone after it; commands run in child processes inherit it.
"""

from pathlib import Path

import pytest


def pytest_configure(config):
    """cablebot's bytecode compiled once, before the tests (in the controller, not in each
    pytest-xdist worker), as a second run of any Python program has it: where
    PYTHONDONTWRITEBYTECODE is set, every ``cablebot`` command a test runs in a child process
    would otherwise compile the modules it imports again (a fifth of a short command's time)."""
    if not hasattr(config, "workerinput"):
        import compileall

        compileall.compile_dir(Path(__file__).resolve().parents[1] / "cablebot", quiet=1)


@pytest.fixture(scope="session", autouse=True)
def plain_output():
    """cablebot's stderr without terminal styling, for the whole session (undone at its end)."""
    patch = pytest.MonkeyPatch()
    patch.delenv("FORCE_COLOR", raising=False)  # Rich would colour cablebot's own stderr lines
    yield
    patch.undo()
