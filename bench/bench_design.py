"""`design` speed and answers, each measured in this run.

1. Issue 15's row: `cablebot design routings/paper_robot.yaml --tip 30 70 150 --top 1`, the whole
   process, wall and CPU time, against B = a bare `python -c "import numpy, yaml"` (median of 5,
   alternating with the design runs so that both see the same load).
2. Small robots (n 4 with 8 and 12 holes): design's time and answer against a brute-force run
   over every routing and pull (tests/test_design_brute.py's), on targets built from a known
   routing and on an unreachable one.
3. The paper's robot on targets built from known routings (0 mm is reachable): the error found.
4. The README's profile example, `cablebot solve routings/paper_phi30.yaml -d 12 -o profile.csv &&
   cablebot design routings/paper_robot.yaml --target profile.csv`, the design process's wall and
   CPU time against B (hostile F4: was 274 to 529 s and missed the 0 mm answer), and profile
   targets of other known routings: the error found.
5. `--workers 1` against `--workers 2` on the paper's robot (the same JSON outside timing): wall
   time of the whole process, and whether the answers are equal.
6. The paper's robot on the far target (300, 0, 0) and on (30, 70, 150): the error, the lower
   bound and the gap with the default work, then each with the work that certifies it
   (``--work 1000``), on one process and on two workers (the same answer and certificate).

Run: .venv/bin/python bench/bench_design.py (``workers`` for row 5 alone, ``bound`` for row 6)
"""

import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from timing import CABLEBOT, load, median, ratio, run, shown

from cablebot import Robot, solve
from cablebot.inverse.design import design
from cablebot.kinematic.branch import natural_branches

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from test_design_brute import _targets, brute_force  # noqa: E402


def _run(cmd: list[str]) -> tuple[float, float | None]:
    """Wall and CPU seconds (user + system, children; None where not counted) of one process."""
    return run(cmd, cwd=ROOT)


def paper_row(repeats: int = 3) -> None:
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "cablebot")], check=True)
    out = tempfile.mkdtemp(prefix="bench-design-")
    bare = [sys.executable, "-c", "import numpy, yaml"]
    cmd = [CABLEBOT, "design", "routings/paper_robot.yaml", "--tip", "30", "70", "150", "--top", "1", "-o", out]
    b, d = [], []
    for _ in range(repeats):
        b += [_run(bare) for _ in range(2)]
        d.append(_run(cmd))
    b += [_run(bare)]
    b_wall, b_cpu = statistics.median(x[0] for x in b), median(x[1] for x in b)
    d_wall, d_cpu = statistics.median(x[0] for x in d), median(x[1] for x in d)
    print(f"B (python -c 'import numpy, yaml'): {b_wall * 1e3:.0f} ms wall, {shown(b_cpu, '.3f', ' s')} CPU")
    print(
        f"design routings/paper_robot.yaml --tip 30 70 150 --top 1: {d_wall:.1f} s wall = {d_wall / b_wall:.0f} B, "
        f"{shown(d_cpu, '.1f', ' s')} CPU = {ratio(d_cpu, b_cpu, '.0f')} B (target <= 100 B; {load()})"
    )


def small_robots() -> None:
    for name, robot in {"n 4, 8 holes": Robot(80, 4, 8, 8), "n 4, 12 holes": Robot(80, 4, 8, 12)}.items():
        targets = _targets(robot)
        start = time.process_time()
        brute = brute_force(robot, list(targets.values()))
        brute_s = time.process_time() - start
        print(
            f"{name}: brute force over {(robot.holes - 1) ** robot.n:,} routings and every pull, "
            f"{len(targets)} targets: {brute_s:.1f} s CPU"
        )
        for (what, target), (best, _) in zip(targets.items(), brute, strict=True):
            natural_branches.cache_clear()
            start = time.process_time()
            result = design(robot, target, top=1)
            seconds = time.process_time() - start
            first = result.candidates[0]
            print(
                f"  {what:22s} design {seconds:5.2f} s CPU, error {first.error_mm:.9f} mm, brute force "
                f"{best:.9f} mm, difference {first.error_mm - best:+.1e} mm, certified {result.certified}"
            )


def paper_known_routings() -> None:
    paper = Robot(180, 9, 8, 12)
    cases = {
        "mixed at 10 mm": ([30, 30, 30, 30, 0, -30, -30, -30, -30], 10.0),
        "phi 30 at 10 mm": (30, 10.0),
        "phi 60 at 12 mm": (60, 12.0),
    }
    print("paper robot, targets built from a known routing (0 mm reachable):")
    for what, (phi, pull) in cases.items():
        target = solve(paper, paper.routing(phi), pull).tip
        natural_branches.cache_clear()
        start = time.process_time()
        result = design(paper, target, top=1)
        seconds = time.process_time() - start
        first = result.candidates[0]
        state = "certified" if result.certified else f"not certified (could be beaten by <= {result.gap_mm:.2g} mm)"
        print(
            f"  {what:16s} {seconds:5.1f} s CPU, {result.ratios} ratios: error {first.error_mm:.2e} mm, "
            f"{state}; routing {list(first.routing.phi_deg)}"
        )
    target = np.array([30.0, 70.0, 150.0])
    result = design(paper, target, top=1)
    print(f"  tip (30, 70, 150)  error {result.candidates[0].error_mm:.4f} mm, gap {result.gap_mm:.4f} mm")


def profile_targets(repeats: int = 3) -> None:
    out = tempfile.mkdtemp(prefix="bench-design-")
    profile = str(Path(out) / "profile.csv")
    subprocess.run(
        [CABLEBOT, "solve", "routings/paper_phi30.yaml", "-d", "12", "-o", profile],
        check=True,
        capture_output=True,
        cwd=ROOT,
    )
    bare = [sys.executable, "-c", "import numpy, yaml"]
    cmd = [CABLEBOT, "design", "routings/paper_robot.yaml", "--target", profile, "-o", str(Path(out) / "d")]
    b, d = [], []
    for _ in range(repeats):
        b.append(_run(bare))
        d.append(_run(cmd))
    b_wall, d_wall = statistics.median(x[0] for x in b), statistics.median(x[0] for x in d)
    d_cpu = median(x[1] for x in d)
    print(
        f"README profile example, design process: {d_wall:.1f} s wall = {d_wall / b_wall:.0f} B, "
        f"{shown(d_cpu, '.1f', ' s')} CPU ({load()})"
    )
    paper = Robot(180, 9, 8, 12)
    for phi, pull in (
        ([30] * 9, 12.0),
        ([30, 30, 30, 30, 0, -30, -30, -30, -30], 10.0),
        ([90, -30, 0, 150, -60, 30, 120, -90, 0], 25.0),
        ([60] * 9, 40.0),
    ):
        target = solve(paper, paper.routing(phi), pull).points
        natural_branches.cache_clear()
        start = time.process_time()
        result = design(paper, target_profile=target, top=1)
        first = result.candidates[0]
        print(
            f"  profile of {phi} at {pull:g} mm: {time.process_time() - start:4.1f} s CPU, error "
            f"{first.error_mm:.1e} mm, found {list(first.routing.phi_deg) == phi}, certified {result.certified}"
        )


def workers_row() -> None:
    import json

    answers = {}
    for n in (1, 2):
        out = tempfile.mkdtemp(prefix=f"bench-design-w{n}-")
        cmd = [CABLEBOT, "design", "routings/paper_robot.yaml", "--tip", "30", "70", "150", "--top", "1"]
        cmd += ["--workers", str(n), "--json", "-o", out]
        start = time.perf_counter()
        done = subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT, text=True)
        wall = time.perf_counter() - start
        doc = json.loads(done.stdout)
        answers[n] = (doc["designs"][0]["phi"], doc["designs"][0]["error_mm"], doc["search"])
        print(f"design paper robot --tip 30 70 150 --workers {n}: {wall:.1f} s wall ({load()})")
    print(f"  the same answer and search with 1 and 2 workers: {answers[1] == answers[2]}")


#: Work (``--work``) that certifies the paper robot's far and near targets (``bound_row``).
FAR_WORK, NEAR_WORK = 1000, 1000


def bound_row() -> None:
    paper = Robot(180, 9, 8, 12)
    # the default work, then each target with the work that certifies it, on 1 and 2 workers
    runs = [
        ((300.0, 0.0, 0.0), {}),
        ((30.0, 70.0, 150.0), {}),
        ((300.0, 0.0, 0.0), {"max_passes": FAR_WORK}),
        ((300.0, 0.0, 0.0), {"max_passes": FAR_WORK, "workers": 2}),
        ((30.0, 70.0, 150.0), {"max_passes": NEAR_WORK}),
        ((30.0, 70.0, 150.0), {"max_passes": NEAR_WORK, "workers": 2}),
    ]
    for tip, work in runs:
        natural_branches.cache_clear()
        start = time.perf_counter()
        result = design(paper, np.array(tip), top=1, **work)
        wall = time.perf_counter() - start
        print(
            f"design paper robot --tip {tip} {work or ''}: {wall:.1f} s wall ({load()}), error "
            f"{result.candidates[0].error_mm:.10f} mm, lower bound {result.lower_bound_mm:.10f} mm, gap "
            f"{result.gap_mm:.3g} mm, certified {result.certified}, work {result.work}, ratios {result.ratios}"
        )


if __name__ == "__main__":
    if sys.argv[1:] == ["workers"]:
        workers_row()
        sys.exit(0)
    if sys.argv[1:] == ["bound"]:
        bound_row()
        sys.exit(0)
    workers_row()
    profile_targets()
    paper_row()
    small_robots()
    paper_known_routings()
