"""Sweep figures: the tip's path with pull marks beside the tip deflection and bend, and the
robot bending through the sweep as an animation (GIF, or MP4 through ffmpeg)."""

from __future__ import annotations

import shutil

import numpy as np

from ..errors import InputError
from .artists import draw_shape
from .panels import data_bounds
from .profiles import disk_radius, shape_points
from .space3d import fit_3d, in_place_of, natural_aspect, setup_3d, slot_rect, turned_view
from .style import (
    PULL_STOPS,
    SCREEN_HEIGHT_IN,
    UNPULLED,
    FigureStyle,
    drawing,
    new_figure,
    nice_ticks,
    pull_cmap,
    save,
    wrap,
)
from .text import length_unit, set_length_axis, text_width_in, wrap_lines

#: Animation formats by suffix.
ANIMATION_FORMATS = ("gif", "mp4")
_FPS = 15


def _pull_marks(pulls_mm: np.ndarray, count: int) -> np.ndarray:
    """Round pulls inside the sweep, about ``count`` of them (0, 5, 10 ... mm)."""
    from matplotlib.ticker import MaxNLocator

    marks = MaxNLocator(nbins=count, steps=[1, 2, 2.5, 5, 10]).tick_values(pulls_mm[0], pulls_mm[-1])
    return marks[(marks >= pulls_mm[0] - 1e-9) & (marks <= pulls_mm[-1] + 1e-9)]


def sweep_figure(
    pulls_mm,
    tips,
    deflection_mm,
    tip_bend_deg,
    title: str,
    path,
    *,
    style: FigureStyle | None = None,
    fmt: str = "png",
    x_label: str = "pull (mm)",
):
    """Write the sweep figure: the tip's path in 3D, and the tip deflection and bend against the pull.

    The round pulls are marked along the path (true proportions) and on both curves.

    Parameters
    ----------
    pulls_mm : array_like, shape (P,)
        Ascending, mm.
    tips : array_like, shape (P, 3)
        mm.
    deflection_mm : array_like, shape (P,)
    tip_bend_deg : array_like, shape (P,)
    title : str
    path : str, pathlib.Path or binary file object
    style : FigureStyle, optional
    fmt : str, optional
        png, pdf or svg.
    x_label : str, optional
        What ``pulls_mm`` are (a table's rows: "row").

    Returns
    -------
    matplotlib.figure.Figure
        Already saved.
    """
    style = style or FigureStyle()
    pulls, tips = np.asarray(pulls_mm, float), np.asarray(tips, float)
    column = style.size == "column"
    low, high = data_bounds([tips])
    unit = length_unit(float(np.max(high - low)))
    style = turned_view(style, tips)
    with drawing(style):
        width = style.width_in
        aspect = natural_aspect(low, high, style, unit)
        if column:
            # the 3D tip path over [deflection | bend]: beside the curves a column's 3D view is
            # about an inch wide, and a flat path (one cable's, in its plane) a sliver with one tick
            path_in = float(np.clip(0.8 * (width - 1.0) / aspect, 1.5, 3.0))
            fig = new_figure(style, path_in + 2.0)
            grid = fig.add_gridspec(2, 2, height_ratios=[path_in, 1.6])
            slot = fig.add_subplot(grid[0, :])
            axes = [fig.add_subplot(grid[1, 0]), fig.add_subplot(grid[1, 1])]
            share = 0.5
        else:
            # [3D tip path | deflection over bend]: the 3D view's share of the width from its
            # drawn proportions (a tall path a narrow share), so neither side is left empty; the
            # slot is about 0.85 of the height beside the colour bar, which with the layout
            # takes about 1.2 in of its width
            height = 0.5 * width if style.print else SCREEN_HEIGHT_IN
            share = float(np.clip((aspect * 0.85 * height + 1.2) / width, 0.34, 0.62))
            fig = new_figure(style, height)
            grid = fig.add_gridspec(2, 2, width_ratios=[share, 1 - share])
            slot = fig.add_subplot(grid[:, 0])
            axes = [fig.add_subplot(grid[0, 1]), fig.add_subplot(grid[1, 1])]
            axes[0].sharex(axes[1])
            axes[0].tick_params(labelbottom=False)
        slot.set_axis_off()  # the 3D view's place: laid out as a plain panel, then given to it
        slot.set_title("tip path, pulls marked" if x_label == "pull (mm)" else f"tip path, {x_label}s marked")
        from matplotlib.cm import ScalarMappable
        from matplotlib.colors import Normalize

        marks = _pull_marks(pulls, 5 if column else 8) if len(pulls) > 1 else pulls
        colour_of = ScalarMappable(Normalize(pulls[0], max(pulls[-1], pulls[0] + 1e-9)), pull_cmap())
        colours = colour_of.to_rgba(marks)
        # the marks' key is a colour bar beside the path, not text beside the marks (which would
        # meet the tick labels)
        bar = fig.colorbar(
            colour_of,
            ax=slot,
            location="right",
            shrink=0.8,
            aspect=25,
            label=x_label,
            pad=0.02,
        )
        set_length_axis(axes[0].yaxis, "tip deflection", *length_unit(float(np.ptp(deflection_mm))))
        axes[1].set_ylabel("tip bend (deg)")
        for ax, values in ((axes[0], deflection_mm), (axes[1], tip_bend_deg)):
            ax.plot(pulls, values, color=PULL_STOPS[1], lw=style.lw(1.6), zorder=1)
            ax.scatter(marks, np.interp(marks, pulls, values), color=colours, s=style.marker(5.0), zorder=3)
            ax.grid(True, alpha=0.5)
            nice_ticks(ax, 0.8 * (1 - share) * width, "x", style)
        for ax in axes if column else axes[1:]:
            ax.set_xlabel(x_label)
        shown_title = style.title_for(title)
        if shown_title.strip():
            fig.suptitle(wrap(shown_title, style))
        fig.draw_without_rendering()  # the layout, then frozen: the 3D view takes the slot's place
        fig.set_layout_engine(None)  # none left: saving draws once, with no layout draw first
        # the colour bar's ticks thinned by their measured widths, like every axis's
        bar.set_ticks(marks)
        box = bar.ax.get_position().transformed(fig.transFigure).transformed(fig.dpi_scale_trans.inverted())
        nice_ticks(bar.ax, box.height, "y", style, vertical=True)
        ax3 = in_place_of(fig, slot)
        ax3.plot(*tips.T, color=UNPULLED, lw=style.lw(2.0), zorder=1)
        where = np.stack([np.interp(marks, pulls, tips[:, k]) for k in range(3)], axis=1)
        ax3.scatter(*where.T, color=colours, s=style.marker(5.0), depthshade=False, zorder=3)
        setup_3d(ax3, low, high, style, unit)
        x, y, w, h = slot_rect(fig, slot)
        # an em clear of the deflection's label beside it, or of the curves' titles under it
        em = style.font_pt / 72
        fit_3d(ax3, (x, y + em, w, h - em) if column else (x, y, w - 1.2 * em, h), style)
        save(fig, path, fmt, style, title=title)
    return fig


def animation_format(path) -> str:
    """gif or mp4, from the file's suffix.

    Parameters
    ----------
    path : str or pathlib.Path

    Returns
    -------
    str

    Raises
    ------
    InputError
        Any other suffix.
    """
    from .style import figure_format

    return figure_format(path, ANIMATION_FORMATS, field="animation")


def check_animation_writer(path, fmt: str) -> None:
    """Refuse an animation whose writer program is missing (ffmpeg for .mp4).

    Checked after the size checks, so that a run refused for its size says so on any machine.

    Parameters
    ----------
    path : str or pathlib.Path
    fmt : str
        As ``animation_format`` gives.

    Raises
    ------
    InputError
        mp4 without ffmpeg on the PATH.
    """
    if fmt == "mp4" and shutil.which("ffmpeg") is None:
        raise InputError(
            f"{path}: writing .mp4 needs ffmpeg on the PATH, which has none; write a .gif instead",
            field="animation",
        )


def frame_indices(count: int, frames: int) -> np.ndarray:
    """At most ``frames`` indices of a sweep of ``count`` pulls, evenly spread, first and last included.

    Parameters
    ----------
    count : int
    frames : int

    Returns
    -------
    numpy.ndarray of int, shape (F,)

    Raises
    ------
    InputError
        ``frames`` < 1.
    """
    from ..measure.compare import evenly

    if frames < 1:
        raise InputError(f"{frames} frames: give at least 1", field="frames")
    return evenly(count, frames)


def animate_sweep(
    shapes, pulls_mm, title: str, path, *, style: FigureStyle | None = None, fmt: str = "gif", progress=None
) -> int:
    """Write an animation of the robot through a sweep, one frame per shape.

    Fixed axes hold every frame, the unpulled robot in light grey behind, the pull in the top
    left corner (the title wrapped clear of it).

    Parameters
    ----------
    shapes : list of profiles
        Ascending pulls.
    pulls_mm : sequence of float
        Their pulls, mm.
    title : str
    path : str, pathlib.Path or binary file object
    style : FigureStyle, optional
    fmt : str, optional
        gif (matplotlib's Pillow writer) or mp4 (ffmpeg).
    progress : callable, optional
        ``progress(done, total)`` after every frame.

    Returns
    -------
    int
        The number of frames.
    """
    import tempfile
    from pathlib import Path

    if not hasattr(path, "write"):
        return _animate(shapes, pulls_mm, title, Path(path), style, fmt, progress)
    # the writers (and ffmpeg) want a file name with the format's suffix: a scratch file
    with tempfile.TemporaryDirectory(prefix="cablebot-") as scratch:
        name = Path(scratch) / f"animation.{fmt}"
        count = _animate(shapes, pulls_mm, title, name, style, fmt, progress)
        path.write(name.read_bytes())
    return count


def _animate(shapes, pulls_mm, title: str, path, style, fmt: str, progress) -> int:
    from matplotlib.animation import FFMpegWriter, PillowWriter

    from .artists import hole_marks, legend_handles
    from .panels import Panels

    style = style or FigureStyle()
    robot = shapes[0].robot
    radius = disk_radius(robot)
    with drawing(style):
        straight = _straight(robot)
        low, high = data_bounds(shape_points([*shapes, straight], radius, style))
        marks = hole_marks(shapes, style)
        handles = legend_handles([(UNPULLED, "unpulled", True)], style, shapes[0], radius, holes=bool(marks[0]))
        # the same layout as a profile figure: a tall robot's 3D view alone would use a third
        # of a 16:10 frame; the projections and the legend take the rest
        # the title, centred, wrapped clear of the pull in the top left corner (its widest text)
        em = style.font_pt / 72
        corner_in = max(text_width_in(_pull_text(p), style.font_pt + 1) for p in pulls_mm)
        title = style.title_for(title)
        title = "\n".join(wrap_lines(title, style.font_pt + 1, style.width_in - 2 * (corner_in + 1.5 * em)))
        panels = Panels(style, low, high, title, handles, tips=[s.points[-1] for s in shapes])
        fig = panels.fig
        for ax, view in panels.each():
            draw_shape(ax, view, straight, UNPULLED, style, radius, faded=True)
        corner = fig.text(
            0.5 * em / style.width_in,
            panels.title.get_position()[1] if panels.title else 1 - 0.35 * em / fig.get_size_inches()[1],
            "",
            va="top",
            ha="left",
            fontsize=style.font_pt + 1,
        )
        # the robot darkens along the pull palette as the sweep goes on
        span = max(float(pulls_mm[-1]) - float(pulls_mm[0]), 1e-12)
        cmap = pull_cmap()
        # x264 takes even frame sizes only: ffmpeg pads a pixel where the figure's size is odd
        pad = ["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-pix_fmt", "yuv420p"]
        writer = PillowWriter(fps=_FPS) if fmt == "gif" else FFMpegWriter(fps=_FPS, codec="libx264", extra_args=pad)
        with writer.saving(fig, str(path), style.resolution):
            for k, (shape, pull) in enumerate(zip(shapes, pulls_mm, strict=True)):
                before = {ax: set(ax.lines) | set(ax.collections) for ax, _ in panels.each()}
                for ax, view in panels.each():
                    colour = cmap((float(pull) - float(pulls_mm[0])) / span)
                    draw_shape(ax, view, shape, colour, style, radius, marks=marks)
                corner.set_text(_pull_text(pull))
                writer.grab_frame()
                if progress is not None:  # the frame still drawn: a caller may look at it
                    progress(k + 1, len(shapes))
                for ax, drawn in before.items():
                    for artist in (set(ax.lines) | set(ax.collections)) - drawn:
                        artist.remove()
    return len(shapes)


def _pull_text(pull) -> str:
    return f"pull {float(pull):.2f} mm"


def _straight(robot):
    """The unpulled robot's backbone and disks (no cable: its holes depend on the routing)."""
    from ..api.shape import Shape

    z = np.concatenate([[0.0], np.cumsum(robot.segment_lengths_mm)])
    points = np.column_stack([np.zeros_like(z), np.zeros_like(z), z])
    frames = np.broadcast_to(np.eye(3), (len(z), 3, 3))
    return Shape(model="kinematic", robot=robot, points=points, frames=frames, holes={}, cables={}, pulls_mm={})
