"""The energy solver (cablebot.rod) against the independent shooting solver of tests/shooting.py
(docs/mechanics.md, "The shooting check for real robots"): several cables, end disks, tension inputs, held pulls, slack
cables, tip force and moment, gravity and disk forces. And what the physics says about a cable
held at zero opposite a pulled one."""

import math

import numpy as np
import pytest
from shooting import Rod, constant_law

from cablebot import ConflictingPullsError, Robot
from cablebot.kinematic.cables import Cable
from cablebot.robot.loads import DiskForce, Loads
from cablebot.rod import solve_rod_cables
from tests.marks import first_fast

ROBOT = Robot(200, 10, 8, 12, E=54000, backbone_diameter=1.4, nu=0.3)
MIXED = [30, 30, 0, 0, -30, -30, 0, 30, 0, 0]


def cable(name, hole, phi=0, end=None):
    return Cable(name, hole, ROBOT.routing(phi), end_disk=end)


def shooting_rod(cables, loads=None):
    return Rod(ROBOT, [(c.start_hole, np.array(c.routing.phi_deg), c.last_disk(ROBOT)) for c in cables], loads)


def shoot(cables, pulls, tensions, loads=None, **kw):
    index = {c.name: i for i, c in enumerate(cables)}
    return shooting_rod(cables, loads).solve(
        {index[k]: v for k, v in pulls.items()}, {index[k]: v for k, v in tensions.items()}, **kw
    )


CASES = {
    "six cables: section 1 held, section 2 by tension, tip force": (
        (
            cable("s1a", 3, end=5),
            cable("s1b", 11, end=5),
            cable("s1c", 7, end=5),
            cable("s2a", 1),
            cable("s2b", 5),
            cable("s2c", 9),
        ),
        {"s1a": 3.0},
        {"s2b": 1.0},
        Loads(tip_force_N=(0.05, 0, -0.02)),
    ),
    "helical held, a tension ending at disk 6, horizontal robot under its weight": (
        (cable("A", 0, 30), cable("B", 7, 0, 6)),
        {"A": 5.0},
        {"B": 0.3},
        Loads(gravity_m_s2=(-9.81, 0, 0), backbone_mass_g=3.0, disk_mass_g=0.5),
    ),
    "two held, one goes slack; tip moment and a disk force": (
        (cable("A", 0), cable("B", 2, 0, 7)),
        {"A": 4.0, "B": 1.0},
        {},
        Loads(tip_moment_Nmm=(2, -3, 4), disk_forces=(DiskForce(4, (0, 0.1, 0)),)),
    ),
    "mixed routing by tension, a helix ending at disk 8, vertical gravity, disk forces": (
        (cable("A", 0, MIXED), cable("B", 8, -30, 8)),
        {},
        {"A": 1.5, "B": 0.4},
        Loads(
            gravity_m_s2=(0, 0, -9.81), backbone_mass_g=2.0, disk_mass_g=0.4, disk_forces=(DiskForce(9, (0.05, 0, 0)),)
        ),
    ),
    "three at 120 degrees: two held taut, one by tension; compressive tip force, twisting moment": (
        (cable("A", 0), cable("B", 4), cable("C", 8)),
        {"A": 3.0, "B": 1.0},
        {"C": 0.2},
        Loads(tip_force_N=(0, 0.02, -0.3), tip_moment_Nmm=(0, 0, 3)),
    ),
    "two sections held, a part-helical cable, tip force and moment": (
        (
            cable("s1a", 3, end=5),
            cable("s1b", 11, end=5),
            cable("s2a", 5, [30, 30, 30, 0, 0, 0, 0, 0, 0, 0]),
            cable("s2b", 1),
        ),
        {"s1b": 2.0, "s2a": 4.0},
        {"s2b": 0.2},
        Loads(tip_force_N=(0, 0, -0.02), tip_moment_Nmm=(1, 0, 0)),
    ),
}


#: About 2 s a case (two independent solvers): the first in the fast set, the rest with -m slow.
@pytest.mark.parametrize("name", first_fast(list(CASES)))
def test_energy_and_shooting_agree(name):
    cables, pulls, tensions, loads = CASES[name]
    shot = shoot(cables, pulls, tensions, loads)
    default = solve_rod_cables(ROBOT, cables, pulls, tensions, loads)  # 20 elements per segment
    coarse = solve_rod_cables(ROBOT, cables, pulls, tensions, loads, elements_per_segment=10)
    assert np.linalg.norm(shot["points"][-1, :2]) > 25  # a large deflection
    # the default discretisation, as the user gets it
    assert np.abs(default.points - shot["points"]).max() < 0.01
    # the element error is second order: Richardson's extrapolation removes it
    extrapolated = default.points + (default.points - coarse.points) / 3
    assert np.abs(extrapolated - shot["points"]).max() < 1e-5
    for j, c in enumerate(cables):
        state, other = default.cables[c.name], coarse.cables[c.name]
        tension = state.tension + (state.tension - other.tension) / 3
        assert tension == pytest.approx(shot["motor"][j], rel=1e-5, abs=1e-9)
        if c.name in pulls:  # taut with a tension, or slack by what its path leaves
            slack = state.slack_mm + (state.slack_mm - other.slack_mm) / 3
            gap = shot["rest"][j] - pulls[c.name] - shot["lengths"][j]
            assert slack == pytest.approx(gap if not shot["taut"][j] else 0.0, abs=1e-5)
            assert (state.tension > 0) == shot["taut"][j]
    if "slack" in name:
        assert not shot["taut"][1] and default.cables["B"].slack_mm > 0.1


def test_pulling_a_cable_lengthens_the_path_of_the_cable_opposite_it():
    # the issue expected B (held at 0) to go slack; the physics says the opposite
    pair = (cable("A", 0), cable("B", 6))
    shot = shoot(pair, {"A": 2.0}, {})
    rod = solve_rod_cables(ROBOT, pair, {"A": 2.0})
    lengthened = shot["lengths"][1] - shot["rest"][1]
    assert lengthened == pytest.approx(2.0, rel=0.05)  # by about the pull: a bend moves them oppositely
    assert rod.cables["B"].slack_mm == pytest.approx(-lengthened, abs=1e-3)  # "must be let out"


def test_two_opposite_cables_buckle_the_backbone_between_disks_at_the_euler_load():
    """Equal tensions T in two opposite cables leave the robot straight, its segments
    compressed by 2T: the straight shape stops being isolated (the shooting Jacobian singular)
    at 2T = pi^2 EI / l0^2, the Euler load of one pinned segment between two disks, which the
    rod's conflict check uses."""
    rod = shooting_rod((cable("A", 0), cable("B", 6)))
    held = np.zeros(2, dtype=bool)
    critical = math.pi**2 * rod.ei / rod.l**2 / 2

    def smallest_singular_value(t):
        x = rod.straight(held)
        x[2] = -2 * t  # the force past the base: both cables' pull at the tip
        args = (constant_law, np.array([t, t]), held, rod.rest, 1.0)
        f = rod.residual(x[None], *args)[0]
        assert np.abs(f).max() < 1e-9  # straight is an equilibrium at every T
        eps = 1e-6 * np.maximum(1, np.abs(x))
        jac = ((rod.residual(x[None] + np.diag(eps), *args) - f) / eps[:, None]).T
        return np.linalg.svd(jac, compute_uv=False)[-1]

    near = [smallest_singular_value(f * critical) for f in (0.9, 1.0, 1.1)]
    assert near[1] < 1e-3 * min(near[0], near[2])


def test_a_cable_held_at_zero_opposite_a_pulled_one_is_a_conflict():
    pair = (cable("A", 0), cable("B", 6))
    with pytest.raises(
        ConflictingPullsError,
        match=r"held cables A \(1 mm\) and B \(0 mm\) lock the robot.*"
        r"a segment buckles at 251\.3 N",
    ):
        solve_rod_cables(ROBOT, pair, {"A": 1.0, "B": 0.0})
    # B free, or pulled with a tension, is no conflict
    assert solve_rod_cables(ROBOT, pair, {"A": 1.0}, {"B": 0.1}).cables["A"].tension > 0


@pytest.mark.slow
def test_held_pulls_the_inextensible_backbone_cannot_give_are_a_conflict():
    # three straight cables 120 degrees apart, or two opposite ones, all shortened: the backbone
    # would have to shorten; no shape exists (hostile G17: it was the solver's "no equilibrium", exit 1)
    twelve = tuple(cable(f"c{i}", i) for i in range(12))
    with pytest.raises(
        ConflictingPullsError,
        match=r"held cables c0 \(1 mm\), c4 \(1 mm\) and c8 \(1 mm\) cannot take "
        r"these lengths together.*no bend of the inextensible backbone",
    ):
        solve_rod_cables(ROBOT, twelve, {"c0": 1.0, "c4": 1.0, "c8": 1.0})
    with pytest.raises(ConflictingPullsError, match=r"c0 \(1 mm\) and c6 \(2 mm\) cannot take"):
        solve_rod_cables(ROBOT, twelve, {"c0": 1.0, "c6": 2.0})
    # with a third held cable or a load the lock was found by no solve (exit 1): the first-order test
    with pytest.raises(ConflictingPullsError, match=r"c0 \(3 mm\), c3 \(2 mm\) and c6 \(0 mm\) cannot take"):
        solve_rod_cables(ROBOT, twelve, {"c0": 3.0, "c3": 2.0, "c6": 0.0})
    with pytest.raises(ConflictingPullsError, match=r"c0 \(3 mm\), c4 \(3 mm\) and c8 \(0 mm\) cannot take"):
        solve_rod_cables(ROBOT, twelve, {"c0": 3.0, "c4": 3.0, "c8": 0.0}, loads=Loads(tip_force_N=(0, 0.05, 0)))
    # two of the three, or one pulled and one held at zero beside it, are shapes
    assert solve_rod_cables(ROBOT, twelve, {"c0": 1.0, "c4": 1.0}).cables["c0"].tension > 0
    assert solve_rod_cables(ROBOT, twelve, {"c0": 1.0, "c1": 0.0}).cables["c0"].tension > 0


def test_cli_says_the_conflict_in_one_line_with_exit_3(tmp_path):
    from click.testing import CliRunner

    from cablebot.cli import app

    routing = tmp_path / "opposite.yaml"
    routing.write_text(
        "robot: {L0: 200, n: 10, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4, nu: 0.3}\n"
        "cables:\n  - {name: A, start_hole: 0, phi: 0}\n  - {name: B, start_hole: 6, phi: 0}\n"
    )
    result = CliRunner().invoke(
        app, ["solve", str(routing), "--model", "mechanics", "-d", "A=1", "-d", "B=0", "-o", str(tmp_path / "out.csv")]
    )
    assert result.exit_code == 3
    assert "lock the robot" in result.output and "Traceback" not in result.output
    assert not (tmp_path / "out.csv").exists()
