"""A dongle carrying more vehicles than it can: one alert with its cause, then counts only.

Six vehicles on one simulated Crazyradio PA (docs/radio.md: about 3 fit at 100 Hz), in
lockstep: the virtual clock never runs late, so the cause must be the dongle, not the station.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.config import loads
from tests.station.flying import fly

if TYPE_CHECKING:
    from pathlib import Path

    from swarmctl.sim.world import SimWorld
    from swarmctl.station import StationHandle

SIX_ON_ONE_PA = """
radios: [{index: 0, arc: 3}]
mocap: {server: tcp://127.0.0.1:3883, rate_hz: 100, stale_after_s: 0.1}
vehicles:
VEHICLES
sim: {seed: 5, dongle_model: PA}
"""


def _config() -> str:
    rows = [
        f"  - {{name: cf{i}, uri: radio://0/80/2M/E7E7E7E70{i}, start: [{i * 0.4 - 1.2}, 0, 0]}}"
        for i in range(1, 7)
    ]
    return SIX_ON_ONE_PA.replace("VEHICLES", "\n".join(rows))


def test_a_saturated_dongle_is_one_alert_then_a_count_and_the_csv_keeps_all(
    tmp_path: Path,
) -> None:
    config = loads(_config(), "six.yaml")
    seen: list[str] = []

    async def watch(station: StationHandle, _world: SimWorld, _marks: dict[str, float]) -> None:
        deadline = asyncio.get_running_loop().time() + 40.0  # virtual seconds
        while asyncio.get_running_loop().time() < deadline:
            snap = station.snapshot()
            for alert in () if snap is None else snap.alerts:
                if "saturated" in alert.text and alert.text not in seen:
                    seen.append(alert.text)
            if len(seen) >= 2:
                await asyncio.sleep(3.5)  # three more checks, held back, before the end
                station.finish()
                return
            await asyncio.sleep(0.1)
        station.finish()

    flight = fly(config, tmp_path, watch)
    assert flight.error is None, flight.error
    assert len(seen) >= 2, seen
    first, summary = seen[:2]
    assert first.startswith("radio 0 saturated: cf")
    assert "cause: the dongle is full" in first
    assert "(×" in summary
    assert summary.endswith(" in the last 10 s)")
    count = int(summary.rsplit("(×", 1)[1].split(" ", 1)[0])
    in_csv = [e for e in flight.events if e["kind"] == "alert" and "saturated" in e["text"]]
    # One check a second: the summary counts the repeats of its window, the CSV keeps each.
    assert count >= 5
    assert len(in_csv) >= count + 1
    assert not any("(×" in e["text"] for e in in_csv)
    # The repeats held back when the flight ended are counted in the last alerts.
    assert flight.result is not None
    last = [a.text for a in flight.result.alerts if "saturated" in a.text][-1]
    assert last != summary
    assert last.endswith((" in the last 3 s)", " in the last 4 s)")), last
