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

from ..errors import InputError
from .labels3d import AXIS
from .space3d import fit_3d, natural_aspect, renderer_of, setup_3d, turned_view
from .style import SCREEN_HEIGHT_IN, FigureStyle, new_figure, nice_ticks
from .text import length_unit, set_length_axis, text_width_in, tick_text, wrap_lines

#: The projections: (horizontal axis, vertical axis, name).
VIEWS = ((0, 2, "x-z"), (1, 2, "y-z"), (0, 1, "x-y"))
#: A print figure at most this many widths tall (a column figure: 6.5 in).
_TALLEST = 1.85
#: Some of the panels in a row: at most this many widths tall, one panel or more (one panel in
#: a column: 3.5 x about 3 in, the size of the field's published figures; a slender robot's 3D
#: view beside another panel needs more to label its short axes).
_ROW_TALLEST = {"column": (0.9, 1.3), "page": (0.6, 0.8)}
_INDEX = {"xz": 0, "yz": 1, "xy": 2}
#: A column figure's legend beside its 3D view: its entries broken after a colon when it
#: would take more than this share of the width (at most 0.6: the 3D view keeps the rest).
_LEGEND_SHARE = 0.5


#: No range of a figure's box under this share of its largest, centred on the data: a slender
#: robot (1000 m long, 40 m of bend) drawn in slivers left its 3D axes foreshortened to stubs
#: whose labels strayed from the box, and its x-y projection a speck.
MIN_SHARE = 0.25


def _two_lines(label: str, size_pt: float, width_in: float) -> str:
    """A legend entry wider than ``width_in`` broken in two: after its colon, else at the space
    nearest its middle."""
    if "\n" in label or text_width_in(label, size_pt) <= width_in:
        return label
    if ": " in label:
        return label.replace(": ", ":\n", 1)
    spaces = [k for k, c in enumerate(label) if c == " "]
    if not spaces:
        return label
    k = min(spaces, key=lambda k: abs(k - len(label) / 2))
    return label[:k] + "\n" + label[k + 1 :]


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
    """A figure with the panels of ``style.panels``: the 3D view (``ax3``, None when not shown)
    and the projections (``axes2``, in VIEWS order; None for one not shown), the title and
    legend already placed.

    Draw into every panel with ``for ax, view in panels.each()`` (``view`` is None for the 3D
    view, else the (horizontal, vertical) axis indices).

    Parameters
    ----------
    style : FigureStyle
    low, high : array_like, shape (3,)
        The limits every panel shows, mm.
    title : str
        Wrapped to the figure's width (phrases whole, lines balanced); "" draws none.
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
        fig.set_layout_engine(None)  # placed by hand: saving then draws once, with no layout draw first
        width = style.width_in
        lines = wrap_lines(title, font + 1, width - 4 * em) if title.strip() else []
        self.title = fig.suptitle("\n".join(lines), y=1.0, va="top") if lines else None
        title_in = len(lines) * 1.25 * (font + 1) / 72 + 0.9 * em if lines else 0.4 * em
        self.legend = fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0, 1), borderaxespad=0)
        # measured, not drawn: a legend's extent needs the renderer's text sizes only
        box = self.legend.get_window_extent(renderer_of(fig)).transformed(fig.dpi_scale_trans.inverted())
        self._labels = [h.get_label() for h in handles]  # as given: under a row of panels they stay whole
        if style.size == "column" and box.width + 0.6 * em + 0.15 > _LEGEND_SHARE * width:
            # the legend shares the 3D view's row: a long entry ("section 1 (disk 4): s1a, s1b,
            # s1c") is broken after its colon rather than the 3D view shrunk
            for handle in handles:
                handle.set_label(_two_lines(handle.get_label(), font, 0.4 * width))
            self.legend.remove()
            self.legend = fig.legend(handles=handles, loc="upper left", bbox_to_anchor=(0, 1), borderaxespad=0)
            box = self.legend.get_window_extent(renderer_of(fig)).transformed(fig.dpi_scale_trans.inverted())
        legend_w, legend_h = box.width + 0.6 * em, box.height + 0.6 * em
        self._handles, self._two = handles, None
        if not style.all_panels and len(handles) > 3:
            # under a row of panels the legend may take two columns: measured on a scratch legend
            broken = [h.get_label() for h in handles]
            for handle, label in zip(handles, self._labels, strict=True):
                handle.set_label(label)
            scratch = fig.legend(handles=handles, ncols=2, loc="upper left", bbox_to_anchor=(0, 1), borderaxespad=0)
            two = scratch.get_window_extent(renderer_of(fig)).transformed(fig.dpi_scale_trans.inverted())
            scratch.remove()
            for handle, label in zip(handles, broken, strict=True):
                handle.set_label(label)
            self._two = (two.width + 0.6 * em, two.height + 0.6 * em)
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
        self.aspect3 = natural_aspect(self.low, self.high, style, self.unit) if "3d" in style.panels else 1.0
        if style.all_panels:
            place = self._column if style.size == "column" else self._beside
            height, rects, slot3, legend_at = place(width, title_in, rx, ry, rz, legend_w, legend_h, margin)
        if style.all_panels and style.height_in is not None and self.k * self.span < 1.0:
            # the robot drawn under an inch: nothing could be read in it
            raise InputError(
                f"{style.height_in:g} in is too low for all four panels at {style.size} size; give fewer "
                "panels or a larger height",
                field="height",
            )
        if not style.all_panels:
            height, rects, slot3, legend_at = self._chosen(width, title_in, legend_w, legend_h, margin)
        fig.set_size_inches(width, height)
        if self.title is not None:
            self.title.set_position((0.5, 1 - 0.35 * em / height))
        self.ax3 = None
        if slot3 is not None:
            self.ax3 = fig.add_axes(
                (slot3[0] / width, slot3[1] / height, slot3[2] / width, slot3[3] / height),
                projection="3d",
                computed_zorder=False,
            )
        self.axes2: list = []
        for (i, j, name), rect in zip(VIEWS, rects, strict=True):
            if rect is None:
                self.axes2.append(None)
                continue
            x, y, w, h = rect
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
        if self._shares_z():
            # y-z sits right of x-z at the same z limits: its z tick labels would repeat x-z's
            self.axes2[1].tick_params(labelleft=False)
            self.axes2[1].set_ylabel("")
        self.legend.set_bbox_to_anchor((legend_at[0] / width, legend_at[1] / height), transform=fig.transFigure)
        self.legend.set_loc(legend_at[2])
        if self.ax3 is not None:
            setup_3d(self.ax3, self.low, self.high, style, self.unit)
            fit_3d(self.ax3, slot3, style)

    def add_strip(self, height_in: float):
        """A 2D axes across the figure's foot, ``height_in`` tall: the figure grows by it and
        everything already placed keeps its size and place above it.

        Parameters
        ----------
        height_in : float
            Inches, the axes' labels included.

        Returns
        -------
        matplotlib.axes.Axes
        """
        fig, em = self.fig, self.style.font_pt / 72
        width, height = fig.get_size_inches()
        grown = height + height_in
        for ax in fig.axes:
            x, y, w, h = ax.get_position().bounds
            ax.set_position((x, (y * height + height_in) / grown, w, h * height / grown))
        anchor = self.legend.get_bbox_to_anchor().transformed(fig.transFigure.inverted())
        self.legend.set_bbox_to_anchor((anchor.x0, (anchor.y0 * height + height_in) / grown), transform=fig.transFigure)
        if self.title is not None:
            x, y = self.title.get_position()
            self.title.set_position((x, (y * height + height_in) / grown))
        fig.set_size_inches(width, grown)
        left, bottom = 4.2 * em, 3.0 * em
        return fig.add_axes(
            (left / width, bottom / grown, (width - left - 1.2 * em) / width, (height_in - bottom - 1.0 * em) / grown)
        )

    def _shares_z(self) -> bool:
        """y-z drawn right after x-z, which then labels their common z axis."""
        names = [p for p in self.style.panels if p != "3d"]
        return "xz" in names and "yz" in names and names.index("yz") == names.index("xz") + 1

    def _chosen(self, width, title_in, legend_w, legend_h, m):
        """Some of the panels, in one row in the order given, at one common scale, the legend
        right of them or under them (whichever draws them larger)."""
        style = self.style
        ranges = self.high - self.low
        names = list(style.panels)
        shares = self._shares_z()
        tallest = _ROW_TALLEST[style.size][min(len(names), 2) - 1] if style.print else 0.0
        given = style.height_in or (SCREEN_HEIGHT_IN if not style.print else tallest * width)

        def cells(k):
            """Width and height of each panel's cell, inches (margins included)."""
            out = []
            for n in names:
                if n == "3d":
                    out.append(None)
                    continue
                i, j, _name = VIEWS[_INDEX[n]]
                left = m["left_z"] if j == 2 else m["left_y"]
                if shares and n == "yz":
                    left = self._gap(k)
                right = self._right(k) if n == "yz" else m["right"]
                out.append((left + k * ranges[i] + right, m["top"] + k * ranges[j] + m["bottom"]))
            return out

        def row(k):
            sized = [c for c in cells(k) if c is not None]
            h = max(c[1] for c in sized) if sized else k * self.span
            w = sum(c[0] for c in sized) + (self.aspect3 * h if "3d" in names else 0.0)
            return w, h

        def fits_with(where):
            def fits(k):
                w, h = row(k)
                if where == "right":
                    return w + legend_w + 0.15 <= width - 0.1 and title_in + max(h, legend_h + 0.1) <= given
                return w <= width - 0.1 and title_in + h + legend_h + 0.1 <= given

            return fits

        options = {where: _largest(fits_with(where), self.span) for where in ("right", "below")}
        if self._two is not None and self._two[0] <= width - 0.1:
            one = legend_w, legend_h
            legend_w, legend_h = self._two
            options["two below"] = _largest(fits_with("below"), self.span)
            legend_w, legend_h = one
        where = max(options, key=lambda w: options[w] * (1.03 if w == "right" else 1.0))
        k = options[where]
        if where == "two below":
            legend_w, legend_h = self._two
            where = "below"
            self.legend.remove()
            for handle, label in zip(self._handles, self._labels, strict=True):
                handle.set_label(label)
            self.legend = self.fig.legend(handles=self._handles, ncols=2, loc="upper left", borderaxespad=0)
        row_w, row_h = row(k)
        below = legend_h + 0.1 if where == "below" else 0.0
        used = title_in + (max(row_h, legend_h + 0.1) if where == "right" else row_h + below)
        height = style.height_in or (SCREEN_HEIGHT_IN if not style.print else used + 0.05)
        top = height - title_in - max(0.0, height - used - 0.05) / 2  # any height over: half above, half below
        y_row = top - (max(row_h, legend_h + 0.1) + row_h) / 2 if where == "right" else top - row_h
        total = row_w + (legend_w + 0.15 if where == "right" else 0.0)
        x = (width - total) / 2
        rects: list = [None, None, None]
        slot3 = None
        for n, cell in zip(names, cells(k), strict=True):
            if cell is None:
                slot3 = (x, y_row, self.aspect3 * row_h, row_h)
                x += self.aspect3 * row_h
                continue
            i, j, _name = VIEWS[_INDEX[n]]
            left = m["left_z"] if j == 2 else m["left_y"]
            if shares and n == "yz":
                left = self._gap(k)
            y = y_row + (row_h - cell[1]) / 2 + m["bottom"]
            rects[_INDEX[n]] = (x + left, y, k * ranges[i], k * ranges[j])
            x += cell[0]
        if where == "right":
            legend_at = (x + 0.1, y_row + row_h / 2, "center left")
        else:
            legend_at = (width / 2, y_row - 0.05, "upper center")
        self.k = k
        return height, rects, slot3, legend_at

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
        if style.print and style.height_in is None:

            def fits(k):
                w, h = block(k)
                return w + self.aspect3 * h <= room and title_in + h <= 0.9 * width

            k = _largest(fits, self.span)
            height = title_in + block(k)[1] + 0.05
        else:
            height = style.height_in or SCREEN_HEIGHT_IN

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
            tallest = self.style.height_in or _TALLEST * width
            return wide <= width and title_in + row_a + row_b <= tallest and right_column(k)[0] < 0.6 * width

        k = _largest(fits, self.span)
        row_a, row_b = rows(k)
        # a height given: what the panels leave over goes to the 3D view's row
        height = self.style.height_in or title_in + row_a + row_b
        row_a = height - title_in - row_b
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
        if self.ax3 is not None:
            yield self.ax3, None
        for ax, (i, j, _name) in zip(self.axes2, VIEWS, strict=True):
            if ax is not None:
                yield ax, (i, j)
