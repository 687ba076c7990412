"""The ``swarmctl mocap`` table rendered headless (``Console(file=StringIO())``), golden text."""

from __future__ import annotations

import io
import math

from rich.console import Console

from swarmctl.mocap.bodies import BodyStore
from swarmctl.mocap.frames import yaw_quaternion
from swarmctl.ui.mocap_view import mocap_table, print_mocap_table

GOLDEN = """\
tcp://127.0.0.1:3883
body       x m      y m      z m    yaw°      Hz   age ms   skip   frames   state
─────────────────────────────────────────────────────────────────────────────────
cf1     +0.500   -0.250   +1.000   +90.0   100.0        4    100      101   ok
cf2     -1.234   +2.000   +0.000   -30.0    48.3      514     49       50   STALE
ghost        -        -        -       -     0.0    never      0        0   STALE
connected
"""


def _store() -> BodyStore:
    """cf1 streams at 100 Hz, cf2 stopped half a second ago, ghost never reported."""
    store = BodyStore(stale_after_s=0.1, expected=["cf1", "cf2", "ghost"])
    for i in range(101):
        t = i / 100
        store.update("cf1", (0.5, -0.25, 1.0), yaw_quaternion(math.radians(90)), t, t)
        if i < 50:
            store.update("cf2", (-1.234, 2.0, 0.0), yaw_quaternion(math.radians(-30)), t, t)
    return store


def _render(**colour: bool) -> str:
    console = Console(file=io.StringIO(), width=100, **colour)  # type: ignore[arg-type]
    table = mocap_table(_store().snapshot(1.004), title="tcp://127.0.0.1:3883", caption="connected")
    console.print(table)
    return str(console.file.getvalue())  # type: ignore[attr-defined]


def test_the_table_matches_the_golden_text() -> None:
    lines = [line.rstrip() for line in _render().splitlines()]
    assert "\n".join(lines) + "\n" == GOLDEN


def test_stale_rows_are_red() -> None:
    text = _render(force_terminal=True)
    cf2 = next(line for line in text.splitlines() if "cf2" in line)
    cf1 = next(line for line in text.splitlines() if "cf1" in line)
    assert "\x1b[1;31m" in cf2  # bold red name and state
    assert "31m" not in cf1


def test_an_empty_table_says_so_and_printing_goes_to_the_file() -> None:
    out = io.StringIO()
    print_mocap_table(mocap_table([], title="x"), out)
    assert "(no bodies yet)" in out.getvalue()
