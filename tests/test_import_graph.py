"""tools/import_graph.py: the package graph read with ast, and the cycles in it."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from typing import Any

TOOL = Path(__file__).resolve().parents[1] / "tools" / "import_graph.py"


def _tool() -> Any:
    spec = importlib.util.spec_from_file_location("import_graph", TOOL)
    assert spec is not None
    assert spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_cycles_are_found_and_only_cycles() -> None:
    tool = _tool()
    graph = {
        "a": {"b": False},
        "b": {"c": False},
        "c": {"a": True},
        "d": {"a": False},
        "e": {},
    }
    assert tool.cycles(graph) == [["a", "b", "c"]]
    assert tool.cycles({"a": {"b": False}, "b": {}}) == []


def test_the_package_graph_of_the_tree_has_no_cycle() -> None:
    tool = _tool()
    graph = tool.package_graph()
    assert "station" in graph["cli"]
    assert graph["ui"]["scripts"] is True  # only imported for type checking
    assert "sim" not in graph["radio"]
    assert tool.cycles(graph) == []
