"""tools/import_graph.py: the package graph read with ast, and the cycles in it."""

from __future__ import annotations

from tests.tool_scripts import TOOLS, load_tool

TOOL = TOOLS / "import_graph.py"


def test_cycles_are_found_and_only_cycles() -> None:
    tool = load_tool(TOOL)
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
    tool = load_tool(TOOL)
    graph = tool.package_graph()
    assert "station" in graph["cli"]
    assert graph["ui"]["scripts"] is True  # only imported for type checking
    assert "sim" not in graph["radio"]
    assert tool.cycles(graph) == []
