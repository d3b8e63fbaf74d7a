"""The 3D panel: true proportions, ticks that fit each axis as drawn, tick and axis labels at a
set distance from the box, and the whole of it (box and labels) fitted into a given rectangle
of the figure.

mplot3d places its labels outside the axes' rectangle, at offsets that depend on the data
ranges and the panel's size, and a layout engine does not see them. Here every distance is
measured on the drawn figure and corrected: the offset of a label is linear in its pad, so
two draws of the (still empty) panel put every label where it is wanted, whatever the size,
the ranges or the view.
"""

from __future__ import annotations

import numpy as np

from .style import FigureStyle

_AXIS = "xyz"
#: Gaps, in em of the body font: tick labels off the box's edge, axis labels off the tick labels.
TICK_GAP, LABEL_GAP = 0.35, 0.45
# mplot3d's fixed offsets (axis3d.py): a label sits (pad + 8) or (labelpad + 21) units out.
_TICK_OFFSET, _LABEL_OFFSET = 8.0, 21.0


#: The 3D view unless one is given: elevation and azimuth, degrees.
DEFAULT_VIEW = (18.0, -60.0)


def turned_view(style: FigureStyle, points) -> FigureStyle:
    """``style`` with its 3D view: the one given, else DEFAULT_VIEW, turned when the robot bends
    nearly along the line of sight (within 35 degrees), where the bend would be hidden: then
    seen from across the bend, from the side nearer the default.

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

            def apart(a: float, b: float) -> float:
                return abs((a - b + 180.0) % 360.0 - 180.0)

            if min(apart(bend, azim), apart(bend, azim + 180.0)) < 35.0:
                sides = [(bend + 90.0 + 180.0) % 360.0 - 180.0, (bend - 90.0 + 180.0) % 360.0 - 180.0]
                azim = float(np.round(min(sides, key=lambda a: apart(a, DEFAULT_VIEW[1])) / 5.0) * 5.0)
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

    unit = unit or length_unit(float(np.max(np.asarray(high, float) - np.asarray(low, float))))
    for k, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        setter(low[k], high[k])
    _zoom(ax, 0.85)  # < 1: the box inside the axes' square, whose edge clips the panes
    elev, azim = style.view or DEFAULT_VIEW
    ax.view_init(elev=elev, azim=azim)
    ax.patch.set_visible(False)
    for name in _AXIS:
        set_length_axis(getattr(ax, f"{name}axis"), name, *unit)


def _zoom(ax, zoom: float) -> None:
    """The box aspect from the limits' ranges, drawn at ``zoom`` (kept as ``ax.cablebot_zoom``)."""
    spans = np.maximum(np.ptp(np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]), axis=1), 1e-9)
    ax.set_box_aspect(spans / spans.max(), zoom=zoom)
    ax.cablebot_zoom = zoom


def renderer_of(fig):
    """The renderer of the figure's last draw (matplotlib keeps it, with no public way to it).

    Parameters
    ----------
    fig : matplotlib.figure.Figure

    Returns
    -------
    matplotlib renderer
    """
    return fig._get_renderer()


def _inches(fig, box):
    return box.transformed(fig.dpi_scale_trans.inverted())


def _corners(ax) -> np.ndarray:
    """The box's 8 corners as drawn, (8, 2) display pixels."""
    from mpl_toolkits.mplot3d import proj3d  # type: ignore[import-untyped]

    lims = [ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]
    grid = np.array(np.meshgrid(*lims, indexing="ij")).reshape(3, -1)
    x, y, _ = proj3d.proj_transform(*grid, ax.get_proj())
    return ax.transData.transform(np.column_stack([x, y]))


def _axis_ends(ax, k: int) -> np.ndarray:
    """Where axis ``k`` is drawn, its two ends (2, 2) display pixels (after a draw)."""
    line = getattr(ax, f"{_AXIS[k]}axis").line
    return ax.transData.transform(np.column_stack(line.get_data()))


def _ticks_for_length(ax, k: int, style: FigureStyle, renderer) -> None:
    """As many ticks on axis ``k`` as its drawn length holds: labels stand upright, so along
    a slanted axis one label needs its width or its height, whichever the slant makes shorter."""
    from matplotlib.ticker import FixedLocator, MaxNLocator

    from .text import text_width_in

    ends = _axis_ends(ax, k)
    d = ends[1] - ends[0]
    length = float(np.hypot(*d)) / ax.get_figure().dpi  # inches
    em = style.font_pt / 72
    axis = getattr(ax, f"{_AXIS[k]}axis")
    low, high = sorted(axis.get_view_interval())
    # the widest label the axis can get, as its formatter writes it, and the gap after it
    candidates = MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)
    labels = [axis.get_major_formatter()(v) for v in candidates]
    width = max(max(text_width_in(t, style.font_pt) for t in labels) + 0.7 * em, 2.6 * em)
    height = 1.25 * em
    c, s = abs(d[0]) / max(np.hypot(*d), 1e-9), abs(d[1]) / max(np.hypot(*d), 1e-9)
    need = max(min(width / max(c, 1e-9), height / max(s, 1e-9)) + 1.0 * em, 3.2 * em)
    if length < 2 * need:  # room for one label: a round value near the middle
        step = 10.0 ** np.floor(np.log10(max(high - low, 1e-9) / 2))
        axis.set_major_locator(FixedLocator([step * np.round((low + high) / 2 / step)]))
        return
    axis.set_major_locator(MaxNLocator(nbins=int(np.clip(length / need, 1, 6)), steps=[1, 2, 2.5, 5, 10]))


def _shown_ticks(ax, k: int) -> list:
    """The ticks of axis ``k`` that are drawn: labelled and inside the limits."""
    axis = getattr(ax, f"{_AXIS[k]}axis")
    low, high = sorted(axis.get_view_interval())
    span = high - low
    return [t for t in axis.get_major_ticks() if t.label1.get_visible() and t.label1.get_text()
            and low - 1e-9 * span <= t.get_loc() <= high + 1e-9 * span]


def _reach(box, direction) -> float:
    """How far a text's box reaches from its centre along the unit ``direction`` (pixels)."""
    return abs(direction[0]) * box.width / 2 + abs(direction[1]) * box.height / 2


def _space_labels(ax, style: FigureStyle) -> None:
    """Tick labels TICK_GAP em off the box's edge and axis labels LABEL_GAP em beyond them: the
    distances are measured as drawn and each pad rescaled (a label's offset is linear in it)."""
    fig = ax.get_figure()
    px = style.font_pt / 72 * fig.dpi  # one em, pixels
    fig.draw_without_rendering()
    renderer = renderer_of(fig)
    for k in range(3):
        axis = getattr(ax, f"{_AXIS[k]}axis")
        ticks = _shown_ticks(ax, k)
        out, wanted = [], []
        for tick in ticks:
            anchor = ax.transData.transform(tick.tick1line.get_xydata()[0])  # the tick's outer end
            d = ax.transData.transform(tick.label1.get_position()) - anchor
            dist = float(np.hypot(*d))
            if dist > 1e-6:
                out.append(dist)
                wanted.append(TICK_GAP * px + _reach(tick.label1.get_window_extent(renderer), d / dist))
        if out:
            scale = float(np.median(np.array(wanted) / np.array(out)))
            pad = (ticks[0].get_pad() + _TICK_OFFSET) * scale - _TICK_OFFSET
            axis.set_tick_params(pad=float(np.clip(pad, -7.0, 80.0)))
    fig.draw_without_rendering()  # the tick labels where they now are, for the axis labels
    for k in range(3):
        axis = getattr(ax, f"{_AXIS[k]}axis")
        centre = _axis_ends(ax, k).mean(axis=0)
        d = ax.transData.transform(axis.label.get_position()) - centre
        dist = float(np.hypot(*d))
        if dist < 1e-6:
            continue
        u = d / dist
        # the tick labels' farthest reach along the same direction, from the axis's middle
        reach = max([float(np.dot(ax.transData.transform(t.label1.get_position()) - centre, u))
                     + _reach(t.label1.get_window_extent(renderer), u) for t in _shown_ticks(ax, k)] + [0.0])
        target = reach + LABEL_GAP * px + _reach(axis.label.get_window_extent(renderer), u)
        pad = (axis.labelpad + _LABEL_OFFSET) * target / dist - _LABEL_OFFSET
        axis.labelpad = float(np.clip(pad, -20.0, 120.0))
    _part_labels(ax)


def _part_labels(ax) -> None:
    """Two axis labels that meet (a thin box's x and y labels, both near its foot) moved out
    along their own directions, a step at a time, until they part."""
    fig = ax.get_figure()
    axes = [getattr(ax, f"{name}axis") for name in _AXIS]
    for _ in range(8):
        fig.draw_without_rendering()
        renderer = renderer_of(fig)
        boxes = {k: a.label.get_window_extent(renderer) for k, a in enumerate(axes) if a.label.get_text()}
        met = {k for i in boxes for j in boxes if i < j and boxes[i].overlaps(boxes[j]) for k in (i, j)}
        if not met:
            return
        for k in met:
            axes[k].labelpad = (axes[k].labelpad + _LABEL_OFFSET) * 1.15 - _LABEL_OFFSET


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
    for k, name in enumerate(_AXIS):
        axis = getattr(ax, f"{name}axis")
        boxes += [t.label1.get_window_extent(renderer) for t in _shown_ticks(ax, k)]
        if axis.label.get_text():
            boxes.append(axis.label.get_window_extent(renderer))
    return Bbox.union(boxes)


def fit_3d(ax, rect_in, style: FigureStyle, rounds: int = 3) -> None:
    """Size and place the 3D panel so that its box and every label fill ``rect_in``, centred.

    Ticks and label distances follow the size. The panel is measured drawn without data:
    call it before drawing into the panel.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    rect_in : tuple of float
        (left, bottom, width, height), inches in the figure.
    style : FigureStyle
    rounds : int, optional
        Measure-and-correct passes (the labels do not scale with the box).
    """
    fig = ax.get_figure()
    width, height = fig.get_size_inches()
    left, bottom, w, h = rect_in
    side = min(w, h)
    cx, cy = left + w / 2, bottom + h / 2

    def place():
        ax.set_position([(cx - side / 2) / width, (cy - side / 2) / height, side / width, side / height])
        fig.draw_without_rendering()
        for k in range(3):
            _ticks_for_length(ax, k, style, renderer_of(fig))
        _space_labels(ax, style)
        fig.draw_without_rendering()
        # the axes' square clips the panes: keep the drawn box inside it
        corners = _corners(ax)
        over = max((corners.max(axis=0) - corners.min(axis=0)) / np.array([ax.bbox.width, ax.bbox.height]))
        if over > 0.96:
            _zoom(ax, ax.cablebot_zoom * 0.94 / over)
            fig.draw_without_rendering()
        return _inches(fig, content_box(ax, renderer_of(fig)))

    for k in range(rounds + 1):
        box = place()
        grow = min(w / box.width, h / box.height)
        if k == rounds and grow >= 0.995:
            break
        # the box scales with the square, the labels do not: grow a little less than measured
        side *= grow ** 0.9 if grow > 1 else grow * 0.99
        # centre what is drawn (not the axes' square) in the rectangle
        cx += left + w / 2 - (box.x0 + box.x1) / 2
        cy += bottom + h / 2 - (box.y0 + box.y1) / 2
    else:
        place()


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
        fit_3d(ax, (0.0, 0.0, 4.0, 4.0), style, rounds=1)
        box = _inches(fig, content_box(ax, renderer_of(fig)))
    return box.width / box.height


__all__ = ["DEFAULT_VIEW", "content_box", "fit_3d", "natural_aspect", "renderer_of", "setup_3d", "turned_view"]
