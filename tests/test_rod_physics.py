"""The rod model for real robots against physics: closed forms, an elastica and a shooting
solver written here with scipy, slack cables, sections, and the analytic Jacobian against
finite differences of the residual."""

import math

import numpy as np
import pytest

from cablebot import Robot, SolverError
from cablebot.kinematic.cables import Cable
from cablebot.robot.loads import DiskForce, Loads
from cablebot.rod import RodModel, solve_rod_cables, sweep_rod_cables
from cablebot.rod.equations import Equations

ROBOT = Robot(200, 10, 8, 12, E=54000, backbone_diameter=1.4, nu=0.3)
EI = ROBOT.bending_stiffness
L = ROBOT.L0
STRAIGHT = ROBOT.routing(0)


def cable(name, hole, phi=0, end=None):
    return Cable(name, hole, ROBOT.routing(phi), end_disk=end)


SIX = (
    cable("s1a", 3, end=5),
    cable("s1b", 11, end=5),
    cable("s1c", 7, end=5),
    cable("s2a", 1),
    cable("s2b", 5),
    cable("s2c", 9),
)


def test_zero_load_zero_tension_is_the_straight_robot():
    rod = solve_rod_cables(ROBOT, SIX, {"s1a": 0.0, "s2b": 0.0}, {"s2c": 0.0})
    expected = np.stack([np.zeros(11), np.zeros(11), np.linspace(0, L, 11)], axis=1)
    assert np.abs(rod.points - expected).max() < 1e-12
    assert all(c.tension == 0 and c.slack_mm == 0 for c in rod.cables.values())


def test_tension_input_and_pull_input_are_the_same_equilibrium():
    cables = (cable("A", 0, [30, 30, 0, 0, -30, -30, 0, 30, 0, 0]), cable("B", 6, end=7))
    by_tension = solve_rod_cables(ROBOT, cables, tensions_N={"A": 1.2}, loads=Loads(tip_force_N=(0, 0.02, 0)))
    pull = by_tension.cables["A"].pull_mm
    assert by_tension.cables["A"].mode == "tension" and pull > 1
    by_pull = solve_rod_cables(ROBOT, cables, {"A": pull}, loads=Loads(tip_force_N=(0, 0.02, 0)))
    assert by_pull.cables["A"].tension == pytest.approx(1.2, rel=1e-9)
    assert np.abs(by_pull.points - by_tension.points).max() < 1e-9
    assert by_pull.cables["B"].mode == "free" and by_pull.cables["B"].tension == 0


def circle_through(points):
    """Centre and radius of the circle through three points of a plane."""
    a, b, c = points
    ab, ac = b - a, c - a
    n = np.cross(ab, ac)
    centre = a + (np.dot(ac, ac) * np.cross(n, ab) + np.dot(ab, ab) * np.cross(ac, n)) / (2 * np.dot(n, n))
    return centre, np.linalg.norm(a - centre)


def test_a_pure_tip_moment_bends_the_rod_into_a_circle_of_curvature_m_over_ei():
    moment = 0.4 * EI / L  # a 0.4 rad bend
    errors = []
    for m in (2, 4, 8):
        rod = solve_rod_cables(
            ROBOT, (cable("A", 0),), loads=Loads(tip_moment_Nmm=(moment, 0, 0)), elements_per_segment=m
        )
        centre, radius = circle_through(rod.points[[0, 5, 10]])
        assert np.abs(np.linalg.norm(rod.points - centre, axis=1) - radius).max() < 1e-9
        assert np.abs(rod.points[:, 0]).max() < 1e-12  # in the plane normal to the moment
        errors.append(abs(1 / radius - moment / EI))
    assert errors[0] / errors[1] == pytest.approx(4, rel=0.02)
    assert errors[1] / errors[2] == pytest.approx(4, rel=0.02)


@pytest.mark.parametrize("turn", [math.pi, 2 * math.pi])
def test_a_large_tip_moment_bends_the_rod_into_a_half_or_full_circle_not_a_buckling(turn):
    # a dead end moment about a fixed transverse axis: not conservative in 3D (the symmetric part
    # of the Jacobian goes indefinite), but in its plane the rod bends stably into a circle of
    # curvature M / EI; the old stability test stopped it at about 140 degrees
    moment = turn * EI / L
    rod = solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(tip_moment_Nmm=(0, moment, 0)))
    h = L / (ROBOT.n * rod.elements_per_segment)
    centre, radius = circle_through(rod.points[[0, 3, 7]])
    assert np.abs(np.linalg.norm(rod.points - centre, axis=1) - radius).max() < 1e-9
    assert np.abs(rod.points[:, 1]).max() < 1e-12  # in the x-z plane
    assert np.abs(centre - [EI / moment, 0, 0]).max() < 1e-3 * EI / moment  # tangent to z at the base
    # the curvature's error converges at second order (the small-moment test above); its leading
    # term here is (h M / EI)^2 / 24 relative: allow twice that
    assert abs(radius * moment / EI - 1) < (h * moment / EI) ** 2 / 12
    angles = turn * np.arange(ROBOT.n + 1) / ROBOT.n  # each disk's normal turned by M s / EI
    normals = np.stack([np.sin(angles), np.zeros_like(angles), np.cos(angles)], axis=1)
    assert np.abs(rod.frames[:, :, 2] - normals).max() < 1e-9


def test_a_small_tip_force_deflects_the_tip_by_f_l3_over_3ei():
    force = 1e-4 * EI / L**2
    rod = solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(tip_force_N=(force, 0, 0)))
    assert rod.tip[0] == pytest.approx(force * L**3 / (3 * EI), rel=1e-4)
    assert abs(rod.tip[1]) < 1e-15


def elastica_tip(force_x, force_z, ei, length):
    """An inextensible planar elastica clamped at the base, dead tip force (force_x, force_z):
    theta' = m / EI, m' = -(cos theta F_x - sin theta F_z), m(L) = 0, shot on m(0)."""
    from scipy.integrate import solve_ivp
    from scipy.optimize import brentq

    def run(m0):
        def rhs(_s, y):
            x, z, theta, m = y
            return [math.sin(theta), math.cos(theta), m / ei, -(math.cos(theta) * force_x - math.sin(theta) * force_z)]

        return solve_ivp(rhs, (0, length), [0, 0, 0, m0], rtol=1e-12, atol=1e-12).y[:, -1]

    high = 0.1 * math.hypot(force_x, force_z) * length
    while run(high)[3] < 0:  # the first root up from 0: the natural branch
        high *= 1.5
    m0 = brentq(lambda m: run(m)[3], 0.0, high, xtol=1e-14)
    return run(m0)[:2]


@pytest.mark.parametrize("load", [2.0, -1.0])
def test_a_large_tip_force_matches_the_elastica(load):
    fx, fz = 2.0 * EI / L**2, load * EI / L**2
    rod = solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(tip_force_N=(fx, 0, fz)))
    x, z = elastica_tip(fx, fz, EI, L)
    assert rod.tip[0] > 50  # a large deflection
    assert np.hypot(rod.tip[0] - x, rod.tip[2] - z) < 0.01


@pytest.mark.parametrize("force", [200.0, pytest.param(500.0, marks=pytest.mark.slow)])
def test_a_large_transverse_tip_force_aligns_the_rod_with_it_as_the_elastica(force):
    # a cantilever under a transverse dead load does not buckle (hostile F6: the first long step
    # landed on an equilibrium bent back the other way, taken as buckling). Past a boundary layer
    # of length lam = sqrt(EI/F) at the base the rod lies along the force: the elastica
    # EI phi'' = F sin phi, phi(0) = pi/2, phi(inf) = 0 (phi from the force), whose first
    # integral EI phi'^2 / 2 = F (1 - cos phi) gives the tip at x = L - (2 - sqrt 2) lam,
    # z = sqrt 2 lam, up to terms in exp(-L / lam) (< 1e-12 here)
    rod = solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(tip_force_N=(force, 0, 0)))
    lam = math.sqrt(EI / force)
    assert np.hypot(rod.tip[0] - (L - (2 - math.sqrt(2)) * lam), rod.tip[2] - math.sqrt(2) * lam) < 0.01
    assert abs(rod.tip[1]) < 1e-12


def test_a_horizontal_robot_under_its_own_weight_sags_by_w_l4_over_8ei():
    mass = 0.3  # g
    rod = solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(gravity_m_s2=(-9.81, 0, 0), backbone_mass_g=mass))
    w = mass * 1e-3 * 9.81 / L
    assert rod.tip[0] == pytest.approx(-w * L**4 / (8 * EI), rel=1e-4)


def buckling_bracket(force_z, moment=None):
    """The tip loads (N) between which the axially loaded column is reported to buckle."""
    with pytest.raises(SolverError, match=r"buckles\) between .* \(load fraction 0\.[0-9]+ to 0\.[0-9]+\)") as info:
        solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(tip_force_N=(0, 0, force_z), tip_moment_Nmm=moment))
    low, high = (float(x) for x in str(info.value).split("load fraction ")[1].split(")")[0].split(" to "))
    return -force_z * low, -force_z * high


@pytest.mark.parametrize("force", [-0.7, -2 * math.pi**2 * EI / (4 * L**2)])
def test_a_load_past_buckling_stops_with_the_fraction_reached(force):
    euler = math.pi**2 * EI / (4 * L**2)  # a clamped-free column
    low, high = buckling_bracket(force)
    # located to 1/4096 of the ramp (1/64 before hostile F6: a bracket 0.011 N wide)
    assert low <= euler <= high and high - low < 5e-4


@pytest.mark.slow  # a buckling scan: the slow set (.ci/run)
@pytest.mark.parametrize("moment", [(0, 0, 1e-6), (0, 1e-6, 0)])
def test_a_column_past_buckling_with_a_tiny_tip_moment_still_stops_at_euler(moment):
    # a tip moment switches the stability test to the eigenvalues of the unsymmetric Jacobian:
    # the round column's buckling modes cross zero as a pair, which det J's sign would miss
    euler = math.pi**2 * EI / (4 * L**2)
    low, high = buckling_bracket(-0.7, moment)
    assert low <= euler <= high and high - low < 5e-4


def test_a_load_past_buckling_leaves_the_column_straight_below_and_an_imperfection_bends_it():
    euler = math.pi**2 * EI / (4 * L**2)
    rod = solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(tip_force_N=(0, 0, -0.9 * euler)))
    assert np.abs(rod.points[:, :2]).max() < 1e-12 and rod.tip[2] == pytest.approx(L, abs=1e-12)
    # with an imperfection there is no bifurcation: the column bends over, as an elastica
    bent = solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(tip_force_N=(0.01 * euler, 0, -2 * euler)))
    x, z = elastica_tip(0.01 * euler, -2 * euler, EI, L)
    assert np.hypot(bent.tip[0] - x, bent.tip[2] - z) < 0.01 and bent.tip[0] > 50


def buckled_elastica_tip(force):
    """The tip (x, z) of the clamped-free elastica past buckling under an axial tip force (N):
    x = 2 k c, z = c (2 E(k) - K(k)), c = sqrt(EI/P), K(k) = L / c."""
    from scipy.optimize import brentq
    from scipy.special import ellipe, ellipk

    c = math.sqrt(EI / force)
    m = brentq(lambda m: ellipk(m) - L / c, 0, 1 - 1e-15)
    return 2 * math.sqrt(m) * c, c * (2 * ellipe(m) - ellipk(m))


@pytest.mark.parametrize("side", [1, -1])
def test_a_column_far_past_buckling_bends_the_way_its_imperfection_pushes_it(side):
    # from the straight robot the first steps are long: Newton converged on the mirror elastica
    # (tip x -103.6 mm for a push towards +x) and the step counted; a step now counts only if it
    # follows on from the predictor. 0.05 mm: the discretisation's 0.005 mm and the 1e-3 N push's
    # own shift (0.03 mm; a 1e-4 N push lands 0.005 mm from the perfect elastica)
    euler = math.pi**2 * EI / (4 * L**2)
    bent = solve_rod_cables(ROBOT, (cable("A", 0),), loads=Loads(tip_force_N=(side * 1e-3, 0, -6 * euler)))
    x, z = buckled_elastica_tip(6 * euler)
    assert np.hypot(bent.tip[0] - side * x, bent.tip[2] - z) < 0.05


@pytest.mark.slow  # a buckling continuation
def test_a_column_past_buckling_with_a_tip_moment_bends_the_way_the_moment_turns_it():
    # +y turns the tangent from z towards +x; the axial load amplifies it to the elastica at
    # 2 P_cr; the 1 N mm moment shifts its tip by less than the deflection it gives alone,
    # M L^2 / 2 EI = 2 mm (measured: 0.28 mm)
    force, moment = 2 * math.pi**2 * EI / (4 * L**2), 1.0
    loads = Loads(tip_force_N=(0, 0, -force), tip_moment_Nmm=(0, moment, 0))
    rod = solve_rod_cables(ROBOT, (cable("A", 0),), loads=loads)
    x, _ = buckled_elastica_tip(force)
    assert rod.tip[0] > 0 and abs(rod.tip[0] - x) < moment * L**2 / (2 * EI)


def test_a_section_one_cable_leaves_the_segments_above_its_end_disk_straight():
    rod = solve_rod_cables(ROBOT, SIX, {"s1a": 4.0})
    normals = rod.normals
    assert np.abs(normals[5:] - normals[5]).max() < 1e-12
    beyond = rod.points[6:] - rod.points[5]
    assert np.abs(beyond - np.outer(np.linalg.norm(beyond, axis=1), normals[5])).max() < 1e-9
    assert np.linalg.norm(normals[5] - [0, 0, 1]) > 0.1  # the lower section bends
    assert rod.cables["s1a"].segment_tensions == (rod.cables["s1a"].tension,) * 5


def test_kinematic_model_with_a_section_one_cable_leaves_the_segments_above_straight():
    from cablebot.kinematic.cables import solve_cables

    profile = solve_cables(ROBOT, SIX, {"s1a": 4.0})
    assert np.abs(profile.normals[5:] - profile.normals[5]).max() < 1e-9
    assert np.linalg.norm(profile.normals[5] - [0, 0, 1]) > 0.1  # the lower section bends


def test_a_held_cable_whose_path_gets_shorter_goes_slack():
    # B sits beside A: pulling A shortens B's path too, so B, held at 0, is slack by La - path
    pair = (cable("A", 0), cable("B", 1))
    rod = solve_rod_cables(ROBOT, pair, {"A": 10.0, "B": 0.0})
    alone = solve_rod_cables(ROBOT, pair, {"A": 10.0})
    holes = rod.holes["B"]
    path = np.linalg.norm(np.diff(holes, axis=0), axis=1).sum()
    assert rod.cables["B"].tension == 0 and rod.cables["B"].mode == "held"
    assert rod.cables["B"].slack_mm == pytest.approx(L - path, abs=1e-9) and rod.cables["B"].slack_mm > 1
    assert np.abs(rod.points - alone.points).max() < 1e-9
    # held at a pull beyond that, B is taut again and shares the load
    taut = solve_rod_cables(ROBOT, pair, {"A": 10.0, "B": rod.cables["B"].slack_mm + 1.0})
    assert taut.cables["B"].tension > 0 and taut.cables["B"].slack_mm == 0
    assert taut.max_residual_mm < 1e-9


def test_analytic_jacobian_matches_finite_differences_of_the_residual():
    robot = Robot(100, 4, 6, 12, E=54000, backbone_diameter=1.4)
    cables = (
        Cable("A", 0, robot.routing([30, 0, -30, 30])),
        Cable("B", 3, robot.routing(0), end_disk=2),
        Cable("C", 7, robot.routing(-30)),
    )
    loads = Loads(
        tip_force_N=(0.1, -0.2, 0.05),
        tip_moment_Nmm=(3, -2, 1),
        gravity_m_s2=(0, -9.81, 0),
        backbone_mass_g=3,
        disk_mass_g=0.5,
        disk_forces=(DiskForce(2, (0, 0.1, 0)),),
    )
    model = RodModel(robot, cables, loads, 3)
    eq = Equations(model.grid, model.problem({"A": 2.0}, {"C": 1.5}))
    u = np.random.default_rng(1).normal(size=(model.grid.count, 3)) * 0.01
    tensions = np.array([0.7, -0.3, 0.5]) * 1e-2
    shape = eq.evaluate(u, tensions, 1.0)[0]
    jac = eq.jacobian(shape, tensions, 1.0)
    dense = jac.dense()
    eps = 1e-6
    numeric = np.empty_like(dense)
    for i in range(u.size):
        step = np.zeros(u.size)
        step[i] = eps
        plus = eq.evaluate(u + step.reshape(u.shape), tensions, 1.0)[1].ravel()
        minus = eq.evaluate(u - step.reshape(u.shape), tensions, 1.0)[1].ravel()
        numeric[:, i] = (plus - minus) / (2 * eps)
    assert np.abs(dense - numeric).max() < 1e-7 * np.abs(numeric).max()
    assert np.abs(dense - dense.T).max() > 1e-3  # the tip moment makes it unsymmetric
    rhs = np.random.default_rng(2).normal(size=(dense.shape[0], 2))
    assert np.abs(jac.solve(rhs) - np.linalg.solve(dense, rhs)).max() < 1e-10
    assert jac.sign == np.linalg.slogdet(dense)[0]


def test_a_sweep_reports_progress_as_it_goes():
    seen = []
    profiles = sweep_rod_cables(
        ROBOT,
        SIX,
        [({}, {"s2a": t}) for t in (0.1, 0.2, 0.3)],
        Loads(tip_force_N=(0, 0, -0.01)),
        progress=lambda d, t: seen.append((d, t)),
    )
    assert seen == [(1, 3), (2, 3), (3, 3)]
    assert [p.cables["s2a"].tension for p in profiles] == pytest.approx([0.1, 0.2, 0.3], rel=1e-12)
