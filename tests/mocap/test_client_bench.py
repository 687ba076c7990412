"""Keep tools/bench/bench_vrpn_client.py honest: both measurements run and count every pose."""

from __future__ import annotations

import asyncio

from tests.tool_scripts import TOOLS, load_tool

BENCH = TOOLS / "bench" / "bench_vrpn_client.py"


def test_the_encoded_stream_holds_what_it_says() -> None:
    bench = load_tool(BENCH)
    head, chunk, poses = bench.encode_stream(3, 10)
    assert poses == 30
    assert head.startswith(b"vrpn: ver. 07.")
    assert len(chunk) == 30 * 88  # one 24 + 64 byte Pos_Quat message per pose


def test_both_measurements_run_on_a_tiny_load() -> None:
    bench = load_tool(BENCH)
    poses, elapsed = asyncio.run(bench.blast(2, 0.05))
    assert poses > 0
    assert elapsed >= 0.05
    for tcp in (True, False):
        received, wall, rate = bench.sim(3, 100.0, 0.5, tcp=tcp)
        assert received >= 3 * 48
        assert wall > 0
        assert abs(rate - 100.0) < 1.0
