"""The layout every robot figure shares: a 3D view and the x-z, y-z and x-y projections, all
at one common scale (mm per inch), the legend outside the axes.

page and screen put the 3D view left of the projections, drawn as in an engineering drawing
(x-z and y-z side by side sharing z, x-y below x-z sharing x); column stacks the 3D view over
a row of the three projections. The scale is made common after the layout is computed: the
largest scale at which every panel's data fits its box, each box then filled around its data
(the layout is frozen so that saving does not move the boxes again).
"""

from __future__ import annotations

import numpy as np

from .style import FigureStyle, new_figure, nice_ticks, wrap

#: The projections: (horizontal axis, vertical axis, name).
VIEWS = ((0, 2, "x-z"), (1, 2, "y-z"), (0, 1, "x-y"))
_AXIS = "xyz"


def data_bounds(point_sets, pad_share: float = 0.04) -> tuple[np.ndarray, np.ndarray]:
    """Low and high corners of every point, padded by ``pad_share`` of the largest range.

    A zero range (a straight robot seen edge-on) still gets a box of 2 % of the largest (or 1 mm).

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
    span = max(float((high - low).max()), 1.0)
    half = np.maximum((high - low) / 2, 0.01 * span) + pad_share * span
    centre = (low + high) / 2
    return centre - half, centre + half


class Panels:
    """A figure with the 3D view (``ax3``) and the three projections (``axes2``, in VIEWS order).

    Draw into every panel with ``for ax, view in panels.each()`` (``view`` is None for the 3D
    view, else the (horizontal, vertical) axis indices), then call ``finish``."""

    def __init__(self, style: FigureStyle, low: np.ndarray, high: np.ndarray, legend_entries: int,
                 legend_chars: int, title_lines: int) -> None:
        self.style, self.low, self.high = style, np.asarray(low, float), np.asarray(high, float)
        rx, ry, rz = self.high - self.low
        em = style.font_pt / 72
        title_in = (title_lines * 1.25 + 0.8) * em
        if style.size == "column":
            # The 3D view of a tall robot is narrow: the legend goes beside it, not below.
            legend_w = (legend_chars * 0.55 + 3.5) * em
            k = (style.width_in - 12.5 * em) / (2 * rx + ry)  # inches per mm in the projection row
            k = min(k, 0.8 * style.width_in / rz)  # a thin robot: the row not much taller than wide
            height3 = max(0.62 * style.width_in, (legend_entries * 1.35 + 1) * em)
            row = k * rz + 5.5 * em
            self.fig = new_figure(style, title_in + height3 + row + 0.15 + 0.6 * em)
            self.fig.get_layout_engine().set(h_pad=0.6 * em)  # room for the 3D view's x and y labels
            grid = self.fig.add_gridspec(2, 3, width_ratios=[rx, ry, rx], height_ratios=[height3, row])
            top = grid[0, :].subgridspec(1, 2, width_ratios=[style.width_in - legend_w, legend_w])
            self.ax3 = self.fig.add_subplot(top[0, 0], projection="3d", computed_zorder=False)
            self.legend_ax = self.fig.add_subplot(top[0, 1])
            self.legend_ax.set_axis_off()
            self.axes2 = [self.fig.add_subplot(grid[1, j]) for j in range(3)]
            self.shrink = [False, False, True]  # x-y: its box shrinks to the data, not padded to z's height
            self.legend = {"loc": "center left"}
        else:
            legend_w = (legend_chars * 0.6 + 4) * em
            width = style.width_in - legend_w
            margin_w, margin_h = 7 * em, 2 * 5.5 * em
            k = (0.5 * width - margin_w) / (rx + ry)  # the projections take at most half the width
            if style.print:
                height = min(max(k * (rz + ry) + margin_h + title_in, 3.2), 0.9 * style.width_in)
            else:
                from .style import SCREEN_HEIGHT_IN
                height = SCREEN_HEIGHT_IN
            k = min(k, (height - title_in - margin_h) / (rz + ry))
            block = k * (rx + ry) + margin_w
            self.fig = new_figure(style, height)
            grid = self.fig.add_gridspec(2, 3, width_ratios=[max(width - block, 0.3 * width) / k, rx, ry],
                                         height_ratios=[rz, ry])
            self.ax3 = self.fig.add_subplot(grid[:, 0], projection="3d", computed_zorder=False)
            self.axes2 = [self.fig.add_subplot(grid[0, 1]), self.fig.add_subplot(grid[0, 2]),
                          self.fig.add_subplot(grid[1, 1])]
            self.shrink = [False, False, False]
            self.legend_ax = None
            self.legend = {"loc": "outside right upper"}

    def each(self):
        """The panels to draw in.

        Yields
        ------
        (axes, view)
            The 3D view (view None), then each projection (view: its two axes).
        """
        yield self.ax3, None
        for ax, (i, j, _name) in zip(self.axes2, VIEWS, strict=True):
            yield ax, (i, j)

    def finish(self, title: str, handles: list) -> None:
        """Titles, labels, legend, limits at one common scale and ticks that do not collide.

        Parameters
        ----------
        title : str
        handles : list of matplotlib artists
            The legend's entries.
        """
        style = self.style
        self.fig.suptitle(wrap(title, style))
        (self.legend_ax or self.fig).legend(handles=handles, **self.legend)
        self.zoom = 0.8 if style.size == "column" else 0.9
        setup_3d(self.ax3, self.low, self.high, style, self.zoom)
        for ax, (i, j, name) in zip(self.axes2, VIEWS, strict=True):
            ax.set_xlabel(f"{_AXIS[i]} (mm)")
            ax.set_ylabel(f"{_AXIS[j]} (mm)")
            ax.set_title(name if style.size == "column" else f"{name} projection")
            ax.grid(True, alpha=0.5)
            ax.set_xlim(self.low[i], self.high[i])
            ax.set_ylim(self.low[j], self.high[j])
        # y-z sits right of x-z at the same z limits: its z tick labels would repeat x-z's
        self.axes2[1].tick_params(labelleft=False)
        self.axes2[1].set_ylabel("")
        for _ in range(2):  # the layout depends on the tick labels, which depend on the limits
            self.fig.draw_without_rendering()
            self._common_scale()
        self.fig.set_layout_engine("none")

    def _box_in(self, ax) -> tuple[float, float]:
        box = ax.get_position(original=True)
        width, height = self.fig.get_size_inches()
        return box.width * width, box.height * height

    def _common_scale(self) -> None:
        """Limits that put every projection at the same inches per mm, filling its box."""
        style = self.style
        sizes = [self._box_in(ax) for ax in self.axes2]
        ranges = [(self.high[i] - self.low[i], self.high[j] - self.low[j]) for i, j, _ in VIEWS]
        scale = min(min(w / rh, h / rv) for (w, h), (rh, rv) in zip(sizes, ranges, strict=True))
        for ax, (i, j, _), (w, h), shrink in zip(self.axes2, VIEWS, sizes, self.shrink, strict=True):
            for k, length, setter, fill in ((i, w, ax.set_xlim, True), (j, h, ax.set_ylim, not shrink)):
                centre = (self.low[k] + self.high[k]) / 2
                half = length / scale / 2 if fill else (self.high[k] - self.low[k]) / 2
                setter(centre - half, centre + half)
            ax.set_aspect("equal", adjustable="box", anchor="S")
            nice_ticks(ax, w, "x", style)
            nice_ticks(ax, min(h, (self.high[j] - self.low[j]) * scale) if shrink else h, "y", style, vertical=True)
        _ticks_3d(self.ax3, self.low, self.high, min(self._box_in(self.ax3)), style)
        pads_3d(self.ax3, style, self.zoom)


def setup_3d(ax, low, high, style: FigureStyle, zoom: float, size_in: float | None = None) -> None:
    """A 3D panel at true proportions: limits, box aspect from their ranges, the style's view, labels.

    Parameters
    ----------
    ax : mplot3d Axes3D
    low, high : array_like, shape (3,)
        Limits, mm.
    style : FigureStyle
    zoom : float
        The box's zoom (< 1 keeps the labels inside the panel).
    size_in : float, optional
        The box's size across, inches (default 0.4 of the figure's width).
    """
    for k, setter in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        setter(low[k], high[k])
    spans = np.maximum(np.asarray(high) - np.asarray(low), 1e-9)
    # mplot3d puts its tick and axis labels outside the box, and constrained layout does not
    # see them: ``zoom`` < 1 keeps them inside the panel
    ax.set_box_aspect(spans / spans.max(), zoom=zoom)
    ax.view_init(elev=style.view[0], azim=style.view[1])
    pads_3d(ax, style, zoom)
    _ticks_3d(ax, low, high, size_in or 0.4 * style.width_in, style)


def pads_3d(ax, style: FigureStyle, zoom: float) -> None:
    """Tick and axis label distances of a 3D panel, in the panel's present size.

    mplot3d moves an axis's labels off the box by a share of the other axes' ranges, in units
    of the panel's size rather than the font's: scaled back by those ranges, by the box's size
    in the panel and by the font, every axis's labels sit as close to it as in a 3.5 in column
    figure (where the constants were set by eye).

    Parameters
    ----------
    ax : mplot3d Axes3D
    style : FigureStyle
    zoom : float
        The box's zoom.
    """
    spans = np.ptp(np.array([ax.get_xlim(), ax.get_ylim(), ax.get_zlim()]), axis=1)
    size = ax.get_figure().get_size_inches() * ax.get_position().size  # the panel, inches
    relative = (zoom * size.min() / size.sum()) / 0.4  # the box's share of the panel, against a column's
    for k, axis in enumerate((ax.xaxis, ax.yaxis, ax.zaxis)):
        share = max(np.delete(spans, k)) / spans.max() * relative * 7 / style.font_pt
        tick, label = (6, 22) if k == 2 else (4, 13)  # z's labels stand beside vertical tick labels
        axis.set_tick_params(pad=float(np.clip(tick / share - 8, -6, 40)))
        axis.labelpad = float(np.clip(label / share - 21, -12, 60))


def _ticks_3d(ax, low, high, size_in: float, style: FigureStyle) -> None:
    """Ticks of a 3D panel whose box is about ``size_in`` across: fewer on its shorter axes. An
    axis too short for two tick labels (a thin robot's x and y) gets one, at a round value
    near its middle, and its label without the unit, so that the corner stays legible."""
    from matplotlib.ticker import FixedLocator

    spans = np.maximum(np.asarray(high) - np.asarray(low), 1e-9)
    em = style.font_pt / 72
    for k, name in enumerate(_AXIS):
        length = 0.3 * size_in * spans[k] / spans.max()
        axis = getattr(ax, f"{name}axis")
        if length < 1.2 * em:
            step = 10.0 ** np.floor(np.log10(spans[k] / 2))
            axis.set_major_locator(FixedLocator([step * np.round((low[k] + high[k]) / 2 / step)]))
            axis.set_label_text(name)
        else:
            # sparse: an axis label sits at the middle of its axis, between the tick labels
            nice_ticks(ax, length, name, style)
            axis.set_label_text(f"{name} (mm)")
