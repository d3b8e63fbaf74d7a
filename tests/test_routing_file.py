"""Every broken routing file in tests/data/ and the exact error it must give."""

from dataclasses import replace
from pathlib import Path

import pytest

from cablebot import InputError
from cablebot.files.routing_file import load_routing_file

DATA = Path(__file__).parent / "data"
OK = Path(__file__).parent / "data_ok"

BROKEN = {
    "yaml_syntax.yaml": ":2: not valid YAML: expected ',' or ']'",
    "empty.yaml": ":1: the file is empty (expected robot: and routing:)",
    "only_comment.yaml": ":1: the file is empty",
    "top_is_list.yaml": ":1: expected a mapping of keys (robot, routing, cables, loads, name, description), got a list",
    "missing_robot.yaml": ":1: robot: missing (a routing file needs robot: and routing:)",
    "missing_routing.yaml": ":1: routing: missing (a routing file needs robot: and routing:, or cables:)",
    "unknown_top_key.yaml": ":6: rooting: unknown key 'rooting'; did you mean 'routing'?",
    "unknown_robot_key.yaml": ":5: robot.holse: unknown key 'holse'; did you mean 'holes'?",
    "routing_unknown_key.yaml": ":7: routing.angle: unknown key 'angle'; did you mean 'phi'?",
    "duplicate_key.yaml": ":5: robot.a: repeated key (first given on line 4)",
    "not_a_number.yaml": ":4: robot.a: 'eight' is not a number",
    "quoted_number.yaml": ":4: robot.a: '8' is not a number",
    "full_width_digits.yaml": ":4: robot.a: '\uff18' is not a number",  # float() reads it as 8
    "nan_value.yaml": ":2: robot.L0: .nan is not a finite number",
    "infinite_value.yaml": ":4: robot.a: .inf is not a finite number",
    "negative_length.yaml": ":2: robot.L0: -180 is not positive (a length in mm, > 0)",
    "zero_radius.yaml": ":4: robot.a: 0 is not positive",
    "fractional_n.yaml": ":3: robot.n: 9.5 is not a positive integer",
    "negative_holes.yaml": ":5: robot.holes: -12 is not a positive integer",
    "missing_holes.yaml": ":1: robot: missing holes (a robot needs L0, n, a, holes)",
    "disk_radius_inside_holes.yaml": ":6: robot.disk_radius: 6 mm does not reach the holes (must exceed a = 8 mm)",
    "phi_count.yaml": ":7: routing.phi: 8 angles given, the robot has n = 9 segments (give 9 angles, or one for all)",
    "phi_off_hole.yaml": ":10: routing.phi[2]: 25 is not on a hole (holes are every 30 degrees; nearest 30)",
    "phi_half_turn.yaml": ":7: routing.phi[2]: 180 is not within (-180, 180) degrees",
    "phi_not_a_number.yaml": ":7: routing.phi[4]: 'yes' is not a number",
    "routing_not_mapping.yaml": (
        ":6: routing: expected a mapping of keys (phi, friction, pull_scale, pull_offset_mm), got '30'"
    ),
    "pull_scale_zero.yaml": ":8: routing.pull_scale: 0 is not a pull scale (a finite number above 0)",
    "pull_offset_infinite.yaml": ":8: routing.pull_offset_mm: .inf is not a finite number",
    "robot_path_missing.yaml": ":1: robot: robot file 'nowhere.yaml' does not exist",
    # several cables
    "cables_both.yaml": ":4: cables: give routing: (one cable) or cables:, not both",
    "cables_repeated_name.yaml": ":6: cables[1].name: 'A' is used twice (also cables[0])",
    "cables_bad_name.yaml": ":6: cables[1].name: 'B c' is not a cable name (letters, digits, _ and -)",
    "cables_bad_start.yaml": ":4: cables[0].start_hole: 12 is not a hole of disk 0 (0 to 11)",
    "cables_same_hole.yaml": ":6: cables: cables 'A' and 'B' both pass through hole 0 of disk 1",
    "cables_off_hole.yaml": ":5: cables[0].phi[8]: 45 is not on a hole",
    "cables_missing_start.yaml": ":3: cables[0]: missing start_hole",
    "cables_empty_list.yaml": ":2: cables: expected a list of cables",
    "cables_negative_pull_scale.yaml": (
        ":13: cables[1].pull_scale: -0.5 is not a pull scale (a finite number above 0)"
    ),
    "cables_pull_offset_text.yaml": ":10: cables[0].pull_offset_mm: 'slack' is not a number",
}


def test_every_broken_file_has_a_case():
    assert sorted(p.name for p in DATA.glob("*.yaml")) == sorted(BROKEN)


@pytest.mark.parametrize("name", sorted(BROKEN))
def test_broken_file_gives_its_error(name):
    path = DATA / name
    with pytest.raises(InputError) as info:
        load_routing_file(path)
    message = str(info.value)
    assert message.startswith(str(path) + BROKEN[name]), message
    assert "\n" not in message


def test_missing_file():
    with pytest.raises(InputError, match=r"^nowhere\.yaml: no such file$"):
        load_routing_file("nowhere.yaml")


def test_yaml_1_1_number_forms_are_read_as_written():
    spec = load_routing_file(OK / "yaml11_numbers.yaml")
    # 1.8e2 is a number (not the string PyYAML makes of it), 011 is eleven (not octal 9)
    assert (spec.robot.L0, spec.robot.n, spec.robot.a) == (180.0, 11, 8.0)
    assert spec.routing.phi_deg == (30.0,) * 11


def test_robot_given_by_path_relative_to_the_routing_file():
    spec = load_routing_file(OK / "robot_by_path.yaml")
    assert (spec.robot.L0, spec.robot.n, spec.robot.a, spec.robot.holes) == (180.0, 9, 8.0, 12)
    assert spec.robot.disk_thickness == 2.0 and spec.name == "shared robot"


ROUTINGS = [
    p for p in sorted((Path(__file__).parents[1] / "routings").glob("*.yaml")) if p.name != "paper_robot.yaml"
]  # the robot the others share


@pytest.mark.parametrize("path", ROUTINGS, ids=lambda p: p.name)
def test_shipped_routing_files_load(path):
    spec = load_routing_file(path)
    assert spec.robot.n == len(spec.routing.phi_deg)


def test_a_robot_file_that_points_further_is_refused(tmp_path):
    (tmp_path / "r.yaml").write_text(f"robot: {OK / 'robot_is_a_path.yaml'}\nrouting:\n  phi: 0\n")
    with pytest.raises(InputError, match=r"robot_is_a_path.yaml:1: robot: a robot file holds the robot: mapping"):
        load_routing_file(tmp_path / "r.yaml")


#: Words YAML 1.1 resolves to booleans, null or numbers; the cable names among them are valid names.
YAML_WORDS = ["yes", "no", "on", "off", "null", "Null", "NO", "True", "y", "1e3", "0x1F", "017", "1_000"]
#: Texts that are names of a routing or its description only (a cable name is letters, digits, _, -).
YAML_TEXTS = ["~", ".inf", "12:30", "a: b", "# x", "- x", "'q'", " a ", "", "é", "line\u2028break", "2026-12-24"]
#: Past U+FFFF (JSON's surrogate pair would read back as two lone surrogates).
YAML_TEXTS += ["robot \U0001f916", "\U0001d11e clef"]


@pytest.mark.parametrize("word", YAML_WORDS + YAML_TEXTS)
def test_written_names_read_back_as_text_by_any_yaml_reader(tmp_path, word):
    import yaml

    from cablebot.files.routing_file import routing_file_text

    spec = load_routing_file(DATA.parents[1] / "routings" / "two_cables.yaml")
    cables = spec.cables
    if word in YAML_WORDS:  # as a cable's name too (and a second name, the first with a suffix)
        cables = tuple(replace(c, name=word + "_2" * i) for i, c in enumerate(cables))
    text = routing_file_text(spec.robot, cables, word, [f"from {word}"], description=word)
    (tmp_path / "w.yaml").write_text(text, encoding="utf-8")
    again = load_routing_file(tmp_path / "w.yaml")
    assert (again.name, again.description, again.names) == (word, word, [c.name for c in cables])
    # PyYAML's safe_load (YAML 1.1: `yes` is True, `null` None, `1e3` a float) reads the same text
    plain = yaml.safe_load(text)
    assert (plain["name"], plain["description"]) == (word, word)
    assert [c["name"] for c in plain["cables"]] == [c.name for c in cables]


@pytest.mark.parametrize("word", ["y", "Y", "n", "N"])
def test_the_yaml_spec_one_letter_booleans_are_quoted(word):
    # YAML 1.1's spec (and readers that follow it, unlike PyYAML) reads a plain y or n as a boolean
    from cablebot.files.yaml_nodes import yaml_text

    assert yaml_text(word) == f'"{word}"'


def test_a_header_line_holding_a_line_break_stays_a_comment(tmp_path):
    from cablebot.files.routing_file import routing_file_text

    spec = load_routing_file(DATA.parents[1] / "routings" / "two_cables.yaml")
    for brk in ("\n", "\r\n", "\u2028", "\x85"):  # a file name in a header can hold any of them
        text = routing_file_text(spec.robot, spec.cables, "x", [f"from a{brk}loads: 3"])
        (tmp_path / "h.yaml").write_text(text, encoding="utf-8")
        assert load_routing_file(tmp_path / "h.yaml").cables == spec.cables
