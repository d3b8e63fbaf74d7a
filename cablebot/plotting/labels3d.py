"""The 3D panel's tick and axis labels: upright, at set distances from the box, apart.

mplot3d places its labels outside the axes' rectangle, at offsets that depend on the data
ranges and the panel's size, and rotates an axis label along its axis with no regard for which
way it then reads. Here the distances are measured on the panel as placed (``settle``, no draw)
and each pad rescaled (a label's offset is linear in it), and the rotations chosen so that every label reads upright.
"""

from __future__ import annotations

import numpy as np

from .style import FigureStyle

AXIS = "xyz"
#: An axis drawn shorter than this (em) and than 0.15 of the longest is seen end-on: no ticks
#: and no label.
EDGE_ON = 2.0
#: Gaps, in em of the body font: tick labels off the box's edge, axis labels off the tick labels.
TICK_GAP, LABEL_GAP = 0.35, 0.45
# mplot3d's fixed offsets (axis3d.py): a label sits (pad + 8) or (labelpad + 21) units out.
_TICK_OFFSET, _LABEL_OFFSET = 8.0, 21.0
#: Where a tick crosses the box's edge, from its inner to its outer end (mplot3d's ticks reach
#: 0.2 in and 0.1 out, in the box's units).
_EDGE_SHARE = 2.0 / 3.0


def renderer_of(fig):
    """A renderer of the figure's size, to measure text with (kept by its canvas).

    A Figure made without pyplot has a canvas that makes no renderer: matplotlib then starts
    a whole PNG export to get one, each time (15 ms); an Agg canvas keeps its renderer until
    the size changes. The file is still written by the format's own backend.

    Parameters
    ----------
    fig : matplotlib.figure.Figure

    Returns
    -------
    matplotlib renderer
    """
    if not hasattr(fig.canvas, "get_renderer"):
        from matplotlib.backends.backend_agg import FigureCanvasAgg

        FigureCanvasAgg(fig)
    return fig.canvas.get_renderer()


def settle(ax):
    """Every tick, tick label and axis label of a 3D panel placed as a draw would place them,
    without drawing anything (the axes' tight box places them): measuring the panel costs text
    extents, not a draw of the figure.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D

    Returns
    -------
    matplotlib renderer
        Measures the labels.
    """
    renderer = renderer_of(ax.get_figure())
    ax.apply_aspect()
    ax.M = ax.get_proj()
    ax.invM = np.linalg.inv(ax.M)
    for name in AXIS:
        getattr(ax, f"{name}axis").get_tightbbox(renderer)
    return renderer


def _axis_ends(ax, k: int) -> np.ndarray:
    """Where axis ``k`` is drawn, its two ends (2, 2) display pixels (after ``settle``)."""
    line = getattr(ax, f"{AXIS[k]}axis").line
    return ax.transData.transform(np.column_stack(line.get_data()))


#: An axis steeper than this (degrees from the horizontal) gets its label read bottom to top.
_STEEP = 70.0


def upright_angle(dx: float, dy: float) -> float:
    """The rotation, degrees, of a label along the direction (dx, dy) that reads upright: left
    to right, and bottom to top along a steep axis (as a 2D panel's y label).

    mplot3d keeps the angle in (-90, 90]: a nearly vertical axis leaning the other way got -88,
    text running top to bottom, upside down beside a 2D panel's z label.

    Parameters
    ----------
    dx, dy : float
        The axis's direction as drawn (display pixels).

    Returns
    -------
    float
        In (-_STEEP, 180 - _STEEP].
    """
    angle = (float(np.degrees(np.arctan2(dy, dx))) + 180.0) % 180.0  # [0, 180)
    return angle - 180.0 if angle > 180.0 - _STEEP else angle


def upright_labels(ax) -> None:
    """Every axis label rotated along its axis as drawn, reading upright (after ``settle``); mplot3d
    no longer rotates them itself (it would again on the next draw).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    """
    for k in range(3):
        axis = getattr(ax, f"{AXIS[k]}axis")
        d = np.diff(_axis_ends(ax, k), axis=0)[0]
        if np.hypot(*d) > 1e-6:
            axis.set_rotate_label(False)
            axis.label.set_rotation(upright_angle(*d))


def ticks_for_length(ax, k: int, style: FigureStyle, renderer) -> None:
    """As many ticks on axis ``k`` as its drawn length holds: labels stand upright, so along
    a slanted axis one label needs its width or its height, whichever the slant makes shorter.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    k : int
        The axis (0 x, 1 y, 2 z).
    style : FigureStyle
    renderer : matplotlib renderer
        Measures the labels.
    """
    from matplotlib.ticker import FixedLocator, MaxNLocator, NullLocator

    from .text import text_width_in

    ends = _axis_ends(ax, k)
    d = ends[1] - ends[0]
    length = float(np.hypot(*d)) / ax.get_figure().dpi  # inches
    em = style.font_pt / 72
    axis = getattr(ax, f"{AXIS[k]}axis")
    lengths = [float(np.hypot(*np.diff(_axis_ends(ax, i), axis=0)[0])) / ax.get_figure().dpi for i in range(3)]
    if length < EDGE_ON * em and length < 0.15 * max(lengths):
        # seen end-on (--view -90 0: z): a point, whose labels would pile on the others'
        axis.set_major_locator(NullLocator())
        axis.label.set_text("")
        return
    low, high = sorted(axis.get_view_interval())
    # the widest label the axis can get, as its formatter writes it, and the gap after it
    candidates = MaxNLocator(nbins=6, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)
    labels = [axis.get_major_formatter()(v) for v in candidates]
    width = max(max(text_width_in(t, style.font_pt) for t in labels) + 0.7 * em, 2.6 * em)
    height = 1.25 * em
    c, s = abs(d[0]) / max(np.hypot(*d), 1e-9), abs(d[1]) / max(np.hypot(*d), 1e-9)
    need = max(min(width / max(c, 1e-9), height / max(s, 1e-9)) + 1.0 * em, 3.2 * em)
    if length < 2 * need:
        # short: the two round values farthest apart when their labels keep apart (one label
        # gives neither scale nor direction), else one round value near the middle
        # the round values farthest apart inside the limits (finer steps reach nearer the ends)
        tol = 1e-9 * (high - low)
        inside = max(
            (
                [
                    v
                    for v in MaxNLocator(nbins=b, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)
                    if low - tol <= v <= high + tol
                ]
                for b in (6, 10, 15)
            ),
            key=lambda vs: vs[-1] - vs[0] if len(vs) > 1 else -1.0,
        )
        # two upright labels keep apart when they are a width apart across, or a line height
        # up the page (a slanted axis): a third of an em between them
        widest = max(text_width_in(t, style.font_pt) for t in labels)
        apart = min((widest + 0.35 * em) / max(c, 1e-9), 1.35 * em / max(s, 1e-9))
        if len(inside) >= 2 and (inside[-1] - inside[0]) / max(high - low, 1e-12) * length >= apart:
            axis.set_major_locator(FixedLocator([inside[0], inside[-1]]))
            return
        step = 10.0 ** np.floor(np.log10(max(high - low, 1e-9) / 2))
        axis.set_major_locator(FixedLocator([step * np.round((low + high) / 2 / step)]))
        return
    axis.set_major_locator(MaxNLocator(nbins=int(np.clip(length / need, 1, 6)), steps=[1, 2, 2.5, 5, 10]))


def shown_ticks(ax, k: int) -> list:
    """The ticks of axis ``k`` that are drawn: labelled and inside the limits.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    k : int
        The axis (0 x, 1 y, 2 z).

    Returns
    -------
    list of matplotlib.axis.Tick
    """
    axis = getattr(ax, f"{AXIS[k]}axis")
    low, high = sorted(axis.get_view_interval())
    span = high - low
    return [
        t
        for t in axis.get_major_ticks()
        if t.label1.get_visible() and t.label1.get_text() and low - 1e-9 * span <= t.get_loc() <= high + 1e-9 * span
    ]


def _reach(box, direction) -> float:
    """How far a text's box reaches from its centre along the unit ``direction`` (pixels)."""
    return abs(direction[0]) * box.width / 2 + abs(direction[1]) * box.height / 2


def _turned_reach(text, renderer, direction) -> float:
    """How far a rotated text reaches from its centre along the unit ``direction`` (pixels):
    from its own rectangle, not the upright box around it (which, for a label slanted along
    its axis, would set it off its axis by half its length)."""
    angle = text.get_rotation()
    text.set_rotation(0)
    flat = text.get_window_extent(renderer)
    text.set_rotation(angle)
    c, s = np.cos(np.radians(angle)), np.sin(np.radians(angle))
    return _reach(flat, (direction[0] * c + direction[1] * s, -direction[0] * s + direction[1] * c))


def space_labels(ax, style: FigureStyle) -> bool:
    """Tick labels TICK_GAP em off the box's edge and axis labels LABEL_GAP em beyond them: the
    distances are measured as placed and each pad rescaled (a label's offset is linear in it).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    style : FigureStyle

    Returns
    -------
    bool
        Whether the panel is left as last measured (see ``_part_labels``).
    """
    fig = ax.get_figure()
    px = style.font_pt / 72 * fig.dpi  # one em, pixels
    renderer = settle(ax)
    #: where each tick label will be once its pad is set, and its box (display pixels): a
    #: label's offset from its edge of the box is linear in its pad, so no second measurement
    moved: list[list] = [[], [], []]
    for k in range(3):
        axis = getattr(ax, f"{AXIS[k]}axis")
        ticks = shown_ticks(ax, k)
        out, wanted = [], []
        for tick in ticks:
            anchor = ax.transData.transform(tick.tick1line.get_xydata()[0])  # the tick's outer end
            d = ax.transData.transform(tick.label1.get_position()) - anchor
            dist = float(np.hypot(*d))
            if dist > 1e-6:
                out.append(dist)
                wanted.append(TICK_GAP * px + _reach(tick.label1.get_window_extent(renderer), d / dist))
        factor = 1.0
        if out:
            scale = float(np.median(np.array(wanted) / np.array(out)))
            was = ticks[0].get_pad()
            pad = float(np.clip((was + _TICK_OFFSET) * scale - _TICK_OFFSET, -7.0, 80.0))
            axis.set_tick_params(pad=pad)
            factor = (pad + _TICK_OFFSET) / (was + _TICK_OFFSET)
        for tick in ticks:
            outer, inner = ax.transData.transform(tick.tick1line.get_xydata()[:2])
            edge = inner + _EDGE_SHARE * (outer - inner)  # the box's edge, from which labels move out
            at = ax.transData.transform(tick.label1.get_position())
            moved[k].append((edge + factor * (at - edge), tick.label1.get_window_extent(renderer)))
    for k in range(3):
        axis = getattr(ax, f"{AXIS[k]}axis")
        ends = _axis_ends(ax, k)
        centre = ends.mean(axis=0)
        d = ax.transData.transform(axis.label.get_position()) - centre
        along = ends[1] - ends[0]
        if np.hypot(*along) < 1e-6 or np.hypot(*d) < 1e-6:
            continue
        # distances are taken square to the axis as drawn: the label moves out along a slant,
        # and measured along it, a long axis's end tick labels would push it far off (a tall
        # robot's z label stood 6.7 em from its axis)
        u = np.array([-along[1], along[0]]) / np.hypot(*along)
        dist = float(np.dot(d, u))
        if dist < 0:
            u, dist = -u, -dist
        if dist < 1e-3 * float(np.hypot(*d)):  # moved along its axis: no distance to set
            continue
        # the tick labels' farthest reach on the label's side of the axis
        reach = max([float(np.dot(at - centre, u)) + _reach(box, u) for at, box in moved[k]] + [0.0])
        target = reach + LABEL_GAP * px + _turned_reach(axis.label, renderer, u)
        pad = (axis.labelpad + _LABEL_OFFSET) * target / dist - _LABEL_OFFSET
        axis.labelpad = float(np.clip(pad, -20.0, 120.0))
    return _part_labels(ax)


def part_ticks(ax, style: FigureStyle, drawn: bool = False) -> bool:
    """Tick labels of two axes that meet where the axes do (a thin box's front corner: x's
    "100" on y's "-100") thinned: the one of the axis with more labels, else the later axis's,
    dropped, or of an axis's last two moved a round step inwards.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
    style : FigureStyle
    drawn : bool, optional
        The panel is already measured as it stands (no measurement first).

    Returns
    -------
    bool
        Whether any was dropped; when none was, the panel is left as last measured.
    """
    from matplotlib.ticker import FixedLocator, MaxNLocator

    fig = ax.get_figure()
    margin = 0.1 * style.font_pt / 72 * fig.dpi  # pixels kept between them
    dropped = False
    for i in range(6):
        renderer = settle(ax) if i or not drawn else renderer_of(fig)
        shown = [shown_ticks(ax, k) for k in range(3)]
        boxes = [[t.label1.get_window_extent(renderer).padded(margin) for t in ticks] for ticks in shown]
        meeting = [
            (i, j, a, b)
            for i in range(3)
            for j in range(i + 1, 3)
            for a in range(len(shown[i]))
            for b in range(len(shown[j]))
            if boxes[i][a].overlaps(boxes[j][b])
        ]
        if not meeting:
            return dropped
        i, j, a, b = meeting[0]
        k, gone = (i, a) if len(shown[i]) > len(shown[j]) else (j, b)
        axis = getattr(ax, f"{AXIS[k]}axis")
        kept = [t.get_loc() for n, t in enumerate(shown[k]) if n != gone]
        if len(kept) == 1:
            # the axis's last two labels: the one that meets moved a round step inwards, not
            # dropped (an axis with one label gives neither scale nor direction)
            other, here = kept[0], shown[k][gone].get_loc()
            low, high = sorted(axis.get_view_interval())
            step = float(np.diff(MaxNLocator(nbins=10, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)[:2])[0])
            moved = here - np.sign(here - other) * step
            if abs(moved - other) >= 2 * step:
                kept = sorted([other, moved])
        axis.set_major_locator(FixedLocator(kept))
        dropped = True
    return dropped


def _part_labels(ax) -> bool:
    """Two axis labels that meet (a thin box's x and y labels, both near its foot) moved out
    along their own directions, a step at a time, until they part. Whether they did, the panel
    left as measured then (else a last move is not measured yet)."""
    axes = [getattr(ax, f"{name}axis") for name in AXIS]
    for _ in range(8):
        renderer = settle(ax)
        boxes = {k: a.label.get_window_extent(renderer) for k, a in enumerate(axes) if a.label.get_text()}
        met = {k for i in boxes for j in boxes if i < j and boxes[i].overlaps(boxes[j]) for k in (i, j)}
        if not met:
            return True
        for k in met:
            axes[k].labelpad = (axes[k].labelpad + _LABEL_OFFSET) * 1.15 - _LABEL_OFFSET
    return False
