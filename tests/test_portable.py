"""cablebot's source runs on any platform and Python release: no ctypes, no private module (a
name starting with ``_``: CPython's C parts such as ``_signal``, or a library's internals)."""

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "cablebot"
#: What is left, and why (nothing: the app's group knows Click's exceptions by class name).
KNOWN: dict[str, list[str]] = {}


def private_or_ctypes(tree: ast.AST) -> list[str]:
    """The imports of a module's tree that name ctypes or a private module (any dotted part)."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            modules = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module != "__future__":
            # from a library, a private name may be a module too (``from typer import _click``)
            modules = [node.module or ""] + [f"{node.module}.{alias.name}" for alias in node.names]
        else:
            continue
        for module in modules:
            parts = module.split(".")
            if parts[0] == "ctypes" or any(p.startswith("_") for p in parts):
                found.append(f"line {node.lineno}: {module}")
    return found


def test_the_scan_finds_what_it_refuses():
    code = "import ctypes\nimport _signal\nfrom _sha2 import sha256\nfrom typer import _click\nimport os.path\n"
    found = private_or_ctypes(ast.parse(code))
    assert found == [
        "line 1: ctypes",
        "line 2: _signal",
        "line 3: _sha2",
        "line 3: _sha2.sha256",
        "line 4: typer._click",
    ]
    assert private_or_ctypes(ast.parse("from __future__ import annotations\nfrom .files import _temp_prefix\n")) == []


def test_no_ctypes_and_no_private_module_in_the_package():
    found = {
        str(path.relative_to(PACKAGE)): hits
        for path in sorted(PACKAGE.rglob("*.py"))
        if (hits := private_or_ctypes(ast.parse(path.read_text(encoding="utf-8"))))
    }
    assert found == KNOWN
