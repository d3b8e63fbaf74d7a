"""A panel of curves against an input (a pull, a waypoint): the hysteresis figure's and the
track figure's, drawn one way."""

from __future__ import annotations

import numpy as np

from .style import FigureStyle, nice_ticks
from .text import length_unit, set_length_axis, set_scaled_axis


def curves_panel(ax, curves, x_label: str, y_name: str, unit: str, style: FigureStyle, length_in: float) -> None:
    """Draw each curve, name both axes and give the x axis ticks that fit ``length_in``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    curves : list of (x, y, colour, line style, label)
        x and y array_like of one length; label None for no legend entry.
    x_label : str
    y_name : str
        What y is, without its unit ("tip deflection", "motor tension").
    unit : str
        "mm" (ticks in the unit that keeps them short: ``text.length_unit``) or another unit
        (scaled by a power of ten when far from 1: ``text.set_scaled_axis``).
    style : FigureStyle
    length_in : float
        The x axis's length about, inches.
    """
    values = np.concatenate([np.asarray(y, float).ravel() for _x, y, *_ in curves] or [np.zeros(1)])
    if unit == "mm":
        set_length_axis(ax.yaxis, y_name, *length_unit(float(np.ptp(values))))
    else:
        set_scaled_axis(ax.yaxis, y_name, unit, values)
    for x, y, colour, line, label in curves:
        ax.plot(x, y, color=colour, ls=line, lw=style.lw(1.6), label=label)
    ax.set_xlabel(x_label)
    ax.grid(True, alpha=0.5)
    nice_ticks(ax, length_in, "x", style)
