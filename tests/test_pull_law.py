"""A cable's pull law (pull_scale s, pull_offset_mm o): a given pull P solves as the effective
pull max(0, s P - o). The reference is the same robot without the keys, solved at s P - o as
this test computes it; the given pull is what every command reports.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.cli import app
from cablebot.files.routing_file import load_routing_file, routing_file_text
from cablebot.robot.cabling import Cable
from cablebot.robot.loads import DiskForce, Loads

ROBOT = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\n"
SMALL = "robot:\n  L0: 60\n  n: 3\n  a: 6\n  holes: 12\n  E: 54000\n  backbone_diameter: 1.4\n"
SCALE, OFFSET = 0.9, 0.6  # scale and offset (mm)


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def one_cable(robot: str, law: str = "") -> str:
    return robot + "routing:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n" + law


def one_small(law: str = "") -> str:
    return SMALL + "routing:\n  phi: [30, 0, -30]\n" + law


def two_cables(robot: str, law: str = "", phi: str = "0") -> str:
    return (
        robot
        + f"cables:\n  - name: A\n    start_hole: 0\n    phi: {phi}\n"
        + f"  - name: B\n    start_hole: 3\n    phi: {phi}\n"
        + law
    )


def law_keys(indent: str) -> str:
    return f"{indent}pull_scale: {SCALE!r}\n{indent}pull_offset_mm: {OFFSET!r}\n"


def files(tmp_path, plain: str, law: str) -> tuple:
    (tmp_path / "plain.yaml").write_text(plain)
    (tmp_path / "law.yaml").write_text(law)
    return tmp_path / "plain.yaml", tmp_path / "law.yaml"


def gap(a, b) -> float:
    return float(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)).max())


def test_solve_one_cable_cli_equals_the_plain_file_at_the_effective_pull(tmp_path):
    plain, law = files(tmp_path, one_cable(ROBOT), one_cable(ROBOT, law_keys("  ")))
    for given in (12.0, 0.3):  # 0.3: below o / s, the law clamps to 0 (straight)
        effective = max(0.0, SCALE * given - OFFSET)
        a = run("solve", law, "-d", given, "--json", "-o", tmp_path / "a.csv")
        b = run("solve", plain, "-d", effective, "--json", "-o", tmp_path / "b.csv")
        assert a.exit_code == 0 and b.exit_code == 0, a.output + b.output
        ja, jb = json.loads(a.stdout), json.loads(b.stdout)
        assert gap(ja["points_mm"], jb["points_mm"]) < 1e-9
        assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()
        assert ja["pulls_mm"] == {"cable": given}  # reported as given
        assert ja["cables"]["cable"]["pull_mm"] == given
        assert ja["cables"]["cable"]["effective_pull_mm"] == pytest.approx(effective, abs=1e-12)
        # the keys of today, and effective_pull_mm only with a law
        assert set(ja["cables"]["cable"]) == set(jb["cables"]["cable"]) | {"effective_pull_mm"}
        assert "effective_pull_mm" not in jb["cables"]["cable"]
        assert set(ja) == set(jb)
        # the largest reachable pull is a given one: (largest effective + o) / s
        assert ja["max_pull_mm"] == pytest.approx((jb["max_pull_mm"] + OFFSET) / SCALE, rel=1e-12)


def test_solve_several_cables_cli_equals_the_plain_file(tmp_path):
    law = two_cables(ROBOT, "    pull_scale: 1.1\n    pull_offset_mm: -0.2\n", phi="30")  # on cable B only
    plain, lawful = files(tmp_path, two_cables(ROBOT, phi="30"), law)
    a = run("solve", lawful, "-d", "A=3", "-d", "B=4", "--json", "-o", tmp_path / "a.csv")
    b = run("solve", plain, "-d", "A=3", "-d", f"B={1.1 * 4 + 0.2!r}", "--json", "-o", tmp_path / "b.csv")
    assert a.exit_code == 0 and b.exit_code == 0, a.output + b.output
    ja, jb = json.loads(a.stdout), json.loads(b.stdout)
    assert gap(ja["points_mm"], jb["points_mm"]) < 1e-9
    assert ja["pulls_mm"] == {"A": 3.0, "B": 4.0}
    assert "effective_pull_mm" not in ja["cables"]["A"]  # A has no law
    assert ja["cables"]["B"]["effective_pull_mm"] == pytest.approx(1.1 * 4 + 0.2, abs=1e-12)


def test_sweep_cli_tables_carry_the_given_pulls(tmp_path):
    plain, law = files(tmp_path, one_cable(ROBOT), one_cable(ROBOT, law_keys("  ")))
    a = run("sweep", law, "--start", 1, "--stop", 11, "--num", 3, "-o", tmp_path / "a")
    low, high = (repr(SCALE * p - OFFSET) for p in (1.0, 11.0))  # evenly spaced too: the law is affine
    b = run("sweep", plain, "--start", low, "--stop", high, "--num", 3, "-o", tmp_path / "b")
    assert a.exit_code == 0 and b.exit_code == 0, a.output + b.output
    ta, tb = (np.loadtxt(tmp_path / d / "profiles.csv", delimiter=",", skiprows=1) for d in ("a", "b"))
    assert sorted(set(ta[:, 0])) == [1.0, 6.0, 11.0]  # the given pulls
    assert gap(ta[:, 1:], tb[:, 1:]) < 1e-9


@pytest.mark.parametrize("model", ["kinematic", "mechanics"])
def test_sweep_one_cable_both_models(tmp_path, model):
    robot = ROBOT if model == "kinematic" else SMALL
    make = one_cable if model == "kinematic" else (lambda _r, law="": one_small(law))
    plain, law = files(tmp_path, make(robot), make(robot, law_keys("  ")))
    given = np.array([0.0, 0.5, 2.0, 4.0, 6.0])
    effective = np.maximum(0.0, SCALE * given - OFFSET)
    a = cablebot.load(law).sweep(given, model=model)
    b = cablebot.load(plain).sweep(effective, model=model)
    assert gap(a.points, b.points) < 1e-9
    assert gap(a.holes["cable"], b.holes["cable"]) < 1e-9
    assert [s.pulls_mm["cable"] for s in a] == given.tolist()
    assert gap([s.cables["cable"].effective_pull_mm for s in a], effective) < 1e-12
    assert [s.cables["cable"].effective_pull_mm for s in b] == [None] * len(given)


@pytest.mark.parametrize("model", ["kinematic", "mechanics"])
def test_several_cables_both_models_and_a_tensioned_cable(tmp_path, model):
    robot = ROBOT if model == "kinematic" else SMALL
    law = two_cables(robot, law_keys("    "))  # on B
    plain_spec, law_spec = (load_routing_file(p) for p in files(tmp_path, two_cables(robot), law))
    steps = [({"A": 0.0, "B": 1.5}, {}), ({"A": 1.0, "B": 2.5}, {})]
    reference = [({"A": p["A"], "B": max(0.0, SCALE * p["B"] - OFFSET)}, {}) for p, _ in steps]
    a, b = law_spec.sweep_steps(steps, model), plain_spec.sweep_steps(reference, model)
    assert gap(a.points, b.points) < 1e-9
    assert [s.pulls_mm for s in a] == [p for p, _ in steps]
    if model == "mechanics":  # a tensioned cable reports the given pull that makes its path's pull
        shape = law_spec.solve({"A": 1.0}, {"B": 0.2}, model=model)
        state = shape.cables["B"]
        assert state.effective_pull_mm > 0
        assert state.pull_mm == pytest.approx((state.effective_pull_mm + OFFSET) / SCALE, rel=1e-12)
        same = plain_spec.solve({"A": 1.0}, {"B": 0.2}, model=model)
        assert gap(shape.points, same.points) < 1e-9  # a tension is not a pull: the law leaves it


@pytest.mark.slow  # a figure drawn: matplotlib
def test_plot_draws_the_shape_at_the_effective_pull(tmp_path, monkeypatch):
    import cablebot.cli.figures as figures

    plain, law = files(tmp_path, two_cables(ROBOT, phi="30"), two_cables(ROBOT, law_keys("    "), phi="30"))
    drawn = {}
    real = figures.profiles_bytes

    def spy(shapes, *args, **kwargs):
        drawn["shapes"] = shapes
        return real(shapes, *args, **kwargs)

    monkeypatch.setattr(figures, "profiles_bytes", spy)
    r = run("plot", law, "-d", "A=2", "-d", "B=5", "-o", tmp_path / "f.png")
    assert r.exit_code == 0, r.stderr
    reference = cablebot.load(plain).solve({"A": 2.0, "B": SCALE * 5 - OFFSET})
    assert gap(drawn["shapes"][-1].points, reference.points) < 1e-9


def test_reach_reports_the_given_pull_that_re_solves(tmp_path):
    plain, law = files(tmp_path, one_cable(ROBOT), one_cable(ROBOT, law_keys("  ")))
    target = ("--tip", 30, 70, 150)
    a = run("reach", law, *target, "--json", "-o", tmp_path / "a.csv")
    b = run("reach", plain, *target, "--json", "-o", tmp_path / "b.csv")
    assert a.exit_code == 0 and b.exit_code == 0, a.output + b.output
    ja, jb = json.loads(a.stdout), json.loads(b.stdout)
    assert SCALE * ja["pull_mm"] - OFFSET == pytest.approx(jb["pull_mm"], abs=1e-9)  # the search, in effective pulls
    assert gap(ja["tip_mm"], jb["tip_mm"]) < 1e-9
    # re-solved: the law file at the reported pull, the plain file at s P - o
    again = cablebot.load(law).solve(ja["pull_mm"])
    assert gap(again.tip, ja["tip_mm"]) < 1e-9
    assert gap(cablebot.load(plain).solve(SCALE * ja["pull_mm"] - OFFSET).tip, ja["tip_mm"]) < 1e-9
    assert ja["max_pull_mm"] == pytest.approx((jb["max_pull_mm"] + OFFSET) / SCALE, rel=1e-12)


@pytest.mark.slow  # the grid search of several cables: about 5 s
def test_reach_several_cables_reports_given_pulls(tmp_path):
    tiny = "robot:\n  L0: 40\n  n: 2\n  a: 6\n  holes: 12\n"
    law = two_cables(tiny, law_keys("    "), phi="30")
    plain, lawful = files(tmp_path, two_cables(tiny, phi="30"), law)
    a = run("reach", lawful, "--tip", 8, 4, 36, "--cables", "B", "--json", "-o", tmp_path / "a.csv")
    assert a.exit_code == 0, a.output
    ja = json.loads(a.stdout)
    pull = ja["pulls_mm"]["B"]
    shape = cablebot.load(plain).solve({"B": SCALE * pull - OFFSET})
    assert gap(shape.tip, ja["tip_mm"]) < 1e-9


def test_info_gives_the_largest_given_pull(tmp_path):
    plain, law = files(tmp_path, one_cable(ROBOT), one_cable(ROBOT, law_keys("  ")))
    a, b = (json.loads(run("info", p, "--json").stdout) for p in (law, plain))
    assert a["max_pull_mm"] == pytest.approx((b["max_pull_mm"] + OFFSET) / SCALE, rel=1e-12)
    assert a["cables"]["cable"]["pull_scale"] == SCALE and a["cables"]["cable"]["pull_offset_mm"] == OFFSET
    # just below it solves, just above it is out of reach, said in given pulls
    spec = cablebot.load(law)
    spec.solve(a["max_pull_mm"] - 1e-6)
    over = a["max_pull_mm"] + 0.5
    r = run("solve", law, "-d", repr(over), "-o", tmp_path / "x.csv")
    assert r.exit_code == 3 and f"{a['max_pull_mm']!r}"[:10] in r.stderr, r.stderr
    assert f"a pull of {over!r} mm cannot" in r.stderr  # the pull given, not one computed back
    assert not (tmp_path / "x.csv").exists()


def test_jacobian_is_per_mm_of_given_pull(tmp_path):
    _, law = files(tmp_path, one_cable(ROBOT), one_cable(ROBOT, law_keys("  ")))
    r = run("solve", law, "-d", 10, "--jacobian", "--json", "-o", tmp_path / "a.csv")
    assert r.exit_code == 0, r.output
    d = np.array(json.loads(r.stdout)["tip_jacobian_mm_per_mm"]["cable"])
    spec, h = cablebot.load(law), 1e-4
    numeric = (spec.solve(10 + h).tip - spec.solve(10 - h).tip) / (2 * h)
    assert gap(d, numeric) < 1e-5


def test_compare_of_its_own_solves_is_exact(tmp_path):
    from cablebot.measure.compare import compare
    from cablebot.measure.measured import load_measured

    _, law = files(tmp_path, one_cable(ROBOT), one_cable(ROBOT, law_keys("  ")))
    spec = cablebot.load(law)
    rows = ["pull_mm,disk,x_mm,y_mm,z_mm"]
    for pull in (0.0, 3.0, 8.0):
        points = spec.solve(pull).points
        rows += [f"{pull},{k},{x!r},{y!r},{z!r}" for k, (x, y, z) in enumerate(points.tolist())]
    (tmp_path / "m.csv").write_text("\n".join(rows) + "\n")
    report = compare(spec, load_measured(tmp_path / "m.csv", spec.names))
    assert report.nominal.max_error_mm < 1e-9


@pytest.mark.parametrize(
    ("law", "line", "message"),
    [
        ("  pull_scale: 0\n", 8, "routing.pull_scale: 0 is not a pull scale (a finite number above 0)"),
        ("  pull_scale: -2\n", 8, "routing.pull_scale: -2 is not a pull scale"),
        ("  pull_scale: .nan\n", 8, "routing.pull_scale: .nan is not a finite number"),
        ("  pull_offset_mm: .inf\n", 8, "routing.pull_offset_mm: .inf is not a finite number"),
        ("  pull_offset_mm: [1]\n", 8, "routing.pull_offset_mm: expected a number"),
    ],
)
def test_bad_pull_law_is_one_line_exit_2(tmp_path, law, line, message):
    path = tmp_path / "bad.yaml"
    path.write_text(one_cable(ROBOT, law))
    r = run("solve", path, "-d", 5, "-o", tmp_path / "out.csv")
    assert r.exit_code == 2, r.output
    assert r.stderr.strip().startswith(f"error: {path}:{line}: {message}"), r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not (tmp_path / "out.csv").exists()


def test_a_negative_given_pull_is_refused_not_clamped(tmp_path):
    _, law = files(tmp_path, one_cable(ROBOT), one_cable(ROBOT, law_keys("  ")))
    with pytest.raises(cablebot.InputError, match="negative"):
        cablebot.load(law).solve(-0.1)


def test_cable_refuses_a_bad_law():
    routing = cablebot.Robot(L0=180, n=9, a=8, holes=12).routing(0)
    for bad in (
        {"pull_scale": 0.0},
        {"pull_scale": float("inf")},
        {"pull_offset_mm": float("nan")},
        {"pull_scale": True},
    ):
        with pytest.raises(cablebot.InputError):
            Cable("A", 0, routing, **bad)


# --- writing a routing file -------------------------------------------------------------------


def same_spec(a, b) -> None:
    assert a.robot == b.robot and a.loads == b.loads and a.name == b.name and a.description == b.description
    assert len(a.cables) == len(b.cables)
    for c, d in zip(a.cables, b.cables, strict=True):
        assert (c.name, c.start_hole, c.end_disk, c.friction, c.pull_scale, c.pull_offset_mm) == (
            d.name,
            d.start_hole,
            d.end_disk,
            d.friction,
            d.pull_scale,
            d.pull_offset_mm,
        )
        assert list(c.routing.phi_deg) == list(d.routing.phi_deg)


def comment_of(text: str, key: str, nth: int = 0) -> str | None:
    lines = [line for line in text.splitlines() if line.strip().lstrip("- ").startswith(key + ":")]
    return lines[nth].split("  # ", 1)[1] if "  # " in lines[nth] else None


def test_round_trip_several_cables_with_comments(tmp_path):
    robot = cablebot.Robot(L0=120, n=6, a=5, holes=12, E=54321.5, backbone_diameter=1.3)
    cables = (
        Cable("A", 0, robot.routing(0), friction=0.3, pull_offset_mm=0.2833333333333333),
        Cable("s2-b", 4, robot.routing([30, 30, 0, 0, -30, 0]), end_disk=4, pull_scale=0.97),
        Cable("C", 8, robot.routing(0)),
    )
    loads = Loads(
        tip_force_N=(0.0, 0.05, 0.0),
        gravity_m_s2=(0.0, 0.0, -9.81),
        disk_mass_g=0.5,
        disk_forces=(DiskForce(3, (0.0, 0.0, -0.1)),),
    )
    comments = {
        "robot.E": "95% CI 5.1e4 to 5.7e4",
        "cables[0].friction": "95% CI 0.21 to 0.39",
        "cables[0].pull_offset_mm": "95% CI 0.25 to 0.31",
        "cables[1].pull_scale": "fitted",
        "loads.disk_mass_g": "weighed",
    }
    text = routing_file_text(
        robot, cables, "calibrated", ["cablebot calibrate"], loads, comments=comments, description="a: b # c"
    )
    path = tmp_path / "calibrated.yaml"
    path.write_text(text)
    back = load_routing_file(path)
    spec = cablebot.Spec(robot, cables, loads, name="calibrated", description="a: b # c")
    same_spec(back, spec)
    assert text.startswith("# cablebot calibrate\n")
    assert comment_of(text, "E") == comments["robot.E"]
    assert comment_of(text, "friction") == comments["cables[0].friction"]
    assert comment_of(text, "pull_offset_mm") == comments["cables[0].pull_offset_mm"]
    assert comment_of(text, "pull_scale") == "fitted"
    assert comment_of(text, "disk_mass_g") == "weighed"
    assert comment_of(text, "phi") is None
    # the defaults are not written: C has no end disk, friction or law; only A and s2-b have keys
    assert text.count("pull_scale") == 1 and text.count("pull_offset_mm") == 1 and text.count("end_disk") == 1
    # and it solves the same
    pulls = {"A": 2.0, "s2-b": 1.0}
    assert gap(back.solve(pulls, model="mechanics").points, spec.solve(pulls, model="mechanics").points) < 1e-12


def test_round_trip_one_cable_writes_routing_with_its_law(tmp_path):
    robot = cablebot.Robot(L0=180, n=9, a=8, holes=12)
    cable = Cable(
        "cable", 0, robot.routing([30, 30, 30, 30, 0, -30, -30, -30, -30]), pull_scale=SCALE, pull_offset_mm=OFFSET
    )
    text = routing_file_text(robot, (cable,), "one", comments={"cables[0].pull_scale": "a", "routing.phi": "b"})
    assert "routing:\n" in text and "cables:" not in text
    path = tmp_path / "one.yaml"
    path.write_text(text)
    same_spec(load_routing_file(path), cablebot.Spec(robot, (cable,), name="one"))
    assert comment_of(text, "pull_scale") == "a" and comment_of(text, "phi") == "b"
    # the paper's form (angles only) is still taken, as design writes it
    angles = routing_file_text(robot, [30, 30, 30, 30, 0, -30, -30, -30, -30], "design_1", ["c"])
    assert "pull_scale" not in angles and angles.startswith("# c\nname: design_1\n")


def test_a_comment_for_a_line_not_written_is_refused():
    robot = cablebot.Robot(L0=180, n=9, a=8, holes=12)
    with pytest.raises(ValueError, match="robot.E"):
        routing_file_text(robot, [0] * 9, "x", comments={"robot.E": "no E in this robot"})
    with pytest.raises(ValueError, match="more than one line"):
        routing_file_text(robot, [0] * 9, "x", comments={"robot.a": "two\nlines"})


def test_the_law_s_slope_and_inverse_are_what_the_law_says():
    robot = cablebot.Robot(L0=180, n=9, a=8, holes=12)
    cable = Cable("c", 0, cablebot.Routing.for_robot(robot, [0] * 9), pull_scale=SCALE, pull_offset_mm=OFFSET)
    kink = OFFSET / SCALE  # below it the effective pull is held at 0
    assert [cable.pull_slope(p) for p in (0.0, kink * 0.5, kink, kink + 1, 40.0)] == [0, 0, SCALE, SCALE, SCALE]
    assert Cable("c", 0, cable.routing).pull_slope(0.0) == 1.0
    given = np.array([kink, 3.0, 17.25])
    np.testing.assert_allclose(cable.given_pull(SCALE * given - OFFSET), given, rtol=1e-14)
    assert cable.given_pull(0.0) == pytest.approx(kink, rel=1e-15)  # the largest given pull making 0


def test_a_partial_sweep_past_the_limit_names_the_given_pull_asked(tmp_path):
    _, law = files(tmp_path, one_cable(ROBOT), one_cable(ROBOT, law_keys("  ")))
    spec = cablebot.load(law)
    limit = spec.solve(5.0).max_pull_mm
    asked = [5.0, 0.1 + limit * 0.5, limit + 0.3, limit + 1.0]
    shapes = spec.sweep_steps([({"cable": p}, {}) for p in asked], partial=True)
    assert len(shapes) == 2 and shapes.stopped.pull_mm == asked[2]  # the given pull, not computed back
    assert shapes.stopped.max_pull_mm == limit
    with pytest.raises(cablebot.UnreachablePullError) as caught:
        spec.sweep_steps([({"cable": p}, {}) for p in asked])
    assert caught.value.pull_mm == asked[3]
