"""An interactive view: one self-contained HTML page (plotly.js inside it, no network) with a 3D
view of the profiles that the reader can rotate and zoom. plotly is the optional extra
``cablebot[html]``."""

from __future__ import annotations

import html
import textwrap

import numpy as np

from ..errors import InputError
from .artists import broken_polyline, cable_looks, cable_paths, disk_circles, sections
from .panels import data_bounds
from .profiles import disk_radius, shape_styles
from .space3d import turned_view
from .style import BACKBONE, HOLE, FigureStyle, section_style

#: plotly.js's camera: a perspective of this vertical field of view, radians (gl-plot3d's fovy).
FOVY = np.pi / 4
#: The share of the view's half-width and half-height the box may fill: room for the tick
#: labels and axis titles plotly draws outside the box.
FILL = 0.78
#: Title lines wrapped at this many characters (plotly draws a title on one line, cut at the
#: page's edges).
TITLE_CHARS = 90


def camera_eye(ratio, view: tuple[float, float], aspect: float = 1.0) -> np.ndarray:
    """Where the camera goes so that the whole box is in view, as near as that allows.

    plotly draws the box at ``ratio`` (its sides, the largest 1) centred on the origin and looks
    from the eye at the origin, z up, through a perspective of FOVY; every corner of the box
    is kept within FILL of the view's half-height and half-width (``aspect``: width over
    height; 1 holds for any window wider than tall).

    Parameters
    ----------
    ratio : array_like, shape (3,)
        The box's sides, plotly's ``aspectratio``.
    view : tuple of float
        Elevation and azimuth, degrees (as matplotlib's).
    aspect : float, optional

    Returns
    -------
    numpy.ndarray, shape (3,)
        plotly's ``camera.eye``.
    """
    elev, azim = np.radians(view)
    back = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])  # to the eye
    right = np.array([-np.sin(azim), np.cos(azim), 0.0])
    up = np.cross(back, right)
    half = np.asarray(ratio, float) / 2
    corners = np.array(np.meshgrid(*[(-h, h) for h in half], indexing="ij")).reshape(3, -1).T
    tan_y = FILL * np.tan(FOVY / 2)
    # a corner at depth (distance - corner . back) is in view when its offsets across are
    # within tan times that depth
    needed = corners @ back + np.maximum(np.abs(corners @ up) / tan_y, np.abs(corners @ right) / (aspect * tan_y))
    return float(np.max(needed)) * back


def _ticks(span: float) -> int:
    """At most this many ticks on an axis of the box's ``span`` (its largest 1): a short axis's
    labels piled on each other at plotly's default."""
    return int(np.clip(round(7 * span), 3, 7))


def plotly_module():
    """plotly.graph_objects, imported.

    Returns
    -------
    module

    Raises
    ------
    InputError
        plotly is not installed (the message names the extra).
    """
    try:
        import plotly.graph_objects as go
    except ImportError:
        raise InputError(
            "an HTML figure needs plotly, the optional extra cablebot[html] (pip install 'cablebot[html]')",
            field="path",
        ) from None
    return go


def _hex(colour) -> str:
    from matplotlib.colors import to_hex

    return to_hex(colour)


def html_view(
    profiles, title: str, labels: list[str] | None = None, disks: bool = True, view: tuple[float, float] | None = None
) -> str:
    """The interactive page, as text: every profile's backbone, disks, cables and markers.

    Cables each in their colour and dash, on the disks they pass; true proportions (aspect from
    the data); user text is HTML-escaped (plotly reads tags in titles and legends).

    Parameters
    ----------
    profiles : list of profiles
    title : str
    labels : list of str, optional
        Legend text of each profile.
    disks : bool, optional
        Draw the disks' rims.
    view : tuple of float, optional
        The camera's elevation and azimuth, degrees; default as the other figures' 3D view
        (turned across a bend along the line of sight).

    Returns
    -------
    str
        A whole HTML page, plotly.js included.

    Raises
    ------
    InputError
        plotly is not installed.
    """
    go = plotly_module()
    radius = disk_radius(profiles[0].robot)
    fig = go.Figure()

    def line(points, width, colour, group, opacity, name=None, legend=False, dash="solid", **kw):
        fig.add_trace(
            go.Scatter3d(
                x=points[:, 0],
                y=points[:, 1],
                z=points[:, 2],
                name=name or group,
                legendgroup=group,
                showlegend=legend,
                opacity=opacity,
                line={"color": colour, "width": width, "dash": dash},
                **kw,
            )
        )

    for shape, (colour, label, faded) in zip(profiles, shape_styles(profiles, labels), strict=True):
        look = {"colour": _hex(colour), "group": html.escape(label), "opacity": 0.5 if faded else 1.0}
        line(
            shape.points,
            6,
            **look,
            mode="lines+markers",
            legend=True,
            marker={"size": 3.5, "color": BACKBONE},
            hovertemplate="backbone x %{x:.2f} y %{y:.2f} z %{z:.2f} mm",
        )
        if disks:
            line(broken_polyline(disk_circles(shape, radius)), 2, **look, mode="lines", hoverinfo="skip")
        looks = cable_looks(shape)
        for name, holes in cable_paths(shape).items():
            colour_k, _, dash = looks[name]
            line(
                holes,
                3,
                **(look | {"colour": colour_k}),
                dash=dash,
                name=f"{look['group']}: cable" + ("" if name == "cable" else f" {html.escape(str(name))}"),
                mode="lines+markers",
                marker={"size": 3, "color": HOLE},
                hovertemplate="hole x %{x:.2f} y %{y:.2f} z %{z:.2f} mm",
            )
    # a key to the cables: each section (cables ending at one disk) or each cable, as drawn
    last = profiles[-1]
    parts = sections(last)
    looks = cable_looks(last)
    keys = (
        [
            (section_style(i, 0)[0], "solid", f"section {i + 1} (disk {end}): {', '.join(names)}")
            for i, (end, names) in enumerate(parts)
        ]
        if len(parts) > 1
        else [(looks[n][0], looks[n][2], "cable" if n == "cable" else f"cable {n}") for n in parts[0][1]]
    )
    for colour, dash, said in keys:
        fig.add_trace(
            go.Scatter3d(
                x=[None], y=[None], z=[None], mode="lines", name=html.escape(said), legendgroup="cables",
                showlegend=True, line={"color": _hex(colour), "width": 3, "dash": dash}, hoverinfo="skip",
            )
        )  # fmt: skip
    # the box the data fill, drawn at true proportions with its largest side 1 (plotly's "data"
    # aspect scales a slender robot's long side past the view), and the camera as near as
    # holds it whole, from the figures' 3D view
    low, high = data_bounds([s.points for s in profiles] + [h for s in profiles for h in cable_paths(s).values()])
    spans = high - low
    ratio = spans / spans.max()
    tips = np.array([s.points[-1] for s in profiles])
    eye = camera_eye(ratio, turned_view(FigureStyle(view=view), tips).view)  # type: ignore[arg-type]
    axes = {
        f"{name}axis": {
            "range": [float(low[k]), float(high[k])],
            "title": f"{name} (mm)",
            "nticks": _ticks(float(ratio[k])),
        }
        for k, name in enumerate("xyz")
    }
    lines = [html.escape(t) for t in str(title).splitlines() if t.strip()]
    # the name, then its description smaller, each wrapped to the page
    heading = [f"<b>{lines[0]}</b>"] if lines else []
    for extra in lines[1:]:
        heading += [f"<span style='font-size:12px'>{t}</span>" for t in textwrap.wrap(extra, TITLE_CHARS)]
    fig.update_layout(
        # over the plot area, the top margin grown to hold it (every line of it)
        title={
            "text": "<br>".join(heading),
            "x": 0.5,
            "xanchor": "center",
            "yref": "paper",
            "y": 1,
            "yanchor": "bottom",
            "automargin": True,
            "pad": {"b": 8},
        }
        if heading
        else None,
        scene={
            **axes,
            "aspectmode": "manual",
            "aspectratio": dict(zip("xyz", ratio.tolist(), strict=True)),
            "camera": {"eye": dict(zip("xyz", eye.tolist(), strict=True)), "center": {"x": 0, "y": 0, "z": 0}},
        },
        # right of the view, outside it: never over the robot (plotly widens the margin for it)
        legend={"x": 1.0, "y": 0.5, "xanchor": "left", "yanchor": "middle", "title": {"text": "profiles and cables"}},
        margin={"l": 0, "r": 0, "t": 12, "b": 0},
        template="plotly_white",
    )
    page = fig.to_html(
        include_plotlyjs=True,
        full_html=True,
        config={"displaylogo": False},
        div_id="cablebot",
        default_height="100vh",
    )
    # the view fills the window with no scroll bar (the body's default margin would add one)
    return page.replace("<body>", '<body style="margin:0">', 1)
