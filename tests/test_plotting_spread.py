"""The tolerance and workspace figures: legible text that never overlaps, at every size, and
what they draw (the bands hold the nominal shape, the hull outlines every tip)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from marks import first_fast
from test_plotting import drawn_texts, outline, overlap

import cablebot
from cablebot.plotting import FigureStyle
from cablebot.plotting.spread import tolerance_figure, workspace_figure

ROOT = Path(__file__).resolve().parents[1]


def _samples():
    spec = cablebot.load(ROOT / "routings" / "paper_phi30.yaml")
    rng = np.random.default_rng(1)
    shapes = spec.sweep(pulls=10.0 + rng.normal(0.0, 0.3, 80))
    return spec.solve(pulls=10.0).points, shapes.points


def _clashes(fig, style):
    renderer, drawn = drawn_texts(fig)
    assert min(t.get_fontsize() for t in drawn) >= style.font_pt >= 7
    shapes = [(t.get_text(), outline(t, renderer)) for t in drawn]
    return [(a, b) for i, (a, p) in enumerate(shapes) for b, q in shapes[i + 1 :] if overlap(p, q)]


@pytest.mark.parametrize("size", first_fast(["screen", "column", "page"], fast=0))  # 5 to 20 s each
def test_tolerance_figure_text_never_overlaps(tmp_path, size):
    nominal, points = _samples()
    style = FigureStyle(size=size, dpi=40)
    fig = tolerance_figure(nominal, points, "paper_phi30: tolerance (80 samples)", tmp_path / "t.png", style=style)
    assert _clashes(fig, style) == []
    assert (tmp_path / "t.png").read_bytes()[:4] == b"\x89PNG"
    titles = [ax.get_title() for ax in fig.axes]
    assert titles[:3] == ["xz: nominal, 95% band", "yz: nominal, 95% band", "xy: nominal, 95% band"]
    assert titles[3] == "tip: 80 samples, 95% ellipse"


@pytest.mark.parametrize("size", first_fast(["screen", "column"], fast=0))
def test_workspace_figure_text_never_overlaps_and_the_hull_holds_every_tip(tmp_path, size):
    rng = np.random.default_rng(2)
    tips = rng.normal(size=(60, 3)) * [10, 5, 2] + [0, 0, 170]
    style = FigureStyle(size=size, dpi=40)
    fig = workspace_figure(tips, "two_cables: workspace of A, B", tmp_path / "w.png", style=style)
    assert _clashes(fig, style) == []
    from scipy.spatial import ConvexHull

    for ax, (h, v) in zip(fig.axes, ((0, 2), (1, 2), (0, 1)), strict=True):
        ring = ax.lines[0].get_xydata()
        flat = tips[:, [h, v]]
        corners = flat[ConvexHull(flat).vertices]
        assert np.allclose(ring[0], ring[-1]) and len(ring) == len(corners) + 1  # closed, one corner each
        assert {tuple(p) for p in ring[:-1].round(9).tolist()} == {tuple(p) for p in corners.round(9).tolist()}
