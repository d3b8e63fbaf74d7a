"""The tests' environment is set in one place (tests/conftest.py, audit T7): no test module
changes os.environ for the rest of the session, whichever order the modules run in."""

import ast
import os
from pathlib import Path

HERE = Path(__file__).parent


def _environ_writes(tree: ast.AST) -> list[int]:
    """Lines that write os.environ: ``os.environ[k] = v``, ``del os.environ[k]`` and its mutating methods."""

    def is_environ(node):
        return isinstance(node, ast.Attribute) and node.attr == "environ" and getattr(node.value, "id", "") == "os"

    lines = []
    for node in ast.walk(tree):
        targets = (
            node.targets
            if isinstance(node, ast.Assign | ast.Delete)
            else [node.target]
            if isinstance(node, ast.AugAssign)
            else []
        )
        if any(isinstance(t, ast.Subscript) and is_environ(t.value) for t in targets):
            lines.append(node.lineno)
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute)
            and is_environ(node.func.value)
            and node.func.attr in ("update", "setdefault", "pop", "popitem", "clear")
        ):
            lines.append(node.lineno)
        if isinstance(node, ast.Call) and getattr(node.func, "attr", "") in ("putenv", "unsetenv"):
            lines.append(node.lineno)
    return lines


def test_no_test_module_writes_the_environment_itself():
    found = {
        path.name: lines
        for path in sorted(HERE.glob("*.py"))
        if path.name != "conftest.py"
        if (lines := _environ_writes(ast.parse(path.read_text())))
    }
    assert found == {}, "use monkeypatch.setenv, or tests/conftest.py for the whole session"


def test_the_session_environment_is_in_effect():
    assert "FORCE_COLOR" not in os.environ
