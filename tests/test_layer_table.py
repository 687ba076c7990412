"""docs/architecture.md's layer table is the layers contract and the architecture test's rules."""

from __future__ import annotations

from pathlib import Path

from tests.tool_scripts import TOOLS, load_tool

ROOT = Path(__file__).resolve().parents[1]
TOOL = TOOLS / "layer_table.py"


def test_the_architecture_page_has_the_current_layer_table() -> None:
    tool = load_tool(TOOL)
    block = tool.current_block(tool.DOC.read_text(encoding="utf-8"))
    assert block is not None, "docs/architecture.md lost its layer table markers"
    fresh = tool.render("2000-01-01")
    assert tool._undated(block) == tool._undated(fresh), (
        "docs/architecture.md is out of date: run python tools/layer_table.py"
    )


def test_every_package_of_the_tree_is_in_the_contract() -> None:
    tool = load_tool(TOOL)
    layers, edges = tool.contract()
    listed = {package for layer in layers for package in layer.packages}
    on_disk = {
        path.stem if path.is_file() else path.name
        for path in tool.PACKAGE.iterdir()
        if (path.is_dir() and (path / "__init__.py").exists())
        or (path.suffix == ".py" and path.stem != "__init__")
    }
    assert on_disk <= listed, f"not in the layers contract: {sorted(on_disk - listed)}"
    optional = {package for layer in layers for package in layer.optional}
    assert listed - on_disk <= optional, f"listed but missing: {sorted(listed - on_disk)}"
    for source, target in edges:
        (row,) = [layer for layer in layers if source in layer.packages]
        assert target in row.packages, f"{source} -> {target} is not a same-row edge"
