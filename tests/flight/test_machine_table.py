"""Walk the whole transitions table: every (state, event) pair, legal and illegal."""

from __future__ import annotations

import pytest

from swarmctl.errors import IllegalTransition
from swarmctl.flight import (
    AIRBORNE,
    TRANSITIONS,
    EmergencyStopRequested,
    FlightEvent,
    FlightState,
    MocapStale,
    SendStop,
    StateChanged,
)

from .helpers import SAMPLE_EVENTS, machine_in

NOW = 10.0
PAIRS = [(state, kind) for state in FlightState for kind in SAMPLE_EVENTS]


def test_sample_events_cover_every_event_type() -> None:
    def all_subclasses(cls: type) -> set[type]:
        found = set()
        for sub in cls.__subclasses__():
            found |= {sub, *all_subclasses(sub)}
        return found

    # by name: a slots dataclass replaces its class, the original stays in __subclasses__
    assert {k.__name__ for k in SAMPLE_EVENTS} == {k.__name__ for k in all_subclasses(FlightEvent)}
    assert {kind for _, kind in TRANSITIONS} <= set(SAMPLE_EVENTS)


@pytest.mark.parametrize(("state", "kind"), PAIRS, ids=[f"{s.name}-{k.__name__}" for s, k in PAIRS])
def test_every_pair(state: FlightState, kind: type[FlightEvent]) -> None:
    machine = machine_in(state, NOW)
    event = SAMPLE_EVENTS[kind]
    expected = TRANSITIONS.get((state, kind))
    if expected is None:
        before = (machine.state, machine.setpoint(NOW), machine.target_at(NOW + 0.5))
        assert not machine.can_handle(event, NOW)
        with pytest.raises(IllegalTransition, match=f"{kind.__name__} is not allowed in"):
            machine.handle(event, NOW)
        assert (machine.state, machine.setpoint(NOW), machine.target_at(NOW + 0.5)) == before
        return
    assert machine.can_handle(event, NOW)
    actions = machine.handle(event, NOW)
    assert machine.state is expected
    changes = [a for a in actions if isinstance(a, StateChanged)]
    if expected is state:
        assert changes == []
    else:
        assert changes == [StateChanged(state, expected, kind.__name__)]
    if expected is FlightState.EMERGENCY:
        assert any(isinstance(a, SendStop) for a in actions)


def test_emergency_stop_is_legal_everywhere() -> None:
    assert all((state, EmergencyStopRequested) in TRANSITIONS for state in FlightState)


def test_every_state_can_be_left_and_reached() -> None:
    sources = {state for state, _ in TRANSITIONS}
    targets = set(TRANSITIONS.values())
    assert sources == set(FlightState)
    assert targets == set(FlightState)


def test_every_airborne_state_has_a_failsafe_for_stale_mocap() -> None:
    for state in AIRBORNE:
        assert TRANSITIONS[(state, MocapStale)] is FlightState.FAILSAFE
