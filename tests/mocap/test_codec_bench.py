"""Keep tools/bench/bench_vrpn_decode.py honest: every decoder it times must agree."""

from __future__ import annotations

from tests.tool_scripts import TOOLS, load_tool

BENCH = TOOLS / "bench" / "bench_vrpn_decode.py"


def test_benchmark_decoders_agree_on_a_small_stream() -> None:
    bench = load_tool(BENCH)
    ticks, count = bench.build_stream(bodies=4, rate=100.0, seconds=0.2)
    assert count == 80
    for chunk in (0, 1, 100, 1448):
        chunks = bench.rechunk(ticks, chunk)
        assert bench.decode_with_endpoint(chunks) == count
        assert bench.decode_with_stream(chunks) == count
        assert bench.decode_frames(chunks) == count
        assert bench.decode_naively(chunks) == count
