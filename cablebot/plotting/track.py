"""The figure of ``track``: the path and the tips reached (3D), and the inputs against the
waypoint, unreached waypoints marked."""

from __future__ import annotations

import numpy as np

from .style import PULL_STOPS, FigureStyle, drawing, new_figure, save, wrap


def track_figure(
    targets, tips, inputs, names, unit: str, reached, title: str, path, *, style: FigureStyle | None = None,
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
    unit : str
        "N" or "mm".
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
    from matplotlib.ticker import MaxNLocator

    style = style or FigureStyle()
    targets, tips = np.asarray(targets, float), np.asarray(tips, float)
    inputs, reached = np.asarray(inputs, float), np.asarray(reached, bool)
    column = style.size == "column"
    waypoints = np.arange(1, len(targets) + 1)
    with drawing(style):
        fig = new_figure(style, 5.2 if column else 0.36 * style.width_in)
        grid = fig.add_gridspec(2, 1, height_ratios=[1.5, 1]) if column else fig.add_gridspec(1, 2)
        space = fig.add_subplot(grid[0], projection="3d")
        chart = fig.add_subplot(grid[1])
        space.plot(*targets.T, color="0.55", lw=style.lw(1.2), ls="--", label="path")
        space.scatter(*tips[reached].T, color=PULL_STOPS[2], s=style.marker(6.0), label="tip reached", depthshade=False)
        if (~reached).any():
            space.scatter(
                *tips[~reached].T, color="tab:red", marker="x", s=style.marker(14.0), label="closest (unreached)"
            )
        span = np.ptp(np.concatenate([targets, tips]), axis=0)
        # a slender path is shown thicker than it is: each axis at least a third of the longest
        space.set_box_aspect(np.maximum(span, max(float(span.max()), 1e-9) / 3))
        for axis in (space.xaxis, space.yaxis, space.zaxis):
            axis.set_major_locator(MaxNLocator(3 if column else 4))
        space.set_xlabel("x (mm)")
        space.set_ylabel("y (mm)")
        space.set_zlabel("z (mm)")
        space.legend(loc="upper left", fontsize="small")
        colours = colormaps["tab10"]
        for k, name in enumerate(names):
            chart.plot(waypoints, inputs[:, k], color=colours(k % 10), lw=style.lw(1.4), label=name)
        for w in waypoints[~reached]:
            chart.axvline(w, color="tab:red", lw=style.lw(0.8), ls=":")
        chart.set_xlabel("waypoint")
        chart.set_ylabel("tension (N)" if unit == "N" else "pull (mm)")
        chart.grid(True, alpha=0.5)
        chart.legend(loc="best", fontsize="small")
        shown_title = style.title_for(f"{title}: track")
        if shown_title.strip():
            fig.suptitle(wrap(shown_title, style))
        save(fig, path, fmt, style)
    return fig
