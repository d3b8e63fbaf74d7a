"""The command line: parse, call the library, write files; errors become one line and an exit code.

The commands live by group: ``shape`` (solve, info, sweep, plot), ``measurement`` (compare,
contrast), ``calibrate`` and ``inverse`` (reach, design); ``common`` holds the app, the shared
options and the error handling.
"""

from __future__ import annotations

from typing import Annotated

import typer

from .. import __version__
from .common import app

# Importing a module registers its commands, in this order in --help.
# isort: off
from . import shape  # noqa: F401, E402
from . import sweep  # noqa: F401, E402
from . import measurement  # noqa: F401, E402
from . import calibrate  # noqa: F401, E402
from . import inverse  # noqa: F401, E402
from . import study  # noqa: F401, E402
from . import init  # noqa: F401, E402
# isort: on

__all__ = ["app", "main"]


def _version(value: bool) -> None:
    if value:
        typer.echo(f"cablebot {__version__}")
        raise typer.Exit()


@app.callback()
def _main(
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Show the version and exit.")
    ] = False,
) -> None:
    """Shape of a cable-driven continuum robot for any disk-and-hole cable routing."""


def main() -> None:
    """Entry point of the ``cablebot`` command."""
    app()
