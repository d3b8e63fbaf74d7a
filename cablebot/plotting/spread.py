"""The figures of many samples: a tolerance run's bands about the nominal shape and its tip
ellipse, and a workspace's tip cloud with its hull, in the three projections."""

from __future__ import annotations

import numpy as np

from .style import BACKBONE, ERROR, UNPULLED, FigureStyle, drawing, new_figure, save, wrap

__all__ = ["tolerance_figure", "workspace_figure"]

#: The projections drawn: (horizontal, vertical) coordinate and their names.
PROJECTIONS = ((0, 2, "x", "z"), (1, 2, "y", "z"), (0, 1, "x", "y"))
#: Sampled shapes drawn behind the bands at most (more only darkens them).
DRAWN_SAMPLES = 60
#: chi-square's 95% quantile with 2 degrees of freedom: the 95% ellipse of a normal point.
CHI2_95_2 = 5.991464547107979


def _ellipse(mean: np.ndarray, cov: np.ndarray, count: int = 90) -> np.ndarray:
    """The 95% ellipse of a 2D normal, as (count, 2) points."""
    values, vectors = np.linalg.eigh(cov)
    t = np.linspace(0.0, 2.0 * np.pi, count)
    circle = np.stack([np.cos(t), np.sin(t)], axis=1) * np.sqrt(CHI2_95_2 * np.clip(values, 0.0, None))
    return mean + circle @ vectors.T


def tolerance_figure(
    nominal: np.ndarray,
    points: np.ndarray,
    title: str,
    path,
    *,
    style: FigureStyle | None = None,
    fmt: str = "png",
):
    """Write the tolerance figure and return it.

    Three projections of the nominal shape (green) with every disk's 2.5 to 97.5 percentile
    band of the samples (shaded) and a few sampled shapes (grey); a fourth panel: the sampled
    tips about their mean in x and y with the 95% ellipse of their covariance.

    Parameters
    ----------
    nominal : numpy.ndarray, shape (n + 1, 3)
    points : numpy.ndarray, shape (M, n + 1, 3)
        The solved samples' disk points.
    title : str
    path : str, pathlib.Path or binary file object
    style : FigureStyle, optional
    fmt : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    style = style or FigureStyle()
    low = np.percentile(points, 2.5, axis=0)
    high = np.percentile(points, 97.5, axis=0)
    shown = points[:: max(1, len(points) // DRAWN_SAMPLES)]
    with drawing(style):
        # two rows of two: a column's panels are half its width, and as high as that
        fig = new_figure(style, style.width_in * (0.95 if style.size == "column" else 0.62))
        axes = fig.subplots(2, 2).ravel()
        for ax, (h, v, hn, vn) in zip(axes[:3], PROJECTIONS, strict=True):
            for sample in shown:
                ax.plot(sample[:, h], sample[:, v], color=UNPULLED, lw=style.lw(0.4), alpha=0.5)
            if v == 2:  # along the robot: the band of the horizontal coordinate at each disk's height
                ax.fill_betweenx(nominal[:, v], low[:, h], high[:, h], color=BACKBONE, alpha=0.25, lw=0)
            else:  # the top view: each disk's box of percentiles
                for k in range(len(nominal)):
                    ax.add_patch(_box(low[k, h], high[k, h], low[k, v], high[k, v], BACKBONE))
            ax.plot(
                nominal[:, h], nominal[:, v], color=BACKBONE, lw=style.lw(1.2), marker="o", ms=style.marker(2) ** 0.5
            )
            _projection(ax, hn, vn, f"{hn}{vn}: nominal, 95% band")
        tips = points[:, -1, :2]
        mean = tips.mean(axis=0)
        ax = axes[3]
        ax.scatter(tips[:, 0] - mean[0], tips[:, 1] - mean[1], s=style.marker(3), color=UNPULLED, lw=0)
        if len(tips) > 2:
            ring = _ellipse(np.zeros(2), np.cov(tips, rowvar=False))
            ax.plot(ring[:, 0], ring[:, 1], color=ERROR, lw=style.lw(1.2))
        ax.plot(
            [nominal[-1, 0] - mean[0]],
            [nominal[-1, 1] - mean[1]],
            marker="+",
            color=BACKBONE,
            ms=style.marker(6) ** 0.5,
            lw=0,
        )
        _projection(ax, "tip x \u2212 mean", "tip y \u2212 mean", f"tip: {len(tips)} samples, 95% ellipse")
        _finish(fig, title, path, fmt, style)
    return fig


def _box(x0: float, x1: float, y0: float, y1: float, colour: str):
    from matplotlib.patches import Rectangle

    return Rectangle((x0, y0), x1 - x0, y1 - y0, color=colour, alpha=0.25, lw=0)


def workspace_figure(tips: np.ndarray, title: str, path, *, style: FigureStyle | None = None, fmt: str = "png"):
    """Write the workspace figure and return it: the reachable tips in three projections, each
    with the outline of their projection's convex hull.

    Parameters
    ----------
    tips : numpy.ndarray, shape (M, 3)
    title : str
    path : str, pathlib.Path or binary file object
    style : FigureStyle, optional
    fmt : str, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    style = style or FigureStyle()
    with drawing(style):
        fig = new_figure(style, style.width_in * 0.36)
        axes = fig.subplots(1, 3)
        for ax, (h, v, hn, vn) in zip(axes, PROJECTIONS, strict=True):
            flat = tips[:, [h, v]]
            ax.scatter(flat[:, 0], flat[:, 1], s=style.marker(3), color=BACKBONE, lw=0)
            outline = _hull_2d(flat)
            if outline is not None:
                ax.plot(outline[:, 0], outline[:, 1], color=ERROR, lw=style.lw(1.0))
            _projection(ax, hn, vn, f"{hn}{vn}: tips, hull")
        _finish(fig, title, path, fmt, style)
    return fig


def _projection(ax, horizontal: str, vertical: str, title: str) -> None:
    """A projection's axes named, its title, and one scale on both (a circle drawn round)."""
    ax.set_xlabel(f"{horizontal} (mm)")
    ax.set_ylabel(f"{vertical} (mm)")
    ax.set_title(title)
    ax.set_aspect("equal", adjustable="datalim")


def _finish(fig, title: str, path, fmt: str, style: FigureStyle) -> None:
    """The figure's title (or the one the style gives, or none), then the file."""
    shown = style.title_for(title)
    if shown.strip():
        fig.suptitle(wrap(shown, style))
    save(fig, path, fmt, style, title=title)


def _hull_2d(flat: np.ndarray) -> np.ndarray | None:
    """The closed outline of the points' convex hull (None: fewer than 3 points or all on a line)."""
    from scipy.spatial import ConvexHull, QhullError

    if len(flat) < 3:
        return None
    try:
        hull = ConvexHull(flat)
    except QhullError:
        return None
    ring = flat[hull.vertices]
    return np.vstack([ring, ring[:1]])
