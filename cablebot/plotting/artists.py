"""Drawing one robot shape into a 3D or a 2D (projection) panel, and its legend entries."""

from __future__ import annotations

import numpy as np

from .style import BACKBONE, HOLE, FigureStyle, cable_style, section_style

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


def sections(shape) -> list[tuple[int, list[str]]]:
    """The cables grouped by the disk they end at, base first: a robot's sections.

    Parameters
    ----------
    shape : api.Shape

    Returns
    -------
    list of (int, list of str)
        Each section's last disk and its cables, in the routing's order.
    """
    groups: dict[int, list[str]] = {}
    for name, end in last_disks(shape).items():
        groups.setdefault(end, []).append(name)
    return sorted(groups.items())


def cable_looks(shape) -> dict:
    """Every cable's colour, matplotlib line style and plotly dash.

    One section: each cable its own pair (``style.cable_style``); several: each section a hue
    family, its cables shades and patterns of it (``style.section_style``), so that nine
    cables read as three groups of three.

    Parameters
    ----------
    shape : api.Shape

    Returns
    -------
    dict of str to (str, object, str)
    """
    parts = sections(shape)
    if len(parts) == 1:
        return {name: cable_style(k) for k, name in enumerate(parts[0][1])}
    return {name: section_style(i, k) for i, (_end, names) in enumerate(parts) for k, name in enumerate(names)}


def driven(shapes) -> set:
    """The cables whose holes a figure marks: those held or pulled with a tension in any of
    ``shapes`` (every cable when none is).

    The holes of a cable left free say nothing a reader looks for and, on a robot of many
    cables, hide the backbone.

    Parameters
    ----------
    shapes : list of api.Shape

    Returns
    -------
    set of str
    """
    names = {name for s in shapes for name, c in s.cables.items() if c.mode != "free"}
    return names or {name for s in shapes for name in s.cables}


def hole_marks(shapes, style: FigureStyle) -> tuple[set, float]:
    """The cables whose holes are marked and the markers' diameter at a 10 pt font, pt.

    an empty set with ``style.holes`` off; smaller markers when more than three cables' are marked.

    Parameters
    ----------
    shapes : list of api.Shape
    style : FigureStyle

    Returns
    -------
    names : set of str
    diameter : float
    """
    names = driven(shapes) if style.holes else set()
    return names, MARKER_PT * (1.0 if len(names) <= 3 else 0.7)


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
    ax,
    view,
    shape,
    colour,
    style: FigureStyle,
    radius: float,
    *,
    faded: bool = False,
    dashed: bool = False,
    marks: tuple[set, float] | None = None,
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
    marks : (set of str, float), optional
        The cables whose holes are marked and the markers' diameter (``hole_marks``; default:
        every cable's, at MARKER_PT).
    """
    marked, diameter = marks if marks is not None else (set(shape.cables), MARKER_PT)
    looks = cable_looks(shape)
    alpha = FADED if faded else 1.0
    ls = (0, (4, 2)) if dashed else "-"
    ax.plot(*pick(shape.points, view), color=colour, lw=style.lw(BACKBONE_LW), alpha=alpha, ls=ls, zorder=Z_BACKBONE)
    if style.disks and not dashed:
        rims = broken_polyline(disk_circles(shape, radius))
        ax.plot(*pick(rims, view), color=colour, lw=style.lw(DISK_LW), alpha=0.8 * alpha, zorder=Z_DISK)
    for name, holes in cable_paths(shape).items():
        line, cable_ls, _ = looks[name]
        ax.plot(
            *pick(holes, view),
            color=line,
            lw=style.lw(CABLE_LW),
            alpha=alpha,
            ls=ls if dashed else cable_ls,
            zorder=Z_CABLE,
            gid=f"cable {name}",
        )
        if not dashed and name in marked:
            scatter(ax, view, holes, style, HOLE, diameter=diameter, alpha=alpha, zorder=Z_HOLE, gid=f"holes {name}")
    if not dashed:
        scatter(ax, view, shape.points, style, BACKBONE, alpha=alpha)


def legend_handles(entries, style: FigureStyle, shape, radius: float | None, holes: bool = True) -> list:
    """Legend entries: each shape, the markers, each cable of ``shape`` (or each section) and the disks.

    A cable that ends before the tip says the disk it ends at; cables ending at several
    disks are listed a section to an entry, "section 1 (disk 5): s1a, s1b, s1c".

    Parameters
    ----------
    entries : list of (colour, label, faded)
    style : FigureStyle
    shape : a profile
        Its cables are listed.
    radius : float or None
        Disk radius, mm (None: no disk entry).
    holes : bool, optional
        Holes are marked (an entry for them).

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
    ]
    if holes:
        handles.append(Line2D([], [], color=HOLE, marker="o", ms=ms, ls="none", label="cable holes"))
    ends, tip = last_disks(shape), len(shape.points) - 1
    parts = sections(shape)
    for i, (end, names) in enumerate(parts if len(parts) > 1 else []):
        listed = ", ".join(names) if len(names) <= 4 else f"{names[0]} ... {names[-1]} ({len(names)} cables)"
        handles.append(
            Line2D(
                [],
                [],
                color=section_style(i, 0)[0],
                lw=style.lw(CABLE_LW) * 1.5,
                label=f"section {i + 1} (disk {end}): {listed}",
            )
        )
    for k, (name, end) in enumerate(ends.items() if len(parts) == 1 else []):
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
