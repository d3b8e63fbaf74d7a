"""The mechanics model (docs/mechanics.md) against its closed form, an independent shooting solver,
and the figures docs/mechanics.md quotes."""

import functools
import math

import numpy as np
import pytest

from cablebot import Robot, solve
from cablebot.rod.mechanics import DEFAULT_ELEMENTS, solve_rod, solve_rod_pulls

PAPER = Robot(180, 9, 8, 12)
MIXED = [30, 30, 30, 30, 0, -30, -30, -30, -30]


@pytest.mark.parametrize("robot", [PAPER, Robot(100, 5, 6, 8, nu=0.2)])
@pytest.mark.parametrize("pull", [2.0, 8.0, 20.0])
def test_one_element_per_segment_with_straight_routing_is_the_kinematic_arc(robot, pull):
    rod = solve_rod(robot, robot.routing(0), pull, elements_per_segment=1)
    kin = solve(robot, robot.routing(0), pull)
    assert np.abs(rod.points - kin.points).max() < 1e-9
    assert np.abs(rod.holes - kin.holes).max() < 1e-9
    assert abs(rod.length_residual_mm) < 1e-9 and rod.tension > 0


def test_second_order_convergence_in_the_number_of_elements():
    tips = {m: solve_rod(PAPER, PAPER.routing(30), 10.0, m).tip for m in (4, 8, 16)}
    ratio = np.linalg.norm(tips[4] - tips[8]) / np.linalg.norm(tips[8] - tips[16])
    assert ratio == pytest.approx(4.0, rel=0.05)


def shoot(robot, phi, pull, guess, steps=60):
    """Independent check: the rod integrated along s (RK4), with the cable's point loads at the
    holes and zero force and moment past the tip; Newton on base force, base moment, tension
    and the hole positions (finite-difference Jacobian). Returns the disk centres and holes."""
    n, a, l0 = robot.n, robot.a, robot.l0
    k_inv = np.array([1.0, 1.0, 1.0 + robot.nu])  # K^-1 in units of EI
    alpha = np.concatenate([[0.0], np.cumsum(np.radians(phi))])
    mu = np.stack([np.cos(alpha), np.sin(alpha), np.zeros(n + 1)], axis=1)
    la = np.sqrt(l0**2 + (2 * a * np.sin(np.radians(phi) / 2)) ** 2)
    target = la.sum() - pull

    def hat(v):
        z = np.zeros(v.shape[0])
        return np.stack(
            [
                np.stack([z, -v[:, 2], v[:, 1]], -1),
                np.stack([v[:, 2], z, -v[:, 0]], -1),
                np.stack([-v[:, 1], v[:, 0], z], -1),
            ],
            -2,
        )

    def residual(z):  # z: (B, 7 + 3n)
        b = len(z)
        force, moment, tension = z[:, 0:3].copy(), z[:, 3:6].copy(), z[:, 6]
        holes_guess = np.concatenate([np.broadcast_to(a * mu[0], (b, 1, 3)), z[:, 7:].reshape(b, n, 3)], axis=1)
        d = np.diff(holes_guess, axis=1)
        e = d / np.linalg.norm(d, axis=-1, keepdims=True)
        p, rot = np.zeros((b, 3)), np.broadcast_to(np.eye(3), (b, 3, 3)).copy()
        h = l0 / steps
        found = []
        for k in range(n):
            p_start, m_start = p.copy(), moment.copy()

            def deriv(p_, r_, m_start=m_start, p_start=p_start, force=force):
                m_ = m_start - np.cross(p_ - p_start, force)
                u = k_inv * np.einsum("bji,bj->bi", r_, m_)
                return r_[:, :, 2], r_ @ hat(u)

            for _ in range(steps):
                k1 = deriv(p, rot)
                k2 = deriv(p + h / 2 * k1[0], rot + h / 2 * k1[1])
                k3 = deriv(p + h / 2 * k2[0], rot + h / 2 * k2[1])
                k4 = deriv(p + h * k3[0], rot + h * k3[1])
                p = p + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
                rot = rot + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
            moment = m_start - np.cross(p - p_start, force)
            hole = p + a * rot @ mu[k + 1]
            found.append(hole)
            load = tension[:, None] * ((e[:, k + 1] if k + 1 < n else 0.0) - e[:, k])
            force = force - load
            moment = moment - np.cross(hole - p, load)
        found = np.stack(found, axis=1)
        length = np.linalg.norm(d, axis=-1).sum(axis=1) - target
        return np.concatenate([force, moment, (found - holes_guess[:, 1:]).reshape(b, -1), length[:, None]], axis=1)

    tension = guess.tension
    holes = guess.holes
    d = np.diff(holes, axis=0)
    e = d / np.linalg.norm(d, axis=1, keepdims=True)
    loads = [tension * ((e[k] if k < n else 0.0) - e[k - 1]) for k in range(1, n + 1)]
    z = np.concatenate(
        [sum(loads), sum(np.cross(holes[k], loads[k - 1]) for k in range(1, n + 1)), [tension], holes[1:].ravel()]
    )
    for _ in range(20):
        r = residual(z[None])[0]
        if np.abs(r).max() < 1e-10:
            break
        eps = 1e-7
        jac = (residual(z[None] + eps * np.eye(len(z))) - r[None]).T / eps
        z = z - np.linalg.solve(jac, r)
    else:
        raise AssertionError("shooting did not converge")
    return z[7:].reshape(n, 3), z[6]


#: Each case takes about 8 s (two independent solvers): the mixed routing at 10 mm is in the fast
#: set, the other seven run with -m slow.
@pytest.mark.parametrize(
    "phi,pull",
    [
        pytest.param(phi, pull, marks=[] if (phi is MIXED and pull == 10.0) else [pytest.mark.slow])
        for pull in (5.0, 10.0)
        for phi in (0, 30, 60, MIXED)
    ],
)
def test_energy_and_shooting_agree(phi, pull):
    energy = solve_rod(PAPER, PAPER.routing(phi), pull)  # the default discretisation
    holes, tension = shoot(PAPER, PAPER.routing(phi).phi_deg, pull, energy)
    assert np.abs(holes - energy.holes[1:]).max() < 0.01
    assert tension == pytest.approx(energy.tension, rel=1e-3)


@functools.cache
def _extrapolated(phi, pull):
    a, b = (solve_rod(PAPER, PAPER.routing(list(phi) if isinstance(phi, tuple) else phi), pull, m) for m in (32, 64))
    return a, b, b.points + (b.points - a.points) / 3  # O(h^2): Richardson


def extrapolated(phi, pull):
    return _extrapolated(tuple(phi) if isinstance(phi, list) else phi, pull)


@pytest.mark.parametrize(
    "phi,pull,distance,pct",
    [
        (0, 5.0, 0.40, 0.7),
        (0, 10.0, 1.5, 1.4),
        (30, 10.0, 2.8, 4.6),
        (MIXED, 10.0, 5.2, 5.7),
        (60, 10.0, 5.4, 19),
    ],
)
def test_the_figures_mechanics_md_quotes(phi, pull, distance, pct):
    _, _, rod_points = extrapolated(phi, pull)
    kin = solve(PAPER, PAPER.routing(phi), pull)
    largest = np.linalg.norm(rod_points - kin.points, axis=1).max()
    quoted_digits = 0.05 if distance < 1 else (0.1 if distance != 1.5 else 0.15)  # as docs/mechanics.md rounds them
    assert largest == pytest.approx(distance, abs=quoted_digits)
    assert 100 * largest / kin.deflection_mm == pytest.approx(pct, abs=0.06 * pct + 0.05)


def test_the_rod_tip_at_5_mm_straight():
    _, _, points = extrapolated(0, 5.0)
    assert points[-1][0] == pytest.approx(54.09, abs=0.005)
    assert points[-1][2] == pytest.approx(168.66, abs=0.005)
    kin = solve(PAPER, PAPER.routing(0), 5.0)
    assert (kin.tip[0], kin.tip[2]) == (pytest.approx(54.46, abs=0.005), pytest.approx(168.54, abs=0.005))


def test_default_discretisation_is_converged_to_a_hundredth_of_a_millimetre():
    for phi in (0, 30, 60, MIXED):
        for pull in (5.0, 10.0):
            default = solve_rod(PAPER, PAPER.routing(phi), pull, DEFAULT_ELEMENTS)
            _, _, points = extrapolated(phi, pull)
            assert np.linalg.norm(default.points[-1] - points[-1]) < 0.01


def test_tension_in_newtons_scales_with_the_stiffness():
    robot = Robot(180, 9, 8, 12, E=2000.0, backbone_diameter=1.5)
    plain = solve_rod(PAPER, PAPER.routing(30), 10.0)
    real = solve_rod(robot, robot.routing(30), 10.0)
    ei = 2000.0 * math.pi * 1.5**4 / 64
    assert real.tension_unit == "N" and plain.tension_unit == "EI/mm^2"
    assert real.tension == pytest.approx(plain.tension * ei, rel=1e-12)
    assert np.abs(real.points - plain.points).max() < 1e-12  # the shape depends on nu only


def test_warm_started_sweep_equals_single_solves():
    pulls = [0.0, 2.5, 7.0, 12.0]
    sweep = solve_rod_pulls(PAPER, PAPER.routing(MIXED), pulls)
    for pull, profile in zip(pulls, sweep, strict=True):
        single = solve_rod(PAPER, PAPER.routing(MIXED), pull)
        assert np.abs(profile.points - single.points).max() < 1e-8


@pytest.mark.slow
def test_mechanics_on_the_command_line(tmp_path):
    import json

    from click.testing import CliRunner

    from cablebot.cli import app

    (tmp_path / "r.yaml").write_text(
        "robot: {L0: 180, n: 9, a: 8, holes: 12, E: 2000, backbone_diameter: 1.5}\nrouting:\n  phi: 30\n"
    )
    run = CliRunner().invoke
    r = run(app, ["solve", str(tmp_path / "r.yaml"), "-d", "10", "--model", "mechanics", "-o", str(tmp_path / "m.csv")])
    assert r.exit_code == 0, r.stderr
    header = (tmp_path / "m.csv").read_text().splitlines()[0].split(",")
    assert (
        header[:10]
        == [
            "disk",
            "x_mm",
            "y_mm",
            "z_mm",
            "cable_x_mm",
            "cable_y_mm",
            "cable_z_mm",
            "normal_x",
            "normal_y",
            "normal_z",
        ]
        and header[10] == "tension_N"
    )
    table = np.loadtxt(tmp_path / "m.csv", delimiter=",", skiprows=1)
    rod = solve_rod(Robot(180, 9, 8, 12, E=2000, backbone_diameter=1.5), PAPER.routing(30), 10.0)
    np.testing.assert_allclose(table[:, 1:4], rod.points, atol=1e-9)
    assert table[0, 10] == pytest.approx(rod.tension, rel=1e-10)
    r = run(app, ["contrast", str(tmp_path / "r.yaml"), "-d", "5", "-d", "10", "--json", "-o", str(tmp_path / "c")])
    assert r.exit_code == 0, r.stderr
    rows = json.loads(r.stdout)["pulls"]
    assert [row["pull_mm"] for row in rows] == [5.0, 10.0]
    assert {"pull_mm", "max_distance_mm", "tip_distance_mm", "pct_of_deflection", "tension"} <= set(rows[1])
    assert rows[1]["max_distance_mm"] == pytest.approx(2.78, abs=0.02)  # docs/mechanics.md: 2.8 mm at 10 mm
    assert (tmp_path / "c" / "contrast.csv").exists() and (tmp_path / "c" / "contrast.png").exists()
    r = run(
        app,
        [
            "sweep",
            str(tmp_path / "r.yaml"),
            "--start",
            "0",
            "--stop",
            "4",
            "--step",
            "2",
            "--model",
            "mechanics",
            "-o",
            str(tmp_path / "s"),
        ],
    )
    assert r.exit_code == 0 and "tension_N" in (tmp_path / "s" / "tip.csv").read_text().splitlines()[0]
    r = run(app, ["plot", str(tmp_path / "r.yaml"), "-d", "8", "--model", "both", "-o", str(tmp_path / "b.png")])
    assert r.exit_code == 0 and (tmp_path / "b.png").read_bytes()[:4] == b"\x89PNG"
