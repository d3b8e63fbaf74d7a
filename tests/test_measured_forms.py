"""Measured files for any robot (issue 26 point 1): every form of the file (one cable, several
cables pulled, tensions, cables held by -d/-t, loads, friction) compared with the model's own
solves, each configuration solved alone with ``Spec.solve``, written to a file and read back:
the errors are below 1e-6 mm. And the new forms' bad files: one line naming the column."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

import cablebot
from cablebot import InputError
from cablebot.cli import app
from cablebot.measure.compare import Inputs, compare
from cablebot.measure.measured import load_measured

ROBOT = "robot: {L0: 180, n: 9, a: 8, holes: 12, E: 54000, backbone_diameter: 1.4}\n"
MIXED = "[30, 30, 30, 30, 0, -30, -30, -30, -30]"
ONE = ROBOT + f"routing:\n  phi: {MIXED}\n"
TWO = ROBOT + f"cables:\n  - {{name: A, start_hole: 0, phi: {MIXED}}}\n  - {{name: B, start_hole: 6, phi: 0}}\n"
THREE = TWO + "  - {name: C, start_hole: 9, phi: 0}\n"
LOADED = TWO + "loads: {tip_force_N: [0.01, 0, -0.02]}\n"


def write(path, spec, configurations, columns, *, model="kinematic", friction=None, holes=(), held=(None, None)):
    """A measured file of ``configurations`` [(pulls, tensions)], each solved alone by Spec.solve
    (with the held pulls and tensions added): every disk, the holes of ``holes``, rows shuffled.
    ``columns`` maps a cable to its input column name (``pull_mm`` or NAME_pull_mm/NAME_tension_N)."""
    rng = np.random.default_rng(5)
    rows = []
    for pulls, tensions in configurations:
        shape = spec.solve(pulls | (held[0] or {}), tensions | (held[1] or {}) or None, model=model, friction=friction)
        for disk in range(spec.robot.n + 1):
            cells = [pulls.get(c, tensions.get(c)) for c in columns] + [disk, *shape.points[disk]]
            for name in holes:
                cells += list(shape.holes[name][disk])
            rows.append(cells)
    rows = [rows[i] for i in rng.permutation(len(rows))]
    head = list(columns.values()) + ["disk", "x_mm", "y_mm", "z_mm"]
    for name in holes:
        head += (
            ["cable_x_mm", "cable_y_mm", "cable_z_mm"]
            if "pull_mm" in columns.values()
            else [f"{name}_{a}_mm" for a in "xyz"]
        )
    text = ",".join(head) + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows)
    path.write_text(text)
    return path


def check(tmp_path, text, configurations, columns, *, model="kinematic", friction=None, holes=(), held=(None, None)):
    (tmp_path / "r.yaml").write_text(text)
    spec = cablebot.load(tmp_path / "r.yaml")
    path = write(
        tmp_path / "m.csv", spec, configurations, columns, model=model, friction=friction, holes=holes, held=held
    )
    pulled = next((c for c, col in columns.items() if col == "pull_mm"), None)
    measured = load_measured(path, spec.names, pulled)
    assert len(measured.configurations) == len(configurations)
    assert len(measured.disks) == len(configurations) * (spec.robot.n + 1)
    inputs = Inputs(held=held[0] or {}, tensions=held[1] or {}, model=model)
    report = compare(spec.with_friction(friction), measured, inputs=inputs)
    points = (1 + len(holes)) * len(measured.disks)
    assert report.nominal.errors.shape == (points,)
    assert report.nominal.max_error_mm < 1e-6, report.nominal.max_error_mm
    # the configurations as solved: the file's inputs with the held ones
    said = {
        (tuple(sorted(c.pulls_mm.items())), tuple(sorted(c.tensions_N.items()))) for c in report.nominal.configurations
    }
    want = {
        (tuple(sorted((p | (held[0] or {})).items())), tuple(sorted((t | (held[1] or {})).items())))
        for p, t in configurations
    }
    assert said == want
    return spec, measured, report


def test_one_cable_form_with_its_holes(tmp_path):
    configurations = [({"cable": p}, {}) for p in (7.0, 0.0, 3.5)]
    _, measured, report = check(tmp_path, ONE, configurations, {"cable": "pull_mm"}, holes=("cable",))
    assert measured.pulled == "cable" and measured.cable_columns == "cable"
    assert [r["pull_mm"] for r in report.nominal.per_pull()] == [0.0, 3.5, 7.0]  # ascending, as before


def test_several_cables_pulled_with_every_cables_holes(tmp_path):
    configurations = [({"A": 4.0, "B": 0.0}, {}), ({"A": 2.0, "B": 3.0}, {}), ({"A": 0.0, "B": 5.0}, {})]
    _, measured, report = check(tmp_path, TWO, configurations, {"A": "A_pull_mm", "B": "B_pull_mm"}, holes=("A", "B"))
    assert measured.pulled is None and set(measured.holes) == {"A", "B"}
    assert report.nominal.per_pull() is None and len(report.nominal.per_configuration()) == 3
    assert set(report.nominal.kinds.tolist()) == {"backbone", "A", "B"}


def test_a_cable_held_by_the_command_line_in_every_configuration(tmp_path):
    configurations = [({"A": p}, {}) for p in (1.0, 4.0)]
    check(tmp_path, THREE, configurations, {"A": "A_pull_mm"}, holes=("C",), held=({"B": 2.5}, None))


def test_the_command_line_compares_several_cables_and_writes_their_inputs(tmp_path):
    (tmp_path / "r.yaml").write_text(THREE)
    spec = cablebot.load(tmp_path / "r.yaml")
    configurations = [({"A": 3.0}, {}), ({"A": 1.0}, {})]
    write(tmp_path / "m.csv", spec, configurations, {"A": "A_pull_mm"}, holes=("B",), held=({"C": 2.0}, None))
    lines = (tmp_path / "m.csv").read_text().splitlines()  # and a camera's frame number, not read
    (tmp_path / "m.csv").write_text(
        "".join(f"{c},{line}\n" for c, line in zip(["frame", *range(len(lines) - 1)], lines, strict=True))
    )
    args = ["compare", str(tmp_path / "r.yaml"), str(tmp_path / "m.csv"), "-d", "C=2", "--json"]
    r = CliRunner().invoke(app, [*args, "-o", str(tmp_path / "out")])
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["max_error_mm"] < 1e-6 and doc["cable"] is None and doc["pulls"] is None
    assert doc["held"] == {"pulls_mm": {"C": 2.0}, "tensions_N": {}}
    assert doc["warnings"] == [f"{tmp_path / 'm.csv'}:1: column not read: frame"]
    assert [c["pulls_mm"] for c in doc["configurations"]] == [{"C": 2.0, "A": 3.0}, {"C": 2.0, "A": 1.0}]
    assert "the file gives A, C held at 2 mm, the others (B) free" in " ".join(r.stderr.split())
    lines = (tmp_path / "out" / "compare.csv").read_text().splitlines()
    assert lines[0].startswith("A_pull_mm,disk,point,x_mm,")
    table = np.genfromtxt(tmp_path / "out" / "compare.csv", delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert len(table) == 40 and set(table["point"].tolist()) == {"backbone", "B"}
    row = table[(table["A_pull_mm"] == 1.0) & (table["point"] == "B") & (table["disk"] == 9)][0]
    tip_hole = spec.solve({"A": 1.0, "C": 2.0}).holes["B"][9]  # B free
    np.testing.assert_allclose([row["model_x_mm"], row["model_y_mm"], row["model_z_mm"]], tip_hole, atol=1e-9)
    # the file's own cable held again by -d: refused, nothing written
    r = CliRunner().invoke(app, [*args, "-d", "A=1", "-o", str(tmp_path / "again")])
    assert r.exit_code == 2 and not (tmp_path / "again").exists()
    assert "option -d/--pull: cable 'A' has a column in" in r.stderr and "(A_pull_mm)" in r.stderr


def test_the_rod_with_tensions(tmp_path):
    configurations = [({"A": 3.0}, {"B": 0.0}), ({"A": 1.0}, {"B": 0.4})]
    spec, measured, _ = check(
        tmp_path, TWO, configurations, {"A": "A_pull_mm", "B": "B_tension_N"}, model="mechanics", holes=("A",)
    )
    with pytest.raises(InputError) as info:  # the kinematic model has no forces: said at the column
        compare(spec, measured)
    assert str(info.value) == (
        f"{measured.source}:1: B_tension_N: the kinematic model has no forces: a tension column needs the "
        "mechanics model"
    )


@pytest.mark.slow  # friction: some seconds of rod solves
def test_the_rod_with_loads_friction_and_a_tension_held_by_the_command_line(tmp_path):
    configurations = [({"A": 2.0}, {}), ({"A": 4.0}, {})]
    check(
        tmp_path,
        LOADED,
        configurations,
        {"A": "A_pull_mm"},
        model="mechanics",
        friction=0.1,
        holes=("A", "B"),
        held=(None, {"B": 0.2}),
    )


@pytest.mark.slow  # the rod and a figure
def test_the_rod_one_cable_on_the_command_line_with_the_files_loads(tmp_path):
    (tmp_path / "r.yaml").write_text(ONE + "loads: {tip_force_N: [0, 0.01, -0.02]}\n")
    spec = cablebot.load(tmp_path / "r.yaml")
    write(
        tmp_path / "m.csv",
        spec,
        [({"cable": 2.0}, {}), ({"cable": 5.0}, {})],
        {"cable": "pull_mm"},
        model="mechanics",
        holes=("cable",),
    )
    r = CliRunner().invoke(
        app,
        [
            "compare",
            str(tmp_path / "r.yaml"),
            str(tmp_path / "m.csv"),
            "--model",
            "mechanics",
            "--json",
            "-o",
            str(tmp_path / "c"),
        ],
    )
    assert r.exit_code == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["max_error_mm"] < 1e-6 and doc["cable"] == "cable" and [p["pull_mm"] for p in doc["pulls"]] == [2, 5]


def test_rows_with_equal_inputs_are_one_configuration_in_the_order_of_their_first_row(tmp_path):
    (tmp_path / "m.csv").write_text(
        "B_tension_N,A_pull_mm,disk,x_mm,y_mm,z_mm\n0.5,2,9,0,0,180\n0,2,9,0,0,180\n0.5,2,3,0,0,60\n0,1,0,0,0,0\n"
    )
    m = load_measured(tmp_path / "m.csv", ["A", "B"])
    assert [(c.pulls_mm, c.tensions_N) for c in m.configurations] == [
        ({"A": 2.0}, {"B": 0.5}),
        ({"A": 2.0}, {"B": 0.0}),
        ({"A": 1.0}, {"B": 0.0}),
    ]
    assert m.configuration.tolist() == [0, 1, 0, 2] and m.columns == ("B_tension_N", "A_pull_mm")
    columns, values = m.input_table()
    assert columns == ["B_tension_N", "A_pull_mm"] and values.tolist() == [[0.5, 2], [0, 2], [0.5, 2], [0, 1]]
    # no input column at all: one configuration, every cable free (or held by -d/-t)
    (tmp_path / "rest.csv").write_text("disk,x_mm,y_mm,z_mm\n9,0,0,180\n")
    rest = load_measured(tmp_path / "rest.csv", ["A", "B"])
    assert rest.configurations[0].pulls_mm == {} and rest.configuration.tolist() == [0]
    assert rest.with_held({"A": 3.0})[0].pulls_mm == {"A": 3.0}
    (tmp_path / "r.yaml").write_text(TWO)
    spec = cablebot.load(tmp_path / "r.yaml")
    assert compare(spec, rest, inputs=Inputs(held={"A": 0.0})).nominal.max_error_mm < 1e-9  # at rest
    with pytest.raises(InputError, match=r"rest\.csv: fit calibrates the pull law of the file's pulls"):
        compare(spec, rest, inputs=Inputs(held={"A": 3.0}), fit=True)  # a law of -d's pull: nothing to fit


HEAD = "disk,x_mm,y_mm,z_mm"
BROKEN = [
    (
        f"A_pull_mm,C_pull_mm,{HEAD}\n1,1,9,0,0,180\n",
        ":1: unknown column 'C_pull_mm': no cable named 'C' (cables: A, B)",
    ),
    (f"A_pul_mm,{HEAD}\n1,9,0,0,180\n", ":1: unknown column 'A_pul_mm'; did you mean 'A_pull_mm'?"),
    (
        f"A_pull_mm,A_tension_N,{HEAD}\n1,0.1,9,0,0,180\n",
        ":1: A_tension_N: cable A is both held at a pull (A_pull_mm) and pulled with a tension (A_tension_N)",
    ),
    ("A_pull_mm,disk,x_mm,y_mm\n1,9,0,0\n", ":1: missing column z_mm (the header needs disk,x_mm,y_mm,z_mm besides"),
    (f"A_pull_mm,{HEAD}\n1,9,0,,180\n", ":2: y_mm: '' is not a number"),
    (
        f"A_pull_mm,{HEAD},B_x_mm,B_y_mm\n1,9,0,0,180,1,2\n",
        ":1: give all three hole columns of cable B (B_x_mm, B_y_mm, B_z_mm)",
    ),
    (
        f"A_pull_mm,{HEAD},D_x_mm,D_y_mm\n1,9,0,0,180,1,2\n",
        ":1: unknown column 'D_x_mm' (a cable's holes are three columns",
    ),
    (f"A_pull_mm,{HEAD},D_x_mm,D_y_mm,D_z_mm\n1,9,0,0,180,1,2,3\n", ":1: unknown column 'D_x_mm': no cable named 'D'"),
    (f"pull_mm,{HEAD}\n1,9,0,0,180\n", ":1: pull_mm: this robot has cables A, B: name the cable pull_mm pulls"),
    (
        f"A_pull_mm,{HEAD},cable_x_mm,cable_y_mm,cable_z_mm\n1,9,0,0,180,1,2,3\n",
        ":1: cable_x_mm: this robot has cables A, B: whose holes",
    ),
    (f"A_pull_mm,B_tension_N,{HEAD}\n1,-0.5,9,0,0,180\n", ":2: B_tension_N: -0.5 is not a tension in newtons"),
    (
        f"A_pull_mm,B_tension_N,{HEAD}\n1,0.5,9,0,0,180\n1,2e9,9,0,0,180\n",
        ":3: B_tension_N: 2e9 is not a finite number within +-1e+09 N",
    ),
    (f"A_pull_mm,{HEAD}\n-2,9,0,0,180\n", ":2: A_pull_mm: -2 mm is negative: a cable can pull, not push"),
    (f"A_pull_mm,{HEAD}\n1,9.5,0,0,180\n", ":2: disk: 9.5 is not a disk index (a whole number)"),
]


@pytest.mark.parametrize("text,message", BROKEN)
def test_broken_files_of_the_new_forms(tmp_path, text, message):
    (tmp_path / "r.yaml").write_text(TWO)
    path = tmp_path / "m.csv"
    path.write_text(text)
    with pytest.raises(InputError) as info:
        load_measured(path, ["A", "B"])
    assert str(info.value).startswith(str(path) + message), str(info.value)
    r = CliRunner().invoke(app, ["compare", str(tmp_path / "r.yaml"), str(path), "-o", str(tmp_path / "out")])
    assert r.exit_code == 2 and message in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "out").exists()
