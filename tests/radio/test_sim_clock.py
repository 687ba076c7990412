"""The two clocks of simulated hardware: virtual and wall time."""

from __future__ import annotations

import pytest

from swarmctl.sim.clock import ManualClock, WallClock


def test_manual_clock_jumps_forward_and_never_back() -> None:
    clock = ManualClock(5.0)
    clock.sleep_until(7.5)
    assert clock.now() == 7.5
    clock.sleep_until(6.0)
    assert clock.now() == 7.5
    clock.advance(0.5)
    assert clock.now() == 8.0
    with pytest.raises(ValueError, match="cannot advance"):
        clock.advance(-1.0)


def test_manual_clock_follows_its_floor() -> None:
    outside = [0.0]
    clock = ManualClock(floor=lambda: outside[0])
    clock.sleep_until(1.0)
    outside[0] = 3.0
    assert clock.now() == 3.0
    outside[0] = 2.0  # the floor went back (it never should): the clock does not
    assert clock.now() == 3.0


def test_wall_clock_sleeps_only_for_the_time_left() -> None:
    now = [10.0]
    slept: list[float] = []

    def sleep(seconds: float) -> None:
        slept.append(seconds)
        now[0] += seconds

    clock = WallClock(monotonic=lambda: now[0], sleep=sleep)
    assert clock.now() == 0.0
    clock.sleep_until(0.25)
    clock.sleep_until(0.1)  # already past: no sleep at all
    assert slept == [0.25]
    assert clock.now() == pytest.approx(0.25)
