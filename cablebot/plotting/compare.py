"""The compare figure: the model at every measured pull, the measured backbone and hole points,
and an error vector from each model point to its measurement."""

from __future__ import annotations

import numpy as np

from .draw import BACKBONE_LW, MARKER_PT, pick, scatter
from .draw import draw_shape as draw
from .draw import legend_handles as shape_handles
from .profiles import disk_radius, shape_styles, start_panels
from .style import BACKBONE, ERROR, HOLE, FigureStyle, drawing, save

_MEASURED = {"backbone": ("s", BACKBONE, "measured backbone"), "cable": ("^", HOLE, "measured cable holes")}


def _errors_text(comparison, what: str) -> str:
    return f"{what}max error {comparison.max_error_mm:.2f} mm, RMS {comparison.rms_error_mm:.2f} mm"


def _effective(configuration, comparison) -> str:
    """The effective pulls of a configuration at a fitted pull law, for its label."""
    pulls = configuration.pulls_mm
    if comparison.pulled is not None:
        return f"{pulls[comparison.pulled]:.3g}"
    return ", ".join(f"{n} {p:.3g}" for n, p in pulls.items())


def compare_figure(report, title: str, path, *, style: FigureStyle | None = None, fmt: str = "png"):
    """Write the figure of a ``compare.Report``.

    The model's profile at every measured configuration (the fitted one's when there is one, solid, the
    nominal model dashed), the measured points as open squares (backbone) and triangles (cable
    holes), a thin magenta vector from every model point to its measurement, and the largest and
    RMS errors in the title. Of many pulls and points, some (``Comparison.drawn``), said in the
    title.

    Parameters
    ----------
    report : compare.Report
    title : str
    path : str, pathlib.Path or binary file object
    style : FigureStyle, optional
    fmt : str, optional
        png, pdf or svg.

    Returns
    -------
    matplotlib.figure.Figure
        Already saved (for inspection).
    """
    from matplotlib.lines import Line2D

    style = style or FigureStyle()
    final = report.fitted or report.nominal
    sweep = report.sweeps["fitted" if report.fitted is not None else "nominal"]
    chosen, rows, note = final.drawn()  # of many pulls and points, some (the caption says so)
    shapes = [sweep.profile(i) for i in chosen.tolist()]
    nominal = [report.sweeps["nominal"].profile(i) for i in chosen.tolist()] if report.fitted is not None else None
    law = nominal and report.fitted.friction is None  # a fitted pull law: the effective pulls differ
    solved = sweep.configurations if law else ()
    labels = [final.label(i) + (f" (effective {_effective(solved[i], final)})" if law else "") for i in chosen.tolist()]
    measured, model = final.measured[rows], final.model[rows]
    point_kinds = np.where(final.kinds[rows] == "backbone", "backbone", "cable")  # any cable's holes
    if report.fitted is not None:
        what = "fitted pull: " if report.fitted.friction is None else f"fitted mu {report.fitted.friction:.3g}: "
        title += "\n" + _errors_text(report.fitted, what) + "; " + _errors_text(report.nominal, "nominal: ")
    else:
        title += "\n" + _errors_text(report.nominal, "")
    if note:
        title += "\n" + note
    radius = disk_radius(shapes[0].robot)
    with drawing(style):
        styles = shape_styles(shapes, labels)
        # a measured pull of 0 is a measurement like the others: draw it in the palette, not faded
        styles = [(c, lab, False) for c, lab, _f in styles]
        handles = shape_handles(styles, style, shapes[0], radius)
        kinds = [k for k in ("backbone", "cable") if np.any(point_kinds == k)]
        ms = MARKER_PT * style.scale * 1.3
        handles += [
            Line2D(
                [],
                [],
                marker=_MEASURED[k][0],
                mec=_MEASURED[k][1],
                mfc="none",
                ms=ms,
                ls="none",
                mew=style.lw(0.8),
                label=_MEASURED[k][2],
            )
            for k in kinds
        ]
        handles.append(Line2D([], [], color=ERROR, lw=style.lw(0.9), label="error (model to measured)"))
        if nominal:
            handles.append(
                Line2D(
                    [],
                    [],
                    color="#555555",
                    lw=style.lw(BACKBONE_LW),
                    ls=(0, (4, 2)),
                    label="nominal pull (model)" if law else f"mu {report.nominal.friction:g} (model)",
                )
            )
        panels = start_panels(style, shapes + (nominal or []), radius, title, handles, [measured])
        for ax, view in panels.each():
            for k, (shape, (colour, _label, _faded)) in enumerate(zip(shapes, styles, strict=True)):
                draw(ax, view, shape, colour, style, radius)
                if nominal:
                    draw(ax, view, nominal[k], colour, style, radius, dashed=True)
            for kind in kinds:
                marker, colour, _label = _MEASURED[kind]
                scatter(
                    ax,
                    view,
                    measured[point_kinds == kind],
                    style,
                    "none",
                    marker=marker,
                    edgecolors=colour,
                    diameter=MARKER_PT * 1.3,
                    zorder=4.0,
                )
            segments = np.stack([model, measured, np.full_like(model, np.nan)], axis=1)
            ax.plot(*pick(segments.reshape(-1, 3), view), color=ERROR, lw=style.lw(0.9), zorder=3.8)
        save(panels.fig, path, fmt, style, title=title)
    return panels.fig
