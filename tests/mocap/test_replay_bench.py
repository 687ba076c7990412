"""Keep tools/bench/bench_vrpn_replay.py honest: its synthetic recording is what it says, and
one replay is measured frame for frame with nothing lost (the timing target is the bench's)."""

from __future__ import annotations

import asyncio

from swarmctl.mocap.replay import parse_recording
from tests.tool_scripts import TOOLS, load_tool

BENCH = TOOLS / "bench" / "bench_vrpn_replay.py"


def test_the_synthetic_recording_is_about_100_hz_with_jitter() -> None:
    script = parse_recording(load_tool(BENCH).synthetic_recording(3, 2.0))
    assert script.devices == ("Body00", "Body01", "Body02")
    steps = [b.at_s - a.at_s for a, b in zip(script.frames, script.frames[1:], strict=False)]
    assert all(0.0101 < step < 0.0410 for step in steps[1:])
    assert len({round(step, 5) for step in steps}) > 10  # not a fixed period
    assert all(len(frame.messages) == 3 for frame in script.frames[1:])


def test_one_replay_is_measured_for_every_frame() -> None:
    bench = load_tool(BENCH)
    script = parse_recording(bench.synthetic_recording(2, 0.3))
    errors = asyncio.run(bench.replay_once(script, 0.0))
    assert len(errors) == len(script.frames) - 1
    assert all(error >= 0.0 for error in errors)
    assert bench.percentile([3.0, 1.0, 2.0], 0.5) == 2.0
    assert len(asyncio.run(bench.host_timer_errors(5, 0.001))) == 4
