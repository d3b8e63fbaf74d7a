"""Text in figures: widths measured from the font (not guessed from a character count), and
titles wrapped to a width without breaking a phrase or leaving a word alone on a line."""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=4096)
def text_width_in(text: str, size_pt: float) -> float:
    """Width of one line of ``text`` in the figures' font.

    Parameters
    ----------
    text : str
    size_pt : float
        Font size, points.

    Returns
    -------
    float
        Inches.
    """
    from matplotlib.font_manager import FontProperties
    from matplotlib.textpath import TextToPath

    width, _height, _descent = TextToPath().get_text_width_height_descent(
        text, FontProperties(size=size_pt), ismath=False
    )
    return width / 72.0


def _greedy(words: list[str], size_pt: float, width_in: float, sep: str = " ") -> list[str]:
    lines: list[str] = []
    for word in words:
        if lines and text_width_in(lines[-1] + sep + word, size_pt) <= width_in:
            lines[-1] += sep + word
        else:
            lines.append(word)
    return lines


def _balanced(words: list[str], size_pt: float, width_in: float, sep: str = " ") -> list[str]:
    """The fewest lines greedy filling gives, each as short as that count allows: the lines
    come out of about equal length (no word or number alone on the last line)."""
    lines = _greedy(words, size_pt, width_in, sep)
    low, high = 0.0, width_in
    for _ in range(20):  # the narrowest width that still needs no more lines
        mid = (low + high) / 2
        if len(_greedy(words, size_pt, mid, sep)) <= len(lines) and all(
            text_width_in(w, size_pt) <= mid for w in words
        ):
            high = mid
        else:
            low = mid
    return _greedy(words, size_pt, high, sep)


def wrap_lines(text: str, size_pt: float, width_in: float) -> list[str]:
    """``text`` as lines that fit a width, phrases kept whole.

    Each line of the text is kept when it fits; else it breaks after its "; " (a clause is
    never split while whole clauses fit a line), or else after its ": " (a name and what
    follows it), and a clause too long alone breaks between words into lines of about equal
    length.

    Parameters
    ----------
    text : str
    size_pt : float
        Font size, points.
    width_in : float
        Inches.

    Returns
    -------
    list of str
    """
    out: list[str] = []
    for line in str(text).splitlines() or [""]:
        line = line.strip()
        if text_width_in(line, size_pt) <= width_in:
            out.append(line)
            continue
        for sep in ("; ", ": "):
            clauses = _clauses(line, sep)
            if len(clauses) > 1 and all(text_width_in(c, size_pt) <= width_in for c in clauses):
                out += _balanced(clauses, size_pt, width_in)
                break
        else:
            out += _words(line, size_pt, width_in)
    return out


def _clauses(line: str, sep: str) -> list[str]:
    """``line`` split after each ``sep`` ("; " or ": "), each part keeping its mark but the last."""
    clauses = [c.strip() + sep[0] for c in line.split(sep)]
    clauses[-1] = clauses[-1][:-1]
    return clauses


def _words(line: str, size_pt: float, width_in: float) -> list[str]:
    """A line whose clauses do not all fit: each clause broken between words."""
    out: list[str] = []
    for clause in _clauses(line, "; "):
        out += _balanced(clause.split(), size_pt, width_in)
    return out


def wrap(text: str, size_pt: float, width_in: float) -> str:
    """``wrap_lines`` joined by newlines.

    Parameters
    ----------
    text : str
    size_pt : float
        Font size, points.
    width_in : float
        Inches.

    Returns
    -------
    str
    """
    return "\n".join(wrap_lines(text, size_pt, width_in))


def length_unit(span_mm: float) -> tuple[float, str]:
    """The unit for lengths spanning ``span_mm``: mm from 1 mm to 10 m, else m or km, µm or nm,
    so that no tick label has more than four digits before its point (or starts "0.000").

    Parameters
    ----------
    span_mm : float
        The largest range shown, mm (0: mm).

    Returns
    -------
    mm_per_unit : float
    name : str
    """
    span = abs(float(span_mm))
    if not np.isfinite(span) or span == 0 or 1.0 <= span < 1e4:
        return 1.0, "mm"
    if span >= 1e4:
        return (1e6, "km") if span >= 1e7 else (1e3, "m")
    return (1e-3, "\u00b5m") if span >= 1e-3 else (1e-6, "nm")


def tick_text(value: float, mm_per_unit: float = 1.0) -> str:
    """A tick label: ``value`` (mm) in the unit, shortest form, a true minus sign.

    Parameters
    ----------
    value : float
        mm.
    mm_per_unit : float, optional

    Returns
    -------
    str
    """
    # rounded: a tick computed as 0.30000000000000004 or -1e-17 reads 0.3 or 0
    shown = float(np.round(value / mm_per_unit, 9)) + 0.0
    return f"{shown:g}".replace("-", "\u2212")


def set_length_axis(axis, name: str, mm_per_unit: float, unit: str) -> None:
    """Label a matplotlib axis "NAME (UNIT)" and its ticks in that unit (the data stay in mm).

    Parameters
    ----------
    axis : matplotlib.axis.Axis
    name : str
        "x", "tip deflection", ...
    mm_per_unit : float
    unit : str
    """
    from matplotlib.ticker import FuncFormatter

    axis.set_major_formatter(FuncFormatter(lambda v, _pos: tick_text(v, mm_per_unit)))
    axis.set_label_text(f"{name} ({unit})")


_SUPERSCRIPT = str.maketrans("-0123456789", "\u207b\u2070\u00b9\u00b2\u00b3\u2074\u2075\u2076\u2077\u2078\u2079")


def set_scaled_axis(axis, name: str, unit: str, values) -> None:
    """Label an axis of a quantity that is no length "NAME (10^k UNIT)" when its values are
    far from 1 (ticks 0.2 to 1.2, not 0.0002 to 0.0012), else "NAME (UNIT)"; "^2" as "²".

    Parameters
    ----------
    axis : matplotlib.axis.Axis
    name, unit : str
    values : array_like
        What the axis shows.
    """
    top = float(np.nanmax(np.abs(np.asarray(values, float)), initial=0.0))
    power = 3 * int(np.floor(np.log10(top) / 3)) if top > 0 and not 0.01 <= top < 1e4 else 0
    unit = unit.replace("^2", "\u00b2").replace("^3", "\u00b3")
    shown = f"10{str(power).translate(_SUPERSCRIPT)} {unit}" if power else unit
    set_length_axis(axis, name, 10.0**power, shown)
