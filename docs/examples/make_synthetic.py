"""Make docs/examples/mixed_measured.csv: SYNTHETIC measurements, not from a real robot.

The paper's mixed routing is solved at an effective pull 0.92 * pull - 0.6 mm (a cable that
stretches and has slack), 0.2 mm of seeded noise is added to every coordinate, and the points
are put in a "camera" frame turned 8 degrees about (1, 2, 3) and shifted by (40, -25, 300) mm.

Run: .venv/bin/python docs/examples/make_synthetic.py
"""

from pathlib import Path

import numpy as np

from cablebot import solve_pulls
from cablebot.files.routing_file import load_routing_file

HERE = Path(__file__).parent
PULLS = [0.0, 5.0, 10.0, 15.0]
SCALE, OFFSET_MM, NOISE_MM = 0.92, 0.6, 0.2
AXIS, ANGLE_DEG, SHIFT_MM = np.array([1.0, 2.0, 3.0]), 8.0, np.array([40.0, -25.0, 300.0])


def rotation(axis, angle_deg):
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.radians(angle_deg)
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


def main() -> None:
    spec = load_routing_file(HERE.parents[1] / "routings" / "paper_mixed.yaml")
    effective = np.maximum(0, SCALE * np.array(PULLS) - OFFSET_MM)
    sweep = solve_pulls(spec.robot, spec.routing, effective)
    rng = np.random.default_rng(2026)
    rot = rotation(AXIS, ANGLE_DEG)
    lines = ["pull_mm,disk,x_mm,y_mm,z_mm,cable_x_mm,cable_y_mm,cable_z_mm"]
    for i, pull in enumerate(PULLS):
        for disk in range(1, spec.robot.n + 1, 2 if pull else 1):  # not every disk is seen
            p = rot @ sweep.points[i, disk] + SHIFT_MM + rng.normal(0, NOISE_MM, 3)
            h = rot @ sweep.holes[i, disk] + SHIFT_MM + rng.normal(0, NOISE_MM, 3)
            lines.append(f"{pull:g},{disk}," + ",".join(f"{v:.3f}" for v in (*p, *h)))
    (HERE / "mixed_measured.csv").write_text("\n".join(lines) + "\n")
    print(f"wrote {HERE / 'mixed_measured.csv'} ({len(lines) - 1} rows, synthetic)")


if __name__ == "__main__":
    main()
