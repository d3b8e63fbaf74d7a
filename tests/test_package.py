"""The package as a user installs it: its public names, its lazy exports as type checkers see them,
its metadata and files."""

from __future__ import annotations

import ast
import inspect
import re
import subprocess
import sys
import textwrap
import tomllib
import zipfile
from pathlib import Path

import pytest

import cablebot
import cablebot.errors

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
    code = (
        "import sys, cablebot; heavy = [m for m in ('scipy', 'matplotlib', 'cablebot.kinematic.cables', "
        "'cablebot.rod.mechanics') if m in sys.modules]; print(heavy)"
    )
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
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(ROOT)],
        check=True,
        capture_output=True,
    )
    (wheel,) = tmp_path.glob("cablebot-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    assert "cablebot/py.typed" in names
    for routing in (ROOT / "routings").glob("*.yaml"):
        assert f"cablebot/examples/{routing.name}" in names, routing.name


@pytest.mark.slow
def test_the_package_type_checks_clean():
    """mypy on the public API as a user calls it (tests/typecheck_api.py) and on the whole package
    (.ci/run does the same), so that a type error shows in the test run before it reaches CI."""
    pytest.importorskip("mypy", reason="mypy is not installed: pip install -e '.[dev]'")
    for args in ([], ["cablebot"]):  # the public API, then every module of the package
        r = subprocess.run([sys.executable, "-m", "mypy", *args], cwd=ROOT, capture_output=True, text=True)
        assert r.returncode == 0, r.stdout[-3000:]


def test_the_docs_name_only_tests_that_exist():
    """docs/*.md say which test checks what: every test they name is in tests/."""
    sources = "\n".join(p.read_text() for p in (ROOT / "tests").glob("test_*.py"))
    files = {p.stem for p in (ROOT / "tests").glob("test_*.py")}
    for doc in (ROOT / "docs").glob("*.md"):
        for name in set(re.findall(r"\btest_\w+", doc.read_text())) - files:
            assert re.search(rf"def {name}\b", sources), f"{doc.name} names {name}, which no test file defines"


def _public_functions():
    """Every public function and method of the package: defined in a cablebot module under a name
    without a leading underscore (in a module and class without one), the CLI's commands excepted
    (their docstrings are their --help). Properties are checked for a docstring only."""
    import importlib
    import pkgutil

    from cablebot.cli import app

    commands = {c.callback for c in app.commands.values()}
    found = pkgutil.walk_packages(cablebot.__path__, "cablebot.")
    modules = [cablebot] + [importlib.import_module(m.name) for m in found if not m.name.endswith("__main__")]
    for module in modules:
        if any(part.startswith("_") for part in module.__name__.split(".")[1:]):
            continue
        for name, value in vars(module).items():
            if name.startswith("_") or getattr(value, "__module__", None) != module.__name__:
                continue
            if inspect.isfunction(value) and value.__name__ == name and value not in commands:
                yield f"{module.__name__}.{name}", value
            elif inspect.isclass(value):
                for attr, member in vars(value).items():
                    if attr.startswith("_"):
                        continue
                    member = getattr(member, "__func__", member)  # staticmethod, classmethod
                    if isinstance(member, property) or (
                        inspect.isfunction(member) and member.__qualname__ == f"{value.__qualname__}.{attr}"
                    ):
                        yield f"{module.__name__}.{name}.{attr}", member


def _returns_nothing(function) -> bool:
    return inspect.signature(function).return_annotation in (None, "None")


@pytest.mark.parametrize("name,function", list(_public_functions()))
def test_every_public_function_has_a_numpy_style_docstring(name, function):
    """A summary line; Parameters describing every parameter; Returns (or Yields) unless it
    returns None; Raises naming every cablebot error it raises itself."""
    if isinstance(function, property):
        assert (function.__doc__ or "").strip(), f"{name}: property without a docstring"
        return
    doc = inspect.getdoc(function) or ""
    assert doc and doc.splitlines()[0].strip(), f"{name}: no summary line"
    parameters = [p for p in inspect.signature(function).parameters if p not in ("self", "cls")]
    if parameters:
        assert "Parameters\n----------" in doc, f"{name}: no Parameters section"
        for parameter in parameters:
            assert re.search(rf"^\**{parameter}\b|, \**{parameter}\b", doc, re.M), f"{name}: {parameter} not described"
    if not _returns_nothing(function):
        assert "Returns\n-------" in doc or "Yields\n------" in doc, f"{name}: no Returns section"
    source = textwrap.dedent(inspect.getsource(function))
    raised = set(re.findall(r"raise (\w*Error)\(", source)) & set(_CABLEBOT_ERRORS)
    if raised:
        raises = doc.partition("Raises\n------")[2]
        assert raises, f"{name}: raises {', '.join(sorted(raised))} but has no Raises section"
        for error in raised:
            assert re.search(rf"\b{error}\b", raises), f"{name}: {error} not in Raises"


_CABLEBOT_ERRORS = [name for name in dir(cablebot.errors) if name.endswith("Error")] + ["ConflictingPullsError"]
