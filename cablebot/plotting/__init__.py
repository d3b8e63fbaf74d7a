"""Figures: robot profiles like the paper's Figs. 10 to 12, sweeps, comparisons with
measurement, animations and an interactive HTML view; ``draw`` puts shapes onto axes of the
caller's own figure.

Matplotlib (and plotly, for HTML) is imported inside the functions that draw, through
``matplotlib.figure`` (no pyplot, no display): importing this package costs numpy only.
"""

from .artists import disk_circles
from .compare import compare_figure
from .compose import draw
from .html import html_view
from .hysteresis import hysteresis_figure
from .profiles import profiles_figure
from .style import FIGURE_FORMATS, PANELS, PRESETS, FigureStyle, figure_format
from .sweep import (
    ANIMATION_FORMATS,
    animate_sweep,
    animation_format,
    check_animation_writer,
    frame_indices,
    sweep_figure,
)

__all__ = [
    "ANIMATION_FORMATS",
    "FIGURE_FORMATS",
    "PANELS",
    "PRESETS",
    "FigureStyle",
    "animate_sweep",
    "animation_format",
    "check_animation_writer",
    "compare_figure",
    "disk_circles",
    "draw",
    "figure_format",
    "frame_indices",
    "html_view",
    "hysteresis_figure",
    "profiles_figure",
    "sweep_figure",
]
