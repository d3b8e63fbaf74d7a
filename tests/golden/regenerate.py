"""Regenerate the golden profiles of the paper's routings (tests/golden/*.csv).

Run only when a change of the model is intended, and say so in the commit:
    .venv/bin/python tests/golden/regenerate.py
"""

from pathlib import Path

import cablebot
from cablebot.output import profile_csv

HERE = Path(__file__).parent
ROUTINGS = HERE.parents[1] / "routings"
STEMS = ("paper_phi30", "paper_phi60", "paper_mixed", "straight")
PULLS = (2.5, 5.0, 10.0, 15.0, 20.0)


def main() -> None:
    for stem in STEMS:
        shapes = cablebot.load(ROUTINGS / f"{stem}.yaml").sweep(pulls=PULLS)
        for shape, pull in zip(shapes, PULLS, strict=True):
            (HERE / f"{stem}_d{pull:g}.csv").write_text(profile_csv(shape))
    print(f"wrote {len(STEMS) * len(PULLS)} golden profiles to {HERE}")


if __name__ == "__main__":
    main()
