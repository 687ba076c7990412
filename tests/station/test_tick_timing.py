"""When the control tick fires: on the frame, not too often, and without frames by the fallback."""

from __future__ import annotations

import asyncio
import itertools

import pytest

from swarmctl.runtime import run_lockstep
from swarmctl.station.station import MIN_TICK_SPACING, next_tick

PERIOD = 0.01


def tick_times(frame_times: list[float], until: float) -> list[float]:
    """Loop times of the ticks ``next_tick`` gives for frames arriving at ``frame_times``."""

    async def main() -> list[float]:
        loop = asyncio.get_running_loop()
        frames = asyncio.Event()
        for t in frame_times:
            loop.call_at(t, frames.set)
        ticks: list[float] = []
        last = 0.0
        while last < until:
            last = await next_tick(frames, last, PERIOD)
            ticks.append(round(last, 6))
        return ticks

    return run_lockstep(main())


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
