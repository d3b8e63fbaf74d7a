"""What every test runs under, set in this one place.

Typer's help and errors are plain text: ``_TYPER_FORCE_DISABLE_TERMINAL`` (Typer reads it once,
when ``typer.rich_utils`` is imported, so its flag is set too, whichever test imported Typer
first), and a FORCE_COLOR from the caller's environment removed (Rich would colour cablebot's own
stderr), for the session and undone after it; commands run in child processes inherit both.
"""

import pytest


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
