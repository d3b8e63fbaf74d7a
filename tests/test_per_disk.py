"""Per-disk geometry (issue 27 point 1): lists for spacing_mm, a, hole_offset_deg and disk_radius,
validated per disk, read from and written to routing files, and solved by both models."""

from dataclasses import replace

import numpy as np
import pytest
from click.testing import CliRunner

from cablebot import InputError, Robot
from cablebot.cli import app
from cablebot.files.routing_file import load_routing_file, routing_file_text
from tests.marks import first_fast

PAPER = Robot(L0=180, n=9, a=8, holes=12)


def test_lists_equal_to_the_scalars_are_the_scalar_robot():
    same = Robot(L0=None, n=9, a=[8] * 10, holes=12, spacing_mm=[20] * 9, hole_offset_deg=[0] * 10)  # type: ignore[arg-type]
    assert same == PAPER and same.uniform and same.spacing_mm is None and same.a == 8.0


def test_accessors_of_the_scalar_robot():
    assert PAPER.uniform
    assert np.array_equal(PAPER.segment_lengths_mm, np.full(9, 20.0))
    assert np.array_equal(PAPER.hole_radii_mm, np.full(10, 8.0))
    assert np.array_equal(PAPER.hole_offsets_deg, np.zeros(10))
    assert PAPER.disk_radii_mm is None


def test_replace_with_lists_validates_and_keeps_L0_the_total():
    spaced = replace(PAPER, spacing_mm=(20.0,) * 8 + (21.0,), L0=None)
    assert spaced.L0 == 181.0 and spaced.l0 == pytest.approx(181 / 9) and not spaced.uniform
    assert type(spaced.L0) is float and type(PAPER.L0) is float  # plain numbers (yaml.safe_dump takes them)
    assert np.array_equal(spaced.segment_lengths_mm, [20.0] * 8 + [21.0])
    assert replace(spaced, spacing_mm=(20.0,) * 9, L0=None) == PAPER
    assert replace(spaced, spacing_mm=(20.0,) * 8 + (21.0,)) == spaced  # the same total: consistent
    with pytest.raises(InputError, match=r"is not the sum of spacing_mm .*L0=None"):
        replace(PAPER, spacing_mm=(20.0,) * 8 + (21.0,))
    tapered = replace(PAPER, a=tuple(np.linspace(8, 6, 10)))
    assert np.allclose(tapered.hole_radii_mm, np.linspace(8, 6, 10)) and tapered.L0 == 180
    turned = replace(PAPER, hole_offset_deg=(0.0,) * 9 + (3.0,))
    assert turned.hole_offsets_deg[-1] == 3.0 and not turned.uniform
    with pytest.raises(InputError, match=r"robot\.a\[4\]"):
        replace(PAPER, a=(8.0,) * 4 + (-1.0,) + (8.0,) * 5)


@pytest.mark.parametrize(
    ("change", "field", "message"),
    [
        ({"spacing_mm": [20, 20]}, "robot.spacing_mm", "2 lengths given, the robot has n = 9"),
        ({"spacing_mm": [20] * 8 + [-1]}, "robot.spacing_mm[8]", "not positive"),
        ({"L0": 100, "spacing_mm": [20] * 9}, "robot.L0", "not the sum of spacing_mm (180 mm)"),
        ({"a": [8] * 9}, "robot.a", "9 values given, expected 10"),
        ({"a": [8] * 3 + [0] + [8] * 6}, "robot.a[3]", "not positive"),
        ({"a": [8] * 9 + [300], "spacing_mm": [20] * 8 + [1e-3]}, "robot.a[9]", "a / l0 = 3e+05 is outside"),
        ({"a": [8] * 8 + [300, 8], "spacing_mm": [20] * 8 + [1e-3]}, "robot.a[8]", "spacing_mm[8] = 0.001 mm"),
        ({"disk_radius": [9] * 9 + [7]}, "robot.disk_radius[9]", "must exceed a = 8 mm"),
        ({"disk_radius": 7.9, "a": [7] * 9 + [8]}, "robot.disk_radius", "must exceed a[9] = 8 mm"),
        ({"disk_thickness": 19.5, "spacing_mm": [20] * 8 + [19]}, "robot.disk_thickness", "spacing_mm[8] = 19"),
        ({"hole_offset_deg": [0] * 3}, "robot.hole_offset_deg", "3 values given, expected 10"),
        ({"hole_offset_deg": [0] * 9 + [float("nan")]}, "robot.hole_offset_deg[9]", "not finite"),
        ({"hole_offset_deg": "x"}, "robot.hole_offset_deg", "not a number or a list of 10 numbers"),
        ({"L0": None}, "robot.L0", "give L0 (mm) or spacing_mm"),
    ],
)
def test_bad_lists_name_the_index(change, field, message):
    values = {"L0": 180, "n": 9, "a": 8, "holes": 12} | change
    if "spacing_mm" in change and "L0" not in change:
        values["L0"] = None
    with pytest.raises(InputError) as e:
        Robot(**values)
    assert e.value.field == field and message in e.value.message


TAPERED = """robot:
  n: 4
  a: [8, 8, 7.5, 7, 6.5]
  holes: 12
  disk_radius: [10, 10, 9.5, 9, 8.5]
  spacing_mm: [20, 20, 18, 16]
  hole_offset_deg: [0, 0, 5, 10, 15]
routing:
  phi: [0, 30, 0, -30]
"""


def test_routing_file_reads_lists_and_writes_them_back(tmp_path):
    path = tmp_path / "tapered.yaml"
    path.write_text(TAPERED)
    robot = load_routing_file(path).robot
    assert robot.L0 == 74 and robot.spacing_mm == (20, 20, 18, 16) and robot.a == (8, 8, 7.5, 7, 6.5)
    assert robot.hole_offset_deg == (0, 0, 5, 10, 15) and robot.disk_radius == (10, 10, 9.5, 9, 8.5)
    again = tmp_path / "again.yaml"
    again.write_text(routing_file_text(robot, load_routing_file(path).cables, None))
    assert load_routing_file(again).robot == robot
    assert "L0" not in again.read_text()  # the sum of spacing_mm


@pytest.mark.parametrize(
    ("line", "error"),
    [
        ("  a: [8, 8, 7.5, 7]", ":3: robot.a: 4 values given, expected 5"),
        ("  a: [8, 8, 7.5, 7,\n     -1]", ":4: robot.a[4]: -1 is not positive"),
        ("  spacing_mm: [20, 20]", ":3: robot.spacing_mm: 2 lengths given, the robot has n = 4 segments"),
        ("  spacing_mm: []", ":3: robot.spacing_mm: the list is empty"),
        ("  L0: 70", ":3: robot.L0: 70 mm is not the sum of spacing_mm (74 mm)"),
        ("  hole_offset_deg: [0, x, 5, 10, 15]", ":3: robot.hole_offset_deg[1]: 'x' is not a number"),
        ("  a: [8, 8, 7.5, 7, 200]\n  spacing_mm: [20, 20, 18, 0.001]", ":3: robot.a[4]: a / l0 = 2e+05 is outside"),
    ],
)
def test_bad_lists_in_a_routing_file_give_one_line_and_exit_2(tmp_path, line, error):
    keys = [t.split(":")[0] for t in line.splitlines() if t.startswith("  ") and not t.startswith("   ")]
    lines = [t for t in TAPERED.splitlines() if t.split(":")[0] not in keys]
    text = "\n".join(lines[:2] + [line] + lines[2:]) + "\n"
    (tmp_path / "bad.yaml").write_text(text)
    result = CliRunner().invoke(app, ["solve", str(tmp_path / "bad.yaml"), "-d", "1", "-o", str(tmp_path / "out")])
    assert result.exit_code == 2, result.output
    out = result.output.strip().splitlines()
    assert len(out) == 1 and "Traceback" not in result.output
    assert error in out[0], out[0]
    assert not (tmp_path / "out").exists()


# --- the kinematic model ---------------------------------------------------------------------

TWO_CABLES = """robot: {ROBOT}
cables:
  - name: A
    start_hole: 0
    phi: [0, 30, 0, -30, 0, 30, 0, 0, 0]
  - name: B
    start_hole: 3
    phi: 0
"""
SCALAR = "{L0: 180, n: 9, a: 8, holes: 12, disk_radius: 10, E: 54000, backbone_diameter: 1.4}"
LISTED = (
    "{n: 9, a: [8, 8, 8, 8, 8, 8, 8, 8, 8, 8], holes: 12, disk_radius: [10, 10, 10, 10, 10, 10, 10, 10, 10, 10], "
    "spacing_mm: [20, 20, 20, 20, 20, 20, 20, 20, 20], hole_offset_deg: [0, 0, 0, 0, 0, 0, 0, 0, 0, 0], "
    "E: 54000, backbone_diameter: 1.4}"
)


@pytest.mark.parametrize(
    ("pulls", "model"),
    [
        ({"A": 6.0}, "kinematic"),
        ({"A": 4.0, "B": 2.0}, "kinematic"),
        ({"A": 6.0}, "mechanics"),
        ({"A": 4.0, "B": 2.0}, "mechanics"),
    ],
)
def test_lists_equal_to_the_scalars_solve_to_the_same_shape(tmp_path, pulls, model):
    shapes = []
    for robot in (SCALAR, LISTED):
        path = tmp_path / "robot.yaml"
        path.write_text(TWO_CABLES.replace("{ROBOT}", robot))
        shapes.append(load_routing_file(path).solve(pulls, model=model))
    assert np.abs(shapes[0].points - shapes[1].points).max() < 1e-9
    for name in ("A", "B"):
        assert np.abs(shapes[0].holes[name] - shapes[1].holes[name]).max() < 1e-9
    assert np.abs(shapes[0].points[-1] - [0, 0, 180]).max() > 1.0  # a real deformation


ROUTE = [30, 30, -30, 0]
SMALL = Robot(L0=80, n=4, a=6, holes=12)


def test_every_disk_turned_alike_is_the_untwisted_robot_turned():
    """One offset c for every disk (not the uniform fast path): the untwisted shape turned by c
    about the backbone; offsets growing by c a disk: the routing with every angle c more."""
    from scipy.spatial.transform import Rotation

    from cablebot import Spec

    pull = 5.0
    plain = Spec.of(SMALL, SMALL.routing(ROUTE)).solve(pull)
    turned_robot = replace(SMALL, hole_offset_deg=(12.5,) * 5)
    assert not turned_robot.uniform
    turned = Spec.of(turned_robot, turned_robot.routing(ROUTE)).solve(pull)
    turn = Rotation.from_euler("z", 12.5, degrees=True).as_matrix()
    assert np.abs(turned.points - plain.points @ turn.T).max() < 1e-9
    assert np.abs(turned.holes["cable"] - plain.holes["cable"] @ turn.T).max() < 1e-9
    assert np.abs(plain.points[-1] - [0, 0, 80]).max() > 1.0
    # a twist of 30 degrees a disk is phi + 30 on every segment (the same holes, 12 holes)
    twisted_robot = replace(SMALL, hole_offset_deg=tuple(30.0 * k for k in range(5)))
    twisted = Spec.of(twisted_robot, twisted_robot.routing(ROUTE)).solve(pull)
    shifted = Spec.of(SMALL, SMALL.routing([p + 30 for p in ROUTE])).solve(pull)
    assert np.abs(twisted.points - shifted.points).max() < 1e-9
    assert np.abs(twisted.holes["cable"] - shifted.holes["cable"]).max() < 1e-9


def test_an_offset_that_turns_the_cable_by_half_a_turn_is_refused():
    robot = replace(SMALL, hole_offset_deg=(0.0, 0.0, 150.0, 150.0, 150.0))
    with pytest.raises(InputError) as e:
        robot.routing(ROUTE)
    assert e.value.field == "routing.phi[1]" and "turns the cable by 180 degrees" in e.value.message


TAPERED_ROBOT = replace(SMALL, a=(7.0, 6.5, 6.0, 5.0, 4.0), spacing_mm=(22.0, 20.0, 18.0, 16.0), L0=None)
PER_DISK_CASES = [
    (replace(TAPERED_ROBOT, hole_offset_deg=(0.0, 4.0, -7.0, 10.0, 3.0)), ROUTE, 6.0),  # all three
    (TAPERED_ROBOT, ROUTE, 6.0),  # tapered and unequal spacing
    (replace(SMALL, spacing_mm=(14.0, 26.0, 20.0, 24.0), L0=None), [0, 30, 30, -60], 5.0),  # unequal spacing alone
]


@pytest.mark.parametrize("case", first_fast(range(len(PER_DISK_CASES)), fast=0))  # SLSQP: 5 to 50 s each here
def test_per_disk_shapes_agree_with_an_independent_slsqp_solution(case):
    from test_cross_check import slsqp_profile

    from cablebot import Spec

    robot, route, pull = PER_DISK_CASES[case]
    points, holes = slsqp_profile(robot, route, pull, holes=True)
    shape = Spec.of(robot, robot.routing(route)).solve(pull)
    assert np.abs(shape.points - points).max() < 1e-6
    assert np.abs(shape.holes["cable"] - holes).max() < 1e-6
    assert np.abs(shape.points[-1] - [0, 0, robot.L0]).max() > 1.0  # a real deformation
    # the undeformed robot: each disk at its height, each hole on its circle
    rest = Spec.of(robot, robot.routing(route)).solve(0.0)
    assert np.allclose(rest.points[:, 2], np.r_[0, np.cumsum(robot.segment_lengths_mm)], atol=1e-12)
    assert np.allclose(np.hypot(*rest.holes["cable"][:, :2].T), robot.hole_radii_mm, atol=1e-12)


def test_the_largest_pull_of_a_per_disk_robot_is_solved_and_beyond_refused():
    from cablebot import UnreachablePullError, max_pull, solve

    routing = TAPERED_ROBOT.routing(ROUTE)
    limit = max_pull(TAPERED_ROBOT, routing)
    assert 0 < limit < 2 * 7.0 * 4
    solve(TAPERED_ROBOT, routing, limit)
    with pytest.raises(UnreachablePullError):
        solve(TAPERED_ROBOT, routing, limit * (1 + 1e-9) + 1e-9)


# --- the rod model -----------------------------------------------------------------------------

ROD = Robot(200, 10, 8, 12, E=54000, backbone_diameter=1.4, nu=0.3)
EI = ROD.bending_stiffness
UNEQUAL = (14.0, 26.0, 18.0, 22.0, 16.0, 24.0, 20.0, 20.0, 15.0, 25.0)  # L0 = 200 still


def straight(robot, name="A", hole=0):
    from cablebot.kinematic.cables import Cable

    return (Cable(name, hole, robot.routing(0)),)


def test_rod_with_unequal_spacing_deflects_by_f_l3_over_3ei_converging_at_second_order():
    """The closed form does not depend on where the disks are: the rod's elements (l0_k / m each)
    must give it, with the error of the uniform rod's (1e-4 at m = 8) falling as h^2."""
    from cablebot.robot.loads import Loads
    from cablebot.rod import solve_rod_cables

    robot = replace(ROD, spacing_mm=UNEQUAL, L0=None)
    length = robot.L0
    force = 1e-4 * EI / length**2
    exact = force * length**3 / (3 * EI)
    errors = [
        solve_rod_cables(robot, straight(robot), loads=Loads(tip_force_N=(force, 0, 0)), elements_per_segment=m).tip[0]
        / exact
        - 1
        for m in (4, 8)
    ]
    assert abs(errors[1]) < 1e-4
    assert errors[0] / errors[1] == pytest.approx(4, rel=0.05)
    # the weight of the backbone, each node carrying half of each element beside it: w L^4 / 8 EI
    mass = 0.3
    sag = solve_rod_cables(robot, straight(robot), loads=Loads(gravity_m_s2=(-9.81, 0, 0), backbone_mass_g=mass))
    assert sag.tip[0] == pytest.approx(-(mass * 1e-3 * 9.81 / length) * length**4 / (8 * EI), rel=1e-4)
    # the disks where the spacing puts them
    assert np.allclose(sag.points[:, 2], np.r_[0, np.cumsum(UNEQUAL)], atol=1e-3)


def test_tapered_rod_under_a_small_tension_bends_as_the_linear_theory_of_its_cable():
    """A straight cable from radius a_k to a_{k+1} crosses the section at height z at r(z), linear
    in z, and its tension T gives the moment T r(z) cos(tilt_k) there (its lateral part has no
    arm in the section): curvature T r cos / EI, tip deflection int kappa (L - z) dz."""
    from cablebot.rod import solve_rod_cables

    radii = np.linspace(8.0, 4.0, 11)
    robot = replace(ROD, a=tuple(radii), spacing_mm=UNEQUAL, L0=None)
    tension = 1e-4
    z = np.r_[0, np.cumsum(UNEQUAL)]
    expected = 0.0
    for k, seg in enumerate(UNEQUAL):
        zz = np.linspace(z[k], z[k + 1], 2001)
        r = radii[k] + (radii[k + 1] - radii[k]) * (zz - z[k]) / seg
        tilt_cos = seg / np.hypot(seg, radii[k + 1] - radii[k])
        expected += np.trapezoid(tension * r * tilt_cos / EI * (robot.L0 - zz), zz)
    errors = [
        solve_rod_cables(robot, straight(robot), tensions_N={"A": tension}, elements_per_segment=m).tip[0] / expected
        - 1
        for m in (4, 8)
    ]
    assert abs(errors[1]) < 3e-5
    assert errors[0] / errors[1] == pytest.approx(4, rel=0.1)
    # the uniform hole circle of the same robot bends more: the taper is taken
    uniform = solve_rod_cables(replace(robot, a=8.0), straight(robot), tensions_N={"A": tension})
    assert uniform.tip[0] > 1.2 * expected


def test_rod_with_every_disk_turned_alike_is_the_untwisted_rod_turned():
    from scipy.spatial.transform import Rotation

    from cablebot.rod import solve_rod_cables

    turned_robot = replace(ROD, hole_offset_deg=(9.0,) * 11)
    cables = straight(ROD, "A", 0) + straight(ROD, "B", 4)
    plain = solve_rod_cables(ROD, cables, {"A": 3.0, "B": 1.0})
    turned = solve_rod_cables(turned_robot, cables, {"A": 3.0, "B": 1.0})
    turn = Rotation.from_euler("z", 9.0, degrees=True).as_matrix()
    assert np.abs(turned.points - plain.points @ turn.T).max() < 1e-9
    assert np.abs(plain.points[-1] - [0, 0, 200]).max() > 1.0


def test_several_cables_solver_takes_per_disk_geometry():
    """The several-cables solver, with one cable pulled and one free, is the one-cable model (which
    the SLSQP reference checks); with two pulled, every disk turned by c turns the shape by c."""
    from scipy.spatial.transform import Rotation

    from cablebot import solve
    from cablebot.kinematic.cables import Cable, solve_cables

    robot = PER_DISK_CASES[0][0]
    routing = robot.routing(ROUTE)
    one = solve(robot, routing, 6.0)
    several = solve_cables(robot, (Cable("A", 0, routing), Cable("B", 6, robot.routing(0))), {"A": 6.0})
    assert np.abs(several.points - one.points).max() < 1e-9
    assert np.abs(several.holes["A"] - one.holes).max() < 1e-9
    cables = (Cable("A", 0, SMALL.routing(ROUTE)), Cable("B", 3, SMALL.routing(0)))
    plain = solve_cables(SMALL, cables, {"A": 4.0, "B": 2.0})
    turned = solve_cables(replace(SMALL, hole_offset_deg=(11.0,) * 5), cables, {"A": 4.0, "B": 2.0})
    turn = Rotation.from_euler("z", 11.0, degrees=True).as_matrix()
    for name in ("A", "B"):
        assert np.abs(turned.holes[name] - plain.holes[name] @ turn.T).max() < 1e-9
    assert np.abs(plain.points[-1] - [0, 0, 80]).max() > 1.0


@pytest.mark.parametrize(
    "command", [["design", "{f}", "--tip", "10", "10", "60"], ["reach", "{f}", "--tip", "10", "10", "60"]]
)
def test_searches_that_take_alike_disks_refuse_a_per_disk_robot_in_one_line(tmp_path, command):
    path = tmp_path / "tapered.yaml"
    path.write_text(TAPERED)
    args = [a.replace("{f}", str(path)) for a in command] + ["-o", str(tmp_path / "out")] * (command[0] == "design")
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.output
    assert result.output.strip() == (
        f"error: robot: {command[0]} takes a robot whose disks are alike; this one has per-disk geometry "
        "(spacing_mm, a or disk_radius lists, or hole_offset_deg)"
    )
    assert not (tmp_path / "out").exists()
