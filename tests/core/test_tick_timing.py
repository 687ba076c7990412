"""When the control tick fires: on the frame, not too often, and without frames by the fallback.

The rule is a function of times (``tick_due``, ``fallback_at``); these tests drive a
``SwarmCore`` with frame times and the fallback deadlines it asks for, as plain numbers.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from swarmctl.config import load
from swarmctl.core import (
    MIN_TICK_SPACING,
    PoseFrame,
    SendSetpoints,
    SwarmCore,
    Tick,
    fallback_at,
    tick_due,
)

PERIOD = 0.01
ONE = Path(__file__).resolve().parents[2] / "configs" / "one.yaml"


def tick_times(frame_times: list[float], until: float) -> list[float]:
    """Times of the ticks a core started at 0 gives for frames arriving at ``frame_times``."""
    core = SwarmCore(load(ONE), 0.0, itertools.count().__next__)
    assert core.period_s == PERIOD
    frames = iter(sorted(frame_times))
    frame = next(frames, None)
    ticks: list[float] = []
    last = 0.0
    while last < until:
        deadline = core.next_deadline()
        assert deadline is not None
        if frame is not None and frame < deadline:
            now, event = frame, PoseFrame({})
            frame = next(frames, None)
        else:
            now, event = deadline, Tick()
        if any(isinstance(o, SendSetpoints) for o in core.handle(event, now)):
            ticks.append(round(now, 6))
            last = now
    return ticks


def test_ticks_on_every_frame_of_a_100_hz_stream() -> None:
    frames = [0.01 * k for k in range(1, 11)]
    assert tick_times(frames, 0.1) == pytest.approx(frames)


def test_the_frame_after_a_late_one_ticks_at_once() -> None:
    # 0.023 is 3 ms late, 0.030 comes on time 7 ms later: it must not wait for the fallback.
    assert tick_times([0.01, 0.023, 0.03, 0.04], 0.04) == [0.01, 0.023, 0.03, 0.04]


def test_a_240_hz_stream_is_thinned_to_no_more_than_the_spacing() -> None:
    frames = [k / 240 for k in range(1, 49)]
    ticks = tick_times(frames, 0.19)
    gaps = [b - a for a, b in itertools.pairwise(ticks)]
    assert min(gaps) >= MIN_TICK_SPACING * PERIOD - 1e-9
    assert all(t in [round(f, 6) for f in frames] for t in ticks)  # every tick is on a frame


def test_without_frames_the_fallback_ticks_every_one_and_a_half_periods() -> None:
    assert tick_times([], 0.04) == pytest.approx([0.015, 0.03, 0.045])


def test_the_rule_on_numbers() -> None:
    assert tick_due(0.1051, 0.1, PERIOD)  # just over half a period after the last tick
    assert not tick_due(0.1049, 0.1, PERIOD)
    assert fallback_at(0.1, PERIOD) == pytest.approx(0.115)
