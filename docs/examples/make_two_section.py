"""Make docs/examples/two_section_measured.csv: SYNTHETIC measurements, not from a real robot.

The two-section robot of routings/two_section.yaml (its tip payload included) is solved with the
elastic rod with cable s2a pulled to 0..6 mm as its motor reads them, while the cable actually
shortens by 0.97 * pull - 0.4 mm (a cable that stretches and has slack); the other cables are
free. Every disk's centre and s2a's hole are seen by a camera turned 8 degrees about (1, 2, 3)
and moved (40, -25, 300) mm, with 0.05 mm of seeded noise on every coordinate.
``cablebot calibrate ... --model mechanics --fit pull_scale,pull_offset --register`` finds 0.97,
0.4 mm and the camera within their intervals.

Run: .venv/bin/python docs/examples/make_two_section.py
"""

from pathlib import Path

import numpy as np

import cablebot

HERE = Path(__file__).parent
CABLE = "s2a"
PULLS = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
SCALE, OFFSET_MM, NOISE_MM = 0.97, 0.4, 0.05
AXIS, ANGLE_DEG, SHIFT_MM = np.array([1.0, 2.0, 3.0]), 8.0, np.array([40.0, -25.0, 300.0])


def rotation(axis, angle_deg):
    k = axis / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    t = np.radians(angle_deg)
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K


def main() -> None:
    spec = cablebot.load(HERE.parents[1] / "routings" / "two_section.yaml")
    effective = [max(0.0, SCALE * p - OFFSET_MM) for p in PULLS]
    shapes = spec.sweep_steps([({CABLE: e}, {}) for e in effective], "mechanics")
    rng = np.random.default_rng(2026)
    rot = rotation(AXIS, ANGLE_DEG)  # camera = rot^T (model - shift)
    lines = ["pull_mm,disk,x_mm,y_mm,z_mm,cable_x_mm,cable_y_mm,cable_z_mm"]
    for i, pull in enumerate(PULLS):
        for disk in range(1, spec.robot.n + 1):
            p = (shapes.points[i, disk] - SHIFT_MM) @ rot + rng.normal(0, NOISE_MM, 3)
            h = (shapes.holes[CABLE][i, disk] - SHIFT_MM) @ rot + rng.normal(0, NOISE_MM, 3)
            lines.append(f"{pull:g},{disk}," + ",".join(f"{v:.3f}" for v in (*p, *h)))
    (HERE / "two_section_measured.csv").write_text("\n".join(lines) + "\n")
    print(f"wrote {HERE / 'two_section_measured.csv'} ({len(lines) - 1} rows, synthetic)")


if __name__ == "__main__":
    main()
