"""The profile figure (the paper's Figs. 10 to 12): the unpulled robot and every pull."""

from __future__ import annotations

import numpy as np

from .artists import BACKBONE_LW, cable_paths, disk_circles, draw_shape, hole_marks, legend_handles
from .panels import Panels, data_bounds
from .style import UNPULLED, FigureStyle, drawing, pull_colours, save


def unpulled(shape) -> bool:
    """Whether no cable of a shape is held at a pull or pulled with a tension.

    Parameters
    ----------
    shape : api.Shape

    Returns
    -------
    bool
    """
    return not any(
        (c.mode == "held" and c.pull_mm) or (c.mode == "tension" and c.tension) for c in shape.cables.values()
    )


def pull_label(shape) -> str:
    """A shape's legend text: "pull P mm" (one cable), or every driven cable's "NAME P mm" (or
    "NAME T unit").

    Parameters
    ----------
    shape : api.Shape

    Returns
    -------
    str
    """
    if shape.single:
        return f"pull {next(iter(shape.cables.values())).pull_mm or 0.0:g} mm"
    return ", ".join(
        f"{name} {c.pull_mm:g} mm" if c.mode == "held" else f"{name} {c.tension:g} {shape.tension_unit}"
        for name, c in shape.cables.items()
        if c.mode != "free"
    )


def disk_radius(robot, given: float | None = None) -> float:
    """The rim drawn for every disk: ``given``, else the robot's disk radius, else 1.25 a (the
    largest, for a robot with per-disk radii).

    Parameters
    ----------
    robot : Robot
    given : float, optional
        mm.

    Returns
    -------
    float
        mm.
    """
    if given:
        return given
    radii = robot.disk_radii_mm
    return float(radii.max()) if radii is not None else 1.25 * float(robot.hole_radii_mm.max())


def shape_styles(shapes, labels: list[str] | None = None) -> list[tuple]:
    """The look of every shape: the unpulled robot light grey and faded, the pulls in the palette.

    Parameters
    ----------
    shapes : list of profiles
        In the order given (ascending pulls: light to dark).
    labels : list of str, optional
        Legend text of each (default "unpulled" or "pull P mm").

    Returns
    -------
    list of (colour, label, faded)
    """
    still = [unpulled(s) for s in shapes]
    colours = pull_colours(still.count(False))
    styles = []
    for k, shape in enumerate(shapes):
        text = labels[k] if labels else None
        if still[k]:
            styles.append((UNPULLED, text or "unpulled", True))
        else:
            styles.append((colours[still[:k].count(False)], text or pull_label(shape), False))
    return styles


def shape_points(shapes, radius: float, style: FigureStyle) -> list[np.ndarray]:
    """Every point a figure of ``shapes`` draws (backbone, holes, disk rims when drawn), for its bounds.

    Parameters
    ----------
    shapes : list of profiles
    radius : float
        Disk radius, mm.
    style : FigureStyle

    Returns
    -------
    list of numpy.ndarray, each shape (..., 3)
        mm.
    """
    out = []
    for s in shapes:
        out += [s.points, *cable_paths(s).values()]
        if style.disks:
            out.append(disk_circles(s, radius, samples=16))
    return out


def start_panels(style: FigureStyle, shapes, radius: float, title: str, handles: list, extra_points=()) -> Panels:
    """The Panels of a figure of ``shapes``, with bounds from all of them and ``extra_points``.

    Parameters
    ----------
    style : FigureStyle
    shapes : list of profiles
    radius : float
        Disk radius, mm.
    title : str
        Wrapped to the figure's width.
    handles : list of matplotlib artists
        The legend's entries.
    extra_points : iterable of array_like, shape (k, 3), optional
        mm.

    Returns
    -------
    Panels
    """
    low, high = data_bounds(shape_points(shapes, radius, style) + list(extra_points))
    return Panels(style, low, high, title, handles, tips=[s.points[-1] for s in shapes])


def figure_title(title: str, description: str | None, style: FigureStyle) -> str:
    """The title a profile figure draws: ``title``, and under it the description on screen only.

    A print figure goes into a paper whose caption says what the description says; drawn
    there it would take a column figure's height (five lines for routings/two_section.yaml)
    and crowd the panels. The file keeps it in its metadata (see ``style.save``).

    Parameters
    ----------
    title : str
        The routing's name.
    description : str or None
        The routing's description.
    style : FigureStyle

    Returns
    -------
    str
    """
    shown = description.strip() if description else ""
    return title + (f"\n{shown}" if shown and not style.print else "")


def profiles_figure(
    profiles,
    title: str,
    path,
    *,
    style: FigureStyle | None = None,
    fmt: str = "png",
    disk_radius_mm: float | None = None,
    labels: list[str] | None = None,
    overlay: list | None = None,
    description: str | None = None,
):
    """Write a figure: the unpulled robot and every profile in one 3D view and the x-z, y-z and
    x-y projections at one common scale.

    Parameters
    ----------
    profiles : list of Profile, CablesProfile or RodProfile
        The shapes, ascending pulls (a profile at zero pull is drawn as the unpulled robot).
    title : str
        Drawn as it is (a ``$`` is a dollar sign, never mathtext), wrapped to the width,
        unless the style gives its own or none (``FigureStyle.title_for``).
    path : str, Path or binary file object
        Where the figure goes, in format ``fmt``.
    fmt : str, optional
        png, pdf or svg.
    style : FigureStyle
        Size preset, resolution, 3D view, disks.
    disk_radius_mm : float, optional
        Rim drawn for every disk (default: the robot's disk radius, else 1.25 a).
    labels : list of str, optional
        Legend text of each profile, instead of "pull P mm".
    overlay : list, optional
        A second shape of each profile (the elastic rod), drawn dashed in the same colour.
    description : str, optional
        The routing's description: drawn under the title on screen, kept in the file's
        metadata on every preset (a print figure's caption says it; see ``figure_title``).

    Returns
    -------
    matplotlib.figure.Figure
        The figure, already saved (for inspection).
    """
    from matplotlib.lines import Line2D

    style = style or FigureStyle()
    radius = disk_radius(profiles[0].robot, disk_radius_mm)
    with drawing(style):
        styles = shape_styles(profiles, labels)
        marks = hole_marks(profiles, style)
        handles = legend_handles(styles, style, profiles[0], radius, holes=bool(marks[0]))
        if overlay is not None:
            handles += [
                Line2D([], [], color="#555555", lw=style.lw(BACKBONE_LW), label="kinematic model"),
                Line2D([], [], color="#555555", lw=style.lw(BACKBONE_LW), ls=(0, (4, 2)), label="elastic rod"),
            ]
        shown = list(profiles) + [o for o, (_c, _l, f) in zip(overlay or [], styles, strict=False) if not f]
        drawn_title = style.title_for(figure_title(title, description, style))
        panels = start_panels(style, shown, radius, drawn_title, handles)
        for ax, view in panels.each():
            for k, (shape, (colour, _label, faded)) in enumerate(zip(profiles, styles, strict=True)):
                draw_shape(ax, view, shape, colour, style, radius, faded=faded, marks=marks)
                if overlay is not None and not faded:
                    draw_shape(ax, view, overlay[k], colour, style, radius, dashed=True)
        save(panels.fig, path, fmt, style, title=title, description=description)
    return panels.fig
