"""The figure of ``track``: the path and the tips reached (3D), and the inputs against the
waypoint, unreached waypoints marked."""

from __future__ import annotations

import numpy as np

from .curves import curves_panel
from .panels import data_bounds
from .space3d import fit_3d, in_place_of, natural_aspect, setup_3d, slot_rect, turned_view
from .style import ERROR, PULL_STOPS, UNPULLED, FigureStyle, drawing, new_figure, save, wrap
from .text import length_unit


def track_figure(
    targets, tips, inputs, names, unit_in: str, reached, title: str, path, *, style: FigureStyle | None = None,
    fmt: str = "png",
):  # fmt: skip
    """Write the track figure: path and reached tips in 3D, and each input against the waypoint.

    Parameters
    ----------
    targets, tips : array_like, shape (W, 3)
        The waypoints and the tips reached, mm.
    inputs : array_like, shape (W, m)
        Each waypoint's inputs, ``unit``.
    names : list of str
        The inputs' cables.
    unit_in : str
        The inputs' unit: "N" or "mm".
    reached : array_like of bool, shape (W,)
    title : str
    path : str, pathlib.Path or binary file object
    style : FigureStyle, optional
    fmt : str, optional
        png, pdf or svg.

    Returns
    -------
    matplotlib.figure.Figure
        Already saved.
    """
    from matplotlib import colormaps
    from matplotlib.lines import Line2D

    style = style or FigureStyle()
    targets, tips = np.asarray(targets, float), np.asarray(tips, float)
    inputs, reached = np.asarray(inputs, float), np.asarray(reached, bool)
    column = style.size == "column"
    waypoints = np.arange(1, len(targets) + 1)
    low, high = data_bounds([targets, tips])
    unit = length_unit(float(np.max(high - low)))
    style = turned_view(style, np.concatenate([targets, tips]))
    with drawing(style):
        if column:  # the path over the chart, as high as its drawn proportions ask (a flat path low)
            path_in = float(np.clip(0.8 * (style.width_in - 0.6) / natural_aspect(low, high, style, unit), 1.5, 3.0))
            fig = new_figure(style, path_in + 2.4)
            grid = fig.add_gridspec(2, 1, height_ratios=[path_in + 0.4, 2.0])
        else:
            fig = new_figure(style, 0.36 * style.width_in)
            grid = fig.add_gridspec(1, 2)
        # the 3D view's place: laid out as a plain panel (its legend above it), then given to it
        slot = fig.add_subplot(grid[0])
        slot.set_axis_off()
        chart = fig.add_subplot(grid[1])
        looks = [
            Line2D([], [], color=UNPULLED, lw=style.lw(1.2), ls="--", label="path"),
            Line2D([], [], color=PULL_STOPS[2], marker="o", ms=6.0 * style.scale, lw=0, label="tip reached"),
        ]
        if (~reached).any():
            looks.append(
                Line2D([], [], color=ERROR, marker="x", ms=8.0 * style.scale, lw=0, label="closest (unreached)")
            )
        slot.legend(handles=looks, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=len(looks), borderaxespad=0.2)
        colours = colormaps["tab10"]
        curves = [(waypoints, inputs[:, k], colours(k % 10), "-", name) for k, name in enumerate(names)]
        width = style.width_in if column else style.width_in / 2
        curves_panel(chart, curves, "waypoint", "tension" if unit_in == "N" else "pull", unit_in, style, 0.8 * width)
        for w in waypoints[~reached]:
            chart.axvline(w, color=ERROR, lw=style.lw(0.8), ls=":")
        chart.legend(loc="best")
        shown_title = style.title_for(f"{title}: track")
        if shown_title.strip():
            fig.suptitle(wrap(shown_title, style))
        fig.draw_without_rendering()  # the layout, then frozen: the 3D view takes the slot's place
        fig.set_layout_engine(None)
        space = in_place_of(fig, slot)
        space.plot(*targets.T, color=UNPULLED, lw=style.lw(1.2), ls="--")
        space.scatter(*tips[reached].T, color=PULL_STOPS[2], s=style.marker(6.0), depthshade=False)
        if (~reached).any():
            space.scatter(*tips[~reached].T, color=ERROR, marker="x", s=style.marker(8.0), depthshade=False)
        setup_3d(space, low, high, style, unit)
        fit_3d(space, slot_rect(fig, slot), style)
        save(fig, path, fmt, style, title=title)
    return fig
