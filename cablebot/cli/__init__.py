"""The command line: parse, call the library, write files; errors become one line and an exit code.

The commands live by group: ``shape`` (solve, info, plot), ``sweep``, ``measurement`` (compare,
contrast), ``calibrate``, ``inverse`` (reach, design, track), ``study`` (tolerance, workspace)
and ``init``; ``common`` holds the app (a Click group), the shared options and the error
handling.
"""

from __future__ import annotations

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


def main() -> None:
    """Entry point of the ``cablebot`` command."""
    app(prog_name="cablebot")
