"""The ground replica of the high-level planner: the firmware's segments, origins and states."""

from __future__ import annotations

import math
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl import protocol as p
from swarmctl.flight.hl_planner import Estimate, HlPlanner, PlannerState, poly7_no_jerk
from swarmctl.flight.trajectory import PolyPiece, Trajectory

FLOOR = Estimate((0.5, -0.25, 0.0), 0.0)
_value = st.floats(-5.0, 5.0, allow_nan=False)


def _derivatives(c: tuple[float, ...], t: float) -> tuple[float, float, float, float]:
    piece = PolyPiece(t, c, c, c, c)
    point = piece.sample(t)
    jerk = sum(k * (k - 1) * (k - 2) * c[k] * t ** (k - 3) for k in range(3, 8))
    return point.position[0], point.velocity[0], point.acceleration[0], jerk


@settings(max_examples=80, deadline=None)
@given(st.floats(0.2, 10.0), _value, _value, _value, _value, _value, _value)
def test_the_degree_7_piece_meets_both_ends_with_zero_jerk(
    duration: float, x0: float, v0: float, a0: float, x1: float, v1: float, a1: float
) -> None:
    c = poly7_no_jerk(duration, x0, v0, a0, x1, v1, a1)
    assert _derivatives(c, 0.0) == pytest.approx((x0, v0, a0, 0.0), abs=1e-9)
    scale = max(1.0, *(abs(v) for v in (x0, v0, a0, x1, v1, a1)))
    end = _derivatives(c, duration)
    assert end == pytest.approx((x1, v1, a1, 0.0), rel=1e-6, abs=1e-6 * scale / duration**3)


def test_a_zero_duration_is_the_goal_at_once() -> None:
    assert poly7_no_jerk(0.0, 1.0, 2.0, 3.0, 4.0, 0.0, 0.0) == (4.0, 0.0, 0.0, 0, 0, 0, 0, 0)


def test_takeoff_climbs_from_the_estimate_to_rest_at_the_height() -> None:
    planner = HlPlanner()
    assert planner.state is PlannerState.DISABLED
    assert planner.setpoint(0.0) is None
    assert planner.takeoff(0.75, 2.0, 10.0, FLOOR)
    assert planner.state is PlannerState.FLYING
    start, middle, end = (planner.setpoint(t) for t in (10.0, 11.0, 12.0))
    assert start is not None
    assert middle is not None
    assert end is not None
    assert start.position == (0.5, -0.25, 0.0)
    assert middle.position == pytest.approx((0.5, -0.25, 0.375))  # symmetric piece
    assert end.position == pytest.approx((0.5, -0.25, 0.75))
    assert end.velocity == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
    assert not planner.finished(11.99)
    assert planner.finished(12.0)
    held = planner.setpoint(30.0)
    assert held is not None
    assert held.position == pytest.approx((0.5, -0.25, 0.75))
    assert planner.state is PlannerState.FLYING  # a take-off holds its end


def test_landing_stops_the_planner_after_its_last_setpoint() -> None:
    planner = HlPlanner()
    planner.takeoff(0.5, 1.0, 0.0, FLOOR)
    planner.land(0.0, 1.5, 2.0, FLOOR)
    assert planner.run is not None
    assert planner.run.landing
    point = planner.setpoint(3.5)
    assert point is not None
    assert point.position == pytest.approx((0.5, -0.25, 0.0))
    assert planner.state is PlannerState.STOPPED
    assert planner.setpoint(3.51) is None
    assert not planner.finished(4.0)


def test_the_yaw_turns_the_shortest_way() -> None:
    planner = HlPlanner()
    planner.takeoff(0.5, 1.0, 0.0, Estimate((0.0, 0.0, 0.0), 3.0), yaw_rad=-3.0)
    end = planner.setpoint(1.0)
    assert end is not None
    assert end.yaw_rad == pytest.approx(2.0 * math.pi - 3.0)  # +0.28 rad, not -6
    # the current yaw (the setpoint's, while flying) wrapped into [-pi, pi), as the firmware
    planner.takeoff(0.5, 1.0, 2.0, Estimate((0.0, 0.0, 0.0), 1.0))
    held = planner.setpoint(3.0)
    assert held is not None
    assert held.yaw_rad == pytest.approx(-3.0)


def test_go_to_while_flying_starts_from_the_setpoint_and_keeps_its_velocity() -> None:
    planner = HlPlanner()
    planner.takeoff(0.5, 1.0, 0.0, FLOOR)
    planner.go_to((1.0, 0.0, 0.5), 0.0, 2.0, 2.0, FLOOR)
    before = planner.setpoint(3.0)
    assert before is not None
    assert before.velocity[0] > 0.3
    planner.go_to((0.0, 0.5, 0.25), 0.5, 1.0, 3.0, FLOOR, relative=True)
    after = planner.setpoint(3.0)
    assert after is not None
    assert after.position == pytest.approx(before.position)
    assert after.velocity == pytest.approx(before.velocity)
    assert after.acceleration == pytest.approx(before.acceleration)
    end = planner.setpoint(4.0)
    assert end is not None
    x, y, z = before.position
    assert end.position == pytest.approx((x, y + 0.5, z + 0.25))
    assert end.yaw_rad == pytest.approx(0.5)


def test_go_to_from_rest_starts_from_the_estimate_and_its_velocity() -> None:
    planner = HlPlanner()
    moving = Estimate((0.0, 0.0, 0.5), 0.0, velocity=(0.2, 0.0, 0.0))
    planner.go_to((1.0, 0.0, 0.5), 0.0, 2.0, 0.0, moving)
    start = planner.setpoint(0.0)
    assert start is not None
    assert start.velocity == (0.2, 0.0, 0.0)


def test_start_trajectory_relative_from_the_hover_point_then_stop() -> None:
    planner = HlPlanner()
    planner.takeoff(0.5, 1.0, 0.0, FLOOR)
    line = Trajectory((PolyPiece(2.0, (0, 0.5, 0, 0, 0, 0, 0, 0), *([(0.0,) * 8] * 3)),))
    assert not planner.start_trajectory(line, 2.0, FLOOR, time_scale=0.0)
    assert planner.start_trajectory(line, 2.0, FLOOR, relative_position=True, time_scale=2.0)
    end = planner.setpoint(6.0)
    assert end is not None
    assert end.position == pytest.approx((1.5, -0.25, 0.5))
    planner.stop()
    assert planner.state is PlannerState.STOPPED
    assert planner.setpoint(6.0) is None


def test_commands_that_are_not_finite_change_nothing() -> None:
    planner = HlPlanner()
    assert not planner.takeoff(math.nan, 1.0, 0.0, FLOOR)
    assert not planner.go_to((0.0, math.inf, 0.0), 0.0, 1.0, 0.0, FLOOR)
    assert planner.state is PlannerState.DISABLED


def test_apply_replays_a_wire_command_with_the_values_the_vehicle_reads() -> None:
    planner = HlPlanner()
    assert planner.apply(p.HlTakeoff(0.3, 1.0, use_current_yaw=True), 0.0, FLOOR)
    end = planner.setpoint(1.0)
    assert end is not None
    assert end.position[2] == struct.unpack("<f", struct.pack("<f", 0.3))[0] != 0.3
    line = Trajectory((PolyPiece(2.0, (0, 0.5, 0, 0, 0, 0, 0, 0), *([(0.0,) * 8] * 3)),))
    assert not planner.apply(p.HlStartTrajectory(2), 2.0, FLOOR, {1: line})  # not defined
    assert not planner.apply(p.HlDefineTrajectory(1, 0, 1), 2.0, FLOOR)
    assert planner.apply(p.HlStartTrajectory(1, relative_position=True), 2.0, FLOOR, {1: line})
    assert planner.run is not None
    assert planner.run.shift == pytest.approx(end.position)
    assert planner.apply(p.HlGoTo(0.5, 0.0, 0.0, 0.0, 1.0, relative=True), 3.0, FLOOR)
    assert planner.apply(p.HlLand(0.0, 1.0), 5.0, FLOOR)
    assert planner.run is not None
    assert planner.run.landing
    assert planner.apply(p.HlStop(), 5.5, FLOOR)
    assert planner.state is PlannerState.STOPPED
