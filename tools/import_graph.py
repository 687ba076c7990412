"""Print swarmctl's package import graph, read from the source with ``ast``.

One line per package: ``package -> the packages it imports``. A package is a first-level name
under ``swarmctl`` (``radio``, ``sim``, ``model``...). Every import counts, also those inside
functions; an edge made only of ``if TYPE_CHECKING:`` imports is marked ``(types)``. Cycles
between packages are listed at the end, so the graph doubles as a check that there are none.

    python tools/import_graph.py            # the whole graph
    python tools/import_graph.py --cycles   # only the cycles; exit 1 if there is one
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections import defaultdict
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
ROOT = "swarmctl"


def _module_name(path: Path) -> tuple[str, bool]:
    """The dotted name of a source file and whether it is a package ``__init__``."""
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    is_package = parts[-1] == "__init__"
    if is_package:
        parts.pop()
    return ".".join(parts), is_package


def _type_checking_nodes(tree: ast.Module) -> set[int]:
    """``id()`` of every import statement under an ``if TYPE_CHECKING:`` block."""
    found: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If):
            test = node.test
            name = test.id if isinstance(test, ast.Name) else getattr(test, "attr", None)
            if name == "TYPE_CHECKING":
                for inner in node.body:
                    found.update(id(n) for n in ast.walk(inner))
    return found


def imports_of(path: Path) -> list[tuple[str, bool]]:
    """``(imported module, only for type checking)`` for every import in one file."""
    module, is_package = _module_name(path)
    tree = ast.parse(path.read_text(encoding="utf-8"))
    typing_only = _type_checking_nodes(tree)
    package = module if is_package else module.rpartition(".")[0]
    found: list[tuple[str, bool]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.extend((alias.name, id(node) in typing_only) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                target = ".".join([*base, node.module] if node.module else base)
            else:
                target = node.module or ""
            found.append((target, id(node) in typing_only))
    return found


def package_of(module: str) -> str | None:
    """The first-level package under ``swarmctl`` of a dotted name, None outside swarmctl."""
    parts = module.split(".")
    if parts[0] != ROOT or len(parts) < 2:
        return None
    return parts[1]


def package_graph() -> dict[str, dict[str, bool]]:
    """package → {imported package: True when every such import is for type checking only}."""
    graph: dict[str, dict[str, bool]] = defaultdict(dict)
    for path in sorted((SRC / ROOT).rglob("*.py")):
        source = package_of(_module_name(path)[0])
        if source is None:
            continue
        graph.setdefault(source, {})
        for target_module, typing_only in imports_of(path):
            target = package_of(target_module)
            if target is None or target == source:
                continue
            graph[source][target] = graph[source].get(target, True) and typing_only
    return dict(graph)


def cycles(graph: dict[str, dict[str, bool]]) -> list[list[str]]:
    """Every strongly connected set of more than one package (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for target in graph.get(node, {}):
            if target not in index:
                visit(target)
                low[node] = min(low[node], low[target])
            elif target in on_stack:
                low[node] = min(low[node], index[target])
        if low[node] == index[node]:
            members = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                members.append(member)
                if member == node:
                    break
            if len(members) > 1:
                found.append(sorted(members))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(found)


def main(argv: list[str] | None = None) -> int:
    """Print the graph (or only its cycles); exit 1 when there is a cycle."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cycles", action="store_true", help="print only the cycles")
    args = parser.parse_args(argv)
    graph = package_graph()
    if not args.cycles:
        for source in sorted(graph):
            targets = [
                f"{target} (types)" if typing_only else target
                for target, typing_only in sorted(graph[source].items())
            ]
            print(f"{source} -> {', '.join(targets) if targets else '(nothing)'}")
    found = cycles(graph)
    for members in found:
        print(f"cycle: {' <-> '.join(members)}")
    if not found and args.cycles:
        print("no cycles")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
