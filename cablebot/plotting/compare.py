"""The compare figure: the model at every measured pull, the measured backbone and hole points,
and an error vector from each model point to its measurement."""

from __future__ import annotations

import numpy as np

from .artists import BACKBONE_LW, MARKER_PT, hole_marks, pick, scatter
from .artists import draw_shape as draw
from .artists import legend_handles as shape_handles
from .profiles import disk_radius, shape_styles, start_panels
from .style import BACKBONE, ERROR, HOLE, FigureStyle, drawing, save

#: The error panel's height, inches (its labels included).
_STRIP_IN = {"column": 1.5, "page": 1.8, "screen": 2.6}
_MEASURED = {"backbone": ("s", BACKBONE, "measured backbone"), "cable": ("^", HOLE, "measured cable holes")}


def _errors_text(comparison, what: str) -> str:
    return f"{what}max error {comparison.max_error_mm:.2f} mm, RMS {comparison.rms_error_mm:.2f} mm"


def _effective(configuration, comparison) -> str:
    """The effective pulls of a configuration at a fitted pull law, for its label."""
    pulls = configuration.pulls_mm
    if comparison.pulled is not None:
        return f"{pulls[comparison.pulled]:.3g}"
    return ", ".join(f"{n} {p:.3g}" for n, p in pulls.items())


def exaggeration(errors_mm, span_mm: float) -> float:
    """How much the error vectors are drawn enlarged: 1 when the largest error is 2 % of the
    figure's span or more, else the round factor (1, 2 or 5 times a power of ten) that draws it
    at about 5 %: an error of 1 % of the robot would be a speck beside its marker.

    Parameters
    ----------
    errors_mm : array_like
    span_mm : float
        The largest range the panels show.

    Returns
    -------
    float
    """
    top = float(np.max(errors_mm, initial=0.0))
    if top <= 0 or top >= 0.02 * span_mm:
        return 1.0
    wanted = 0.05 * span_mm / top
    power = 10.0 ** np.floor(np.log10(wanted))
    return float(max(step * power for step in (1, 2, 5) if step * power <= wanted))


def error_panel(ax, comparison, rows, chosen, styles, style: FigureStyle) -> None:
    """Every drawn point's error against its disk, one line a configuration in its colour:
    backbone points as squares, cable holes as triangles (as the measured markers).

    Parameters
    ----------
    ax : matplotlib Axes
    comparison : compare.Comparison
    rows : numpy.ndarray of int
        The points drawn.
    chosen : numpy.ndarray of int
        The configurations drawn (indices into ``comparison.configurations``), one a style.
    styles : list of (colour, label, faded)
    style : FigureStyle
    """
    from .text import length_unit, set_length_axis

    errors = comparison.errors[rows]
    per, unit = length_unit(float(np.max(errors, initial=0.0)) * 10)  # under 0.1 mm: um
    set_length_axis(ax.yaxis, "error", per, unit)
    backbone = comparison.kinds[rows] == "backbone"
    for index, (colour, _label, _faded) in zip(chosen.tolist(), styles, strict=True):
        for kind, (marker, _c, _l) in _MEASURED.items():
            here = rows[(comparison.configuration[rows] == index) & (backbone == (kind == "backbone"))]
            if not len(here):
                continue
            order = np.argsort(comparison.disks[here], kind="stable")
            ax.plot(
                comparison.disks[here][order],
                comparison.errors[here][order],
                color=colour,
                marker=marker,
                mfc="none",
                ms=MARKER_PT * style.scale * 1.1,
                lw=style.lw(0.9),
                ls="-" if kind == "backbone" else (0, (1, 1.5)),
                gid=f"error {kind} {index}",
            )
    ax.set_xlabel("disk")
    ax.set_ylim(0, max(float(np.max(errors, initial=0.0)) * 1.1, 1e-9))
    from matplotlib.ticker import MaxNLocator

    ax.xaxis.set_major_locator(MaxNLocator(integer=True, nbins=8))
    ax.yaxis.set_major_locator(MaxNLocator(nbins=4, steps=[1, 2, 2.5, 5, 10]))
    ax.grid(True, alpha=0.5)


def compare_figure(
    report,
    title: str,
    path,
    *,
    style: FigureStyle | None = None,
    fmt: str = "png",
    exaggerate: float | None = None,
):
    """Write the figure of a ``compare.Report``.

    The model's profile at every measured configuration (the fitted one's when there is one, solid, the
    nominal model dashed), the measured points as open squares (backbone) and triangles (cable
    holes), a thin magenta vector from every model point to its measurement (enlarged when the
    errors are small, said in the legend), and under the shapes every point's error against
    its disk, one line a configuration; the largest and RMS errors in the title. Of many
    configurations and points, some (``Comparison.drawn``), said in the title.

    Parameters
    ----------
    report : compare.Report
    title : str
    path : str, pathlib.Path or binary file object
    style : FigureStyle, optional
    fmt : str, optional
        png, pdf or svg.
    exaggerate : float, optional
        The error vectors drawn this many times their length (default: ``exaggeration``).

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
        marks = hole_marks(shapes, style)
        handles = shape_handles(styles, style, shapes[0], radius, holes=bool(marks[0]))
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
        error_handle = Line2D([], [], color=ERROR, lw=style.lw(0.9), label="error (model to measured)")
        handles.append(error_handle)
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
        shown_title = style.title_for(title)
        span = float(np.max(np.ptp(np.concatenate([measured, model]), axis=0), initial=1.0))
        factor = exaggerate if exaggerate is not None else exaggeration(final.errors[rows], span)
        if factor != 1:
            error_handle.set_label(f"error \u00d7 {factor:g} (model to measured)")
        ends = model + factor * (measured - model)
        panels = start_panels(style, shapes + (nominal or []), radius, shown_title, handles, [measured, ends])
        for ax, view in panels.each():
            for k, (shape, (colour, _label, _faded)) in enumerate(zip(shapes, styles, strict=True)):
                draw(ax, view, shape, colour, style, radius, marks=marks)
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
            segments = np.stack([model, ends, np.full_like(model, np.nan)], axis=1)
            ax.plot(*pick(segments.reshape(-1, 3), view), color=ERROR, lw=style.lw(0.9), zorder=3.8, gid="errors")
        strip = panels.add_strip(_STRIP_IN[style.size])
        error_panel(strip, final, rows, chosen, styles, style)
        save(panels.fig, path, fmt, style, title=title)
    return panels.fig
