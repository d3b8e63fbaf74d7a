"""Shapes drawn onto axes the caller made: a figure composed with panels of its own."""

from __future__ import annotations

import numpy as np

from .artists import draw_shape, hole_marks, legend_handles
from .labels3d import AXIS
from .panels import data_bounds
from .profiles import disk_radius, shape_points, shape_styles
from .style import FigureStyle
from .text import length_unit, set_length_axis

#: The projections a 2D axes can show: (horizontal, vertical) axis indices.
PROJECTIONS = {"xz": (0, 2), "yz": (1, 2), "xy": (0, 1)}


def draw(
    shapes,
    ax,
    *,
    view: str = "xz",
    style: FigureStyle | None = None,
    labels: list[str] | None = None,
    legend: bool = True,
) -> list:
    """Draw shapes onto a matplotlib axes: a 3D one as the 3D view, a 2D one as a projection.

    The same look as ``cablebot plot``: the unpulled robot light grey, the pulls from light
    blue to dark purple, cables by section, the driven cables' holes marked. The axes get
    the data's limits at true proportions and axis labels with units; its size, ticks and
    title stay the caller's.

    Parameters
    ----------
    shapes : api.Shape, or a sequence of them (api.Shapes)
        Ascending pulls; a shape at zero pull is drawn as the unpulled robot.
    ax : matplotlib.axes.Axes or mpl_toolkits.mplot3d.Axes3D
    view : str, optional
        A 2D axes' projection: "xz", "yz" or "xy" (a 3D axes ignores it).
    style : FigureStyle, optional
        Line widths follow its font (default: the page preset's, 8 pt); disks and holes.
    labels : list of str, optional
        Legend text of each shape.
    legend : bool, optional
        Add the legend to ``ax``.

    Returns
    -------
    list of matplotlib.lines.Line2D
        The legend's entries (for a legend placed elsewhere).

    Raises
    ------
    ValueError
        An unknown ``view``, or no shape.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> spec = cablebot.load("routings/paper_mixed.yaml")           # doctest: +SKIP
    >>> fig = Figure(figsize=(7, 3))                                 # doctest: +SKIP
    >>> ax = fig.add_subplot(1, 2, 1)                                # doctest: +SKIP
    >>> cablebot.plotting.draw(spec.sweep([0, 10]), ax, view="xz")   # doctest: +SKIP
    """
    from ..api.shape import Shape

    shapes = [shapes] if isinstance(shapes, Shape) else list(shapes)
    if not shapes:
        raise ValueError("no shape to draw")
    three_d = getattr(ax, "name", "") == "3d"
    if not three_d and view not in PROJECTIONS:
        raise ValueError(f"{view!r} is not a projection: use one of {', '.join(PROJECTIONS)}")
    style = style or FigureStyle(size="page")
    radius = disk_radius(shapes[0].robot)
    styles = shape_styles(shapes, labels)
    marks = hole_marks(shapes, style)
    low, high = data_bounds(shape_points(shapes, radius, style))
    unit = length_unit(float(np.max(high - low)))
    picked = None if three_d else PROJECTIONS[view]
    for shape, (colour, _label, faded) in zip(shapes, styles, strict=True):
        draw_shape(ax, picked, shape, colour, style, radius, faded=faded, marks=marks)
    if three_d:
        for k, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
            setter(low[k], high[k])
        ax.set_box_aspect(np.maximum(high - low, 1e-9) / float(np.max(high - low)))
        for name in AXIS:
            set_length_axis(getattr(ax, f"{name}axis"), name, *unit)
    else:
        i, j = picked  # type: ignore[misc]
        # one scale on both axes: the limits widened to the axes' shape (never the box shrunk)
        ax.update_datalim([(low[i], low[j]), (high[i], high[j])])
        ax.set_aspect("equal", adjustable="datalim")
        ax.autoscale_view()
        set_length_axis(ax.xaxis, AXIS[i], *unit)
        set_length_axis(ax.yaxis, AXIS[j], *unit)
    handles = legend_handles(styles, style, shapes[0], radius, holes=bool(marks[0]))
    if legend:
        ax.legend(handles=handles, fontsize=style.font_pt)
    return handles
