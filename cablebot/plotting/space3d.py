"""The 3D panel: true proportions, ticks that fit each axis as drawn, tick and axis labels at a
set distance from the box, and the whole of it (box and labels) fitted into a given rectangle
of the figure.

mplot3d places its labels outside the axes' rectangle, at offsets that depend on the data
ranges and the panel's size, and a layout engine does not see them. Here every distance is
measured on the (still empty) panel, placed as a draw would place it but not drawn, and
corrected: the offset of a label is linear in its pad, so one measurement puts every label
where it is wanted, whatever the size, the ranges or the view (see labels3d).
"""

from __future__ import annotations

import numpy as np

from .labels3d import AXIS, part_ticks, renderer_of, settle, shown_ticks, space_labels, ticks_for_length, upright_labels
from .style import FigureStyle

#: The 3D view unless one is given: elevation and azimuth, degrees.
DEFAULT_VIEW = (18.0, -60.0)
#: The 3D box's shortest side at least this share of its longest (the projections keep theirs).
MIN_SHARE_3D = 0.35


def _apart(a, b):
    """Degrees between two directions, [0, 180]."""
    return np.abs((np.asarray(a) - b + 180.0) % 360.0 - 180.0)


def turned_view(style: FigureStyle, points) -> FigureStyle:
    """``style`` with its 3D view: the one given, else DEFAULT_VIEW, turned when the robot bends
    nearly along the line of sight (within 35 degrees), where the bend would be hidden: then
    seen from about across the bend, from the side nearer the default, but never within 25
    degrees of looking along the x or y axis (which would be drawn as a stub, its tick labels
    and label piled on the other axis's).

    Parameters
    ----------
    style : FigureStyle
    points : array_like, shape (..., 3)
        Where the robot's tip goes, mm (the base at the origin).

    Returns
    -------
    FigureStyle
    """
    from dataclasses import replace

    if style.view is not None:
        return style
    elev, azim = DEFAULT_VIEW
    xy = np.asarray(points, float).reshape(-1, 3)[:, :2]
    xy = xy[np.isfinite(xy).all(axis=1)]
    if len(xy):
        far = xy[int(np.argmax(np.hypot(*xy.T)))]
        if np.hypot(*far) > 0:
            bend = float(np.degrees(np.arctan2(far[1], far[0])))
            if min(_apart(bend, azim), _apart(bend, azim + 180.0)) < 35.0:
                grid = np.arange(-180.0, 180.0, 5.0)
                off_axis = np.min([_apart(grid, a) for a in (0.0, 90.0, 180.0, -90.0)], axis=0)
                across = np.minimum(_apart(grid, bend + 90.0), _apart(grid, bend - 90.0))
                grid, across = grid[off_axis >= 25.0], across[off_axis >= 25.0]
                # the nearest to across the bend; of two, the nearer the default
                azim = float(grid[np.lexsort((_apart(grid, DEFAULT_VIEW[1]), across))[0]])
    return replace(style, view=(elev, azim))


def setup_3d(ax, low, high, style: FigureStyle, unit: tuple[float, str] | None = None) -> None:
    """A 3D panel at true proportions: the box aspect from the ranges (never a cube).

    Also the style's view, axis labels with units, and no background behind the panel (its
    square may reach over its rectangle's edge, see ``fit_3d``).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    low, high : array_like, shape (3,)
        Limits, mm.
    style : FigureStyle
    unit : tuple of (float, str), optional
        (mm per unit, name) of the tick labels (default: ``text.length_unit`` of the ranges).
    """
    from .text import length_unit, set_length_axis

    low, high = np.asarray(low, float), np.asarray(high, float)
    unit = unit or length_unit(float(np.max(high - low)))
    # no side of the box under MIN_SHARE_3D of its longest, about its middle: a slender robot's
    # short axes, foreshortened by the view, would hold a single tick label
    half = np.maximum((high - low) / 2, MIN_SHARE_3D / 2 * float(np.max(high - low)))
    low, high = (low + high) / 2 - half, (low + high) / 2 + half
    for k, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        setter(low[k], high[k])
    _zoom(ax, 0.85)  # < 1: the box inside the axes' square, whose edge clips the panes
    elev, azim = style.view or DEFAULT_VIEW
    ax.view_init(elev=elev, azim=azim)
    ax.patch.set_visible(False)
    for name in AXIS:
        set_length_axis(getattr(ax, f"{name}axis"), name, *unit)


def _zoom(ax, zoom: float) -> None:
    """The box aspect from the limits' ranges, drawn at ``zoom`` (kept as ``ax.cablebot_zoom``)."""
    spans = np.maximum(np.ptp(np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]), axis=1), 1e-9)
    ax.set_box_aspect(spans / spans.max(), zoom=zoom)
    ax.cablebot_zoom = zoom


def _inches(fig, box):
    return box.transformed(fig.dpi_scale_trans.inverted())


def _corners(ax) -> np.ndarray:
    """The box's 8 corners as drawn, (8, 2) display pixels."""
    from mpl_toolkits.mplot3d import proj3d  # type: ignore[import-untyped]

    lims = [ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]
    grid = np.array(np.meshgrid(*lims, indexing="ij")).reshape(3, -1)
    x, y, _ = proj3d.proj_transform(*grid, ax.get_proj())
    return ax.transData.transform(np.column_stack([x, y]))


def content_box(ax, renderer):
    """What the 3D panel draws, its box and every label (after a draw).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    renderer : matplotlib renderer
        The one that drew it.

    Returns
    -------
    matplotlib.transforms.Bbox
        Display pixels.
    """
    from matplotlib.transforms import Bbox

    boxes = [Bbox.from_extents(*_corners(ax).min(axis=0), *_corners(ax).max(axis=0))]
    for k, name in enumerate(AXIS):
        axis = getattr(ax, f"{name}axis")
        boxes += [t.label1.get_window_extent(renderer) for t in shown_ticks(ax, k)]
        if axis.label.get_text():
            boxes.append(axis.label.get_window_extent(renderer))
    return Bbox.union(boxes)


def fit_3d(ax, rect_in, style: FigureStyle, rounds: int = 1):
    """Size and place the 3D panel so that its box and every label fill ``rect_in``, centred.

    Ticks and label distances follow the size. The panel is measured without data:
    call it before drawing into the panel.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    rect_in : tuple of float
        (left, bottom, width, height), inches in the figure.
    style : FigureStyle
    rounds : int, optional
        Measure-and-correct passes (the labels do not scale with the box).

    Returns
    -------
    matplotlib.transforms.Bbox
        What the panel draws, its box and labels, inches in the figure (as ``content_box``).
    """
    fig = ax.get_figure()
    width, height = fig.get_size_inches()
    left, bottom, w, h = rect_in
    side = min(w, h)
    cx, cy = left + w / 2, bottom + h / 2

    def place():
        from matplotlib.ticker import NullLocator

        ax.set_position([(cx - side / 2) / width, (cy - side / 2) / height, side / width, side / height])
        # the axes' square clips the panes: the drawn box kept inside it (the corners are
        # projected, nothing measured)
        corners = _corners(ax)
        over = max((corners.max(axis=0) - corners.min(axis=0)) / np.array([ax.bbox.width, ax.bbox.height]))
        if over > 0.96:
            _zoom(ax, ax.cablebot_zoom * 0.94 / over)
        # where the axes are drawn, without tick labels to measure: the ticks follow from it
        for name in AXIS:
            getattr(ax, f"{name}axis").set_major_locator(NullLocator())
        settle(ax)
        upright_labels(ax)
        for k in range(3):
            ticks_for_length(ax, k, style, renderer_of(fig))
        # each step leaves the panel as last measured, or says it does not: none measured twice
        drawn = space_labels(ax, style)
        if part_ticks(ax, style, drawn):  # tick labels dropped: space the rest again
            if not space_labels(ax, style):
                settle(ax)
        return _inches(fig, content_box(ax, renderer_of(fig)))

    # the panel is measured (see labels3d.settle), never drawn: the rest of the figure costs nothing
    for k in range(rounds + 1):
        box = place()
        fits = w / box.width >= 0.995 and h / box.height >= 0.995
        # the box scales with the square, its labels do not: the square sized for the room
        # the labels leave
        corners = _corners(ax) / fig.dpi
        drawn_w, drawn_h = np.ptp(corners, axis=0)
        grow = min((w - (box.width - drawn_w)) / drawn_w, (h - (box.height - drawn_h)) / drawn_h)
        if fits and (k == rounds or grow <= 1.03):  # inside, and about filling it
            break
        side *= max(grow * 0.985, 0.1)  # and a little paper left at the rectangle's sides
        # centre what is drawn (not the axes' square) in the rectangle
        cx += left + w / 2 - (box.x0 + box.x1) / 2
        cy += bottom + h / 2 - (box.y0 + box.y1) / 2
    else:
        box = place()
    dx, dy = left + w / 2 - (box.x0 + box.x1) / 2, bottom + h / 2 - (box.y0 + box.y1) / 2
    cx, cy = cx + dx, cy + dy
    ax.set_position([(cx - side / 2) / width, (cy - side / 2) / height, side / width, side / height])
    return box.translated(dx, dy)


def natural_aspect(low, high, style: FigureStyle, unit: tuple[float, str] | None = None) -> float:
    """Width over height of a 3D panel of these limits as drawn, labels included.

    Measured on an empty panel in a scratch figure (a tenth of a second).

    Parameters
    ----------
    low, high : array_like, shape (3,)
        Limits, mm.
    style : FigureStyle
    unit : tuple of (float, str), optional
        The tick labels' unit (see ``setup_3d``).

    Returns
    -------
    float
    """
    from matplotlib.figure import Figure

    from .style import drawing

    with drawing(style):
        fig = Figure(figsize=(4, 4), dpi=72)
        ax = fig.add_axes((0.1, 0.1, 0.8, 0.8), projection="3d", computed_zorder=False)
        setup_3d(ax, low, high, style, unit)
        box = fit_3d(ax, (0.0, 0.0, 4.0, 4.0), style, rounds=0)
    return box.width / box.height


def slot_rect(fig, slot) -> tuple[float, float, float, float]:
    """A laid-out panel's rectangle below its title or the legend above it, inches.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    slot : matplotlib.axes.Axes
        The panel laid out in the 3D panel's place (see ``in_place_of``).

    Returns
    -------
    tuple of float
        (left, bottom, width, height).
    """
    renderer = renderer_of(fig)
    box = _inches(fig, slot.get_position().transformed(fig.transFigure))
    top = box.y1
    above = [t for t in (slot.title if slot.get_title() else None, slot.get_legend()) if t is not None]
    for text in above:
        top = min(top, _inches(fig, text.get_window_extent(renderer)).y0)
    return box.x0, box.y0, box.width, max(top - box.y0, 0.1)


def in_place_of(fig, slot):
    """A 3D panel where ``slot`` was laid out (its title and legend kept, above it).

    matplotlib's layout engine places a plain panel well and a 3D one badly (its labels lie
    outside its rectangle): the figure is laid out with ``slot``, the layout frozen, and the 3D
    panel put in the slot's place, to be fitted to ``slot_rect`` by ``fit_3d``.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    slot : matplotlib.axes.Axes

    Returns
    -------
    mpl_toolkits.mplot3d.Axes3D
    """
    ax3 = fig.add_axes(slot.get_position().bounds, projection="3d", computed_zorder=False)
    slot.patch.set_visible(False)
    return ax3


__all__ = [
    "DEFAULT_VIEW",
    "content_box",
    "fit_3d",
    "in_place_of",
    "natural_aspect",
    "renderer_of",
    "setup_3d",
    "slot_rect",
    "turned_view",
]
