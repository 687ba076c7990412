"""docs/flight-states.md is generated from TRANSITIONS and must be up to date."""

from __future__ import annotations

from pathlib import Path

from swarmctl.flight import TRANSITIONS, FlightState
from swarmctl.flight.diagram import GUARD_EVENTS, render

DOC = Path(__file__).resolve().parents[2] / "docs" / "flight-states.md"


def test_committed_doc_is_up_to_date() -> None:
    assert DOC.read_text(encoding="utf-8") == render(), (
        "docs/flight-states.md is out of date: run python tools/gen_state_diagram.py"
    )


def test_diagram_has_one_edge_per_state_pair_of_the_table() -> None:
    text = render()
    for (source, event), target in TRANSITIONS.items():
        edge = next(
            line
            for line in text.splitlines()
            if line.startswith(f"    {source.name} --> {target.name}:")
        )
        assert event.__name__ in edge


def test_guard_table_covers_every_state_and_guard() -> None:
    text = render()
    for state in FlightState:
        assert f"| {state.name} |" in text
    for guard in GUARD_EVENTS:
        assert f"**{guard.__name__}**" in text
