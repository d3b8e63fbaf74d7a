"""Drawing one robot shape into a 3D or a 2D (projection) panel, and its legend entries."""

from __future__ import annotations

import numpy as np

from .style import BACKBONE, HOLE, FigureStyle, cable_style

#: Line widths (pt) and marker diameters (pt) at a 10 pt font; FigureStyle scales them.
BACKBONE_LW, CABLE_LW, DISK_LW, MARKER_PT = 1.8, 1.0, 0.5, 4.0
FADED = 0.5
# Painter's order (the 3D panels too: computed_zorder is off, so markers stay on top).
Z_DISK, Z_BACKBONE, Z_CABLE, Z_HOLE, Z_POINT = 1.0, 2.0, 2.5, 3.0, 3.5


def pick(points, view):
    """The coordinates a panel draws.

    Parameters
    ----------
    points : array_like, shape (..., 3)
        mm.
    view : tuple of two int, or None
        The projection's axes; None for the 3D panel.

    Returns
    -------
    tuple of numpy.ndarray, each shape (...)
        x, y, z (view None) or the two of ``view``.
    """
    points = np.asarray(points)
    if view is None:
        return points[..., 0], points[..., 1], points[..., 2]
    return points[..., view[0]], points[..., view[1]]


def last_disks(shape) -> dict:
    """The disk every cable is fixed to (n for a cable that runs to the tip).

    Parameters
    ----------
    shape : api.Shape

    Returns
    -------
    dict of str to int
    """
    tip = len(shape.points) - 1
    return {name: tip if c.last_disk is None else int(c.last_disk) for name, c in shape.cables.items()}


def cable_paths(shape) -> dict:
    """What a figure draws of every cable: its holes in disks 0..its last disk.

    A cable fixed part-way (``end_disk``) has holes in the disks above it only as the disks'
    geometry: the cable does not pass them.

    Parameters
    ----------
    shape : api.Shape

    Returns
    -------
    dict of str to numpy.ndarray, shape (e+1, 3)
        mm.
    """
    ends = last_disks(shape)
    return {name: h[: ends[name] + 1] for name, h in shape.holes.items()}


def disk_circles(profile, radius: float, samples: int = 48) -> np.ndarray:
    """Rim of every disk: circles of ``radius`` about each centre, in the plane of the disk's (u, v).

    Parameters
    ----------
    profile : a profile
        Its points (n+1, 3) mm and frames (n+1, 3, 3).
    radius : float
        mm.
    samples : int, optional
        Points per rim, less one (the last closes it).

    Returns
    -------
    numpy.ndarray, shape (n+1, samples + 1, 3)
        mm.
    """
    t = np.linspace(0, 2 * np.pi, samples + 1)
    ring = np.stack([np.cos(t), np.sin(t)], axis=1)  # (S, 2)
    u, v = profile.frames[:, :, 0], profile.frames[:, :, 1]  # (n+1, 3)
    return profile.points[:, None, :] + radius * (ring[None, :, :1] * u[:, None] + ring[None, :, 1:] * v[:, None])


def broken_polyline(rims: np.ndarray) -> np.ndarray:
    """Several closed curves as one polyline with NaN breaks.

    Parameters
    ----------
    rims : numpy.ndarray, shape (k, S, 3)

    Returns
    -------
    numpy.ndarray, shape (k (S+1), 3)
    """
    gaps = np.full((len(rims), 1, 3), np.nan)
    return np.concatenate([rims, gaps], axis=1).reshape(-1, 3)


def scatter(
    ax,
    view,
    points,
    style: FigureStyle,
    colour,
    *,
    diameter: float = MARKER_PT,
    alpha: float = 1.0,
    zorder: float = Z_POINT,
    **kw,
) -> None:
    """Markers at points in a 3D or a 2D panel.

    Parameters
    ----------
    ax : matplotlib Axes
    view : tuple of two int, or None
    points : numpy.ndarray, shape (k, 3)
        mm.
    style : FigureStyle
    colour : matplotlib colour
    diameter : float, optional
        Marker diameter at a 10 pt font, pt.
    alpha, zorder : float, optional
    **kw
        Passed to ``ax.scatter``.
    """
    if view is None:
        kw["depthshade"] = False
    ax.scatter(
        *pick(points, view),
        s=style.marker(diameter),
        color=colour,
        alpha=alpha,
        zorder=zorder,
        linewidths=style.lw(0.8) if "edgecolors" in kw else 0,
        **kw,
    )


def draw_shape(
    ax, view, shape, colour, style: FigureStyle, radius: float, *, faded: bool = False, dashed: bool = False
) -> None:
    """Draw one shape: backbone, disks, every cable with its hole markers, backbone markers.

    Parameters
    ----------
    ax : matplotlib Axes
    view : tuple of two int, or None
    shape : a profile
    colour : matplotlib colour
        The backbone's and the disks'.
    style : FigureStyle
    radius : float
        Disk radius, mm.
    faded : bool, optional
        Lighter (the unpulled robot).
    dashed : bool, optional
        A second model of the same pull: backbone and cables dashed, no disks or markers.
    """
    alpha = FADED if faded else 1.0
    ls = (0, (4, 2)) if dashed else "-"
    ax.plot(*pick(shape.points, view), color=colour, lw=style.lw(BACKBONE_LW), alpha=alpha, ls=ls, zorder=Z_BACKBONE)
    if style.disks and not dashed:
        rims = broken_polyline(disk_circles(shape, radius))
        ax.plot(*pick(rims, view), color=colour, lw=style.lw(DISK_LW), alpha=0.8 * alpha, zorder=Z_DISK)
    for k, (name, holes) in enumerate(cable_paths(shape).items()):
        line, cable_ls, _ = cable_style(k)
        ax.plot(
            *pick(holes, view),
            color=line,
            lw=style.lw(CABLE_LW),
            alpha=alpha,
            ls=ls if dashed else cable_ls,
            zorder=Z_CABLE,
            gid=f"cable {name}",
        )
        if not dashed:
            scatter(ax, view, holes, style, HOLE, alpha=alpha, zorder=Z_HOLE, gid=f"holes {name}")
    if not dashed:
        scatter(ax, view, shape.points, style, BACKBONE, alpha=alpha)


def legend_handles(entries, style: FigureStyle, shape, radius: float | None) -> list:
    """Legend entries: each shape, the markers, each cable of ``shape`` and the disks.

    A cable that ends before the tip says the disk it ends at.

    Parameters
    ----------
    entries : list of (colour, label, faded)
    style : FigureStyle
    shape : a profile
        Its cables are listed.
    radius : float or None
        Disk radius, mm (None: no disk entry).

    Returns
    -------
    list of matplotlib.lines.Line2D
    """
    from matplotlib.lines import Line2D

    ms = MARKER_PT * style.scale * 1.3
    handles = [
        Line2D([], [], color=c, lw=style.lw(BACKBONE_LW), alpha=FADED if f else 1.0, label=lab) for c, lab, f in entries
    ]
    handles += [
        Line2D([], [], color=BACKBONE, marker="o", ms=ms, ls="none", label="backbone points"),
        Line2D([], [], color=HOLE, marker="o", ms=ms, ls="none", label="cable holes"),
    ]
    ends, tip = last_disks(shape), len(shape.points) - 1
    for k, (name, end) in enumerate(ends.items()):
        line, ls, _ = cable_style(k)
        label = "cable" if list(ends) == ["cable"] else f"cable {name}"
        handles.append(
            Line2D(
                [],
                [],
                color=line,
                lw=style.lw(CABLE_LW),
                ls=ls,
                label=label + (f" (to disk {end})" if end < tip else ""),
            )
        )
    if radius is not None and style.disks:
        from .text import length_unit, tick_text

        per, unit = length_unit(radius)
        handles.append(
            Line2D(
                [],
                [],
                color="#555555",
                marker="o",
                ms=3.2 * ms,
                mfc="none",
                mew=style.lw(DISK_LW),
                ls="none",
                label=f"disks (radius {tick_text(radius, per)} {unit})",
            )
        )
    return handles
