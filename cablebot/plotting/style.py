"""How every figure looks: size presets, fonts and line widths for the medium, the colours of
the visual grammar, the file format from the suffix, and saving. Matplotlib is imported
inside the functions that need it (``cablebot solve`` imports none of this)."""

from __future__ import annotations

import warnings
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError

#: Formats a figure is written in, chosen by the file's suffix.
FIGURE_FORMATS = ("png", "pdf", "svg")
#: Size presets: width (in), body font (pt), default resolution (dpi). A journal column is
#: 3.5 in and a page (two columns) 7.16 in; the text is >= 7 pt printed at that width.
#: screen is 1920 x 1200 pixels (16 x 10 in at 120 dpi).
PRESETS = {"column": (3.5, 7.0, 300.0), "page": (7.16, 8.0, 300.0), "screen": (16.0, 12.0, 120.0)}
SCREEN_HEIGHT_IN = 10.0

BACKBONE = "#1a9641"  # green markers: backbone points (the paper's)
HOLE = "#d7191c"  # red markers: cable holes (the paper's)
UNPULLED = "#b0b0b0"  # the unpulled robot, light grey
ERROR = "#c51b7d"  # compare: error vectors, magenta (not a pull, cable or marker colour)
#: Cables: the paper's dark line, then orange, brown and dark gold (never green, red, a pull's
#: blue or the unpulled robot's light grey), each with a line pattern: solid, dotted and
#: dash-dot (matplotlib's and plotly's names). The (4, 2) dash is not one of them: it marks
#: a second model of the same shape (the elastic rod, compare's nominal pull).
CABLE_COLOURS = ("#252525", "#e66101", "#8c510a", "#c7a000")
CABLE_DASHES = (("-", "solid"), ((0, (1, 1.5)), "dot"), ((0, (5, 1.5, 1, 1.5)), "dashdot"))
#: A robot of several sections (cables that end at different disks): each section one hue
#: family, its first colour CABLE_COLOURS' and two shades of it (never the unpulled grey).
SECTION_FAMILIES = (
    ("#252525", "#5a5a5a", "#000000"),
    ("#e66101", "#f4a05a", "#a63f00"),
    ("#8c510a", "#c08440", "#543005"),
    ("#c7a000", "#e3c84a", "#7f6600"),
)
#: The panels a profile figure can show, in the order they are drawn.
PANELS = ("3d", "xz", "yz", "xy")


def cable_style(k: int) -> tuple[str, object, str]:
    """The k-th cable's colour, matplotlib line style and plotly dash.

    The colours repeat every 4 cables and the patterns every 3: the first 12 cables are 12
    different pairs, and any two cables listed next to each other differ in both.

    Parameters
    ----------
    k : int

    Returns
    -------
    colour : str
    dash : matplotlib line style
    plotly_dash : str
    """
    dash, plotly_dash = CABLE_DASHES[k % len(CABLE_DASHES)]
    return CABLE_COLOURS[k % len(CABLE_COLOURS)], dash, plotly_dash


def section_style(section: int, k: int) -> tuple[str, object, str]:
    """The colour, matplotlib line style and plotly dash of the k-th cable of a section.

    The cables of one section share its hue family (SECTION_FAMILIES) and differ in shade and
    line pattern; the families repeat every 4 sections.

    Parameters
    ----------
    section : int
        0 for the section nearest the base.
    k : int
        The cable's place in its section.

    Returns
    -------
    colour : str
    dash : matplotlib line style
    plotly_dash : str
    """
    family = SECTION_FAMILIES[section % len(SECTION_FAMILIES)]
    dash, plotly_dash = CABLE_DASHES[k % len(CABLE_DASHES)]
    return family[k % len(family)], dash, plotly_dash


#: Pulls: a sequential palette from light blue to dark purple (hues 200 to 275 degrees), so
#: that no pull is green or red and a larger pull is darker.
PULL_STOPS = ["#6baed6", "#2171b5", "#54278f", "#2d004b"]


def pull_cmap():
    """The pull palette as a matplotlib colormap (0: light blue, 1: dark purple).

    Returns
    -------
    matplotlib.colors.LinearSegmentedColormap
    """
    from matplotlib.colors import LinearSegmentedColormap

    return LinearSegmentedColormap.from_list("cablebot_pulls", PULL_STOPS)


def pull_colours(count: int) -> list:
    """Colours of the pull palette, light (smallest pull) to dark.

    Parameters
    ----------
    count : int

    Returns
    -------
    list of RGBA tuples
    """
    cmap = pull_cmap()
    return [cmap(t) for t in (np.linspace(0.0, 1.0, count) if count > 1 else [0.4])]


def figure_format(path, formats=FIGURE_FORMATS, field: str = "path") -> str:
    """The format of a figure file from its suffix (lower case, no dot).

    Parameters
    ----------
    path : str or pathlib.Path
    formats : tuple of str, optional
        The formats allowed.
    field : str, optional
        The parameter named in an error.

    Returns
    -------
    str

    Raises
    ------
    InputError
        Any other suffix (the message names the supported ones).
    """
    suffix = Path(str(path)).suffix.lower().lstrip(".")
    if suffix in formats:
        return suffix
    said = f"'.{suffix}' is not a figure format" if suffix else "the file name has no suffix"
    raise InputError(f"{path}: {said}; use one of " + ", ".join(f".{f}" for f in formats), field=field)


def check_panels(names, field: str = "panels") -> tuple[str, ...]:
    """The panels of a profile figure, checked: one or more of PANELS, each at most once.

    Parameters
    ----------
    names : sequence of str
    field : str, optional
        What an error names ("option --panels" for the command line's list).

    Returns
    -------
    tuple of str

    Raises
    ------
    InputError
        An unknown or repeated name, or none.
    """
    names = tuple(names)
    unknown = [p for p in names if p not in PANELS]
    if unknown or not names or len(set(names)) < len(names):
        said = f"{unknown[0]!r} is not a panel" if unknown else ("no panel" if not names else "a panel repeated")
        raise InputError(f"{said}: give one or more of {','.join(PANELS)}", field=field)
    return names


@dataclass(frozen=True)
class FigureStyle:
    """How a figure is drawn. size: column, page or screen (see PRESETS); dpi: resolution of
    PNG files and animations (None: the preset's); view: (elevation, azimuth) of the 3D panel,
    degrees (None: space3d.DEFAULT_VIEW, turned when the robot bends along the line of sight);
    disks: draw every disk's rim; holes: mark the holes of the pulled or tensioned cables;
    panels: which of PANELS a profile figure shows; title: drawn instead of the figure's own
    (None: its own), titled: whether a title is drawn at all; height_in: a print figure's
    height, inches (None: what its content needs)."""

    size: str = "screen"
    dpi: float | None = None
    view: tuple[float, float] | None = None
    disks: bool = True
    holes: bool = True
    panels: tuple[str, ...] = PANELS
    title: str | None = None
    titled: bool = True
    height_in: float | None = None

    def __post_init__(self) -> None:
        if self.size not in PRESETS:
            raise InputError(f"{self.size!r} is not a size (use {', '.join(PRESETS)})", field="size")
        if self.dpi is not None and not (10 <= self.dpi <= 2400):
            raise InputError(f"{self.dpi:g} dpi is outside 10 to 2400", field="dpi")
        if self.view is not None and not all(np.isfinite(self.view)):
            raise InputError("the view angles must be numbers of degrees", field="view")
        check_panels(self.panels)
        if self.height_in is not None and not (0.5 <= self.height_in <= 100):
            raise InputError(f"{self.height_in:g} in is outside 0.5 to 100 in", field="height")

    def title_for(self, own: str) -> str:
        """The title a figure draws: "" when untitled, else ``title`` when given, else ``own``.

        Parameters
        ----------
        own : str
            The figure's own title.

        Returns
        -------
        str
        """
        if not self.titled:
            return ""
        return own if self.title is None else self.title

    @property
    def all_panels(self) -> bool:
        """All four panels, in the engineering drawing's layout (see panels.Panels)."""
        return set(self.panels) == set(PANELS)

    @property
    def width_in(self) -> float:
        """The preset's figure width, inches."""
        return PRESETS[self.size][0]

    @property
    def font_pt(self) -> float:
        """The preset's font size, pt."""
        return PRESETS[self.size][1]

    @property
    def resolution(self) -> float:
        """Dots per inch: ``dpi``, else the preset's."""
        return self.dpi or PRESETS[self.size][2]

    @property
    def print(self) -> bool:
        """A print preset: the height follows the content (screen is a fixed 16 x 10 in)."""
        return self.size != "screen"

    @property
    def scale(self) -> float:
        """Lines and markers scale with the text: 1 at a 10 pt font."""
        return self.font_pt / 10.0

    def lw(self, width: float) -> float:
        """A line width given for a 10 pt font, scaled to this medium.

        Parameters
        ----------
        width : float
            pt.

        Returns
        -------
        float
            pt.
        """
        return width * self.scale

    def marker(self, diameter: float) -> float:
        """A scatter marker size for a diameter given at a 10 pt font.

        Parameters
        ----------
        diameter : float
            pt.

        Returns
        -------
        float
            pt^2.
        """
        return (diameter * self.scale) ** 2

    def _rc(self) -> dict:
        f, s = self.font_pt, self.scale
        return {
            "font.size": f,
            "axes.titlesize": f,
            "axes.labelsize": f,
            "xtick.labelsize": f,
            "ytick.labelsize": f,
            "legend.fontsize": f,
            "figure.titlesize": f + 1,
            "axes.linewidth": 0.8 * s,
            "lines.linewidth": 1.5 * s,
            "xtick.major.width": 0.8 * s,
            "ytick.major.width": 0.8 * s,
            "xtick.major.size": 3 * s,
            "ytick.major.size": 3 * s,
            "xtick.major.pad": 2.5 * s,
            "ytick.major.pad": 2.5 * s,
            "axes.labelpad": 3 * s,
            "axes.titlepad": 4 * s,
            "grid.linewidth": 0.4 * s,
            "legend.frameon": False,
            "legend.handlelength": 1.8,
            "legend.borderaxespad": 0.3,
            "legend.labelspacing": 0.35,
            # Tick labels are whole values: an offset ("+1.999e2" by the axis) is text that
            # sits where the axis label goes and makes the reader add.
            "axes.formatter.useoffset": False,
            # User text (a routing's name, a cable's) is never parsed as mathtext ("$" stays "$").
            "text.parse_math": False,
            # Editable text in PDF and SVG (TrueType, not Type 3), and stable SVG ids.
            "pdf.fonttype": 42,
            "ps.fonttype": 42,
            "svg.fonttype": "none",
            "svg.hashsalt": "cablebot",
        }


@contextmanager
def drawing(style: FigureStyle):
    """The style's settings for building and saving a figure (a context manager).

    A missing glyph (a name in a script the font lacks) is drawn as a box, not reported as a
    Python warning.

    Parameters
    ----------
    style : FigureStyle

    Yields
    ------
    None
    """
    import matplotlib

    with matplotlib.rc_context(style._rc()), warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=r"Glyph \d+ .*missing from font")
        warnings.filterwarnings("ignore", message=r"Matplotlib currently does not support .* natively")
        yield


def new_figure(style: FigureStyle, height_in: float | None = None):
    """A Figure (no pyplot) of the preset's width.

    Parameters
    ----------
    style : FigureStyle
    height_in : float, optional
        Height for a print preset, inches (the screen preset's is fixed); the style's
        ``height_in``, when given, wins.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    height = style.height_in or (SCREEN_HEIGHT_IN if not style.print else height_in)
    # height_in is given for every print preset
    return Figure(figsize=(style.width_in, height), dpi=style.resolution, layout="constrained")  # type: ignore[arg-type]


def save(fig, target, fmt: str, style: FigureStyle, title: str | None = None, description: str | None = None) -> None:
    """Write ``fig`` in ``fmt``, with no dates or versions: the same figure gives the same bytes.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    target : str, pathlib.Path or binary file object
    fmt : str
        png, pdf or svg.
    style : FigureStyle
    title, description : str, optional
        Kept in the file's metadata (PDF Title and Subject; PNG and SVG Title and Description):
        a print figure does not draw the routing's description.
    """
    meta: dict = {
        "png": {"Software": None},
        "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
        "svg": {"Creator": None, "Date": None},
    }[fmt]
    said = {"Title": title, ("Subject" if fmt == "pdf" else "Description"): description}
    meta.update({key: " ".join(str(v).split()) for key, v in said.items() if v and str(v).strip()})
    fig.savefig(target, format=fmt, dpi=style.resolution, metadata=meta)


def wrap(text: str, style: FigureStyle, share: float = 1.0) -> str:
    """Break ``text`` into lines that fit ``share`` of the figure width at the title font.

    The widths are measured in the font; phrases stay whole and lines balanced (see
    ``text.wrap_lines``).

    Parameters
    ----------
    text : str
    style : FigureStyle
    share : float, optional

    Returns
    -------
    str
    """
    from .text import wrap as measured

    return measured(text, style.font_pt + 1, share * style.width_in - 4 * style.font_pt / 72)


def nice_ticks(
    ax, length_in: float, axis: str, style: FigureStyle, vertical: bool = False, mm_per_unit: float = 1.0
) -> None:
    """Few enough ticks on one axis that its labels never touch.

    Round values (1, 2, 2.5, 5 times a power of ten) about 3.5 em apart along a horizontal
    axis and 2.2 em along a vertical one; then every other one dropped (keeping the one
    nearest zero) while two neighbours' labels, measured in the font, would come closer than
    1 em; a narrow panel keeps the two values farthest apart (0.3 em between their labels),
    a single tick only when even those would meet. Set after the axis's limits.

    Parameters
    ----------
    ax : matplotlib Axes
    length_in : float
        The axis's length, inches.
    axis : str
        "x", "y" or "z".
    style : FigureStyle
    vertical : bool, optional
        The axis runs up the page (labels stacked by their height).
    mm_per_unit : float, optional
        The labels' unit (``text.tick_text``); the axis is given that formatter.
    """
    from matplotlib.ticker import FixedLocator, FuncFormatter, MaxNLocator

    from .text import text_width_in, tick_text

    em = style.font_pt / 72
    low, high = sorted(getattr(ax, f"get_{axis}lim")())
    bins = max(1, int(length_in / ((2.2 if vertical else 3.5) * em)))
    values = MaxNLocator(nbins=bins, steps=[1, 2, 2.5, 5, 10]).tick_values(low, high)
    span = max(high - low, 1e-12)
    values = [v for v in values if low - 1e-9 * span <= v <= high + 1e-9 * span]
    per_unit = length_in / span

    def size(v: float) -> float:
        return em if vertical else text_width_in(tick_text(v, mm_per_unit), style.font_pt)

    def crowded(vs) -> bool:
        return any((b - a) * per_unit < (size(a) + size(b)) / 2 + em for a, b in zip(vs, vs[1:], strict=False))

    every = values
    while len(values) > 1 and crowded(values):
        keep = int(np.argmin(np.abs(values))) % 2
        values = values[keep::2]
    if len(values) < 2 and len(every) >= 2:
        # a narrow panel: the two round values farthest apart, when their labels keep apart
        # (an axis with one label gives neither its scale nor its direction)
        ends = [every[0], every[-1]]
        if (ends[1] - ends[0]) * per_unit >= (size(ends[0]) + size(ends[1])) / 2 + 0.3 * em:
            values = ends
    getattr(ax, f"{axis}axis").set_major_locator(FixedLocator(values))
    getattr(ax, f"{axis}axis").set_major_formatter(FuncFormatter(lambda v, _pos: tick_text(v, mm_per_unit)))
