"""Take-off ramp, landing descent, speed-limited moves and the follow rate limiter."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from swarmctl.control import LandingDescent, StraightMove, TakeoffRamp, rate_limit


def test_takeoff_ramp_is_smooth_from_the_current_height() -> None:
    ramp = TakeoffRamp(start_z=0.03, target_z=0.5, t0=10.0, duration_s=2.0)
    assert ramp.height(9.0) == pytest.approx(0.03)
    assert ramp.height(10.0) == pytest.approx(0.03)
    assert ramp.height(11.0) == pytest.approx((0.03 + 0.5) / 2)
    assert ramp.height(12.0) == pytest.approx(0.5)
    assert ramp.height(20.0) == pytest.approx(0.5)
    assert not ramp.done(11.99)
    assert ramp.done(12.0)
    times = np.linspace(10.0, 12.0, 201)
    heights = np.array([ramp.height(t) for t in times])
    speeds = np.diff(heights) / np.diff(times)
    assert np.all(speeds >= 0)
    assert speeds[0] < 0.01
    assert speeds[-1] < 0.01
    assert speeds.max() == pytest.approx(1.875 * 0.47 / 2.0, rel=0.01)  # min-jerk peak


def test_zero_duration_ramp_jumps() -> None:
    ramp = TakeoffRamp(0.0, 0.5, 0.0, 0.0)
    assert ramp.height(0.0) == 0.5
    assert ramp.done(0.0)


def test_landing_descends_at_constant_speed_to_the_floor() -> None:
    descent = LandingDescent(start_z=0.6, t0=5.0, speed_mps=0.3)
    assert descent.height(5.0) == pytest.approx(0.6)
    assert descent.height(6.0) == pytest.approx(0.3)
    assert descent.height(7.0) == pytest.approx(0.0)
    assert descent.height(9.0) == 0.0
    assert descent.floor_t == pytest.approx(7.0)
    assert LandingDescent(0.6, 0.0, 0.0).floor_t == math.inf


def test_straight_move_respects_the_speed_limit() -> None:
    move = StraightMove(start=(0.0, 0.0, 0.5), target=(0.3, 0.4, 0.5), t0=1.0, speed_mps=0.5)
    assert move.distance_m == pytest.approx(0.5)
    assert move.end_t == pytest.approx(2.0)
    assert move.position(1.0) == pytest.approx((0.0, 0.0, 0.5))
    assert move.position(1.5) == pytest.approx((0.15, 0.2, 0.5))
    assert move.position(5.0) == (0.3, 0.4, 0.5)
    assert move.done(2.0)
    assert not move.done(1.9)
    points = [move.position(1.0 + k * 0.01) for k in range(120)]
    steps = [math.dist(a, b) for a, b in itertools.pairwise(points)]
    assert max(steps) <= 0.5 * 0.01 + 1e-12


def test_zero_length_move_is_done_at_once() -> None:
    move = StraightMove((1.0, 1.0, 1.0), (1.0, 1.0, 1.0), 3.0, 0.5)
    assert move.done(3.0)
    assert move.position(3.0) == (1.0, 1.0, 1.0)


def test_rate_limit_moves_at_most_one_step() -> None:
    assert rate_limit((0, 0, 0), (0.03, 0.04, 0), 0.1) == (0.03, 0.04, 0)
    limited = rate_limit((0.0, 0.0, 0.0), (3.0, 4.0, 0.0), 0.5)
    assert limited == pytest.approx((0.3, 0.4, 0.0))
    assert rate_limit((1.0, 1.0, 1.0), (2.0, 1.0, 1.0), 0.0) == (1.0, 1.0, 1.0)
