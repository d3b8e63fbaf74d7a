"""The package as a user installs it: its public names, its lazy exports as type checkers see them,
its metadata and files."""

from __future__ import annotations

import ast
import inspect
import re
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

import cablebot

ROOT = Path(__file__).parents[1]


def test_every_public_name_resolves():
    for name in cablebot.__all__:
        assert getattr(cablebot, name) is not None, name
    with pytest.raises(AttributeError):
        cablebot.not_a_name  # noqa: B018


def test_type_checkers_see_exactly_the_lazy_exports():
    tree = ast.parse((ROOT / "cablebot" / "__init__.py").read_text())
    checked = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            for imp in node.body:
                assert isinstance(imp, ast.ImportFrom)
                checked |= {alias.name: imp.module for alias in imp.names}
    assert checked == cablebot._LAZY
    assert set(checked) <= set(cablebot.__all__)


def test_importing_cablebot_stays_lean():
    code = ("import sys, cablebot; heavy = [m for m in ('scipy', 'matplotlib', 'cablebot.cables', "
            "'cablebot.mechanics') if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_metadata_declares_what_the_repository_holds():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "MIT" and (ROOT / "LICENSE").read_text().startswith("MIT License")
    assert "Typing :: Typed" in project["classifiers"] and (ROOT / "cablebot" / "py.typed").exists()
    assert f"## [{cablebot.__version__}]" in (ROOT / "CHANGELOG.md").read_text()
    assert f"version: {cablebot.__version__}" in (ROOT / "CITATION.cff").read_text()


@pytest.mark.slow
def test_the_wheel_ships_the_examples_and_py_typed(tmp_path):
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(ROOT)],
                   check=True, capture_output=True)
    (wheel,) = tmp_path.glob("cablebot-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "cablebot/py.typed" in names
    for routing in (ROOT / "routings").glob("*.yaml"):
        assert f"cablebot/examples/{routing.name}" in names, routing.name


def test_the_package_type_checks_clean():
    """mypy on the public API as a user calls it (tests/typecheck_api.py; .ci/run does the same),
    so that a type error there shows in the test run before it reaches CI."""
    pytest.importorskip("mypy", reason="mypy is not installed: pip install -e '.[dev]'")
    r = subprocess.run([sys.executable, "-m", "mypy"], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0, r.stdout[-3000:]


def test_the_docs_name_only_tests_that_exist():
    """docs/*.md say which test checks what: every test they name is in tests/."""
    sources = "\n".join(p.read_text() for p in (ROOT / "tests").glob("test_*.py"))
    files = {p.stem for p in (ROOT / "tests").glob("test_*.py")}
    for doc in (ROOT / "docs").glob("*.md"):
        for name in set(re.findall(r"\btest_\w+", doc.read_text())) - files:
            assert re.search(rf"def {name}\b", sources), f"{doc.name} names {name}, which no test file defines"


def _public_functions():
    from cablebot import examples, routing_file

    for name in cablebot.__all__:
        value = getattr(cablebot, name)
        if inspect.isfunction(value):
            yield name, value
    yield "Robot.routing", cablebot.Robot.routing
    for name in ("for_robot", "check", "mirrored"):
        yield f"Routing.{name}", getattr(cablebot.Routing, name)
    for module, names in ((routing_file, ("load_routing_file", "load_robot_file", "routing_file_text")),
                          (examples, ("example_names", "example_path", "starter_text"))):
        for name in names:
            yield f"{module.__name__}.{name}", getattr(module, name)


@pytest.mark.parametrize("name,function", list(_public_functions()))
def test_the_public_api_has_numpy_style_docstrings(name, function):
    doc = inspect.getdoc(function) or ""
    parameters = [p for p in inspect.signature(function).parameters if p not in ("self", "cls")]
    if parameters:
        assert "Parameters\n----------" in doc, name
        for parameter in parameters:
            assert re.search(rf"^{parameter}\b|, {parameter}\b", doc, re.M), f"{name}: {parameter} not described"
    assert "Returns\n-------" in doc or "Raises\n------" in doc, name
