"""Keep tools/bench/bench_station.py honest: part (a) ticks both modes at a tiny size, and each
mode carries out what its station does (setpoints, or frame broadcasts) every frame."""

from __future__ import annotations

import numpy as np

from tests.tool_scripts import TOOLS, load_tool

BENCH = TOOLS / "bench" / "bench_station.py"


def test_both_modes_hover_and_carry_out_every_frame() -> None:
    bench = load_tool(BENCH)
    rng = np.random.default_rng(1)
    offboard = bench.TickBench(3, onboard=False)
    onboard = bench.TickBench(3, onboard=True)
    assert not offboard.config.onboard
    assert onboard.config.onboard
    frames = bench.hover_frames(offboard.config, 5, rng)
    assert offboard.run(frames) > 0.0  # ``run`` checks that the swarm hovers
    assert onboard.run(frames) > 0.0  # … and, onboard, that every frame was broadcast
    assert all(len(link.last) == 15 for link in offboard.links)  # one RPYT setpoint each
    # Onboard: no setpoint; one high-level command each, the go-to that holds the hover.
    assert [link.commands for link in onboard.links] == [1, 1, 1]
    sent = [s for s in onboard.radios.values() if s.frame_count]
    assert sum(s.frame_count for s in sent) == 5
    packets = [raw for s in sent for raw in s.frames.values()]
    assert [len(raw) for raw in packets[0]] == [1 + 3 * 7]  # three packed positions, §5


def test_the_interleaved_rounds_give_one_timing_per_mode() -> None:
    bench = load_tool(BENCH)
    timing = bench.bench_modes(2, 4, 2, np.random.default_rng(2))
    assert timing.n == 2
    assert timing.offboard_us > 0.0
    assert timing.onboard_us > 0.0
    assert timing.ratio == timing.onboard_us / timing.offboard_us
