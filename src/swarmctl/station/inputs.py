"""Where the station's events come from: the vehicles, the links, the dongles, the recorder.

Each function reads one part of the outside world and hands what changed to ``feed`` (the
station's ``_feed``) as a core event; none of them decides anything.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.core import DongleSaturated, RecordingStopped, SnapshotDue, VehicleProblem
from swarmctl.radio.budget import estimate_budget
from swarmctl.radio.saturation import watch_dongles

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.core import Event, SwarmCore
    from swarmctl.mocap.client import VrpnClient
    from swarmctl.radio.saturation import SaturationWatch
    from swarmctl.recording.csv_sink import CsvSink
    from swarmctl.station.vehicles import VehicleRuntime

    Feed = Callable[[Event], None]

__all__ = ["SNAPSHOT_PERIOD_S", "new_telemetry", "poll", "problems", "watch_recording"]

SNAPSHOT_PERIOD_S = 0.1


def new_telemetry(vehicles: Sequence[VehicleRuntime], feed: Feed) -> None:
    """Each new telemetry sample (they come at 10 Hz; asked every tick), and the link change
    the first one brings (``ready``)."""
    for vehicle in vehicles:
        reading = vehicle.new_telemetry()
        if reading is not None:
            feed(reading)
            _status(vehicle, feed)


def _status(vehicle: VehicleRuntime, feed: Feed) -> None:
    status = vehicle.status_change()
    if status is not None:
        feed(status)


async def poll(
    config: StationConfig,
    vehicles: Sequence[VehicleRuntime],
    mocap: VrpnClient,
    core: SwarmCore,
    feed: Feed,
) -> None:
    """Link counters, link states, saturated dongles and a snapshot, ~10 times a second."""
    lost_after = config.flight.link_lost_after
    counters = {v.name: v.link.engine.counters for v in vehicles}
    saturation = watch_dongles(estimate_budget(config), counters)
    while True:
        for vehicle in vehicles:
            feed(vehicle.reading(lost_after))
            _status(vehicle, feed)
        _saturation(saturation, core, feed)
        feed(SnapshotDue(mocap.snapshot(asyncio.get_running_loop().time())))
        await asyncio.sleep(SNAPSHOT_PERIOD_S)


def _saturation(watch: SaturationWatch, core: SwarmCore, feed: Feed) -> None:
    """Dongles that cannot carry their traffic, with the cause (``radio.saturation``)."""
    tick = core.last_tick
    if tick is None or not watch.due(tick.t_s):
        return
    timing = core.timing()
    for dongle, text in watch.check(tick.t_s, timing.ticks, timing.late_ticks):
        feed(DongleSaturated(dongle, text))


async def problems(vehicle: VehicleRuntime, feed: Feed) -> None:
    """Why the vehicle's connect attempts fail, one event each."""
    while True:
        feed(VehicleProblem(vehicle.index, await vehicle.problems.get()))


async def watch_recording(sink: CsvSink | None, feed: Feed) -> None:
    """One event when the flight log stops being written; the flight itself goes on."""
    if sink is None:
        return
    failed = asyncio.Event()
    sink.on_error = lambda _error: failed.set()
    if sink.statistics().error is None:
        await failed.wait()
    feed(RecordingStopped(str(sink.statistics().error)))
