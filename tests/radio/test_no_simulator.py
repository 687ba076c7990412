"""The real radio layer never names the simulator: the simulated hardware plugs in from above."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

RADIO = Path(__file__).resolve().parents[2] / "src" / "swarmctl" / "radio"
FILES = sorted(RADIO.rglob("*.py"))


def _imported(tree: ast.Module) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_there_are_radio_modules() -> None:
    assert len(FILES) >= 10


@pytest.mark.parametrize("path", FILES, ids=[str(p.relative_to(RADIO)) for p in FILES])
def test_radio_module_imports_nothing_of_the_simulator(path: Path) -> None:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    bad = sorted(n for n in _imported(tree) if n == "swarmctl.sim" or n.startswith("swarmctl.sim."))
    assert not bad, f"{path.name} imports {bad}"
