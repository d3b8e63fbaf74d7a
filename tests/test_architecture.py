"""The package's import graph, read from the source with ``ast``: no import cycle (counting the
imports inside functions and under TYPE_CHECKING), no private name (``_x``) imported from another
module, and every package's ``__init__.py`` saying what it holds."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent / "cablebot"


def modules(root: Path) -> dict[str, Path]:
    """Every module of the package under ``root``, by dotted name (a package by its own name)."""
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def imports(name: str, path: Path, known: dict) -> list[tuple[str, str | None, int]]:
    """(module imported, name taken from it or None, line) for every import of the package in a module.

    ``from .x import y`` takes y from x, unless x.y is itself a module (then that module is
    imported); relative imports are resolved against the module's package.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    top = name.partition(".")[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, None, node.lineno) for a in node.names if a.name.partition(".")[0] == top]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.partition(".")[0] != top:
                continue
            for alias in node.names:
                full = f"{target}.{alias.name}"
                out.append((full, None, node.lineno) if full in known else (target, alias.name, node.lineno))
    return out


def graph(root: Path):
    """The modules' edges and the private names each takes from another module."""
    known = modules(root)
    edges: dict[str, set[str]] = {m: set() for m in known}
    private = []
    for name, path in known.items():
        for target, taken, line in imports(name, path, known):
            if target != name and target in known:
                edges[name].add(target)
            if taken is not None and taken.startswith("_") and not taken.startswith("__") and target != name:
                private.append(f"{path.relative_to(root.parent)}:{line}: {taken} from {target}")
    return known, edges, private


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), and modules importing themselves."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def test_no_import_cycle():
    _, edges, _ = graph(ROOT)
    assert cycles(edges) == []


def test_no_private_name_is_imported_from_another_module():
    _, _, private = graph(ROOT)
    assert private == []


def test_every_package_says_what_it_holds():
    bare = []
    for init in sorted(ROOT.rglob("__init__.py")):
        doc = ast.get_docstring(ast.parse(init.read_text(encoding="utf-8")))
        if not doc or len(doc.split()) < 4:
            bare.append(str(init.relative_to(ROOT.parent)))
    assert bare == []


def test_the_graph_is_read_from_every_kind_of_import():
    """The package's own imports as the graph sees them: relative, absolute and inside functions."""
    known, edges, _ = graph(ROOT)
    assert len(known) > 40 and sum(map(len, edges.values())) > 100
    assert "cablebot.kinematic.branch" in edges["cablebot.kinematic.shapes"]  # relative, module level
    assert "cablebot.kinematic.forward" in edges["cablebot.cli.shape"]  # relative, inside a function


@pytest.fixture
def fake(tmp_path):
    """A small package written to tmp_path: p/a.py, p/b.py, p/sub/c.py; returns a writer."""

    def write(files: dict[str, str]) -> Path:
        for rel, text in files.items():
            path = tmp_path / "p" / rel
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text)
        return tmp_path / "p"

    return write


BASE = {
    "__init__.py": '"""A test package of three modules."""\n',
    "sub/__init__.py": '"""A sub-package for the test."""\n',
}


@pytest.mark.parametrize(
    "files, cycle",
    [
        ({"a.py": "from .b import f\n", "b.py": "def f():\n    from .a import g\n"}, ["p.a", "p.b"]),
        ({"a.py": "import p.sub.c\n", "b.py": "", "sub/c.py": "from .. import a\n"}, ["p.a", "p.sub.c"]),
        (
            {
                "a.py": "from p.b import x\n",
                "b.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .sub.c import y\n",
                "sub/c.py": "from ..a import z\n",
            },
            ["p.a", "p.b", "p.sub.c"],
        ),
        ({"a.py": "from .b import f\n", "b.py": "from .sub import c\n", "sub/c.py": "import os\n"}, None),
    ],
    ids=["inside a function", "absolute and parent", "three through TYPE_CHECKING", "no cycle"],
)
def test_a_cycle_is_found(fake, files, cycle):
    _, edges, _ = graph(fake(BASE | files))
    assert cycles(edges) == ([cycle] if cycle else [])


def test_a_private_import_is_found(fake):
    root = fake(BASE | {"a.py": "def _f():\n    pass\n", "b.py": "def g():\n    from .a import _f\n"})
    _, _, private = graph(root)
    assert private == ["p/b.py:2: _f from p.a"]
    root = fake(BASE | {"b.py": "from .a import __doc__, f\n"})  # dunders and public names pass
    assert graph(root)[2] == []
