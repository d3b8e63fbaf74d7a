"""What the commands that draw share: the figure options (size, resolution, 3D view, disks) and
where a figure goes. A folder command's figure is one file of its set (``--figure NAME``), or
its own file elsewhere when the name has a folder part (``--figure paper/fig3.pdf``)."""

from __future__ import annotations

from contextlib import contextmanager
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer


class Size(StrEnum):
    column = "column"
    page = "page"
    screen = "screen"


SizeOpt = Annotated[Size, typer.Option("--size", help="Figure size: column (3.5 in wide), page (7.16 in) or "
                                                      "screen (1920 x 1200 px); text sized for it.")]
DpiOpt = Annotated[float | None, typer.Option("--dpi", metavar="DPI", min=10, max=2400, show_default=False,
                                              help="Resolution of PNG figures and animations (default 300 for "
                                                   "column and page, 120 for screen).")]
ViewOpt = Annotated[tuple[float, float] | None, typer.Option("--view", metavar="ELEV AZIM", show_default=False,
                                                             help="3D view: elevation and azimuth, degrees "
                                                                  "(default 18 -60).")]
NoDisksOpt = Annotated[bool, typer.Option("--no-disks", help="Leave the disks out (crowded figures).")]


def figure_opt(default: str):
    """The --figure option of a folder command whose figure is DIR/``default``."""
    return Annotated[Path | None, typer.Option(
        "--figure", metavar="FILE", show_default=False,
        help=f"The figure: .png, .pdf or .svg; a name goes into DIR (default {default}), a path is written "
             "where it says.")]


def figure_style(size: Size, dpi: float | None, view, no_disks: bool):
    """The plotting layer's FigureStyle from the figure options."""
    from ..plotting import FigureStyle
    return FigureStyle(size=str(size), dpi=dpi, view=tuple(view) if view else (18.0, -60.0), disks=not no_disks)


class FigureTarget:
    """Where a folder command's figure goes, checked before any work: ``name`` in the folder's
    set, or ``path`` (its own file) when what was given has a folder part. ``fmt`` from the suffix."""

    def __init__(self, given: Path | None, default: str, formats=None, option: str = "--figure",
                 inputs=()) -> None:
        from ..output import file_target
        from ..plotting import FIGURE_FORMATS, figure_format

        given = Path(given or default)
        self.fmt = figure_format(given, formats or FIGURE_FORMATS, field=f"option {option}")
        self.inputs = list(inputs)
        self.inside = given.parent == Path(".")
        self.name, self.path = (given.name, None) if self.inside else (None, given)
        if not self.inside:
            file_target(given, self.inputs)

    def owned(self) -> tuple[str, ...]:
        """The folder's file it adds to the set (none when written elsewhere)."""
        return (self.name,) if self.inside else ()

    @contextmanager
    def open(self, out):
        """A binary file for the figure: in the set being built (``out``), or its own file."""
        from ..output import open_output

        with (out.open(self.name, binary=True) if self.inside else
              open_output(self.path, binary=True, inputs=self.inputs)) as f:
            yield f

    def shown(self, folder: Path) -> str:
        return str(folder / self.name) if self.inside else str(self.path)
