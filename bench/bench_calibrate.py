"""`calibrate` speed and answers on the elastic rod, measured in this run.

The two-section robot (routings/two_section.yaml, its tip payload included) is solved with the
rod at known values: E 10% above the file's, mu 0.1 at every hole, a pull offset of 0.3 mm on
s2a; 8 configurations (s2a pulled 0.5 to 4 mm as its motor reads them), every disk's centre and
s2a's hole seen by a camera turned 10 degrees and moved, 0.02 mm of noise. The calibration of
E, mu and pull_offset:s2a with the camera pose (issue 26's goal: within 30 s here) is timed,
wall and CPU, with the rod solves it took, and every interval is checked to hold its truth.

Run: .venv/bin/python bench/bench_calibrate.py
"""

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

import cablebot
from cablebot.calibrate import Problem, calibrate, configuration_steps, measured_points, parse_fit

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from synthetic import CAMERA, measure  # noqa: E402

PULLS = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0]
GOAL_S = 30.0


def main() -> None:
    spec = cablebot.load(ROOT / "routings" / "two_section.yaml")
    truth = {"E": 1.1 * spec.robot.E, "mu": 0.1, "pull_offset:s2a": 0.3}
    true = dataclasses.replace(
        spec,
        robot=dataclasses.replace(spec.robot, E=truth["E"]),
        cables=tuple(dataclasses.replace(c, friction=truth["mu"]) for c in spec.cables),
    )
    data = measure(true, "s2a", PULLS, offset=truth["pull_offset:s2a"], noise=0.02, seed=0, model="mechanics")
    parameters = parse_fit(",".join(truth), spec, "mechanics")
    problem = Problem(
        spec, parameters, configuration_steps(data.measured, {}, {}), measured_points(data.measured), "mechanics"
    )
    wall, cpu = time.perf_counter(), time.process_time()
    result = calibrate(problem, register=True)
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    print(
        f"two-section rod, {len(PULLS)} configurations, {len(problem.points)} points, fit {', '.join(truth)} + camera"
    )
    print(f"  {wall:.1f} s wall, {cpu:.1f} s CPU, {result.solves} rod sweeps (goal: within {GOAL_S:g} s)")
    for j, (name, value) in enumerate(truth.items()):
        lo, hi = result.lower[j], result.upper[j]
        inside = "holds" if lo <= value <= hi else "MISSES"
        print(f"  {name}: {result.values[j]:.6g} (sd {result.sd[j]:.3g}), 95% {lo:.6g} to {hi:.6g}: {inside} {value:g}")
    angle = np.degrees(np.arccos(np.clip((np.trace(result.camera.rotation @ CAMERA.T) - 1) / 2, -1, 1)))
    before, after = result.nominal.rms_error_mm, result.fitted.rms_error_mm
    print(f"  camera off by {angle:.4f} deg; RMS {before:.3f} mm before, {after:.4f} mm after (noise: 0.0346 mm)")
    if wall > GOAL_S:
        print(f"  over the goal of {GOAL_S:g} s")


if __name__ == "__main__":
    main()
