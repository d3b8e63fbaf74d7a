"""plot --inputs: one profile per row of a table of inputs (the table sweep --inputs reads).

Reference: ``Spec.solve`` of each row (the one path), and the order of the palette the pulls
of ``plot -d`` are drawn in.
"""

from __future__ import annotations

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.cli import app
from cablebot.plotting.profiles import shape_styles


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


@pytest.fixture
def spy(monkeypatch):
    import cablebot.cli.figures as figures

    drawn = {}
    real = figures.profiles_bytes

    def capture(shapes, title, description, labels, *args, **kwargs):
        drawn["shapes"], drawn["labels"] = shapes, labels
        return real(shapes, title, description, labels, *args, **kwargs)

    monkeypatch.setattr(figures, "profiles_bytes", capture)
    return drawn


@pytest.mark.slow
def test_one_profile_per_row_coloured_in_row_order(tmp_path, spy):
    rows = [(0, 0), (2, 0), (4, 1), (6, 2)]
    (tmp_path / "in.csv").write_text("A_pull_mm,B_pull_mm\n" + "".join(f"{a},{b}\n" for a, b in rows))
    result = run("plot", "routings/two_cables.yaml", "--inputs", tmp_path / "in.csv", "--size", "column", "-o",
                 tmp_path / "f.png")  # fmt: skip
    assert result.exit_code == 0, result.output
    assert (tmp_path / "f.png").stat().st_size > 0
    spec = cablebot.load("routings/two_cables.yaml")
    assert len(spy["shapes"]) == len(rows) and spy["labels"] == ["row 1", "row 2", "row 3", "row 4"]
    for shape, (a, b) in zip(spy["shapes"], rows, strict=True):
        assert np.abs(shape.points - spec.solve({"A": a, "B": b}).points).max() < 1e-9
    # the unpulled first row grey, the others as plot -d colours its pulls: light to dark
    pulled = [s for s in spy["shapes"] if any(s.pulls_mm.values())]
    assert [c for c, _, _ in shape_styles(spy["shapes"])[1:]] == [c for c, _, _ in shape_styles(pulled)]


@pytest.mark.parametrize(
    ("extra", "message"),
    [(("-d", "A=1"), "-d does not go with --inputs"), (("-t", "A=1"), "-t does not go with --inputs")],
)
def test_refuses_inputs_given_twice(tmp_path, extra, message):
    (tmp_path / "in.csv").write_text("A_pull_mm\n1\n")
    result = run("plot", "routings/two_cables.yaml", "--inputs", tmp_path / "in.csv", *extra, "-o", tmp_path / "f.png")
    assert result.exit_code == 2 and message in result.stderr, result.output
    assert not (tmp_path / "f.png").exists()


def test_bad_table(tmp_path):
    (tmp_path / "in.csv").write_text("A_pull_mm\n-1\n")
    result = run("plot", "routings/two_cables.yaml", "--inputs", tmp_path / "in.csv", "-o", tmp_path / "f.png")
    assert result.exit_code == 2 and "in.csv:2: A_pull_mm: -1 is below 0" in result.stderr
    assert not (tmp_path / "f.png").exists()
