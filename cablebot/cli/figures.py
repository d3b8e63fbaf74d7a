"""What the commands that draw share: the figure options (size, resolution, 3D view, disks) and
where a figure goes. A folder command's figure is one file of its set (``--figure NAME``), or
its own file elsewhere when the name has a folder part (``--figure paper/fig3.pdf``)."""

from __future__ import annotations

from contextlib import contextmanager
from enum import StrEnum
from pathlib import Path

import click

from ..errors import InputError
from .common import Number, positive_int, strict_float


class Size(StrEnum):
    column = "column"
    page = "page"
    screen = "screen"


size_option = click.option(
    "--size",
    type=click.Choice(Size),
    default=Size.screen,
    help="Figure size: column (3.5 in wide), page (7.16 in) or screen (1920 x 1200 px); text sized for it.",
)
dpi_option = click.option(
    "--dpi",
    metavar="DPI",
    type=Number(float, 10, 2400),
    help="Resolution of PNG figures and animations (default 300 for column and page, 120 for screen).",
)
view_option = click.option(
    "--view",
    metavar="ELEV AZIM",
    nargs=2,
    type=strict_float,
    help="3D view: elevation and azimuth, degrees (default 18 -60, turned across the bend when the robot bends "
    "along the line of sight).",
)
no_disks_option = click.option("--no-disks", is_flag=True, help="Leave the disks out (crowded figures).")
no_holes_option = click.option(
    "--no-holes", is_flag=True, help="Mark no cable holes (by default the pulled or tensioned cables' are marked)."
)
title_option = click.option(
    "--title",
    metavar="TEXT",
    help="The figure's title (default: the routing's name; on screen its description under it).",
)
no_title_option = click.option("--no-title", is_flag=True, help="Draw no title (a paper's caption says it).")
panels_option = click.option(
    "--panels",
    metavar="LIST",
    help="The panels to draw, comma-separated, from 3d,xz,yz,xy (default all four); one or some are laid "
    "out in a row at the size (--panels xz --size column: 3.5 x about 3 in).",
)
exaggerate_option = click.option(
    "--exaggerate",
    metavar="K",
    type=Number(float, 1, 1e6),
    help="Draw the error vectors K times their length, said in the legend (default: enlarged to about 5% "
    "of the figure when the errors are under 2%).",
)
height_option = click.option(
    "--height",
    metavar="IN",
    type=Number(float, 0.5, 100),
    help="Figure height, inches (default: what the content needs at column and page, 10 at screen).",
)
plot_option = click.option(
    "--plot",
    is_flag=True,
    help="Also write a figure: the tip path with pull marks, the tip deflection and bend (DIR/sweep.png unless "
    "--figure).",
)
animate_option = click.option(
    "--animate",
    metavar="FILE",
    type=click.Path(path_type=Path),
    help="Also write an animation of the robot through the sweep: .gif, or .mp4 (needs ffmpeg); a name goes "
    "into DIR, a path is written where it says.",
)
frames_option = click.option(
    "--frames",
    metavar="N",
    type=positive_int,
    default=60,
    help="Animation: at most N frames, sampled evenly from the sweep.",
)


_STYLE = (
    size_option,
    dpi_option,
    view_option,
    no_disks_option,
    no_holes_option,
    panels_option,
    title_option,
    no_title_option,
    height_option,
)


def style_options(command):
    """The options of a figure's style (--size to --height, in that order), for a command that
    draws a full figure (``figure_style`` takes them).

    Parameters
    ----------
    command : callable

    Returns
    -------
    callable
        ``command`` with the options.
    """
    for option in reversed(_STYLE):
        command = option(command)
    return command


def figure_option(default: str):
    """The --figure option of a folder command whose figure is DIR/``default``.

    Parameters
    ----------
    default : str

    Returns
    -------
    callable
        The option's decorator (the command gets a Path, or None).
    """
    return click.option(
        "--figure",
        metavar="FILE",
        type=click.Path(path_type=Path),
        help=f"The figure: .png, .pdf or .svg; a name goes into DIR (default {default}), a path is written "
        "where it says.",
    )


def parse_panels(text: str | None) -> tuple[str, ...] | None:
    """The --panels list: names from 3d, xz, yz, xy, each at most once (None: all four).

    Parameters
    ----------
    text : str or None
        Comma-separated ("3d,xz"); "x-z" is taken for "xz".

    Returns
    -------
    tuple of str, or None

    Raises
    ------
    InputError
        An unknown or repeated name, or none.
    """
    from ..plotting.style import check_panels

    if text is None:
        return None
    return check_panels((p.strip().lower().replace("-", "") for p in text.split(",") if p.strip()), "option --panels")


def figure_style(
    size: Size,
    dpi: float | None,
    view,
    no_disks: bool,
    *,
    title: str | None = None,
    no_title: bool = False,
    panels: str | None = None,
    no_holes: bool = False,
    height: float | None = None,
):
    """The plotting layer's FigureStyle from the figure options.

    Parameters
    ----------
    size : Size
    dpi : float or None
    view : sequence of two float, or None
        Elevation and azimuth, degrees (None: 18, -60, turned across the bend if need be).
    no_disks : bool
    title, no_title, panels, no_holes, height : optional
        As for ``shaped``.

    Returns
    -------
    plotting.FigureStyle

    Raises
    ------
    InputError
        --title with --no-title, or a bad --panels list.
    """
    from ..plotting import FigureStyle

    style = FigureStyle(size=str(size), dpi=dpi, view=tuple(view) if view else None, disks=not no_disks)
    return shaped(style, title, no_title, panels, no_holes, height)


def shaped(
    style,
    title: str | None = None,
    no_title: bool = False,
    panels: str | None = None,
    no_holes: bool = False,
    height: float | None = None,
):
    """``style`` with the options that shape a figure for a paper.

    Parameters
    ----------
    style : plotting.FigureStyle
    title : str, optional
        Drawn instead of the figure's own.
    no_title : bool, optional
    panels : str, optional
        The --panels list (see ``parse_panels``).
    no_holes : bool, optional
    height : float, optional
        Inches.

    Returns
    -------
    plotting.FigureStyle

    Raises
    ------
    InputError
        --title with --no-title, or a bad --panels list.
    """
    from dataclasses import replace

    from ..plotting import PANELS

    if title is not None and no_title:
        raise InputError("--title draws a title and --no-title none: give one of them", field="option --no-title")
    return replace(
        style,
        holes=not no_holes,
        panels=parse_panels(panels) or PANELS,
        title=title,
        titled=not no_title,
        height_in=height,
    )


class FigureTarget:
    """Where a folder command's figure goes, checked before any work: ``name`` in the folder's
    set, or ``path`` (its own file) when what was given has a folder part. ``fmt`` from the suffix."""

    def __init__(self, given: Path | None, default: str, formats=None, option: str = "--figure", inputs=()) -> None:
        from ..output import file_target, name_fits
        from ..plotting import FIGURE_FORMATS, figure_format

        given = Path(given or default)
        self.field = f"option {option}"
        self.fmt = figure_format(given, formats or FIGURE_FORMATS, field=self.field)
        self.inputs = list(inputs)
        self.inside = given.parent == Path(".")
        self.name, self.path = given.name, given  # the name in the folder's set, or its own path
        if not self.inside:
            file_target(given, self.inputs, self.field)
        else:  # a name in the folder's set: a name too long is said now, naming the option
            name_fits(self.name, self.field)

    def owned(self) -> tuple[str, ...]:
        """The folder's file it adds to the set (none when written elsewhere).

        Returns
        -------
        tuple of str
        """
        return (self.name,) if self.inside else ()

    @contextmanager
    def open(self, out):
        """A binary file for the figure: in the set being built (``out``), or its own file.

        Parameters
        ----------
        out : output.folders.FolderWriter

        Yields
        ------
        binary file object
        """
        from ..output import open_output

        with (
            out.open(self.name, binary=True)
            if self.inside
            else open_output(self.path, binary=True, inputs=self.inputs, field=self.field)
        ) as f:
            yield f

    def shown(self, folder: Path) -> str:
        """The figure's path as shown to the user.

        Parameters
        ----------
        folder : pathlib.Path
            The output folder as given.

        Returns
        -------
        str
        """
        return str(folder / self.name) if self.inside else str(self.path)


def sweep_targets(plot: bool, figure, animate, inputs):
    """The sweep's figure and animation targets, checked before any work.

    Formats by suffix (ffmpeg for .mp4 is checked after the sizes).

    Parameters
    ----------
    plot : bool
    figure : pathlib.Path or None
    animate : pathlib.Path or None
    inputs : iterable of paths
        The input files, which no output may be.

    Returns
    -------
    figure, animation : FigureTarget or None
        Each None when not asked for.

    Raises
    ------
    InputError
        An unknown suffix, or a figure option given with nothing to draw.
    """
    from ..plotting import ANIMATION_FORMATS, animation_format

    drawn = FigureTarget(figure, "sweep.png", inputs=inputs) if plot or figure is not None else None
    movie = None
    if animate is not None:
        movie = FigureTarget(animate, "sweep.gif", ANIMATION_FORMATS, "--animate", inputs)
        animation_format(animate)
    drawing = None if drawn or movie else "--plot or --animate"
    refuse_unused(
        frames=None if movie else "--animate",
        size=drawing,
        view=drawing,
        no_disks=drawing,
        title=drawing,
        no_title=drawing,
        height=drawing,
        panels=None if movie else "--animate",  # the sweep figure has panels of its own
        no_holes=None if movie else "--animate",
        dpi=None if movie or (drawn and drawn.fmt == "png") else "a PNG figure or --animate",
    )
    return drawn, movie


def refuse_unused(**needs: str | None) -> None:
    """Refuse options given on the command line that this run would ignore.

    Parameters
    ----------
    **needs : str or None
        For each option (by its parameter name), what it needs when that is not asked for
        (``frames="--animate"``), or None when it is used.

    Raises
    ------
    InputError
        The first option given whose use is not asked for (field ``option --NAME``).
    """
    ctx = click.get_current_context(silent=True)
    for name, needed in needs.items():
        source = ctx.get_parameter_source(name) if ctx is not None else None
        if needed is not None and source is not None and source.name == "COMMANDLINE":
            option = "--" + name.replace("_", "-")
            raise InputError(
                f"{option} is for {needed}, which is not asked for: add {needed}, or leave {option} out",
                field=f"option {option}",
            )


def check_html(overlay: bool) -> None:
    """An HTML view needs plotly (said before any work) and draws one model.

    Parameters
    ----------
    overlay : bool
        Both models asked for.

    Raises
    ------
    InputError
        No plotly, or ``overlay``.
    """
    from ..plotting.html import plotly_module

    plotly_module()
    if overlay:
        raise InputError("the HTML view draws one model: give --model kinematic or mechanics", field="option --model")


def profiles_bytes(shapes, title: str, description: str | None, labels, overlay, style, fmt: str) -> bytes:
    """The plot command's figure, whole: an image in ``fmt``, or the HTML page.

    Parameters
    ----------
    shapes : list of profiles
    title : str
        The routing's name.
    description : str or None
        The routing's description: under the title in the HTML page and on screen, in the
        metadata of a print figure (see plotting.profiles.figure_title).
    labels : list of str or None
    overlay : list of profiles or None
        The rod's shapes, drawn dashed.
    style : plotting.FigureStyle
    fmt : str
        png, pdf, svg or html.

    Returns
    -------
    bytes
    """
    import io

    from ..plotting import html_view, profiles_figure

    if fmt == "html":
        text = title + (f"\n{description.strip()}" if description and description.strip() else "")
        return html_view(shapes, style.title_for(text), labels, disks=style.disks, view=style.view).encode()
    buffer = io.BytesIO()
    profiles_figure(
        shapes, title, buffer, style=style, fmt=fmt, labels=labels, overlay=overlay, description=description
    )
    return buffer.getvalue()


def animation(spec, pulls, frames_of, frames: int, f, fmt: str, style) -> None:
    """A sweep's animation into ``f``: at most ``frames`` shapes, evenly sampled.

    Parameters
    ----------
    spec : api.Spec
    pulls : numpy.ndarray, shape (P,)
        mm.
    frames_of : callable
        ``frames_of(indices)`` gives the shapes at those steps (a streamed sweep solves them
        again: a few dozen, not the whole sweep, are held in memory).
    frames : int
    f : binary file object
    fmt : str
        gif or mp4.
    style : plotting.FigureStyle

    Raises
    ------
    InputError
        ``frames`` < 1.
    """
    from ..plotting import animate_sweep, frame_indices
    from .common import progress

    picked = frame_indices(len(pulls), frames)
    shapes = frames_of(picked)
    with progress("drawing frames", len(picked)) as advance:
        animate_sweep(shapes, pulls[picked], spec.name or spec.stem, f, style=style, fmt=fmt, progress=advance)
