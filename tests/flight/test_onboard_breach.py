"""Onboard mode's geofence rule: a vehicle that leaves the fence lands, and is stopped only if
it is still outside ``BREACH_LANDING_S`` into that landing (offboard: stopped at once)."""

from __future__ import annotations

from swarmctl.config.schema import FlightConfig
from swarmctl.flight.machine import BREACH_LANDING_S, FlightMachine
from swarmctl.flight.states import Alert, FlightState, PoseSample, TakeoffRequested

# Hovering near the fence (it ends at x = 3 m), then drifting out: 0.3 m from the setpoint, so
# the tracking-error guard (0.5 m) stays quiet and only the geofence speaks.
INSIDE = (2.75, 0.0, 0.5)
OUTSIDE = (3.05, 0.0, 0.5)


def _hovering(onboard: bool) -> tuple[FlightMachine, float]:
    machine = FlightMachine("cf1", FlightConfig(), 36000, onboard=onboard)
    machine.tick(0.0, PoseSample((2.75, 0.0, 0.0), 0.0, 0.0), 0, None, None)
    machine.handle(TakeoffRequested(), 0.0)
    now = 0.0
    while machine.state is not FlightState.HOVER:
        now += 0.01
        machine.tick(now, PoseSample(INSIDE, 0.0, now), 0, None, None)
    return machine, now


def _fly_outside(machine: FlightMachine, start: float, seconds: float) -> list[object]:
    actions: list[object] = []
    now = start
    for _ in range(round(seconds / 0.01)):
        now += 0.01
        actions += machine.tick(now, PoseSample(OUTSIDE, 0.0, now), 0, None, None)[1]
    return actions


def test_onboard_a_breach_lands_first_and_stops_only_if_it_goes_on() -> None:
    machine, now = _hovering(onboard=True)
    actions = _fly_outside(machine, now, 0.05)
    assert machine.state is FlightState.LANDING
    texts = [a.text for a in actions if isinstance(a, Alert)]
    assert texts == ["left the geofence: landing"]
    _fly_outside(machine, now + 0.05, BREACH_LANDING_S - 0.2)
    assert machine.state is FlightState.LANDING
    _fly_outside(machine, now + BREACH_LANDING_S - 0.15, 0.3)
    assert machine.state is FlightState.EMERGENCY


def test_onboard_a_breach_that_ends_lets_the_landing_finish() -> None:
    machine, now = _hovering(onboard=True)
    _fly_outside(machine, now, 0.05)
    assert machine.state is FlightState.LANDING
    for _ in range(200):
        now += 0.01
        machine.tick(now + 0.05, PoseSample(INSIDE, 0.0, now + 0.05), 0, None, None)
    assert machine.state is FlightState.LANDING


def test_offboard_a_breach_stops_at_once() -> None:
    machine, now = _hovering(onboard=False)
    _fly_outside(machine, now, 0.05)
    assert machine.state is FlightState.EMERGENCY
