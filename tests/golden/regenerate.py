"""Regenerate the golden profiles of the paper's routings (tests/golden/*.csv).

Run only when a change of the model is intended, and say so in the commit:
    .venv/bin/python tests/golden/regenerate.py
"""

from pathlib import Path

from cablebot.files.routing_file import load_routing_file
from cablebot.kinematic.forward import solve_pulls
from cablebot.output import profile_csv

HERE = Path(__file__).parent
ROUTINGS = HERE.parents[1] / "routings"
STEMS = ("paper_phi30", "paper_phi60", "paper_mixed", "straight")
PULLS = (2.5, 5.0, 10.0, 15.0, 20.0)


def main() -> None:
    for stem in STEMS:
        spec = load_routing_file(ROUTINGS / f"{stem}.yaml")
        sweep = solve_pulls(spec.robot, spec.routing, PULLS)
        for i, pull in enumerate(PULLS):
            (HERE / f"{stem}_d{pull:g}.csv").write_text(profile_csv(sweep.profile(i)))
    print(f"wrote {len(STEMS) * len(PULLS)} golden profiles to {HERE}")


if __name__ == "__main__":
    main()
