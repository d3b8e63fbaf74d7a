"""What every test runs under, set in this one place.

Typer's help and errors are plain text: ``_TYPER_FORCE_DISABLE_TERMINAL`` (Typer reads it once,
when ``typer.rich_utils`` is imported, so its flag is set too, whichever test imported Typer
first), and a FORCE_COLOR from the caller's environment removed (Rich would colour cablebot's own
stderr), for the session and undone after it; commands run in child processes inherit both.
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
def plain_typer_output():
    """Typer's output without terminal styling, for the whole session (undone at its end)."""
    import typer.rich_utils

    patch = pytest.MonkeyPatch()
    patch.setenv("_TYPER_FORCE_DISABLE_TERMINAL", "1")
    patch.setattr(typer.rich_utils, "FORCE_TERMINAL", False)
    patch.delenv("FORCE_COLOR", raising=False)  # Rich would colour cablebot's own stderr lines
    yield
    patch.undo()
