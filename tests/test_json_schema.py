"""Every command's JSON document, and every run.json, against the schema in docs/json-schema.md
(issue 12 point 9); two runs give the same bytes outside ``timing``."""

import json
import math
import os
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

import cablebot
from cablebot import __version__
from cablebot.cli import app
from cablebot.output import SCHEMA_VERSION
from tests.marks import first_fast

DOC = Path(__file__).resolve().parents[1] / "docs" / "json-schema.md"
MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"
TWO = (
    "robot: {L0: 180, n: 9, a: 8, holes: 12}\ncables:\n  - name: A\n    start_hole: 0\n    phi: 0\n"
    "  - name: B\n    start_hole: 3\n    phi: 0\n"
)
MEASURED = (
    "pull_mm,disk,x_mm,y_mm,z_mm\n"
    + "".join(f"0,{k},0.1,0,{20 * k}\n" for k in range(10))
    + "".join(f"5,{k},{0.1 * k * k},{0.2 * k},{20 * k - 0.05 * k * k}\n" for k in range(10))
)


def schemas():
    """The JSON blocks of docs/json-schema.md, by the command in their info string."""
    found = {}
    for info, body in re.findall(r"```json (\{.*?\})\n(.*?)```", DOC.read_text(), re.S):
        tag = json.loads(info)
        found["defs" if tag.get("defs") else tag["command"]] = json.loads(body)
    return found


SCHEMAS = schemas()
TYPES = {"object": dict, "array": list, "string": str, "boolean": bool, "null": type(None)}


def check(value, schema, where="$"):
    """A small JSON Schema check (type, enum, required, properties, additionalProperties, items,
    minItems, maxItems, $ref): every failure names its place."""
    if "$ref" in schema:
        schema = SCHEMAS["defs"][schema["$ref"].rsplit("/", 1)[1]] | {k: v for k, v in schema.items() if k != "$ref"}
    if "enum" in schema:
        assert value in schema["enum"], f"{where}: {value!r} not in {schema['enum']}"
    if "type" in schema:
        kinds = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
        plain = not isinstance(value, bool)
        ok = any(
            (k == "number" and plain and isinstance(value, (int, float)) and math.isfinite(value))
            or (k == "integer" and plain and isinstance(value, int))
            or (k in TYPES and isinstance(value, TYPES[k]))
            for k in kinds
        )
        assert ok, f"{where}: {value!r:.60} is not {kinds}"
    if isinstance(value, dict):
        for key in schema.get("required", []):
            assert key in value, f"{where}: missing {key}"
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties", True)
        for key, item in value.items():
            if key in props:
                check(item, props[key], f"{where}.{key}")
            elif extra is False:
                raise AssertionError(f"{where}: {key} is not in the schema")
            elif isinstance(extra, dict):
                check(item, extra, f"{where}.{key}")
    if isinstance(value, list):
        assert len(value) >= schema.get("minItems", 0) and len(value) <= schema.get("maxItems", len(value)), where
        for i, item in enumerate(value):
            if "items" in schema:
                check(item, schema["items"], f"{where}[{i}]")


def check_document(doc, command):
    assert list(doc)[:3] == SCHEMAS["defs"]["head"]
    assert doc["schema_version"] == SCHEMA_VERSION and doc["cablebot_version"] == __version__
    schema = SCHEMAS[command]
    body = {k: v for k, v in doc.items() if k not in SCHEMAS["defs"]["head"]}
    check(body, schema)


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    work = tmp_path_factory.mktemp("schema")
    (work / "mixed.yaml").write_text(MIXED)
    (work / "two.yaml").write_text(TWO)
    (work / "rod.yaml").write_text(MIXED.replace("holes: 12\n", "holes: 12\n  E: 2000\n  backbone_diameter: 1.5\n"))
    (work / "m.csv").write_text(MEASURED)
    (work / "tol.yaml").write_text("tolerances:\n  pull_mm: 0.1\n")
    (work / "law.yaml").write_text(TWO + "    pull_scale: 0.9\n    pull_offset_mm: 0.5\n")  # on B
    (work / "robot.yaml").write_text("robot:\n  L0: 100\n  n: 4\n  a: 6\n  holes: 4\n")
    tips = [cablebot.load(work / "mixed.yaml").solve(p).tip for p in (5.0, 6.0)]
    (work / "path.csv").write_text(
        "tip_x_mm,tip_y_mm,tip_z_mm\n" + "".join(",".join(map(repr, map(float, t))) + "\n" for t in tips)
    )
    (work / "target.csv").write_text(
        "disk,x_mm,y_mm,z_mm\n" + "".join(f"{k},{k * 0.5},0,{25 * k - 0.1 * k}\n" for k in range(5))
    )
    return work


RUNS = {
    "solve, one cable": ("solve", ["mixed.yaml", "-d", 10, "-o", "p.csv"]),
    "solve, two cables": ("solve", ["two.yaml", "-d", "A=4", "-d", "B=2", "-o", "p2.csv"]),
    "solve, one of two cables free": ("solve", ["two.yaml", "-d", "A=4", "-o", "p3.csv"]),
    "solve, a cable with a pull law": ("solve", ["law.yaml", "-d", "A=4", "-d", "B=2", "-o", "p5.csv"]),
    "info, a cable with a pull law": ("info", ["law.yaml"]),
    "solve, the rod": ("solve", ["rod.yaml", "-d", 5, "--model", "mechanics", "--elements", 4, "-o", "p4.csv"]),
    "info, one cable": ("info", ["mixed.yaml"]),
    "info, two cables": ("info", ["two.yaml"]),
    "compare": ("compare", ["mixed.yaml", "m.csv", "-o", "c1", "--panels", "xz"]),  # (the 3D view: its time)
    "compare --fit --register": (
        "compare",
        ["mixed.yaml", "m.csv", "--fit", "--register", "-o", "c2", "--panels", "xz"],
    ),
    "reach": ("reach", ["mixed.yaml", "--tip", 30, 70, 150, "-o", "r.csv"]),
    "reach, the rod": (
        "reach",
        ["rod.yaml", "--tip", 30, 70, 150, "--model", "mechanics", "--elements", 2, "-o", "r2.csv"],
    ),
    "track": ("track", ["mixed.yaml", "path.csv", "-o", "t"]),
    "design --tip": ("design", ["robot.yaml", "--tip", 5, 3, 95, "--top", 2, "-o", "d1"]),
    "design --target": ("design", ["robot.yaml", "--target", "target.csv", "--top", 1, "-o", "d2"]),
    "contrast": ("contrast", ["mixed.yaml", "-d", 5, "--elements", 4, "-o", "k"]),
    "tolerance": ("tolerance", ["mixed.yaml", "-d", 5, "--tolerances", "tol.yaml", "--samples", 40, "-o", "t"]),
    "workspace": (
        "workspace",
        ["mixed.yaml", "--cables", "cable", "--max-pull", "cable=8", "--samples", 20, "-o", "w"],
    ),
}


def run_json(work, command, args):
    cwd = os.getcwd()
    os.chdir(work)
    try:
        r = CliRunner().invoke(app, [command, *map(str, args), "--json"])
    finally:
        os.chdir(cwd)
    assert r.exit_code == 0, r.stderr
    return r.stdout


@pytest.mark.parametrize("case", sorted(RUNS))
def test_every_document_follows_the_schema(work, case):
    command, args = RUNS[case]
    doc = json.loads(run_json(work, command, args))
    assert doc["command"] == command
    check_document(doc, command)


#: Runs made twice: outside ``timing`` the two documents must be the same bytes (the cheap one
#: in the fast set; the fit, the design search and the tolerance study in the slow one).
REPEATED = ("solve, one cable", "compare --fit --register", "design --tip", "tolerance")


@pytest.mark.parametrize("case", first_fast(REPEATED))
def test_a_document_repeats_byte_for_byte(work, case):
    command, args = RUNS[case]
    first, second = (json.loads(run_json(work, command, args)) for _ in range(2))
    assert set(first.pop("timing", {})) == set(second.pop("timing", {}))
    assert json.dumps(first) == json.dumps(second)


def test_the_check_can_fail(work):
    doc = json.loads(run_json(work, "reach", ["mixed.yaml", "--tip", 30, 70, 150, "-o", "r.csv"]))
    check_document(doc, "reach")
    for broken in (
        doc | {"extra": 1},
        doc | {"pull_mm": True},
        doc | {"tip_mm": [1, 2]},
        {k: v for k, v in doc.items() if k != "distance_mm"},
        doc | {"max_pull_mm": math.inf},
    ):
        with pytest.raises(AssertionError):
            check_document(broken, "reach")


def test_one_cable_is_named_cable_and_every_model_has_the_same_cable_keys(work):
    one = json.loads(run_json(work, "solve", ["mixed.yaml", "-d", 10, "-o", "p.csv"]))
    rod = json.loads(
        run_json(work, "solve", ["rod.yaml", "-d", 5, "--model", "mechanics", "--elements", 4, "-o", "p4.csv"])
    )
    two = json.loads(run_json(work, "solve", ["two.yaml", "-d", "A=4", "-o", "p3.csv"]))
    assert list(one["cables"]) == ["cable"] and list(rod["cables"]) == ["cable"] and list(two["cables"]) == ["A", "B"]
    keys = set(one["cables"]["cable"])
    assert set(rod["cables"]["cable"]) == keys == set(two["cables"]["A"]) == set(two["cables"]["B"])
    assert set(one) == set(rod) == set(two)
    assert two["cables"]["B"]["pull_mm"] is None and two["cables"]["A"]["pull_mm"] == 4
    assert rod["cables"]["cable"]["tension_N"] > 0 and one["cables"]["cable"]["tension_N"] is None


def _folder_of(args: list) -> object:
    """The -o argument of a command line (None without one)."""
    return args[args.index("-o") + 1] if "-o" in args else None


def test_every_output_folder_has_a_run_json(work):
    import hashlib

    for folder, inputs in (("c2", ["mixed.yaml", "m.csv"]), ("d1", ["robot.yaml"]), ("k", ["mixed.yaml"])):
        if not (work / folder / "run.json").exists():  # its run is another test's (another worker's)
            command, args = next(RUNS[case] for case in sorted(RUNS) if _folder_of(RUNS[case][1]) == folder)
            run_json(work, command, args)
        doc = json.loads((work / folder / "run.json").read_text())
        check_document(doc, "run")
        assert [Path(f["path"]).name for f in doc["inputs"].values()] == inputs
        for f in doc["inputs"].values():
            assert f["sha256"] == hashlib.sha256((work / f["path"]).read_bytes()).hexdigest()
    r = CliRunner().invoke(
        app, ["sweep", str(work / "mixed.yaml"), "--start", 0, "--stop", 2, "--step", 1, "-o", str(work / "sw")]
    )
    assert r.exit_code == 0
    doc = json.loads((work / "sw" / "run.json").read_text())
    check_document(doc, "run")
    assert doc["command"] == "sweep" and doc["options"]["step"] == 1 and doc["model"] == "kinematic"


def test_run_json_options_are_in_the_command_s_order_whatever_the_order_typed(tmp_path):
    """run.json's options as they were under Typer: the command's order of parameters, not the
    order on the command line (so two runs of one command compare line by line), a repeatable
    option not given null and one given a list."""
    routing = tmp_path / "mixed.yaml"
    routing.write_text(MIXED)
    r = CliRunner().invoke(
        app, ["sweep", "-o", str(tmp_path / "sw"), "--num", "2", "--stop", "2", str(routing), "--start", "0"]
    )
    assert r.exit_code == 0, r.output
    options = json.loads((tmp_path / "sw" / "run.json").read_text())["options"]
    assert list(options) == [
        "routing_file", "start", "stop", "step", "num", "cable", "pull", "output", "fmt", "plot", "figure",
        "animate", "frames", "model", "elements", "max_iterations", "size", "dpi", "view", "no_disks",
        "no_holes", "panels", "title", "no_title", "height", "tension", "friction", "unloading", "back",
        "workers", "scheduler", "inputs",
    ]  # fmt: skip
    assert options["pull"] is None and options["tension"] is None and options["view"] is None
    two = Path(__file__).parents[1] / "routings" / "two_cables.yaml"
    args = ["--cable", "A", "-d", "B=1", "--stop", "1", "--num", "2", "--start", "0", "-o", str(tmp_path / "t")]
    r = CliRunner().invoke(app, ["sweep", str(two), *args])
    assert r.exit_code == 0, r.output
    options = json.loads((tmp_path / "t" / "run.json").read_text())["options"]
    assert options["pull"] == ["B=1"] and options["tension"] is None
