"""Write the layer table of docs/architecture.md from the rules CI enforces.

The table is the import-linter ``layers`` contract in pyproject.toml (what ``lint-imports``
checks), with each package described by the first line of its docstring; the pure packages,
their IO shells and the one-importer rules below it are read from tests/test_architecture.py.
So the page says what the checks check. Run it after changing either file;
``tests/test_layer_table.py`` fails while the page is out of date. ``--check`` only compares and
exits 1 on a difference. The table's date changes only when its content does.

    python tools/layer_table.py           # rewrite the block in docs/architecture.md
    python tools/layer_table.py --check   # exit 1 if the block is out of date
"""

from __future__ import annotations

import argparse
import ast
import datetime
import re
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = ROOT / "pyproject.toml"
ARCHITECTURE_TEST = ROOT / "tests" / "test_architecture.py"
DOC = ROOT / "docs" / "architecture.md"
PACKAGE = ROOT / "src" / "swarmctl"
BEGIN = "<!-- layer table: begin (python tools/layer_table.py writes this block) -->"
END = "<!-- layer table: end -->"
_DATE = re.compile(r"as of \d{4}-\d{2}-\d{2}")


@dataclass(frozen=True)
class Layer:
    """One row group of the contract: its packages and whether they are independent."""

    packages: tuple[str, ...]
    optional: frozenset[str]
    independent: bool


def contract(path: Path = PYPROJECT) -> tuple[list[Layer], list[tuple[str, str]]]:
    """The ``layers`` contract: its layers, top first, and the pinned ``(from, to)`` edges."""
    config = tomllib.loads(path.read_text(encoding="utf-8"))
    (found,) = [c for c in config["tool"]["importlinter"]["contracts"] if c["id"] == "layers"]
    layers = []
    for raw in found["layers"]:
        independent = ":" not in raw
        names = [n.strip() for n in re.split(r"[|:]", raw)]
        optional = frozenset(n[1:-1] for n in names if n.startswith("("))
        layers.append(Layer(tuple(n.strip("()") for n in names), optional, independent))
    edges = []
    for expression in found.get("ignore_imports", []):
        source, target = (_package(side) for side in expression.split("->"))
        edges.append((source, target))
    return layers, edges


def _package(expression: str) -> str:
    """``swarmctl.flight.**`` → ``flight``."""
    parts = expression.strip().split(".")
    return parts[1]


def summary(package: str) -> str | None:
    """The first line of a package's (or top-level module's) docstring; None if it is absent."""
    path = PACKAGE / package / "__init__.py"
    if not path.exists():
        path = PACKAGE / f"{package}.py"
    if not path.exists():
        return None
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    return doc.splitlines()[0].replace("``", "`") if doc else ""


def architecture_rules(path: Path = ARCHITECTURE_TEST) -> dict[str, object]:
    """The literal rule tables of tests/test_architecture.py, by name."""
    wanted = {"PURE_PACKAGES", "IO_SHELLS", "BANNED_IN_PURE", "SOLE_IMPORTERS"}
    found: dict[str, object] = {}
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        target: ast.expr
        if isinstance(node, ast.AnnAssign) and node.value is not None:
            target, value = node.target, node.value
        elif isinstance(node, ast.Assign) and len(node.targets) == 1:
            target, value = node.targets[0], node.value
        else:
            continue
        if isinstance(target, ast.Name) and target.id in wanted:
            found[target.id] = ast.literal_eval(value)
    return found


def _short(module: str) -> str:
    return f"`{module.removeprefix('swarmctl.')}`"


def render(today: str) -> str:
    """The block between BEGIN and END (both included), dated ``today``."""
    layers, edges = contract()
    lines = [
        BEGIN,
        f"**Table 1 — the package layers of swarmctl, as of {today}.** Top to bottom: a package",
        "imports only from rows below its own (type-checking imports included), and the packages",
        "of one row do not import each other. This is the `layers` contract in `pyproject.toml`,",
        "which `lint-imports` checks in CI; a new package fails it until it is placed there.",
        "",
        "| layer | package | what it is |",
        "|---|---|---|",
    ]
    for number, layer in enumerate(layers, start=1):
        for index, package in enumerate(layer.packages):
            text = summary(package)
            if text is None:
                text = "(optional: not in the tree yet)" if package in layer.optional else "?"
            cell = str(number) if index == 0 else ""
            lines.append(f"| {cell} | `{package}` | {text} |")
    if edges:
        pinned = ", ".join(f"`{source}` → `{target}`" for source, target in edges)
        lines += ["", f"Same-row imports allowed (the contract's `ignore_imports`): {pinned}."]
    rules = architecture_rules()
    pure = rules["PURE_PACKAGES"]
    shells = rules["IO_SHELLS"]
    banned = rules["BANNED_IN_PURE"]
    sole = rules["SOLE_IMPORTERS"]
    assert isinstance(pure, tuple)
    assert isinstance(shells, tuple)
    assert isinstance(banned, tuple)
    assert isinstance(sole, dict)
    lines += [
        "",
        "`tests/test_architecture.py` checks the rest with `ast`, on every module:",
        "",
        f"- **Pure** (no {', '.join(f'`{b}`' for b in banned)}; time is a `now` argument): "
        f"{', '.join(_short(p) for p in pure)} — except their IO shells "
        f"{', '.join(_short(s) for s in shells)}.",
        "- **One importer per outside world**: "
        + "; ".join(
            f"`{external}` → {', '.join(_short(m) for m in allowed)}"
            for external, allowed in sole.items()
        )
        + ".",
        END,
    ]
    return "\n".join(lines)


def _undated(text: str) -> str:
    return _DATE.sub("as of DATE", text)


def current_block(doc: str) -> str | None:
    """The block as the page has it now (None when the markers are missing)."""
    start, end = doc.find(BEGIN), doc.find(END)
    if start < 0 or end < start:
        return None
    return doc[start : end + len(END)]


def main(argv: list[str] | None = None) -> int:
    """Rewrite (or with ``--check`` verify) the block; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, do not write")
    args = parser.parse_args(argv)
    doc = DOC.read_text(encoding="utf-8")
    block = current_block(doc)
    if block is None:
        print(f"{DOC}: no layer table markers ({BEGIN} … {END})", file=sys.stderr)
        return 1
    fresh = render(datetime.date.today().isoformat())
    if _undated(block) == _undated(fresh):
        return 0
    if args.check:
        print(f"{DOC}: the layer table is out of date: run python tools/layer_table.py",
              file=sys.stderr)  # fmt: skip
        return 1
    DOC.write_text(doc.replace(block, fresh), encoding="utf-8")
    print(f"wrote the layer table of {DOC}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
