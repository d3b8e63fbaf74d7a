"""The hysteresis figure of a there-and-back sweep with friction (``sweep --return``): the tip
deflection and the motor's tension against the pull, the loading branch out and the
unloading branch back, arrows along each."""

from __future__ import annotations

import numpy as np

from .curves import curves_panel
from .style import PULL_STOPS, FigureStyle, drawing, new_figure, save, wrap

#: The branches' colours and lines: loading dark blue, unloading light blue dashed.
_BRANCHES = {"loading": (PULL_STOPS[2], "-"), "unloading": (PULL_STOPS[0], "--")}


def hysteresis_figure(
    pulls_mm,
    deflection_mm,
    tension,
    branches,
    tension_unit: str,
    title: str,
    path,
    *,
    style: FigureStyle | None = None,
    fmt: str = "png",
):
    """Write the hysteresis figure: tip deflection and motor tension against the pull, one line per branch.

    Arrows point in the direction of travel.

    Parameters
    ----------
    pulls_mm, deflection_mm, tension : array_like, shape (P,)
        In sweep order (out, then back); mm, mm, ``tension_unit``.
    branches : array_like of str, shape (P,)
        "loading" or "unloading".
    tension_unit : str
        "N" or "EI/mm^2".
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
    style = style or FigureStyle()
    pulls, branches = np.asarray(pulls_mm, float), np.asarray(branches)
    column = style.size == "column"
    with drawing(style):
        fig = new_figure(style, 2.3 if column else 0.32 * style.width_in)
        axes = fig.subplots(1, 2)
        for ax, values, name, unit in (
            (axes[0], np.asarray(deflection_mm, float), "tip deflection", "mm"),
            (axes[1], np.asarray(tension, float), "motor tension", tension_unit),
        ):
            curves = []
            for branch, (colour, line) in _BRANCHES.items():
                picked = np.flatnonzero(branches == branch)
                if not len(picked):
                    continue
                if branch == "unloading" and picked[0] > 0:  # from where loading stopped: the jump at the reversal
                    picked = np.concatenate([[picked[0] - 1], picked])
                curves.append((pulls[picked], values[picked], colour, line, branch))
            curves_panel(ax, curves, "pull (mm)", name, unit, style, 0.4 * style.width_in)
            for x, y, colour, _line, _label in curves:
                if len(x) > 2:  # an arrow head 40% along the branch, pointing the way the sweep went
                    k = min(len(x) - 2, 4 * len(x) // 10)
                    ax.annotate(
                        "",
                        xy=(x[k] + 0.01 * (x[k + 1] - x[k]), y[k] + 0.01 * (y[k + 1] - y[k])),
                        xytext=(x[k], y[k]),
                        arrowprops={"arrowstyle": "-|>", "color": colour, "lw": 0, "mutation_scale": 16 * style.scale},
                    )
        axes[0].legend(loc="upper left")
        shown_title = style.title_for(f"{title}: friction hysteresis")
        if shown_title.strip():
            fig.suptitle(wrap(shown_title, style))
        save(fig, path, fmt, style)
    return fig
