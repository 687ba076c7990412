"""No user-facing message names an internal identifier (``KEY_HELP``, ``_MAX_ROWS`` …).

Every string written into an error, an alert, a warning or a printed line is scanned for a
constant-style name (capitals with an underscore); the user cannot look those up. State names
(``GROUNDED``) and units have no underscore and pass.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "swarmctl"
_INTERNAL = re.compile(r"\b_?[A-Z][A-Z0-9]*_[A-Z0-9_]+\b")
#: Calls whose string arguments reach the user.
_SINKS = frozenset({"error", "alert", "warning", "print", "note", "write", "info"})


def _texts(node: ast.AST) -> list[str]:
    return [
        part.value
        for part in ast.walk(node)
        if isinstance(part, ast.Constant) and isinstance(part.value, str)
    ]


def _messages(tree: ast.Module) -> list[tuple[int, str]]:
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Raise) and node.exc is not None:
            found += [(node.lineno, text) for text in _texts(node.exc)]
        elif isinstance(node, ast.Call):
            func = node.func
            name = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
            if name in _SINKS or name.endswith("Error"):
                for argument in node.args:
                    found += [(node.lineno, text) for text in _texts(argument)]
    return found


MODULES = sorted(SRC.rglob("*.py"))


@pytest.mark.parametrize("path", MODULES, ids=[str(p.relative_to(SRC)) for p in MODULES])
def test_no_internal_names_in_messages(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    bad = [f"line {line}: {text!r}" for line, text in _messages(tree) if _INTERNAL.search(text)]
    assert not bad, f"{path.relative_to(SRC)} shows internal names to the user: {bad}"
