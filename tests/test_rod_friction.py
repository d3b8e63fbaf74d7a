"""Friction at the holes (docs/mechanics.md, "Friction at the holes") against
physics: the frictionless rod at mu = 0, the capstan law on the written holes and tensions, a
closed form for small bends, both branches converging as mu -> 0, the independent shooting
solver of tests/shooting.py with capstan tensions, and mu fitted back from profiles."""

import json
import math
import os

import numpy as np
import pytest
from click.testing import CliRunner
from shooting import Rod, capstan_law

from cablebot import Robot
from cablebot.cli import app
from cablebot.kinematic.cables import Cable
from cablebot.robot.loads import DiskForce, Loads
from cablebot.rod import solve_rod_cables
from tests.marks import first_fast

ROBOT = Robot(200, 10, 8, 12, E=54000, backbone_diameter=1.4, nu=0.3)
EI = ROBOT.bending_stiffness
MIXED = [30, 30, 0, 0, -30, -30, 0, 30, 0, 0]
TWO = (Cable("A", 0, ROBOT.routing(MIXED)), Cable("B", 7, ROBOT.routing(0), end_disk=6))
LOADS = Loads(tip_force_N=(0, 0.02, 0), gravity_m_s2=(0, 0, -9.81), backbone_mass_g=2.0)


def run(*args):
    return CliRunner().invoke(app, [str(a) for a in args])


def test_mu_zero_is_the_frictionless_rod():
    free = solve_rod_cables(ROBOT, TWO, {"A": 8.0}, {"B": 0.3}, LOADS)
    zero = solve_rod_cables(ROBOT, TWO, {"A": 8.0}, {"B": 0.3}, LOADS, friction=0.0)
    assert np.abs(zero.points - free.points).max() < 1e-12
    for unloading in (False, True):  # the friction solver (capstan terms, unsymmetric Newton) at mu -> 0
        tiny = solve_rod_cables(ROBOT, TWO, {"A": 8.0}, {"B": 0.3}, LOADS, friction=1e-12, unloading=unloading)
        assert tiny.branch == ("unloading" if unloading else "loading")
        assert np.abs(tiny.points - free.points).max() < 1e-9
        assert tiny.cables["A"].tension == pytest.approx(free.cables["A"].tension, rel=1e-9)


@pytest.mark.parametrize("branch", ["loading", "unloading"])
def test_written_tensions_follow_the_capstan_law_on_the_written_holes(tmp_path, branch):
    two = os.path.join(os.path.dirname(__file__), "..", "routings", "two_section.yaml")
    args = [
        "solve",
        two,
        "--model",
        "mechanics",
        "-d",
        "s2a=3",
        "-t",
        "s1b=1",
        "--friction",
        "0.2",
        "--json",
        "-o",
        tmp_path / "p.csv",
    ] + (["--unloading"] if branch == "unloading" else [])
    r = run(*args)
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["branch"] == branch
    sign = -1 if branch == "loading" else 1
    checked = 0
    for c in doc["cables"].values():
        holes, tensions = np.array(c["holes_mm"]), np.array(c["segment_tensions_N"])
        assert c["friction"] == 0.2
        chords = np.diff(holes[: len(tensions) + 1], axis=0)
        e = chords / np.linalg.norm(chords, axis=1)[:, None]
        theta = np.arctan2(np.linalg.norm(np.cross(e[:-1], e[1:]), axis=1), (e[:-1] * e[1:]).sum(1))
        if c["tension_N"] == 0:
            assert not tensions.any()
            continue
        assert tensions[0] == c["tension_N"]  # the motor's
        expected = tensions[0] * np.exp(sign * 0.2 * np.concatenate([[0.0], np.cumsum(theta)]))
        assert np.abs(tensions / expected - 1).max() < 1e-9
        assert (np.diff(tensions) < 0).all() if branch == "loading" else (np.diff(tensions) > 0).all()
        checked += 1
    assert checked == 2 and doc["cables"]["s1b"]["tension_N"] == pytest.approx(1.0, rel=1e-12)


def test_small_bends_follow_the_closed_form():
    """docs/mechanics.md, "Friction at the holes": one straight cable held at a small pull delta bends every
    segment by kappa_k l with kappa_k = T_k a / EI; the cable turns by (kappa_{k-1} + kappa_k) l / 2
    at disk k, about delta / (n a); so T_k = T_0 q^k, q = exp(-mu delta / (n a)), and the held
    length gives T_0 = delta EI (1 - q) / (a^2 l (1 - q^n)). Errors first order in the bend."""
    mu, a, n, seg = 0.3, ROBOT.a, ROBOT.n, ROBOT.l0
    errors = []
    for delta in (0.2, 0.1):
        rod = solve_rod_cables(ROBOT, (Cable("A", 0, ROBOT.routing(0)),), {"A": delta}, friction=mu)
        tensions = np.array(rod.cables["A"].segment_tensions)
        q = math.exp(-mu * delta / (n * a))
        t0 = delta * EI * (1 - q) / (a * a * seg * (1 - q**n))
        tangents = rod.frames[:, :, 2]
        kappa = np.arccos(np.clip((tangents[:-1] * tangents[1:]).sum(1), -1, 1)) / seg
        errors.append(
            [
                abs(tensions[0] / t0 - 1),
                np.abs(np.log(tensions[1:] / tensions[:-1]) / math.log(q) - 1).max(),
                np.abs(kappa - t0 * q ** np.arange(n) * a / EI).max() / (t0 * a / EI),
            ]
        )
        assert tensions[-1] < (1 - 0.5 * mu * delta / a) * tensions[0]  # a fall well resolved
    assert max(errors[1]) < 5e-3
    assert np.array(errors[0]) / np.array(errors[1]) == pytest.approx([2, 2, 2], rel=0.05)  # first order


def test_loading_and_unloading_differ_and_both_converge_to_the_frictionless_shape():
    free = solve_rod_cables(ROBOT, TWO, {"A": 8.0}, {"B": 0.3}, LOADS)
    gaps = []
    for mu in (0.2, 0.1, 0.05):
        load = solve_rod_cables(ROBOT, TWO, {"A": 8.0}, {"B": 0.3}, LOADS, friction=mu)
        back = solve_rod_cables(ROBOT, TWO, {"A": 8.0}, {"B": 0.3}, LOADS, friction=mu, unloading=True)
        gaps.append([np.abs(p.points - free.points).max() for p in (load, back)])
        assert np.abs(load.points - back.points).max() > 0.5 * sum(gaps[-1])  # on either side of it
        assert load.cables["A"].tension > free.cables["A"].tension > back.cables["A"].tension
    gaps = np.array(gaps)
    assert gaps[0].min() > 2  # mm, at mu = 0.2
    assert gaps[:-1] / gaps[1:] == pytest.approx(np.full((2, 2), 2.0), rel=0.05)  # linear in mu


CASES = {
    "mixed routing held, a tension ending at disk 6, tip force and weight": (
        TWO,
        {"A": 8.0},
        {"B": 0.3},
        LOADS,
        {"A": 0.3, "B": 0.2},
    ),
    "helix by tension, a held straight cable, twisting tip moment and a disk force": (
        (Cable("A", 0, ROBOT.routing(-30)), Cable("B", 3, ROBOT.routing(0), end_disk=8)),
        {"B": 2.0},
        {"A": 3.0},
        Loads(tip_moment_Nmm=(0, 0, 4), disk_forces=(DiskForce(5, (0.05, 0, 0)),)),
        {"A": 0.25, "B": 0.15},
    ),
}


#: Both branches of the first case in the fast set (about 2 s each), the rest with -m slow.
@pytest.mark.parametrize("branch", ["loading", "unloading"])
@pytest.mark.parametrize("name", first_fast(list(CASES)))
def test_the_shooting_solver_with_capstan_tensions_agrees(name, branch):
    cables, pulls, tensions, loads, mu = CASES[name]
    sign = -1 if branch == "loading" else 1
    index = {c.name: i for i, c in enumerate(cables)}
    rod = Rod(ROBOT, [(c.start_hole, np.array(c.routing.phi_deg), c.last_disk(ROBOT)) for c in cables], loads)
    coefficients = np.array([mu[c.name] for c in cables])
    shot = rod.solve(
        {index[k]: v for k, v in pulls.items()},
        {index[k]: v for k, v in tensions.items()},
        laws=lambda s: capstan_law(s * coefficients, sign),
    )
    kw = {"friction": mu, "unloading": branch == "unloading"}
    default = solve_rod_cables(ROBOT, cables, pulls, tensions, loads, **kw)
    coarse = solve_rod_cables(ROBOT, cables, pulls, tensions, loads, elements_per_segment=10, **kw)
    assert np.abs(default.points - shot["points"]).max() < 0.01
    extrapolated = default.points + (default.points - coarse.points) / 3
    assert np.abs(extrapolated - shot["points"]).max() < 1e-5
    for c in cables:
        mine = np.array(default.cables[c.name].segment_tensions)
        assert np.abs(mine / shot["tau"][index[c.name], : len(mine)] - 1).max() < 2e-4
    frictionless = solve_rod_cables(ROBOT, cables, pulls, tensions, loads)
    assert np.abs(frictionless.points - shot["points"]).max() > 1.0  # friction matters here


@pytest.mark.slow
def test_compare_fit_recovers_mu_from_profiles_at_several_pulls(tmp_path):
    from cablebot.rod import sweep_rod_cables

    routing = tmp_path / "straight.yaml"
    routing.write_text(
        "robot: {L0: 200, n: 10, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4, nu: 0.3}\n"
        "routing: {phi: 0, friction: 0.05}\n"
    )
    pulls = [0.0, 4.0, 8.0]
    cable = (Cable("cable", 0, ROBOT.routing(0)),)
    shapes = sweep_rod_cables(ROBOT, cable, [({"cable": p}, {}) for p in pulls], elements_per_segment=10, friction=0.17)
    rows = ["pull_mm,disk,x_mm,y_mm,z_mm"] + [
        f"{p!r},{k},{x!r},{y!r},{z!r}"
        for p, s in zip(pulls, shapes, strict=True)
        for k, (x, y, z) in enumerate(s.points.tolist())
    ]
    measured = tmp_path / "measured.csv"
    measured.write_text("\n".join(rows) + "\n")
    r = run(
        "compare",
        routing,
        measured,
        "--model",
        "mechanics",
        "--elements",
        "10",
        "--fit",
        "--json",
        "-o",
        tmp_path / "cmp",
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    assert doc["fit"]["friction"] == pytest.approx(0.17, abs=1e-6)
    assert doc["fit"]["max_error_mm"] < 1e-5 and doc["max_error_mm"] > 1  # the file's 0.05 misses
    assert "fitted mu = 0.17 (sd " in r.stderr and doc["fit"]["parameters"]["mu"]["identifiable"]


def test_a_there_and_back_sweep_writes_both_branches_and_the_loop(tmp_path):
    routing = tmp_path / "friction.yaml"
    routing.write_text(
        "name: friction\nrobot: {L0: 200, n: 10, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}\n"
        "cables:\n  - {name: A, start_hole: 0, phi: 0, friction: 0.3}\n"
        "  - {name: B, start_hole: 6, phi: 0}\n"
    )
    r = run(
        "sweep",
        routing,
        "--model",
        "mechanics",
        "--cable",
        "A",
        "--start",
        "0",
        "--stop",
        "6",
        "--step",
        "2",
        "--return",
        "--plot",
        "-o",
        tmp_path / "out",
    )
    assert r.exit_code == 0, r.output
    lines = (tmp_path / "out" / "tip.csv").read_text().splitlines()
    header = lines[0].split(",")
    assert header[-1] == "branch"
    rows = [line.split(",") for line in lines[1:]]
    assert [float(row[0]) for row in rows] == [0, 2, 4, 6, 6, 4, 2, 0]
    assert [row[-1] for row in rows] == ["loading"] * 4 + ["unloading"] * 4
    tension = header.index("A_tension_N")
    deflection = header.index("deflection_mm")
    for k in (1, 2, 3):  # at the same pull, pulling needs more tension and bends more
        out, back = rows[k], rows[7 - k]
        assert float(out[tension]) > float(back[tension]) > 0
        assert float(out[deflection]) > float(back[deflection])
    assert float(rows[-1][deflection]) < 1e-9  # back to straight at zero pull
    assert (tmp_path / "out" / "sweep.png").stat().st_size > 10_000


def test_friction_needs_the_mechanics_model_and_a_valid_mu(tmp_path):
    routing = tmp_path / "f.yaml"
    routing.write_text("robot: {L0: 200, n: 10, a: 8, holes: 12}\nrouting: {phi: 0, friction: 0.2}\n")
    r = run("solve", routing, "-d", "3", "-o", tmp_path / "a.csv")
    assert r.exit_code == 2 and "friction at the holes needs --model mechanics" in r.output.replace("\n", " ")
    r = run("sweep", tmp_path / "f.yaml", "--start", "0", "--stop", "1", "--return", "-o", tmp_path / "s")
    assert r.exit_code == 2 and "--return needs --model mechanics" in r.output.replace("\n", " ")
    plain = tmp_path / "plain.yaml"
    plain.write_text("robot: {L0: 200, n: 10, a: 8, holes: 12}\nrouting: {phi: 0}\n")
    r = run("solve", plain, "--model", "mechanics", "-d", "3", "--unloading", "-o", tmp_path / "b.csv")
    assert r.exit_code == 2 and "--unloading" in r.output
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "robot: {L0: 200, n: 10, a: 8, holes: 12}\ncables:\n  - {name: A, start_hole: 0, phi: 0,\n"
        "     friction: -0.1}\n"
    )
    r = run("solve", bad, "--model", "mechanics", "-d", "3", "-o", tmp_path / "c.csv")
    assert r.exit_code == 2
    assert f"{bad}:4: cables[0].friction: -0.1 is not a friction coefficient" in r.output.replace("\n", "")
    assert not any((tmp_path / name).exists() for name in ("a.csv", "b.csv", "c.csv"))


def test_the_friction_jacobian_matches_finite_differences_and_its_solves_the_dense_ones():
    from cablebot.rod import RodModel
    from cablebot.rod.friction import FrictionEquations

    robot = Robot(100, 4, 6, 12, E=54000, backbone_diameter=1.4)
    cables = (
        Cable("A", 0, robot.routing([30, 0, -30, 30])),
        Cable("B", 3, robot.routing(0), end_disk=2),
        Cable("C", 7, robot.routing(-30)),
    )
    definite = []
    for seed in range(6):
        rng = np.random.default_rng(seed)
        model = RodModel(
            robot,
            cables,
            Loads(tip_force_N=tuple(rng.normal(size=3) * 0.3), tip_moment_Nmm=tuple(rng.normal(size=3))),
            3,
        )
        problem = model.problem({"A": 2.0}, {"C": 1.5})
        problem.friction = rng.uniform(-0.6, 0.6, size=3)
        eq = FrictionEquations(model.grid, problem)
        u = rng.normal(size=(model.grid.count, 3)) * 0.01
        tensions = rng.uniform(0.1, 2, size=3) * 10.0 ** (-4 + seed % 3)  # small to large: definite or not
        shape = eq.evaluate(u, tensions, 1.0)[0]
        jac = eq.jacobian(shape, tensions, 1.0)
        dense = jac.dense()
        if seed == 2:  # d residual / d u and d residual / d motor tension, by central differences
            eps, numeric = 1e-6, np.empty_like(dense)
            for i in range(u.size):
                step = np.zeros(u.size)
                step[i] = eps
                plus, minus = (eq.evaluate(u + s * step.reshape(u.shape), tensions, 1.0)[1].ravel() for s in (1, -1))
                numeric[:, i] = (plus - minus) / (2 * eps)
            assert np.abs(dense - numeric).max() < 1e-7 * np.abs(numeric).max()
            assert np.abs(dense - jac.base.dense()).max() > 0.05 * np.abs(dense).max()  # friction's part counts
            columns = eq.columns(shape, None)
            for j in range(3):
                step = np.zeros(3)
                step[j] = 1e-7
                fd = (eq.evaluate(u, tensions + step, 1.0)[1] - eq.evaluate(u, tensions - step, 1.0)[1]) / 2e-7
                assert np.abs(fd - columns[j]).max() < 1e-6 * np.abs(columns[j]).max()
        rhs = rng.normal(size=(dense.shape[0], 2))
        exact = np.linalg.solve(dense, rhs)
        assert np.abs(jac.solve(rhs) - exact).max() < 1e-9 * np.abs(exact).max()
        assert jac.sign == np.linalg.slogdet(dense)[0]
        gmat = rng.normal(size=(1, dense.shape[0])) * 0.1
        for g, w in ((None, 0.0), (gmat, 10.0)):
            sym = 0.5 * (dense + dense.T) + (0 if g is None else w * g.T @ g)
            definite.append(jac.positive_definite(g, w))
            assert definite[-1] == bool(np.linalg.eigvalsh(sym).min() > 0)
    assert any(definite) and not all(definite)


@pytest.mark.slow
def test_contrast_refuses_a_file_with_friction_and_plot_draws_the_loading_branch(tmp_path):
    routing = tmp_path / "f.yaml"
    routing.write_text("robot: {L0: 200, n: 10, a: 8, holes: 12}\nrouting: {phi: 30, friction: 0.2}\n")
    r = run("contrast", routing, "-d", "5", "-o", tmp_path / "c")
    assert r.exit_code == 2 and "this file has friction" in r.output.replace("\n", " ")
    assert not (tmp_path / "c").exists()
    r = run("plot", routing, "--model", "mechanics", "-d", "5", "-o", tmp_path / "p.png")
    assert r.exit_code == 0 and (tmp_path / "p.png").exists()


def test_a_sweep_on_the_unloading_branch_is_the_unloading_solve(tmp_path):
    # sweep --unloading without --back solved the loading branch and labelled it unloading
    run = CliRunner().invoke
    args = ["routings/paper_mixed.yaml", "--model", "mechanics", "--friction", "0.2", "--unloading", "-q"]
    swept = run(app, ["sweep", *args, "--start", "4", "--stop", "5", "--num", "2", "-o", str(tmp_path / "s")])
    assert swept.exit_code == 0, swept.stderr
    r = run(app, ["solve", *args, "-d", "5", "--json"])
    assert r.exit_code == 0, r.stderr
    tip = np.loadtxt(tmp_path / "s" / "tip.csv", delimiter=",", skiprows=1, usecols=(1, 2, 3))[-1]
    loading = run(app, ["solve", *args[:-2], "-q", "-d", "5", "--json"])
    expected = json.loads(r.stdout)["tip_mm"]
    assert np.abs(tip - expected).max() < 1e-9
    assert np.abs(tip - json.loads(loading.stdout)["tip_mm"]).max() > 0.1  # the branches differ here
