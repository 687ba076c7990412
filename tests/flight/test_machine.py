"""FlightMachine over time: progress, preconditions, plans and guards, with explicit now."""

from __future__ import annotations

import itertools
import math
from dataclasses import replace

import pytest

from swarmctl.config.schema import Box, FlightConfig
from swarmctl.errors import IllegalTransition
from swarmctl.flight import (
    FAILSAFE_THRUST_FACTOR,
    FLOOR_TIMEOUT_S,
    Alert,
    EmergencyStopRequested,
    FlightMachine,
    FlightState,
    FollowOff,
    FollowOn,
    GoToRequested,
    LandRequested,
    LevelDescendSetpoint,
    NudgeRequested,
    OffSetpoint,
    PositionLoopSetpoint,
    Reset,
    SendStop,
    StateChanged,
    TakeoffRequested,
)

from .helpers import FLIGHT, GROUND, HOVER_THRUST, machine_in, pose

S = FlightState


def fly_perfectly(machine: FlightMachine, start: float, seconds: float, **inputs):
    """Tick at 100 Hz with a vehicle that sits exactly on its setpoint; return all ticks."""
    ticks = []
    position = machine.target_at(start) or (machine.pose.position if machine.pose else GROUND)
    for k in range(round(seconds * 100)):
        now = start + k * 0.01
        tick = machine.update(now, pose(now, position), **inputs)
        ticks.append((now, tick))
        if isinstance(tick.setpoint, PositionLoopSetpoint):
            position = tick.setpoint.target
    return ticks


def states_of(ticks) -> list[FlightState]:
    return [a.new for _, t in ticks for a in t.actions if isinstance(a, StateChanged)]


def test_grounded_sends_off() -> None:
    machine = FlightMachine("cf1", FLIGHT, HOVER_THRUST)
    assert machine.state is S.GROUNDED
    tick = machine.update(0.0, pose(0.0))
    assert tick.setpoint == OffSetpoint()
    assert tick.actions == ()


def test_full_flight_takeoff_hover_goto_land() -> None:
    machine = machine_in(S.GROUNDED, now=0.0)
    machine.handle(TakeoffRequested(), 0.0)
    ticks = fly_perfectly(machine, 0.0, 2.5)
    hover_at = next(
        now
        for now, t in ticks
        if any(isinstance(a, StateChanged) and a.new is S.HOVER for a in t.actions)
    )
    assert hover_at == pytest.approx(FLIGHT.takeoff_duration_s)
    assert machine.target_at(3.0) == pytest.approx((GROUND[0], GROUND[1], FLIGHT.takeoff_height_m))
    machine.handle(GoToRequested((GROUND[0] + 0.5, GROUND[1], 0.5), yaw_deg=30.0), 2.5)
    ticks = fly_perfectly(machine, 2.5, 1.2)
    assert states_of(ticks) == [S.HOVER]  # Arrived after 0.5 m at 0.5 m/s
    assert machine.setpoint(4.0) == PositionLoopSetpoint((GROUND[0] + 0.5, GROUND[1], 0.5), 30.0)
    machine.handle(LandRequested(), 4.0)
    ticks = fly_perfectly(machine, 4.0, 2.0)
    assert states_of(ticks) == [S.GROUNDED]
    landed_at, landed = next((now, t) for now, t in ticks if t.actions)
    assert SendStop("landed") in landed.actions
    # 0.5 m at 0.3 m/s, cut below 0.06 m: (0.5 − 0.06)/0.3 ≈ 1.47 s
    assert landed_at - 4.0 == pytest.approx((0.5 - FLIGHT.cutoff_height_m) / 0.3, abs=0.02)
    assert machine.update(6.1, pose(6.1)).setpoint == OffSetpoint()


def test_takeoff_ramp_starts_at_the_current_height_and_holds_the_yaw() -> None:
    machine = FlightMachine("cf1", FLIGHT, HOVER_THRUST)
    machine.update(0.0, pose(0.0, (1.0, 2.0, 0.04), yaw=math.radians(40.0)))
    machine.handle(TakeoffRequested(height_m=1.0), 0.0)
    setpoint = machine.setpoint(0.0)
    assert setpoint == PositionLoopSetpoint((1.0, 2.0, 0.04), pytest.approx(40.0))
    assert machine.target_at(1.0)[2] == pytest.approx(0.52)
    assert machine.target_at(2.0)[2] == pytest.approx(1.0)


@pytest.mark.parametrize(
    ("setup", "message"),
    [
        ("no pose", "without a fresh mocap pose"),
        ("stale pose", "without a fresh mocap pose"),
        ("link lost", "radio link is lost"),
        ("outside", "outside the geofence"),
        ("battery", "battery is low"),
    ],
)
def test_takeoff_preconditions(setup: str, message: str) -> None:
    machine = FlightMachine("cf1", FLIGHT, HOVER_THRUST)
    now = 0.0
    if setup == "stale pose":
        machine.update(0.0, pose(0.0))
        now = 0.5
    elif setup == "link lost":
        machine.update(0.0, pose(0.0), consecutive_misses=FLIGHT.link_lost_after)
    elif setup == "outside":
        machine.update(0.0, pose(0.0, (5.0, 0.0, 0.03)))
    elif setup == "battery":
        for k in range(600):
            machine.update(k * 0.01, pose(k * 0.01), vbat_v=3.0)
        now = 5.99
        assert machine.battery_low
    assert not machine.can_handle(TakeoffRequested(), now)
    with pytest.raises(IllegalTransition, match=message):
        machine.handle(TakeoffRequested(), now)
    assert machine.state is S.GROUNDED


def test_goto_outside_the_geofence_is_clamped_with_an_alert() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    actions = machine.handle(GoToRequested((10.0, 0.0, 1.0)), 0.0)
    alerts = [a for a in actions if isinstance(a, Alert)]
    assert len(alerts) == 1
    assert "clamped" in alerts[0].text
    assert machine.target_at(100.0) == pytest.approx((2.8, 0.0, 1.0))


def test_nudges_move_hover_goto_and_follow() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    machine.handle(NudgeRequested(dx=0.1), 0.0)
    assert machine.target_at(0.0) == pytest.approx((GROUND[0] + 0.1, GROUND[1], 0.5))
    machine.handle(GoToRequested((1.0, 0.0, 0.5)), 0.0)
    machine.handle(NudgeRequested(dz=0.2), 0.0)
    assert machine.target_at(100.0) == pytest.approx((1.0, 0.0, 0.7))
    follow = machine_in(S.FOLLOW, now=0.0)
    offset_before = follow.target_at(0.0)
    follow.handle(NudgeRequested(dy=0.3), 0.0)
    follow.update(10.0, pose(10.0), leader=(0.0, 0.0, 1.0))
    assert follow.target_at(10.0) == pytest.approx(
        (offset_before[0], offset_before[1] + 0.3, offset_before[2])
    )


def test_follow_keeps_the_captured_offset_and_is_rate_limited() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    hover = machine.target_at(0.0)
    leader = (0.0, 0.0, 1.2)
    machine.handle(FollowOn(leader), 0.0)
    offset = tuple(h - ld for h, ld in zip(hover, leader, strict=True))
    # the hand jumps 1 m along x: the setpoint follows at goto_max_speed_mps
    moved = (1.0, 0.0, 1.2)
    targets = []
    for k in range(1, 301):
        now = k * 0.01
        machine.update(now, pose(now, machine.target_at(now)), leader=moved)
        targets.append(machine.target_at(now))
    steps = [math.dist(a, b) for a, b in itertools.pairwise(targets)]
    assert max(steps) <= FLIGHT.goto_max_speed_mps * 0.01 + 1e-9
    wanted = tuple(m + o for m, o in zip(moved, offset, strict=True))
    assert targets[-1] == pytest.approx(wanted)
    # the hand disappears: the formation holds where it is
    machine.update(3.01, pose(3.01, targets[-1]), leader=None)
    assert machine.target_at(3.01) == pytest.approx(wanted)
    machine.handle(FollowOff(), 3.01)
    assert machine.state is S.HOVER
    assert machine.target_at(9.0) == pytest.approx(wanted)


def test_follow_is_kept_inside_the_geofence() -> None:
    machine = machine_in(S.FOLLOW, now=0.0)
    for k in range(1, 2000):
        now = k * 0.01
        machine.update(now, pose(now, machine.target_at(now)), leader=(0.0, 0.0, 10.0))
    assert machine.target_at(20.0)[2] == pytest.approx(FLIGHT.geofence.max[2] - 0.2)


def test_stale_mocap_goes_failsafe_then_flies_back_when_it_returns() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    hold = machine.target_at(0.0)
    tick = machine.update(0.05, None)
    assert machine.state is S.HOVER  # 50 ms old: still fine
    tick = machine.update(0.11, None)
    assert machine.state is S.FAILSAFE
    assert tick.setpoint == LevelDescendSetpoint(round(HOVER_THRUST * FAILSAFE_THRUST_FACTOR))
    assert any(isinstance(a, Alert) and a.level == "warning" for a in tick.actions)
    sagged = (hold[0], hold[1], hold[2] - 0.1)
    tick = machine.update(0.5, pose(0.5, sagged))
    assert machine.state is S.GOTO
    assert StateChanged(S.FAILSAFE, S.GOTO, "MocapResumed") in tick.actions
    assert any(isinstance(a, Alert) and "flying back" in a.text for a in tick.actions)
    # The setpoint starts where the vehicle is (no jump) and climbs back to the old hold point.
    assert tick.setpoint == PositionLoopSetpoint(sagged, 0.0)
    ticks = fly_perfectly(machine, 0.51, 3.0)
    assert states_of(ticks) == [S.HOVER]
    assert machine.target_at(3.5) == pytest.approx(hold)


def test_mocap_back_during_a_takeoff_flies_on_to_the_takeoff_height() -> None:
    machine = machine_in(S.TAKEOFF, now=0.0)
    top = machine.target_at(100.0)
    machine.update(0.3, None)
    assert machine.state is S.FAILSAFE
    machine.update(0.4, pose(0.4, (GROUND[0], GROUND[1], 0.1)))
    assert machine.state is S.GOTO
    fly_perfectly(machine, 0.41, 4.0)
    assert machine.state is S.HOVER
    assert machine.target_at(5.0) == pytest.approx(top)


def test_mocap_back_while_landing_finishes_the_landing() -> None:
    machine = machine_in(S.LANDING, now=0.0)
    machine.update(0.2, None)
    assert machine.state is S.FAILSAFE
    tick = machine.update(0.5, pose(0.5, (0.3, -0.2, 0.4)))
    assert machine.state is S.LANDING
    assert tick.setpoint == PositionLoopSetpoint((0.3, -0.2, 0.4), 0.0)
    assert any(isinstance(a, Alert) and a.text == "mocap back: landing" for a in tick.actions)


def test_mocap_lost_for_long_stops_the_motors() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    machine.update(0.2, None)
    assert machine.state is S.FAILSAFE
    tick = machine.update(0.99, None)
    assert machine.state is S.FAILSAFE
    tick = machine.update(1.01, None)
    assert machine.state is S.EMERGENCY
    assert SendStop("mocap lost for too long") in tick.actions
    assert tick.setpoint == OffSetpoint()


def test_a_very_old_pose_goes_to_emergency_in_one_tick() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    machine.update(1.5, None)
    assert machine.state is S.EMERGENCY


def test_stale_mocap_on_the_ground_changes_nothing() -> None:
    machine = machine_in(S.GROUNDED, now=0.0)
    assert machine.update(5.0, None).actions == ()
    assert machine.state is S.GROUNDED


def test_link_lost_in_the_air_is_an_emergency_but_not_on_the_ground() -> None:
    grounded = machine_in(S.GROUNDED, now=0.0)
    grounded.update(0.01, pose(0.01), consecutive_misses=50)
    assert grounded.state is S.GROUNDED
    flying = machine_in(S.HOVER, now=0.0)
    flying.update(0.01, pose(0.01), consecutive_misses=FLIGHT.link_lost_after - 1)
    assert flying.state is S.HOVER
    tick = flying.update(0.02, pose(0.02), consecutive_misses=FLIGHT.link_lost_after)
    assert flying.state is S.EMERGENCY
    assert SendStop("radio link lost") in tick.actions


def test_geofence_breach_is_debounced_then_an_emergency() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    outside = (3.05, 0.0, 0.5)
    machine.update(0.01, pose(0.01, outside))
    machine.update(0.02, pose(0.02, GROUND))  # a one-frame glitch is forgiven
    assert machine.state is S.HOVER
    for k in range(3, 6):
        machine.update(k * 0.01, pose(k * 0.01, outside))
    assert machine.state is S.EMERGENCY


def test_tracking_error_too_large_for_long_enough_is_an_emergency() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    far = (GROUND[0] + 0.6, GROUND[1], 0.5)
    for k in range(1, 20):
        machine.update(k * 0.01, pose(k * 0.01, far))
    assert machine.state is S.HOVER
    machine.update(0.21, pose(0.21, far))
    assert machine.state is S.EMERGENCY


def test_low_battery_lands_after_five_seconds_and_latches() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    ticks = fly_perfectly(machine, 0.0, 4.9, vbat_v=3.0)
    assert states_of(ticks) == []
    ticks = fly_perfectly(machine, 4.9, 0.2, vbat_v=3.0)
    assert states_of(ticks) == [S.LANDING]
    fly_perfectly(machine, 5.1, 3.0, vbat_v=3.6)  # the voltage recovers once the load is off
    assert machine.state is S.GROUNDED
    with pytest.raises(IllegalTransition, match="battery is low"):
        machine.handle(TakeoffRequested(), 8.1)


def test_a_battery_dip_shorter_than_the_debounce_is_ignored() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    fly_perfectly(machine, 0.0, 4.0, vbat_v=3.0)
    fly_perfectly(machine, 4.0, 0.1, vbat_v=3.3)
    fly_perfectly(machine, 4.1, 4.0, vbat_v=3.0)
    assert machine.state is S.HOVER
    assert not machine.battery_low


def test_landing_on_a_box_times_out_at_the_floor() -> None:
    machine = machine_in(S.LANDING, now=0.0)
    box_top = (GROUND[0], GROUND[1], 0.3)
    floor_t = 0.5 / FLIGHT.landing_speed_mps
    for k in range(1, round((floor_t + FLOOR_TIMEOUT_S) * 100) - 1):
        machine.update(k * 0.01, pose(k * 0.01, box_top))
    assert machine.state is S.LANDING
    end = floor_t + FLOOR_TIMEOUT_S + 0.01
    tick = machine.update(end, pose(end, box_top))
    assert machine.state is S.GROUNDED
    assert SendStop("landed") in tick.actions


def test_emergency_locks_until_reset() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    actions = machine.handle(EmergencyStopRequested(), 0.0)
    assert SendStop("emergency stop") in actions
    assert any(isinstance(a, Alert) and a.level == "error" for a in actions)
    for k in range(1, 100):
        assert machine.update(k * 0.01, pose(k * 0.01)).setpoint == OffSetpoint()
    with pytest.raises(IllegalTransition):
        machine.handle(TakeoffRequested(), 1.0)
    again = machine.handle(EmergencyStopRequested(), 1.0)  # a second press is harmless
    assert again == [SendStop("emergency stop")]
    machine.handle(Reset(), 1.0)
    assert machine.state is S.GROUNDED
    machine.handle(TakeoffRequested(), 1.0)
    assert machine.state is S.TAKEOFF


def test_takeoff_during_landing_climbs_back_from_where_it_is() -> None:
    machine = machine_in(S.LANDING, now=0.0)
    height = machine.target_at(1.0)[2]
    machine.update(1.0, pose(1.0, machine.target_at(1.0)))
    machine.handle(TakeoffRequested(), 1.0)
    assert machine.target_at(1.0)[2] == pytest.approx(height)
    assert machine.target_at(3.0)[2] == pytest.approx(FLIGHT.takeoff_height_m)


def test_next_deadline() -> None:
    machine = machine_in(S.GROUNDED, now=0.0)
    assert machine.next_deadline() is None
    machine.handle(TakeoffRequested(), 0.0)
    assert machine.next_deadline() == pytest.approx(FLIGHT.mocap_hold_after_s)
    slow = replace(FLIGHT, mocap_hold_after_s=5.0)
    machine = machine_in(S.GROUNDED, now=0.0, flight=slow)
    machine.handle(TakeoffRequested(), 0.0)
    assert machine.next_deadline() == pytest.approx(slow.takeoff_duration_s)


def test_alerts_name_the_vehicle() -> None:
    machine = machine_in(S.HOVER, now=0.0)
    actions = machine.handle(EmergencyStopRequested(), 0.0)
    alert = next(a for a in actions if isinstance(a, Alert))
    assert alert.vehicle == "cf1"
    assert alert.t_s == 0.0
    # The vehicle field names it; the text must not repeat it (views and the events CSV
    # print the vehicle column beside the text).
    assert not alert.text.startswith("cf1")


def test_a_tiny_geofence_still_gives_a_setpoint_inside() -> None:
    flight = FlightConfig(geofence=Box(min=(0.0, 0.0, 0.0), max=(0.2, 0.2, 1.0)))
    machine = FlightMachine("cf1", flight, HOVER_THRUST)
    machine.update(0.0, pose(0.0, (0.1, 0.1, 0.02)))
    machine.handle(TakeoffRequested(), 0.0)
    assert machine.target_at(5.0) == pytest.approx((0.1, 0.1, 0.5))
