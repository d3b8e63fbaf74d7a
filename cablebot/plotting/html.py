"""An interactive view: one self-contained HTML page (plotly.js inside it, no network) with a 3D
view of the profiles that the reader can rotate and zoom. plotly is the optional extra
``cablebot[html]``."""

from __future__ import annotations

import html

from ..errors import InputError
from .draw import broken_polyline, cable_paths, disk_circles
from .profiles import disk_radius, shape_styles
from .style import BACKBONE, HOLE, cable_style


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
        for k, (name, holes) in enumerate(cable_paths(shape).items()):
            colour_k, _, dash = cable_style(k)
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
    fig.update_layout(
        title={"text": "<br>".join(html.escape(t) for t in str(title).splitlines())},
        scene={
            "aspectmode": "data",
            "xaxis_title": "x (mm)",
            "yaxis_title": "y (mm)",
            "zaxis_title": "z (mm)",
            "camera": {"eye": {"x": 2.0, "y": -2.0, "z": 1.0}},
        },
        legend={"x": 1.0, "y": 1.0},
        margin={"l": 0, "r": 0, "t": 60, "b": 0},
        template="plotly_white",
    )
    return fig.to_html(include_plotlyjs=True, full_html=True, config={"displaylogo": False}, div_id="cablebot")
