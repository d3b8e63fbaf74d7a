"""An interactive view: one self-contained HTML page (plotly.js inside it, no network) with a 3D
view of the profiles that the reader can rotate and zoom. plotly is the optional extra
``cablebot[html]``."""

from __future__ import annotations

import html

import numpy as np

from ..errors import InputError
from .artists import broken_polyline, cable_looks, cable_paths, disk_circles, sections
from .panels import data_bounds
from .profiles import disk_radius, shape_styles
from .space3d import DEFAULT_VIEW
from .style import BACKBONE, HOLE, section_style

#: The camera's distance from the box's centre, in units of its largest side: the whole box
#: in view from any direction (plotly's default, 1.25 along each axis, is 2.2 for a cube).
CAMERA_DISTANCE = 2.0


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


def html_view(profiles, title: str, labels: list[str] | None = None, disks: bool = True) -> str:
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
    # aspect scales a slender robot's long side past the view), and the camera far enough out
    # to hold it whole, from the figures' default direction
    low, high = data_bounds([s.points for s in profiles] + [h for s in profiles for h in cable_paths(s).values()])
    spans = high - low
    ratio = spans / spans.max()
    elev, azim = np.radians(DEFAULT_VIEW)
    eye = CAMERA_DISTANCE * np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])
    axes = {
        f"{name}axis": {"range": [float(low[k]), float(high[k])], "title": f"{name} (mm)"}
        for k, name in enumerate("xyz")
    }
    lines = [html.escape(t) for t in str(title).splitlines() if t.strip()]
    fig.update_layout(
        title={"text": "<br>".join(lines), "x": 0.5, "xanchor": "center"} if lines else None,
        scene={
            **axes,
            "aspectmode": "manual",
            "aspectratio": dict(zip("xyz", ratio.tolist(), strict=True)),
            "camera": {"eye": dict(zip("xyz", eye.tolist(), strict=True)), "center": {"x": 0, "y": 0, "z": 0}},
        },
        legend={"x": 0.01, "y": 0.99, "xanchor": "left", "yanchor": "top", "bgcolor": "rgba(255,255,255,0.75)"},
        margin={"l": 0, "r": 0, "t": 30 + 22 * len(lines), "b": 0},
        template="plotly_white",
    )

    return fig.to_html(include_plotlyjs=True, full_html=True, config={"displaylogo": False}, div_id="cablebot")
