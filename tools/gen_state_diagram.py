"""Write docs/flight-states.md from the flight machine's TRANSITIONS table.

Run after changing ``swarmctl.flight.machine.TRANSITIONS`` or the guard notes in
``swarmctl.flight.diagram``; ``tests/flight/test_diagram.py`` fails while the committed file is
out of date. ``--check`` only compares and exits 1 on a difference (for CI or a pre-commit hook).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from swarmctl.flight.diagram import render

DOC = Path(__file__).resolve().parents[1] / "docs" / "flight-states.md"


def main(argv: list[str] | None = None) -> int:
    """Write (or with ``--check`` verify) the document; return the exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only check, do not write")
    args = parser.parse_args(argv)
    text = render()
    if args.check:
        current = DOC.read_text(encoding="utf-8") if DOC.exists() else ""
        if current != text:
            print(f"{DOC} is out of date: run python tools/gen_state_diagram.py", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(text, encoding="utf-8")
    print(f"wrote {DOC}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
