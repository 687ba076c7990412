"""Keep tools/bench/bench_onboard.py honest: each part's core runs at a tiny size and counts."""

from __future__ import annotations

from tests.tool_scripts import TOOLS, load_tool

BENCH = TOOLS / "bench" / "bench_onboard.py"


def test_the_onboard_run_counts_frames_telemetry_and_misdeliveries() -> None:
    bench = load_tool(BENCH)
    result = bench.run_onboard([3, 2], "PA", "positions", 0.2)
    assert result.vehicles == 5
    assert result.frames == 20
    assert 0.0 <= result.on_time <= 1.0
    assert len(result.telemetry_hz) == len(result.polls_hz) == 5
    assert all(rate > 0 for rate in result.polls_hz)
    assert result.misdelivered == 0
    assert len(result.latencies) <= 5 * 20
    assert result.served <= 5


def test_the_pose_limit_is_computed_and_printed() -> None:
    bench = load_tool(BENCH)
    limit, computation = bench.largest_cr2_swarm(dongles=3)
    per_dongle = limit // 3
    assert limit == 3 * per_dongle
    assert f"{per_dongle} vehicles:" in computation
    assert f"{per_dongle + 1} vehicles:" in computation
    assert computation.count("does not fit") == 1
    result = bench.run_onboard([4], "CR2", "poses", 0.2)
    assert result.vehicles == 4
    assert result.frames == 20


def test_the_offboard_baseline_measures_setpoint_latency() -> None:
    bench = load_tool(BENCH)
    latencies = bench.run_offboard([2], "PA", 0.2)
    assert 0 < len(latencies) <= 2 * 20
    assert all(latency > 0 for latency in latencies)
    assert bench.percentile([3.0, 1.0, 2.0], 0.5) == 2.0
