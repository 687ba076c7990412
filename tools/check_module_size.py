"""Fail when a module under src/ grows past the hard limit of 600 lines (design.md lesson 15)."""

from __future__ import annotations

import sys
from pathlib import Path

HARD_LIMIT = 600


def main() -> int:
    """Print every module over the limit; exit 1 if there is one."""
    root = Path(__file__).resolve().parents[1] / "src"
    too_big = []
    for path in sorted(root.rglob("*.py")):
        lines = len(path.read_text(encoding="utf-8").splitlines())
        if lines > HARD_LIMIT:
            too_big.append(f"{path.relative_to(root.parent)}: {lines} lines > {HARD_LIMIT}")
    for line in too_big:
        print(line, file=sys.stderr)
    return 1 if too_big else 0


if __name__ == "__main__":
    raise SystemExit(main())
