"""One path from a routing file to a shape: every route to the same answer agrees.

The references are physics and independent routes, not a copy of the code: a robot turned
about its axis (a cable from start hole k is the hole-0 cable turned by k holes), the
several-cables solver against the one-cable batch solver, and every command's output against
``Spec.solve`` for the same inputs (CSV, JSON, sweep rows, plot's drawn shapes, compare of a
command's own output, reach and design files re-solved).
"""

from __future__ import annotations

import io
import json
import math

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot.api import Shape, Spec
from cablebot.api.models import solve_steps
from cablebot.cli import app
from cablebot.kinematic.forward import rz
from cablebot.robot.cabling import Cable
from cablebot.robot.loads import Loads

TOL = 1e-9  # mm


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


#: a figure as one 2D panel where only the numbers are checked (the 3D view's label placement is
#: most of a plot's or a compare's time)
ONE_PANEL = ["--panels", "xz"]


def turned(shape: Shape, angle: float) -> tuple[np.ndarray, np.ndarray, list[np.ndarray]]:
    rot = rz(angle)
    return shape.points @ rot.T, np.einsum("ij,njk->nik", rot, shape.frames), [h @ rot.T for h in shape.holes.values()]


def close(a, b, tol=TOL) -> float:
    gap = float(np.abs(np.asarray(a, dtype=float) - np.asarray(b, dtype=float)).max())
    assert gap <= tol, gap
    return gap


def random_robot(rng) -> tuple[cablebot.Robot, cablebot.Routing]:
    holes = int(rng.choice([4, 6, 8, 12, 24]))
    n = int(rng.integers(1, 9))
    robot = cablebot.Robot(
        L0=float(rng.uniform(20, 400)), n=n, a=float(rng.uniform(1, 12)), holes=holes, E=54000, backbone_diameter=1.4
    )
    step = 360 / holes
    phi = [float(step * k) for k in rng.integers(-holes // 4, holes // 4 + 1, size=n)]
    return robot, robot.routing(phi)


# --- the rotation: start hole k is the hole-0 robot turned by k holes --------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_a_start_hole_turns_the_kinematic_shape_about_z(seed):
    rng = np.random.default_rng(seed)
    robot, routing = random_robot(rng)
    k = int(rng.integers(1, robot.holes))
    pull = float(rng.uniform(0.05, 0.6)) * cablebot.max_pull(robot, routing)
    base = Spec(robot, (Cable("A", 0, routing),)).solve({"A": pull})
    shape = Spec(robot, (Cable("A", k, routing),)).solve({"A": pull})
    points, frames, holes = turned(base, 2 * math.pi * k / robot.holes)
    close(shape.points, points)
    close(shape.frames, frames, 1e-9)
    close(shape.holes["A"], holes[0])


def test_the_issues_start_hole_case_bends_towards_minus_x():
    # cables: [{name: A, start_hole: 6, phi: 0}] on the paper's robot: hole at (-8, 0, 0), bends to -x
    robot = cablebot.Robot(L0=180, n=9, a=8, holes=12)
    spec = Spec(robot, (Cable("A", 6, robot.routing(0)),))
    for model in ("kinematic", "mechanics"):
        shape = spec.solve({"A": 10.0}, model=model)
        close(shape.holes["A"][0], [-8.0, 0.0, 0.0])
        assert shape.tip[0] < -10 and abs(shape.tip[1]) < 1e-9


@pytest.mark.parametrize("seed", [0, pytest.param(1, marks=pytest.mark.slow)])
def test_a_start_hole_turns_the_rod_shape_about_z(seed):
    rng = np.random.default_rng(10 + seed)
    robot, routing = random_robot(rng)
    k = int(rng.integers(1, robot.holes))
    pull = float(rng.uniform(0.05, 0.3)) * cablebot.max_pull(robot, routing)
    base = Spec(robot, (Cable("A", 0, routing),)).solve({"A": pull}, model="mechanics")
    shape = Spec(robot, (Cable("A", k, routing),)).solve({"A": pull}, model="mechanics")
    points, frames, holes = turned(base, 2 * math.pi * k / robot.holes)
    close(shape.points, points)
    close(shape.holes["A"], holes[0])


def test_several_cables_turned_together_turn_the_shape():
    robot = cablebot.Robot(L0=180, n=9, a=8, holes=12, E=54000, backbone_diameter=1.4)
    routing = robot.routing([0, 30, 30, 0, -30, 0, 30, 0, 0])

    def spec(k):
        return Spec(robot, (Cable("A", k, routing), Cable("B", (k + 4) % 12, robot.routing(0))))

    for model in ("kinematic", "mechanics"):
        base = spec(0).solve({"A": 6.0}, model=model)
        shape = spec(5).solve({"A": 6.0}, model=model)
        points, _, holes = turned(base, 2 * math.pi * 5 / 12)
        close(shape.points, points)
        for got, want in zip(shape.holes.values(), holes, strict=True):
            close(got, want)


# --- the fast path equals the general one ------------------------------------------------------------


@pytest.mark.parametrize("seed", range(8))
def test_the_one_cable_batch_solver_equals_the_several_cables_solver(seed):
    rng = np.random.default_rng(100 + seed)
    robot, routing = random_robot(rng)
    cable = Cable("A", int(rng.integers(0, robot.holes)), routing)
    pulls = np.sort(rng.uniform(0, 0.8, size=4)) * cablebot.max_pull(robot, routing)
    steps = [({"A": float(p)}, {}) for p in pulls]
    fast = solve_steps(robot, (cable,), Loads(), steps)
    general = [cablebot.solve_cables(robot, (cable,), {"A": float(p)}) for p in pulls]
    # two solvers, each stopping at a KKT residual of 1e-10 per segment: their shapes part by
    # about that much per segment, levered along the robot
    tol = TOL * max(1.0, robot.L0 / 100)
    for f, g in zip(fast, general, strict=True):
        close(f.points, g.points, tol)
        close(f.holes["A"], g.holes["A"], tol)
        close(f.frames, g.frames, tol)


# --- the library and the commands agree --------------------------------------------------------------

TWO = """robot: {L0: 180, n: 9, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}
cables:
  - {name: A, start_hole: 0, phi: [0, 30, 30, 0, -30, 0, 30, 0, 0]}
  - {name: B, start_hole: 4, phi: 0}
  - {name: C, start_hole: 8, phi: 0, end_disk: 5}
"""
LOADED = TWO + "loads: {tip_force_N: [0, 0.05, -0.02]}\n"
ONE_CABLES = (
    "robot: {L0: 180, n: 9, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}\ncables:\n"
    "  - {name: A, start_hole: 6, phi: [0, 30, 30, 0, -30, 0, 30, 0, 0]}\n"
)
ONE_ROUTING = (
    "robot: {L0: 180, n: 9, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}\n"
    "routing: {phi: [0, 30, 30, 0, -30, 0, 30, 0, 0]}\n"
)

#: (file text, model, -d, -t, friction): one cable in routing:, one in cables:, several, loads, friction
CASES = [
    (ONE_ROUTING, "kinematic", {"cable": 12.0}, {}, None),
    (ONE_ROUTING, "mechanics", {"cable": 8.0}, {}, None),
    (ONE_CABLES, "kinematic", {"A": 12.0}, {}, None),
    (ONE_CABLES, "mechanics", {"A": 8.0}, {}, 0.1),
    (TWO, "kinematic", {"A": 10.0, "B": 0.0}, {}, None),
    (TWO, "mechanics", {"A": 6.0}, {"C": 0.5}, None),
    (LOADED, "mechanics", {"A": 6.0}, {"B": 0.3}, 0.05),
]


def options(pulls, tensions, model, friction, single):
    out = ["--model", model]
    for name, mm in pulls.items():
        out += ["-d", f"{mm!r}" if single else f"{name}={mm!r}"]
    for name, t in tensions.items():
        out += ["-t", f"{t!r}" if single else f"{name}={t!r}"]
    return out + ([] if friction is None else ["--friction", str(friction)])


#: The rod cases past the first take seconds each: the slow set runs them (.ci/run).
PARAMS = [
    pytest.param(i, id=f"{m}-{i}", marks=[pytest.mark.slow] if m == "mechanics" and i > 1 else [])
    for i, (_, m, *_) in enumerate(CASES)
]


@pytest.fixture(params=PARAMS)
def case(request, tmp_path):
    text, model, pulls, tensions, friction = CASES[request.param]
    path = tmp_path / "robot.yaml"
    path.write_text(text)
    spec = cablebot.load(path)
    shape = spec.solve(pulls, tensions, model=model, friction=friction)
    single = len(spec.cables) == 1
    return (
        tmp_path,
        path,
        spec,
        shape,
        options(pulls, tensions, model, friction, single),
        (pulls, tensions, model, friction),
    )


def profile_table(text: str) -> np.ndarray:
    return np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)


def test_solve_csv_and_json_equal_the_library(case):
    tmp, path, spec, shape, opts, _ = case
    r = run("solve", path, *opts, "--json", "-o", tmp / "p.csv")
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    close(doc["points_mm"], shape.points)
    close(doc["tip_mm"], shape.tip)
    for name in spec.names:
        close(doc["cables"][name]["holes_mm"], shape.holes[name])
    table = profile_table((tmp / "p.csv").read_text())
    close(table[:, 1:4], shape.points)
    assert set(shape.to_dict()) <= set(doc)


def test_a_sweep_row_equals_the_library(case):
    tmp, path, spec, shape, opts, (pulls, tensions, model, friction) = case
    swept = next(iter(pulls))
    held = {k: v for k, v in pulls.items() if k != swept}
    extra = [] if len(spec.cables) == 1 else ["--cable", swept]
    hold = []
    for name, mm in held.items():
        hold += ["-d", f"{name}={mm!r}"]
    for name, t in tensions.items():
        hold += ["-t", f"{name}={t!r}" if len(spec.cables) > 1 else f"{t!r}"]
    fric = [] if friction is None else ["--friction", str(friction)]
    stop = pulls[swept]
    r = run(
        "sweep",
        path,
        "--model",
        model,
        "--start",
        "0",
        "--stop",
        repr(stop),
        "--num",
        "3",
        *extra,
        *hold,
        *fric,
        "-o",
        tmp / "sw",
    )
    assert r.exit_code == 0, r.stderr
    rows = profile_table((tmp / "sw" / "profiles.csv").read_text())
    last = rows[rows[:, 0] == stop]
    close(last[:, 2:5], shape.points)


def test_plot_draws_the_library_shape(case, monkeypatch):
    tmp, path, spec, shape, opts, _ = case
    import cablebot.cli.figures as figures

    drawn = {}
    real = figures.profiles_bytes

    def spy(shapes, *args, **kwargs):
        drawn["shapes"] = shapes
        return real(shapes, *args, **kwargs)

    monkeypatch.setattr(figures, "profiles_bytes", spy)
    r = run("plot", path, *opts, "-o", tmp / "f.png", *ONE_PANEL)
    assert r.exit_code == 0, r.stderr
    close(drawn["shapes"][-1].points, shape.points)


def test_compare_of_solves_own_output_is_below_a_nanometre(case):
    tmp, path, spec, shape, opts, (pulls, tensions, model, friction) = case
    measured_cable = next(iter(pulls))
    held = {k: v for k, v in pulls.items() if k != measured_cable}
    steps = [0.0, pulls[measured_cable] / 2, pulls[measured_cable]]
    shapes = [spec.solve(held | {measured_cable: p}, tensions, model=model, friction=friction) for p in steps]
    lines = ["pull_mm,disk,x_mm,y_mm,z_mm"]
    for p, s in zip(steps, shapes, strict=True):
        lines += [f"{p!r},{d},{x!r},{y!r},{z!r}" for d, (x, y, z) in enumerate(s.points.tolist())]
    (tmp / "m.csv").write_text("\n".join(lines) + "\n")
    args = ["--model", model]
    if len(spec.cables) > 1:
        args += ["--cable", measured_cable]
    for name, mm in held.items():
        args += ["-d", f"{name}={mm!r}"]
    for name, t in tensions.items():
        args += ["-t", f"{name}={t!r}"]
    args += [] if friction is None else ["--friction", str(friction)]
    r = run("compare", path, tmp / "m.csv", *args, "--json", "-o", tmp / "c", *ONE_PANEL)
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["max_error_mm"] < 1e-6


@pytest.mark.slow  # a two-cable reach takes seconds
def test_reach_files_resolve_to_their_tips(tmp_path):
    for text, pulls in ((ONE_CABLES, {"A": 12.0}), (ONE_ROUTING, {"cable": 12.0}), (TWO, {"A": 10.0})):
        path = tmp_path / "r.yaml"
        path.write_text(text)
        spec = cablebot.load(path)
        goal = spec.solve(pulls).tip
        cables = [] if len(spec.cables) == 1 else ["--cables", ",".join(pulls)]
        r = run("reach", path, "--tip", *map(repr, goal.tolist()), *cables, "--json", "-o", tmp_path / "r.csv")
        assert r.exit_code == 0, r.stderr
        doc = json.loads(r.stdout)
        assert doc["distance_mm"] < 1e-6
        again = spec.solve(doc["pulls_mm"])
        close(again.tip, doc["tip_mm"])
        close(profile_table((tmp_path / "r.csv").read_text())[:, 1:4], again.points)


def test_design_files_resolve_to_what_design_reports(tmp_path):
    robot = tmp_path / "robot.yaml"
    robot.write_text("robot: {L0: 80, n: 3, a: 8, holes: 6, E: 54000, backbone_diameter: 1.4}\n")
    r = run("design", robot, "--tip", "10", "5", "70", "--top", "2", "--json", "-o", tmp_path / "d")
    assert r.exit_code == 0, r.stderr
    for entry in json.loads(r.stdout)["designs"]:
        shape = cablebot.load(entry["file"]).solve(entry["pull_mm"])
        assert abs(float(np.linalg.norm(shape.tip - [10, 5, 70])) - entry["tip_error_mm"]) < 1e-9


# --- the defects the one path removes ----------------------------------------------------------------


def test_compare_with_the_rod_applies_the_files_loads(tmp_path):
    path = tmp_path / "loaded.yaml"
    path.write_text(ONE_ROUTING + "loads: {tip_force_N: [0.05, 0, -0.02]}\n")
    spec = cablebot.load(path)
    lines = ["pull_mm,disk,x_mm,y_mm,z_mm"]
    for p in (2.0, 6.0):
        s = spec.solve(p, model="mechanics")
        lines += [f"{p!r},{d},{x!r},{y!r},{z!r}" for d, (x, y, z) in enumerate(s.points.tolist())]
    (tmp_path / "m.csv").write_text("\n".join(lines) + "\n")
    r = run("compare", path, tmp_path / "m.csv", "--model", "mechanics", "--json", "-o", tmp_path / "c", *ONE_PANEL)
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["max_error_mm"] < 1e-6  # was 0.40 mm: the loads were dropped


def test_a_cable_named_cable_in_a_cables_file_is_that_cable(tmp_path):
    path = tmp_path / "named.yaml"
    path.write_text(
        "robot: {L0: 180, n: 9, a: 8, holes: 12}\ncables:\n  - {name: A, start_hole: 0, phi: 0}\n"
        "  - {name: cable, start_hole: 3, phi: 0}\n"
    )
    spec = cablebot.load(path)
    lines = ["pull_mm,disk,x_mm,y_mm,z_mm,cable_x_mm,cable_y_mm,cable_z_mm"]
    for p in (0.0, 5.0):
        s = spec.solve({"A": p})
        for d in range(10):
            lines.append(",".join(map(repr, [p, d, *s.points[d].tolist(), *s.holes["cable"][d].tolist()])))
    (tmp_path / "m.csv").write_text("\n".join(lines) + "\n")
    r = run("compare", path, tmp_path / "m.csv", "--cable", "A", "--json", "-o", tmp_path / "c", *ONE_PANEL)
    assert r.exit_code == 0, r.stderr
    assert json.loads(r.stdout)["max_error_mm"] < 1e-6  # was 11.3 mm: taken for A's holes


def test_design_refuses_what_it_would_drop(tmp_path):
    cables = tmp_path / "cables.yaml"
    cables.write_text(TWO)
    r = run("design", cables, "--tip", "10", "5", "150", "-o", tmp_path / "d")
    assert r.exit_code == 2 and "cables" in r.stderr and not (tmp_path / "d").exists()
    loaded = tmp_path / "loaded.yaml"
    loaded.write_text(ONE_ROUTING + "loads: {tip_force_N: [0, 0, -0.02]}\n")
    r = run("design", loaded, "--tip", "10", "5", "150", "-o", tmp_path / "d")
    assert r.exit_code == 2 and "--model mechanics" in r.stderr and not (tmp_path / "d").exists()


def test_every_command_refuses_loads_with_the_kinematic_model(tmp_path):
    path = tmp_path / "loaded.yaml"
    path.write_text(ONE_ROUTING + "loads: {tip_force_N: [0, 0, -0.02]}\n")
    (tmp_path / "m.csv").write_text("pull_mm,disk,x_mm,y_mm,z_mm\n0,0,0,0,0\n")
    for args in (
        ["solve", path, "-d", "5"],
        ["sweep", path, "--start", "0", "--stop", "5", "--num", "3", "-o", tmp_path / "s"],
        ["plot", path, "-d", "5", "-o", tmp_path / "p.png"],
        ["compare", path, tmp_path / "m.csv", "-o", tmp_path / "c"],
        ["contrast", path, "-d", "5", "-o", tmp_path / "k"],
        ["reach", path, "--tip", "0", "0", "170", "-o", tmp_path / "r.csv"],
        ["design", path, "--tip", "0", "0", "170", "-o", tmp_path / "d"],
    ):
        r = run(*args)
        assert r.exit_code == 2, (args[0], r.stderr)
        assert "--model mechanics" in r.stderr or "without forces" in r.stderr, (args[0], r.stderr)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loaded.yaml", "m.csv"]


@pytest.mark.slow
def test_plot_takes_tensions_and_friction_with_the_rod(tmp_path, monkeypatch):
    path = tmp_path / "two.yaml"
    path.write_text(TWO)
    spec = cablebot.load(path)
    want = spec.solve({"A": 4.0}, {"B": 0.5}, model="mechanics", friction=0.1)
    import cablebot.cli.figures as figures

    drawn = {}
    real = figures.profiles_bytes

    def spy(shapes, *args, **kwargs):
        drawn["shapes"] = shapes
        return real(shapes, *args, **kwargs)

    monkeypatch.setattr(figures, "profiles_bytes", spy)
    r = run(
        "plot",
        path,
        "--model",
        "mechanics",
        "-d",
        "A=4",
        "-t",
        "B=0.5",
        "--friction",
        "0.1",
        "-o",
        tmp_path / "p.png",
    )
    assert r.exit_code == 0, r.stderr
    close(drawn["shapes"][-1].points, want.points)


def test_the_shape_document_is_the_solve_json_less_timing_and_paths(tmp_path):
    path = tmp_path / "two.yaml"
    path.write_text(TWO)
    r = run("solve", path, "-d", "A=10", "--json", "-o", tmp_path / "p.csv")
    doc = json.loads(r.stdout)
    from cablebot.output import json_text

    mine = json.loads(json_text(cablebot.load(path).solve({"A": 10.0}).to_dict()))
    drop = {
        "schema_version",
        "cablebot_version",
        "command",
        "routing_file",
        "name",
        "output",
        "timing",
        "tip_jacobian_mm_per_mm",
    }
    assert {k: v for k, v in doc.items() if k not in drop} == mine


def _shipped():
    from cablebot.examples import example_names, example_path

    return [
        n
        for n in example_names()
        if "routing:" in example_path(n).read_text() or "cables:" in example_path(n).read_text()
    ]


@pytest.mark.parametrize("stem", _shipped())
def test_every_shipped_routing_solves_the_same_from_the_command_line(stem, tmp_path):
    from cablebot.examples import example_path

    path = example_path(stem)
    spec = cablebot.load(path)
    if spec.loads.empty:
        pulls = {spec.names[0]: 5.0}
        model = "kinematic"
    else:
        pulls, model = {spec.names[0]: 2.0}, "mechanics"
    opts = [
        "-d",
        "5" if len(spec.cables) == 1 and model == "kinematic" else f"{spec.names[0]}={pulls[spec.names[0]]!r}",
    ]
    r = run("solve", path, *opts, "--model", model, "--json", "-o", tmp_path / "p.csv")
    assert r.exit_code == 0, r.stderr
    want = spec.solve(pulls, model=model)
    close(json.loads(r.stdout)["points_mm"], want.points)
    close(profile_table((tmp_path / "p.csv").read_text())[:, 1:4], want.points)
