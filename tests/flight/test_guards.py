"""Guards with explicit ``now`` values: staleness, link, geofence, battery, tracking."""

from __future__ import annotations

import math

import pytest

from swarmctl.config.schema import Box
from swarmctl.flight import (
    BATTERY_HOLD_S,
    Debounce,
    GeofenceBreach,
    GuardSet,
    LinkDropped,
    LowBattery,
    MocapFresh,
    MocapLost,
    MocapStale,
    TrackingErrorTooLarge,
    link_lost,
    mocap_age_s,
    outside_geofence,
    tracking_error_m,
)

from .helpers import FLIGHT, pose


def kinds(events) -> list[type]:
    return [type(e) for e in events]


def test_debounce_needs_an_unbroken_hold() -> None:
    debounce = Debounce(1.0)
    assert not debounce.update(0.0, True)
    assert not debounce.update(0.9, True)
    assert debounce.update(1.0, True)
    assert not debounce.update(1.1, False)
    assert not debounce.update(1.2, True)
    assert debounce.update(2.2, True)
    debounce.clear()
    assert not debounce.update(2.3, True)
    assert Debounce(0.0).update(5.0, True)


def test_simple_checks() -> None:
    assert mocap_age_s(1.0, None) == math.inf
    assert mocap_age_s(1.25, pose(1.0)) == pytest.approx(0.25)
    assert not link_lost(19, 20)
    assert link_lost(20, 20)
    fence = Box(min=(-1.0, -1.0, 0.0), max=(1.0, 1.0, 2.0))
    assert not outside_geofence(fence, (1.0, -1.0, 2.0))  # faces are inside
    assert outside_geofence(fence, (1.01, 0.0, 1.0))
    assert tracking_error_m((0, 0, 1), (0.3, 0.4, 1)) == pytest.approx(0.5)


def test_mocap_freshness_thresholds() -> None:
    guards = GuardSet(FLIGHT)
    assert kinds(guards.evaluate(0.10, pose(0.0), None)) == [MocapFresh]
    assert kinds(guards.evaluate(0.11, pose(0.0), None)) == [MocapStale]
    assert kinds(guards.evaluate(1.01, pose(0.0), None)) == [MocapStale, MocapLost]
    assert kinds(guards.evaluate(0.0, None, None)) == [MocapStale, MocapLost]
    stale = guards.evaluate(0.5, pose(0.0), None)[0]
    assert isinstance(stale, MocapStale)
    assert stale.age_s == pytest.approx(0.5)


def test_link_is_reported_first() -> None:
    events = GuardSet(FLIGHT).evaluate(0.0, pose(0.0), None, consecutive_misses=25)
    assert kinds(events) == [LinkDropped, MocapFresh]
    assert events[0] == LinkDropped(25)


def test_geofence_and_tracking_need_a_fresh_pose() -> None:
    guards = GuardSet(FLIGHT)
    outside = (4.0, 0.0, 1.0)
    for k in range(30):
        t = k * 0.01
        events = guards.evaluate(t, pose(t, outside), (0.0, 0.0, 1.0))
    assert kinds(events) == [GeofenceBreach, TrackingErrorTooLarge, MocapFresh]
    # the same pose, now stale: neither is judged, and both start their wait over
    assert kinds(guards.evaluate(0.5, pose(0.29, outside), (0.0, 0.0, 1.0))) == [MocapStale]
    assert kinds(guards.evaluate(0.51, pose(0.51, outside), (0.0, 0.0, 1.0))) == [MocapFresh]


def test_tracking_is_not_judged_without_a_setpoint() -> None:
    guards = GuardSet(FLIGHT)
    for k in range(100):
        t = k * 0.01
        assert kinds(guards.evaluate(t, pose(t, (2.0, 0.0, 1.0)), None)) == [MocapFresh]


def test_low_battery_after_the_firmware_debounce() -> None:
    guards = GuardSet(FLIGHT)
    low = FLIGHT.low_battery_v - 0.05
    assert LowBattery not in kinds(guards.evaluate(0.0, pose(0.0), None, vbat_v=low))
    t = BATTERY_HOLD_S - 0.01
    assert LowBattery not in kinds(guards.evaluate(t, pose(t), None, vbat_v=low))
    t = BATTERY_HOLD_S
    events = guards.evaluate(t, pose(t), None, vbat_v=low)
    assert events[-1] == LowBattery(low)
    # unknown voltage is not "low"
    t = BATTERY_HOLD_S + 0.01
    assert LowBattery not in kinds(guards.evaluate(t, pose(t), None, vbat_v=None))
