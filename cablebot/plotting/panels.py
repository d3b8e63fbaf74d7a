"""The layout every robot figure shares: a 3D view and the x-z, y-z and x-y projections, all
at one common scale (mm per inch), the legend where the drawing leaves room for it.

page and screen: the 3D view on the left; on the right the projections as in an engineering
drawing (x-z and y-z side by side sharing z, x-y under x-z sharing x) and the legend in the
fourth quadrant, under y-z. column: x-z and y-z fill the width at the bottom; above them the
3D view, and beside it the legend over x-y.

Every size is computed, in inches, from the data's ranges, the font, the title and the
legend as measured: the largest common scale at which everything fits the width (and a
page's height), then each panel placed at it. No layout engine runs afterwards, so the
projections keep exactly one scale and the 3D view (see space3d) exactly its rectangle.
"""

from __future__ import annotations

import numpy as np

from .labels3d import AXIS
from .space3d import fit_3d, natural_aspect, renderer_of, setup_3d, turned_view
from .style import FigureStyle, new_figure, nice_ticks
from .text import length_unit, set_length_axis, text_width_in, tick_text, wrap_lines

#: The projections: (horizontal axis, vertical axis, name).
VIEWS = ((0, 2, "x-z"), (1, 2, "y-z"), (0, 1, "x-y"))
#: A print figure at most this many widths tall (a column figure: 6.5 in).
_TALLEST = 1.85


#: No range of a figure's box under this share of its largest, centred on the data: a slender
#: robot (1000 m long, 40 m of bend) drawn in slivers left its 3D axes foreshortened to stubs
#: whose labels strayed from the box, and its x-y projection a speck.
MIN_SHARE = 0.25


def data_bounds(point_sets, pad_share: float = 0.04) -> tuple[np.ndarray, np.ndarray]:
    """Low and high corners of every point, padded by ``pad_share`` of the largest range.

    A range under MIN_SHARE of the largest (a straight robot seen edge-on, a slender one) is
    widened to it about its middle, so that no panel is a sliver; all ranges zero: the largest
    taken as 1 mm (a box of 0.27 mm, MIN_SHARE widened). Nothing else is fixed in mm: a robot
    of 10 um or 1 km gets the same box.

    Parameters
    ----------
    point_sets : iterable of array_like, each shape (..., 3)
        mm (non-finite points are left out).
    pad_share : float, optional

    Returns
    -------
    low, high : numpy.ndarray, shape (3,)
        mm.
    """
    points = np.concatenate([np.asarray(p, float).reshape(-1, 3) for p in point_sets])
    points = points[np.isfinite(points).all(axis=1)]
    low, high = points.min(axis=0), points.max(axis=0)
    span = float((high - low).max()) or 1.0
    half = np.maximum((high - low) / 2 + pad_share * span, MIN_SHARE / 2 * (1 + 2 * pad_share) * span)
    centre = (low + high) / 2
    return centre - half, centre + half


def _tick_width_in(low: float, high: float, size_pt: float, mm_per_unit: float) -> float:
    """The widest tick label an axis from ``low`` to ``high`` can get, inches."""
    from matplotlib.ticker import MaxNLocator

    values = MaxNLocator(nbins=8, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)
    return max(text_width_in(tick_text(v, mm_per_unit), size_pt) for v in values)


def _largest(fits, span_mm: float) -> float:
    """The largest scale k (inches per mm) with ``fits(k)`` (monotone): the whole span drawn
    between 1e-4 and 1e3 inches, whatever the robot's size."""
    low, high = 1e-4 / span_mm, 1e3 / span_mm
    if not fits(low):
        return low
    for _ in range(50):
        mid = (low + high) / 2
        low, high = (mid, high) if fits(mid) else (low, mid)
    return low


class Panels:
    """A figure with the 3D view (``ax3``) and the three projections (``axes2``, in VIEWS order),
    the title and legend already placed.

    Draw into every panel with ``for ax, view in panels.each()`` (``view`` is None for the 3D
    view, else the (horizontal, vertical) axis indices).

    Parameters
    ----------
    style : FigureStyle
    low, high : array_like, shape (3,)
        The limits every panel shows, mm.
    title : str
        Wrapped to the figure's width (phrases whole, lines balanced).
    handles : list of matplotlib artists
        The legend's entries.
    tips : array_like, shape (..., 3), optional
        Where the tip goes, mm: a 3D view not given is turned across the bend (see
        ``space3d.turned_view``).
    """

    def __init__(self, style: FigureStyle, low, high, title: str, handles: list, tips=()) -> None:
        style = turned_view(style, tips)
        self.style, self.low, self.high = style, np.asarray(low, float), np.asarray(high, float)
        em, font = style.font_pt / 72, style.font_pt
        self.fig = fig = new_figure(style, style.width_in)  # the height is set below
        fig.set_layout_engine("none")
        width = style.width_in
        lines = wrap_lines(title, font + 1, width - 4 * em)
        self.title = fig.suptitle("\n".join(lines), y=1.0, va="top")
        title_in = len(lines) * 1.25 * (font + 1) / 72 + 0.9 * em
        self.legend = fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0, 1), borderaxespad=0)
        fig.draw_without_rendering()
        box = self.legend.get_window_extent(renderer_of(fig)).transformed(fig.dpi_scale_trans.inverted())
        legend_w, legend_h = box.width + 0.6 * em, box.height + 0.6 * em
        rx, ry, rz = self.high - self.low
        self.span = float(max(rx, ry, rz))
        #: the unit every panel shows lengths in, (mm per unit, name): mm, unless the robot is
        #: far from the paper's size (a 900 m robot's ticks read 0 to 900 "m", not "900000")
        self.unit = length_unit(self.span)
        margin = {
            "left_z": _tick_width_in(self.low[2], self.high[2], font, self.unit[0]) + 2.4 * em,  # z ticks, label
            "left_y": _tick_width_in(self.low[1], self.high[1], font, self.unit[0]) + 2.4 * em,
            "top": 1.9 * em,
            "bottom": 3.3 * em,
            "right": 1.2 * em,
        }
        # x-z and y-z side by side: their titles, centred over panels that a tall robot makes
        # narrow, must not meet (nor the y-z title pass the figure's right edge)
        said = [
            text_width_in(name if style.size == "column" else f"{name} projection", font) for _i, _j, name in VIEWS[:2]
        ]
        self._gap = lambda k: max(1.9 * em, (said[0] + said[1]) / 2 + em - k * (rx + ry) / 2)
        self._right = lambda k: max(1.2 * em, (said[1] - k * ry) / 2 + 0.5 * em)
        self.aspect3 = natural_aspect(self.low, self.high, style, self.unit)
        place = self._column if style.size == "column" else self._beside
        height, rects, slot3, legend_at = place(width, title_in, rx, ry, rz, legend_w, legend_h, margin)
        fig.set_size_inches(width, height)
        self.title.set_position((0.5, 1 - 0.35 * em / height))
        self.ax3 = fig.add_axes(
            (slot3[0] / width, slot3[1] / height, slot3[2] / width, slot3[3] / height),
            projection="3d",
            computed_zorder=False,
        )
        self.axes2 = []
        for (i, j, name), (x, y, w, h) in zip(VIEWS, rects, strict=True):
            ax = fig.add_axes((x / width, y / height, w / width, h / height))
            ax.set_xlim(self.low[i], self.high[i])
            ax.set_ylim(self.low[j], self.high[j])
            set_length_axis(ax.xaxis, AXIS[i], *self.unit)
            set_length_axis(ax.yaxis, AXIS[j], *self.unit)
            ax.set_title(name if style.size == "column" else f"{name} projection")
            ax.grid(True, alpha=0.5)
            nice_ticks(ax, w, "x", style, mm_per_unit=self.unit[0])
            nice_ticks(ax, h, "y", style, vertical=True, mm_per_unit=self.unit[0])
            self.axes2.append(ax)
        # y-z sits right of x-z at the same z limits: its z tick labels would repeat x-z's
        self.axes2[1].tick_params(labelleft=False)
        self.axes2[1].set_ylabel("")
        self.legend.set_bbox_to_anchor((legend_at[0] / width, legend_at[1] / height), transform=fig.transFigure)
        self.legend.set_loc(legend_at[2])
        setup_3d(self.ax3, self.low, self.high, style, self.unit)
        fit_3d(self.ax3, slot3, style)

    def _beside(self, width, title_in, rx, ry, rz, legend_w, legend_h, m):
        """page and screen: [3D | x-z y-z / x-y legend]."""
        style = self.style

        def quadrant(k):
            # the legend keeps 0.1 in of paper from the figure's bottom edge
            return max(k * ry, legend_w), max(m["top"] + k * ry + m["bottom"], legend_h + 0.2)

        def block(k):
            qw, qh = quadrant(k)
            return m["left_z"] + k * rx + self._gap(k) + qw + self._right(k), m["top"] + k * rz + m["bottom"] + qh

        room = width - 0.25  # a little margin at the figure's sides
        if style.print:

            def fits(k):
                w, h = block(k)
                return w + self.aspect3 * h <= room and title_in + h <= 0.9 * width

            k = _largest(fits, self.span)
            height = title_in + block(k)[1] + 0.05
        else:
            from .style import SCREEN_HEIGHT_IN

            height = SCREEN_HEIGHT_IN

            def fits(k):
                w, h = block(k)
                return w + self.aspect3 * h <= room and title_in + h <= height - 0.1

            k = _largest(fits, self.span)
        block_w, block_h = block(k)
        top = height - title_in
        bottom = top - block_h
        # what the width leaves over is shared out: the 3D view as large as its height allows,
        # the rest as equal margins left and right
        w3 = min(width - block_w - 0.25, self.aspect3 * block_h * 1.15)
        left = (width - block_w - w3) / 2
        x0 = left + w3 + m["left_z"]
        z0 = top - m["top"] - k * rz
        xz = (x0, z0, k * rx, k * rz)
        yz = (x0 + k * rx + self._gap(k), z0, k * ry, k * rz)
        y0 = z0 - m["bottom"] - m["top"] - k * ry
        xy = (x0, y0, k * rx, k * ry)
        qw, qh = quadrant(k)
        legend_at = (yz[0] + qw / 2, bottom + (z0 - m["bottom"] - bottom) / 2, "center")
        self.k = k
        return height, [xz, yz, xy], (left, bottom, w3, block_h), legend_at

    def _column(self, width, title_in, rx, ry, rz, legend_w, legend_h, m):
        """column: [3D | legend over x-y] / [x-z y-z]."""

        def right_column(k):
            return (
                max(legend_w + 0.15, m["left_y"] + k * rx + m["right"]),  # 0.1 in of paper right
                legend_h + m["top"] + k * ry + m["bottom"],
            )

        def rows(k):
            rw, rh = right_column(k)
            natural = (width - rw) / max(self.aspect3, 1e-3)
            return max(rh, min(natural, 0.8 * width)), m["top"] + k * rz + m["bottom"]

        def fits(k):
            row_a, row_b = rows(k)
            wide = m["left_z"] + k * (rx + ry) + self._gap(k) + self._right(k)
            return wide <= width and title_in + row_a + row_b <= _TALLEST * width and right_column(k)[0] < 0.6 * width

        k = _largest(fits, self.span)
        row_a, row_b = rows(k)
        height = title_in + row_a + row_b
        wide = m["left_z"] + k * (rx + ry) + self._gap(k) + self._right(k)
        x0 = (width - wide) / 2 + m["left_z"]
        xz = (x0, m["bottom"], k * rx, k * rz)
        yz = (x0 + k * rx + self._gap(k), m["bottom"], k * ry, k * rz)
        rw, _ = right_column(k)
        a_bottom = row_b
        xy = (width - m["right"] - k * rx, a_bottom + m["bottom"], k * rx, k * ry)
        legend_at = (width - 0.12, height - title_in, "upper right")
        self.k = k
        return height, [xz, yz, xy], (0.05, a_bottom, width - rw - 0.05, row_a), legend_at

    def each(self):
        """Every panel with what it shows.

        Yields
        ------
        ax, view : matplotlib Axes, tuple of int or None
            The 3D view (view None), then each projection (view: its two axes).
        """
        yield self.ax3, None
        for ax, (i, j, _name) in zip(self.axes2, VIEWS, strict=True):
            yield ax, (i, j)
