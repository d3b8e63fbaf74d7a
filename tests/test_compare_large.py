"""compare on many measured rows (G11): a row limit refused up front, results over many distinct
pulls equal to those computed pull by pull, a figure and a table that show some of them and say
so."""

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import InputError, Robot, solve_pulls
from cablebot.api import Spec
from cablebot.cli import app
from cablebot.measure.compare import compare, evenly
from cablebot.measure.measured import Configuration, Measured, load_measured

ROBOT = Robot(180, 9, 8, 12)
ROUTING = ROBOT.routing([30, 30, 30, 30, 0, -30, -30, -30, -30])
YAML = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"


def many_pulls(path, pulls, seed=2):
    """Every disk and hole of the model at ``pulls``, with 0.3 mm noise, the rows shuffled."""
    sweep = solve_pulls(ROBOT, ROUTING, pulls)
    rng = np.random.default_rng(seed)
    p = np.repeat(pulls, 10)
    disks = np.tile(np.arange(10), len(pulls))
    table = np.column_stack([p, disks, sweep.points.reshape(-1, 3), sweep.holes.reshape(-1, 3)])
    table[:, 2:] += rng.normal(0, 0.3, (len(table), 6))
    table = table[rng.permutation(len(table))]
    rows = [f"{r[0]!r},{int(r[1])}," + ",".join(repr(v) for v in r[2:]) for r in table.tolist()]
    path.write_text("pull_mm,disk,x_mm,y_mm,z_mm,cable_x_mm,cable_y_mm,cable_z_mm\n" + "\n".join(rows) + "\n")


def test_a_file_over_the_row_limit_is_refused(tmp_path, monkeypatch):
    import cablebot.measure.measured as measured

    monkeypatch.setattr(measured, "MAX_ROWS", 50)
    path = tmp_path / "m.csv"
    path.write_text("pull_mm,disk,x_mm,y_mm,z_mm\n" + "0,9,0,0,180\n" * 50)
    assert len(load_measured(path, ["cable"]).disks) == 50
    path.write_text("pull_mm,disk,x_mm,y_mm,z_mm\n" + "0,9,0,0,180\n\n" * 51)  # blank lines are not rows
    with pytest.raises(InputError, match=r"m\.csv:102: more than 50 rows"):
        load_measured(path, ["cable"])
    (tmp_path / "r.yaml").write_text(YAML)
    r = CliRunner().invoke(app, ["compare", str(tmp_path / "r.yaml"), str(path), "-o", str(tmp_path / "out")])
    assert r.exit_code == 2 and "more than 50 rows" in r.stderr and not (tmp_path / "out").exists()


def test_many_pulls_give_the_errors_of_each_pull_alone(tmp_path):
    """One batched solve over 300 distinct pulls and the errors grouped by pull: each pull's
    errors equal those of a comparison of that pull's rows alone (a solve of its own)."""
    pulls = np.round(np.linspace(0, 20, 300), 6)
    many_pulls(tmp_path / "m.csv", pulls)
    measured = load_measured(tmp_path / "m.csv", ["cable"])
    report = compare(Spec.of(ROBOT, ROUTING), measured)
    rows = report.nominal.per_pull()
    assert [r["pull_mm"] for r in rows] == sorted(pulls.tolist()) and {r["points"] for r in rows} == {20}
    pull = np.array([c.pulls_mm["cable"] for c in measured.configurations])[measured.configuration]
    for k in (0, 1, 150, 299):
        alone = pull == pulls[k]
        one = Measured(
            measured.source,
            (Configuration({"cable": float(pulls[k])}, {}),),
            np.zeros(alone.sum(), int),
            measured.disks[alone],
            measured.points[alone],
            {"cable": measured.holes["cable"][alone]},
            measured.lines[alone],
            pulled="cable",
            columns=("pull_mm",),
            cable_columns="cable",
        )
        single = compare(Spec.of(ROBOT, ROUTING), one).nominal
        errors = np.linalg.norm(single.measured - single.model, axis=1)
        assert rows[k]["max_error_mm"] == pytest.approx(errors.max(), rel=1e-12)
        assert rows[k]["rms_error_mm"] == pytest.approx(np.sqrt(np.mean(errors**2)), rel=1e-12)
        assert rows[k]["tip_deflection_mm"] == pytest.approx(single.max_deflection_mm, rel=1e-12)
    assert report.nominal.max_error_mm == max(r["max_error_mm"] for r in rows)


def test_the_figure_and_the_table_show_some_pulls_and_say_so(tmp_path):
    pulls = np.round(np.linspace(0, 20, 300), 6)
    many_pulls(tmp_path / "m.csv", pulls)
    report = compare(Spec.of(ROBOT, ROUTING), load_measured(tmp_path / "m.csv", ["cable"]))
    chosen, rows, note = report.nominal.drawn(configurations=12, points=100)
    assert len(chosen) == 12 and chosen[0] == 0 and chosen[-1] == 299
    assert set(np.searchsorted(pulls, report.nominal.pulls_mm[rows])) <= set(chosen.tolist())
    assert 50 <= len(rows) <= 100 and note == f"drawn: 12 of 300 pulls, {len(rows)} of 6,000 points (errors over all)"
    # every disk's points among them (a stride over rows listed disk by disk fell on one disk)
    assert set(report.nominal.disks[rows].tolist()) == set(report.nominal.disks.tolist())
    assert report.nominal.drawn(configurations=300, points=6000)[2] == ""
    assert evenly(3, 12).tolist() == [0, 1, 2] and evenly(100, 3).tolist() == [0, 50, 99]
    (tmp_path / "r.yaml").write_text(YAML)
    r = CliRunner().invoke(
        app,
        [
            "compare",
            str(tmp_path / "r.yaml"),
            str(tmp_path / "m.csv"),
            "-o",
            str(tmp_path / "out"),
            "--figure",
            str(tmp_path / "c.svg"),
        ],
    )
    assert r.exit_code == 0, r.stderr
    text = " ".join(r.stderr.split())
    assert "20 of the 300 pulls, evenly spread (--json gives every one)" in text
    assert text.count(" all ") == 1  # the overall row
    assert (tmp_path / "c.svg").stat().st_size < 2e6


def test_the_figure_caption_says_what_it_leaves_out(tmp_path):
    from matplotlib.text import Text

    from cablebot.plotting import compare_figure
    from cablebot.plotting.style import ERROR

    many_pulls(tmp_path / "m.csv", np.round(np.linspace(0, 20, 300), 6))
    report = compare(Spec.of(ROBOT, ROUTING), load_measured(tmp_path / "m.csv", ["cable"]))
    fig = compare_figure(report, "many pulls", tmp_path / "c.png")
    text = " ".join(" ".join(t.get_text() for t in fig.findobj(Text)).split())
    drawn = 12 * 10 * 2  # 12 of the pulls, each with its 10 disks and holes
    assert f"drawn: 12 of 300 pulls, {drawn} of 6,000 points (errors over all)" in text
    vectors = [line for ax in fig.axes for line in ax.get_lines() if line.get_color() == ERROR]
    assert vectors and {len(line.get_xdata()) for line in vectors} == {3 * drawn}  # from, to, a break


def test_the_rod_model_refuses_more_distinct_pulls_than_it_solves_in_reasonable_time(tmp_path, monkeypatch):
    import cablebot.measure.compare as compare_module

    monkeypatch.setattr(compare_module, "MAX_ROD_PULLS", 2)
    many_pulls(tmp_path / "m.csv", np.array([0.0, 2.0, 4.0]))
    r = CliRunner().invoke(
        app,
        [
            "compare",
            "routings/paper_mixed.yaml",
            str(tmp_path / "m.csv"),
            "--model",
            "mechanics",
            "-o",
            str(tmp_path / "out"),
        ],
    )
    assert r.exit_code == 2, r.stderr
    assert r.stderr.strip() == (
        f"error: {tmp_path / 'm.csv'}: 3 distinct pulls: the elastic rod is solved at each "
        "(about 25 ms, more with --fit); at most 2 (the kinematic model takes any number)"
    )
    assert not (tmp_path / "out").exists()


def test_the_drawn_points_spread_over_the_disks_in_files_listed_disk_by_disk(tmp_path):
    # repeated trials, each a pull's ten disks in turn: every 10th row is one disk (hostile check)
    pulls = np.repeat(np.linspace(1, 12, 12), 50)
    sweep = solve_pulls(ROBOT, ROUTING, pulls)
    table = np.column_stack([np.repeat(pulls, 10), np.tile(np.arange(10), len(pulls)), sweep.points.reshape(-1, 3)])
    (tmp_path / "t.csv").write_text(
        "pull_mm,disk,x_mm,y_mm,z_mm\n"
        + "\n".join(f"{r[0]!r},{int(r[1])},{r[2]!r},{r[3]!r},{r[4]!r}" for r in table.tolist())
        + "\n"
    )
    report = compare(Spec.of(ROBOT, ROUTING), load_measured(tmp_path / "t.csv", ["cable"]))
    _, rows, note = report.nominal.drawn(points=600)
    assert len(rows) <= 600 and note
    counts = np.bincount(report.nominal.disks[rows], minlength=10)
    assert counts.min() >= 0.5 * counts.max()
