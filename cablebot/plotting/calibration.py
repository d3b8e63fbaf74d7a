"""The calibrate figure: how far the model is from every measured point, per disk and per
configuration, before and after calibration."""

from __future__ import annotations

import numpy as np

from .style import BACKBONE, ERROR, UNPULLED, FigureStyle, drawing, new_figure, save


def calibration_figure(calibration, title: str, path, *, style: FigureStyle | None = None, fmt: str = "png") -> None:
    """Write the figure of a ``calibrate.Calibration``.

    Three panels. First: the backbone, the calibrated model (lines) and the registered
    measurement (squares). Second: every point's error (model to registered measurement, mm)
    against its disk, before calibration (grey) and after (green; held-out points magenta),
    with the RMS per disk after. Third: the RMS error of every configuration before and after.

    Parameters
    ----------
    calibration : calibrate.Calibration
    title : str
    path : str, pathlib.Path or binary file object
    style : FigureStyle, optional
    fmt : str, optional
        png, pdf or svg.
    """
    from matplotlib import ticker

    style = style or FigureStyle()
    c = calibration
    before = np.linalg.norm(c.model_before - c.registered_before, axis=1)
    after = np.linalg.norm(c.model_after - c.registered_after, axis=1)
    fitted = np.zeros(len(after), bool)
    fitted[c.rows] = True
    disks, configs = c.points.disks, c.points.configuration
    with drawing(style):
        fig = new_figure(style, style.width_in * 0.34)
        shapes, left, right = fig.subplots(1, 3)
        size = style.marker(4)
        _profiles(shapes, c, fitted, style)
        left.scatter(disks, before, s=size, color=UNPULLED, label="before", marker="o")
        left.scatter(disks[fitted], after[fitted], s=size, color=BACKBONE, label="after (fitted)", marker="s")
        if (~fitted).any():
            left.scatter(disks[~fitted], after[~fitted], s=size, color=ERROR, label="after (held out)", marker="^")
        shown = np.unique(disks)
        rms = [np.sqrt(np.mean(after[disks == d] ** 2)) for d in shown]
        left.plot(shown, rms, color=BACKBONE, lw=style.lw(1.0), label="RMS after")
        left.set_xlabel("disk")
        left.set_ylabel("error, mm")
        left.set_yscale("symlog", linthresh=max(float(np.median(after)), 1e-6))
        left.legend(loc="best")
        numbers = np.unique(configs)
        x = np.arange(len(numbers))
        per = [
            (np.sqrt(np.mean(before[configs == k] ** 2)), np.sqrt(np.mean(after[configs == k] ** 2))) for k in numbers
        ]
        right.bar(x - 0.2, [b for b, _ in per], 0.4, color=UNPULLED, label="before")
        colours = [BACKBONE if fitted[configs == k].all() else ERROR for k in numbers]
        right.bar(x + 0.2, [a for _, a in per], 0.4, color=colours, label="after")
        right.set_xlabel("configuration (magenta: held out)")
        right.set_ylabel("RMS error, mm")
        right.set_yscale("log", nonpositive="clip")
        right.legend(loc="best")
        right.set_xticks(x, [str(k) for k in numbers.tolist()])
        plain = ticker.FuncFormatter(lambda v, _: f"{v:g}")  # (the style parses no mathtext)
        for ax in (left, right):
            ax.yaxis.set_major_formatter(plain)
            ax.yaxis.set_minor_formatter(ticker.NullFormatter())
        fig.suptitle(
            f"{title}\nRMS {c.nominal.rms_error_mm:.3g} mm before, {c.fitted.rms_error_mm:.3g} mm after "
            f"({c.fitted.points} points fitted)"
        )
        save(fig, path, fmt, style, title=title)


def _profiles(ax, c, fitted: np.ndarray, style: FigureStyle) -> None:
    """Model against measurement, projected on the plane of the model's two widest directions."""
    backbone = c.points.cables == ""
    model, seen = c.model_after, c.registered_after
    centre = model.mean(axis=0)
    _, _, axes = np.linalg.svd(model - centre, full_matrices=False)
    plane = axes[:2].T  # (3, 2)
    for k in np.unique(c.points.configuration).tolist():
        mine = np.flatnonzero(backbone & (c.points.configuration == k))
        mine = mine[np.argsort(c.points.disks[mine], kind="stable")]
        line = (model[mine] - centre) @ plane
        ax.plot(line[:, 0], line[:, 1], color=BACKBONE, lw=style.lw(1.0))
    for rows, colour in ((fitted & backbone, BACKBONE), (~fitted & backbone, ERROR)):
        xy = (seen[rows] - centre) @ plane
        ax.scatter(xy[:, 0], xy[:, 1], s=style.marker(3), facecolors="none", edgecolors=colour, marker="s")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("widest direction, mm")
    ax.set_ylabel("second direction, mm")
    ax.set_title("backbone: model after (lines), measured (squares)")
