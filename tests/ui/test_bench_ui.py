"""Keep tools/bench/bench_ui.py honest: its frames fit the terminal, its 49-vehicle swarm loads."""

from __future__ import annotations

from typing import TYPE_CHECKING

from tests.tool_scripts import TOOLS, load_tool

if TYPE_CHECKING:
    from pathlib import Path

BENCH = TOOLS / "bench" / "bench_ui.py"


def test_every_frame_the_benchmark_times_fits_its_terminal() -> None:
    bench = load_tool(BENCH)
    costs = bench.frame_costs(sizes=(4, 49), terminals=((80, 24), (120, 40)), frames=2)
    assert [(c.vehicles, c.width, c.height) for c in costs] == [
        (4, 80, 24),
        (49, 80, 24),
        (4, 120, 40),
        (49, 120, 40),
    ]
    for cost in costs:
        assert cost.lines <= cost.height
        assert cost.columns <= cost.width
        assert cost.live_ms > 0
        assert cost.naive_ms > 0


def test_the_benchmark_swarm_has_49_vehicles_on_three_dongles(tmp_path: Path) -> None:
    bench = load_tool(BENCH)
    path = tmp_path / "swarm49.yaml"
    path.write_text(bench.swarm49_yaml(), encoding="utf-8")
    from swarmctl.config import load

    config = load(path)
    assert len(config.vehicles) == 49
    assert [len(config.vehicles_on(radio.index)) for radio in config.radios] == [17, 17, 15]
    layout = bench.swarm_layout(49)
    assert [len(group.vehicles) for group in layout.dongles] == [17, 17, 15]
