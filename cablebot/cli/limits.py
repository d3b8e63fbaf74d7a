"""Sizes no one can mean, refused before any work with the limit and why: pulls in a sweep,
CSV on the disk, shapes or rod elements held in memory, target points (issue 12 point 4)."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError, count_text, size_text

#: Most pulls one sweep takes. A one-cable kinematic sweep is solved and written chunk by chunk
#: in bounded memory, so what limits it is time and disk: 10^7 pulls of a 9-segment robot are
#: about 15 GB of profiles.csv and some minutes of work.
MAX_SWEEP_PULLS = 10**7
#: Memory that results held all at once (the rod, several cables) may take.
MEMORY_BUDGET = 2 * 2**30
#: Bytes of CSV a cell takes at most on average (12 digits, sign, point, exponent, comma).
_CELL_BYTES = 16


_size, _count = size_text, count_text


def check_sweep_size(
    start: float, stop: float, step: float | None, num: int | None, spec, folder: Path, streamed: bool
) -> None:
    """Refuse, before anything is allocated, a sweep no one can mean.

    More pulls than MAX_SWEEP_PULLS, more CSV than the disk holds, or (when every shape is held
    in memory: the rod, several cables) more than MEMORY_BUDGET.

    Parameters
    ----------
    start, stop : float
        mm.
    step : float or None
        mm.
    num : int or None
    spec : api.Spec
    folder : pathlib.Path
        The output folder.
    streamed : bool
        Whether the rows are written as they are solved.

    Raises
    ------
    InputError
        A negative start or one of the limits above (it says which).
    """
    import math
    import shutil

    if start < 0:  # the pulls' one rule, said of --start
        from ..kinematic.forward import check_pulls

        try:
            check_pulls([start])
        except InputError as e:
            raise InputError(e.message, field="option --start") from None
    if (step is not None and not (math.isfinite(step) and step > 0)) or stop < start:
        return  # pull_grid says what is wrong
    if step is not None and (stop - start) > step * MAX_SWEEP_PULLS:
        count = (stop - start) / step
        given = f"--step {step:g} from {start:g} to {stop:g} mm makes {_count(count)} pulls"
    elif num is not None and num > MAX_SWEEP_PULLS:
        count, given = float(num), f"--num {_count(num)}"
    else:
        count = float(num) if num is not None else math.floor((stop - start) / step) + 1.0 if step else 1.0
        given = None
    n1 = spec.robot.n + 1
    row = n1 * (2 + 3 * (2 + len(spec.cables)) + 1) * _CELL_BYTES + 7 * _CELL_BYTES
    if given is not None:
        raise InputError(
            f"{given}: one sweep takes at most {MAX_SWEEP_PULLS:,} (its CSV files would be about "
            f"{_size(count * row)}); give a larger step or split the range",
            field="pulls",
        )
    place = Path(folder).absolute()
    while not place.exists() and place != place.parent:
        place = place.parent
    try:
        free: float = shutil.disk_usage(place).free
    except OSError:
        free = math.inf
    if count * row > free:
        raise InputError(
            f"{_count(count)} pulls write about {_size(count * row)} of CSV; the disk of {place} has "
            f"{_size(free)} free",
            field="pulls",
        )
    held = count * n1 * 3 * (2 + len(spec.cables)) * 8 * 4  # points, normals, holes; profiles and stacked copies
    if not streamed and held > MEMORY_BUDGET:
        limit = int(MEMORY_BUDGET / (held / count))
        raise InputError(
            f"{_count(count)} pulls: this sweep holds every shape in memory (the elastic rod, or several "
            f"cables), about {_size(held)}; at most {limit:,} pulls fit in {_size(MEMORY_BUDGET)}",
            field="pulls",
        )


#: Most rod elements in all (n x M): the rod solver's Jacobian is dense, (3 n M + 1)^2 numbers,
#: and its finite-difference batch holds 3 n M copies of the rod's frames.
def check_elements(elements: int, robot) -> None:
    """The rod model's rule for ``--elements`` (``rod.model.check_elements``), checked before any work.

    Parameters
    ----------
    elements : int
        Elements per segment.
    robot : Robot

    Raises
    ------
    InputError
        As ``rod.model.check_elements`` (field ``elements``, which the command line shows as --elements).
    """
    from ..rod.model import check_elements as rule  # (imported here: the rod is not loaded for every command)

    rule(elements, robot)


#: How tall an animation's frame can be, in widths (print presets): plotting/panels.py keeps a
#: page figure within 0.9 of its width and a column one within 1.85 (its _TALLEST); screen is 10 in.
_TALLEST = {"column": 1.85, "page": 0.9}


def frame_pixels(style) -> tuple[int, int]:
    """The largest frame an animation in ``style`` can have.

    Parameters
    ----------
    style : plotting.FigureStyle

    Returns
    -------
    tuple of int
        Width (the preset's) and the tallest height, pixels.
    """
    from ..plotting.style import SCREEN_HEIGHT_IN

    tall = SCREEN_HEIGHT_IN if style.size == "screen" else _TALLEST[style.size] * style.width_in + 0.1
    if style.height_in is not None:  # --height: the figure is that tall
        tall = style.height_in
    return round(style.width_in * style.resolution), round(tall * style.resolution)


#: Peak memory of drawing one raster figure, in RGBA buffers of its size (4 bytes a pixel):
#: matplotlib's Agg canvas, its copy, the PNG encoder's copy and the writers' own. Measured
#: with /usr/bin/time -v (peak RSS) on paper_mixed --size page: plot 19.8 bytes a pixel
#: (dpi 600 and 900), an animation's drawing 15.5 (dpi 300 and 600); 5 covers both.
DRAW_BUFFERS = 5.0
#: A frame the GIF writer holds, in such buffers: measured 6.2 bytes a pixel (dpi 600, 3 to 6 frames).
HELD_BUFFERS = 1.6
#: What Python, numpy and matplotlib take before any pixel (measured 80 to 115 MB): bytes.
DRAW_BASE = 150e6


def check_picture(style, option: str = "--dpi") -> None:
    """Refuse, before any work, a raster figure (PNG) whose drawing would not fit in MEMORY_BUDGET.

    Parameters
    ----------
    style : plotting.FigureStyle
    option : str, optional
        The option to name in the refusal.

    Raises
    ------
    InputError
        With the highest --dpi that fits.
    """
    width, height = frame_pixels(style)
    need = DRAW_BASE + DRAW_BUFFERS * 4.0 * width * height
    if need <= MEMORY_BUDGET:
        return
    lower = int(style.resolution * ((MEMORY_BUDGET - DRAW_BASE) / (need - DRAW_BASE)) ** 0.5)
    raise InputError(
        f"a figure of up to {width:,} x {height:,} px ({style.size} at {style.resolution:g} dpi) needs "
        f"about {_size(need)} to draw; at most {_size(MEMORY_BUDGET)} may be used: give --dpi {lower} "
        "or less, or a smaller --size",
        field=f"option {option}",
    )


def check_animation(style, frames: int, fmt: str) -> None:
    """Refuse, before any work, an animation whose frames would not fit in MEMORY_BUDGET.

    Matplotlib's GIF writer holds every frame (HELD_BUFFERS RGBA buffers of its size) until it
    writes the file, and drawing one takes DRAW_BUFFERS more, plus DRAW_BASE; ffmpeg (.mp4)
    takes the frames as they come, so only the drawing counts there.

    Parameters
    ----------
    style : plotting.FigureStyle
    frames : int
        Frames the animation will have.
    fmt : str
        gif or mp4.

    Raises
    ------
    InputError
        With the most frames, or the highest --dpi, that fit (field ``option --animate``).
    """
    dpi = style.resolution
    width, height = frame_pixels(style)
    frame = 4.0 * width * height  # RGBA, and Pillow keeps RGB in 4 bytes a pixel too
    held = frames if fmt == "gif" else 0
    need = DRAW_BASE + (HELD_BUFFERS * held + DRAW_BUFFERS) * frame
    if need <= MEMORY_BUDGET:
        return
    what = f"{_count(frames)} frames of up to {width:,} x {height:,} px ({style.size} at {dpi:g} dpi)"
    fewer = max(int(((MEMORY_BUDGET - DRAW_BASE) / frame - DRAW_BUFFERS) / HELD_BUFFERS), 0)
    lower = int(dpi * ((MEMORY_BUDGET - DRAW_BASE) / (need - DRAW_BASE)) ** 0.5)
    if fmt == "gif":
        why = f"hold about {_size(need)} while the GIF is made"
        fix = (
            f"give --frames {fewer:,} or fewer at this size, or --dpi {lower} or less"
            if fewer
            else f"give --dpi {lower} or less"
        )
    else:
        why, fix = f"need about {_size(need)} to draw", f"give --dpi {lower} or less"
    raise InputError(f"{what} {why}; at most {_size(MEMORY_BUDGET)} may be used: {fix}", field="option --animate")


#: Largest coordinate of a target point, mm (1,000 km), as for measured points: past it squared
#: distances overflow or keep no digit a robot needs.
MAX_POINT_MM = 1e9


def check_point(point, field: str = "option --tip"):
    """A target point: finite and within MAX_POINT_MM.

    Parameters
    ----------
    point : array_like, shape (3,)
        mm.
    field : str, optional
        The option, for the error.

    Returns
    -------
    numpy.ndarray, shape (3,)
        mm.

    Raises
    ------
    InputError
        A coordinate that is not finite or beyond MAX_POINT_MM.
    """
    import numpy as np

    p = np.asarray(point, dtype=float)
    bad = [v for v in p.tolist() if not abs(v) <= MAX_POINT_MM]
    if bad:
        raise InputError(
            f"{bad[0]:g} mm is outside +-{MAX_POINT_MM:g} mm (1,000 km): not a point a robot can "
            "reach, and too large to compute with",
            field=field,
        )
    return p
