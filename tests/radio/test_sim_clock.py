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


def test_wall_clock_learns_how_late_its_sleeps_wake_and_never_ends_early() -> None:
    now = [0.0]
    asked: list[float] = []

    def late_sleep(seconds: float) -> None:  # a timer that always wakes 80 µs late
        asked.append(seconds)
        now[0] += seconds + (80e-6 if seconds > 0 else 1e-6)

    clock = WallClock(monotonic=lambda: now[0], sleep=late_sleep, epoch=0.0)
    ends = []
    for _ in range(40):
        deadline = clock.now() + 1e-3
        clock.sleep_until(deadline)
        ends.append(clock.now() - deadline)
    assert all(end >= 0 for end in ends)
    assert ends[0] == pytest.approx(80e-6)
    assert max(ends[-10:]) < 10e-6  # the lead absorbed the lateness
    assert clock.lead_s == pytest.approx(80e-6, abs=5e-6)
    assert asked[-1] == pytest.approx(1e-3 - clock.lead_s, abs=10e-6)


def test_wall_clock_does_not_learn_a_descheduled_thread_as_timer_lateness() -> None:
    now = [0.0]

    def stalled_sleep(seconds: float) -> None:  # a busy machine: every wake-up 5 ms late
        now[0] += seconds + (5e-3 if seconds > 0 else 1e-6)

    clock = WallClock(monotonic=lambda: now[0], sleep=stalled_sleep, epoch=0.0)
    for _ in range(20):
        clock.sleep_until(clock.now() + 1e-3)
    assert clock.lead_s == pytest.approx(0.3e-3)
