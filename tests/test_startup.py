"""What `cablebot solve` leaves out of its start-up, and what it must still print the same."""

import subprocess
import sys

from cablebot import Robot, max_pull, solve
from cablebot.kinematic.branch import branches
from cablebot.kinematic.forward import DEFAULT_OPTIONS

MIXED = "robot:\n  L0: 180\n  n: 9\n  a: 8\n  holes: 12\nrouting:\n  phi: [30, 30, 30, 30, 0, -30, -30, -30, -30]\n"


def test_a_solve_imports_neither_scipy_nor_the_rod_model(tmp_path):
    # nor numpy.ma (np.unique and np.setdiff1d import it), json, or the several-cables solver for a
    # file of one cable
    (tmp_path / "m.yaml").write_text(MIXED)
    code = (
        "import sys; from cablebot.cli import app\n"
        "try:\n    app(['solve', 'm.yaml', '-d', '15', '-o', 'p.csv'])\nexcept SystemExit:\n    pass\n"
        "print(sorted(m for m in ('cablebot.rod.model', 'cablebot.rod.mechanics', 'scipy', 'numpy.ma', 'json',"
        " 'cablebot.kinematic.cables') if m in sys.modules))"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert r.stdout.strip() == "[]", r.stderr
    assert "tip        x" in r.stderr and (tmp_path / "p.csv").exists()


def test_a_solve_traces_the_branch_only_as_far_as_its_pull():
    robot = Robot(L0=171, n=9, a=7.25, holes=12)  # a robot no other test traces (the traces are kept)
    routing = robot.routing([60, 60, 0, -60, -60, 60, 0, 0, -60])
    profile = solve(robot, routing, 5.0)
    traced = branches([1.0471975511965976, 0.0], robot.l0, robot.a, DEFAULT_OPTIONS, 1.0)
    assert all(b.end is None and b.r[-1] < 1 for b in traced)  # traced a little way, not to its end
    assert profile.max_pull_mm == max_pull(robot, routing) > 100  # asked for: traced to its end
    assert all(b.end is not None for b in traced)


def test_the_temporaries_prefix_is_the_names_sha256():
    import hashlib

    from cablebot.output.files import _temp_prefix

    for name in ("p.csv", "é" * 120, ""):
        assert _temp_prefix(name) == f".cablebot-{hashlib.sha256(name.encode()).hexdigest()[:12]}-"


def _tree(node):
    """A node tree as plain values, with every node's tag, style and place."""
    import yaml

    place = (node.start_mark.line, node.start_mark.column, node.end_mark.line, node.end_mark.column)
    if isinstance(node, yaml.ScalarNode):
        return node.tag, node.value, node.style, place
    if isinstance(node, yaml.SequenceNode):
        return node.tag, node.flow_style, place, [_tree(n) for n in node.value]
    return node.tag, node.flow_style, place, [(_tree(k), _tree(v)) for k, v in node.value]


def test_routing_files_are_composed_from_one_parse_as_pyyaml_composes_them(tmp_path):
    # the reader parses a file once (its depth check) and composes those events: the nodes and the
    # composer's errors are PyYAML's own (yaml.compose parses the text again)
    from pathlib import Path

    import yaml

    from cablebot.files.yaml_nodes import Reader, _Replay

    root = Path(__file__).resolve().parents[1]
    texts = [p.read_text() for p in sorted((root / "routings").glob("*.yaml"))]
    texts += [
        MIXED,
        "a: &x [1, {b: 'c', d: |\n    e\n}]\nf: *x\ng: !!str 2\n? [h]\n: ~\n",
        "x\n",
        "",
        "a: *missing\n",
        "a: 1\n---\nb: 2\n",
        "a: &x 1\nb: &x 2\n",
    ]
    reader = Reader(tmp_path / "x.yaml", "x.yaml")
    for text in texts:
        try:
            expected = yaml.compose(text, Loader=yaml.SafeLoader)
        except yaml.YAMLError as e:
            expected = str(e)
        try:
            got = _Replay(reader._events(text)).get_single_node()
        except yaml.YAMLError as e:
            got = str(e)
        if isinstance(expected, str) or expected is None:
            assert got == expected, text
        else:
            assert _tree(got) == _tree(expected), text
