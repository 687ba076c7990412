"""``Station``: the IO shell around the swarm core, and the safety stop that always ends a flight.

``Station(config, backends, ...).run()`` opens the mocap client and one radio scheduler per
dongle (through the injected ``Backends`` — real hardware or the simulated lab, the station
cannot tell) and runs every long-lived task in one ``asyncio.TaskGroup``: a session per vehicle,
the mocap frames, the fallback timer, the command and script queues, the status poll, the UI.
Each task only turns what it hears into an event for ``SwarmCore.handle`` (core/), and
``_feed`` sends every output where it goes: setpoints to the links, records to the recorder,
snapshots to the UI. Whatever ends the flight — ``q``, ``--duration``, Ctrl-C, SIGTERM, a dongle
unplugged, a bug — the ``finally`` sends every vehicle stop setpoints and an emergency-stop
broadcast before the radios close, and the records of that stop reach the CSV.
"""

from __future__ import annotations

import asyncio
import logging
import time
from typing import TYPE_CHECKING, Any

from swarmctl.commands import Quit
from swarmctl.core import (
    Finish,
    Note,
    OperatorCommand,
    PoseFrame,
    PublishSnapshot,
    RaiseAlert,
    SendSetpoints,
    SnapshotDue,
    SwarmCore,
    Tick,
    WriteRecord,
)
from swarmctl.errors import SwarmctlError
from swarmctl.model import LoopTiming, SwarmSnapshot
from swarmctl.radio.link import LinkState
from swarmctl.recording.csv_sink import run_sink
from swarmctl.recording.records import EventRecord
from swarmctl.station.backends import Backends, StationResult, UiRunner
from swarmctl.station.handle import StationHandle
from swarmctl.station.inputs import new_telemetry, poll, problems, watch_recording
from swarmctl.station.vehicles import VehicleRuntime

if TYPE_CHECKING:
    from collections.abc import Callable, Coroutine, Mapping, Sequence

    from swarmctl.commands import Command
    from swarmctl.config.schema import StationConfig
    from swarmctl.core import Event, ScriptStep
    from swarmctl.mocap.client import VrpnClient
    from swarmctl.radio.scheduler import RadioScheduler, StopReport
    from swarmctl.recording.csv_sink import CsvSink
    from swarmctl.recording.records import Record
    from swarmctl.vehicle.toc_cache import TocCache

__all__ = ["Backends", "Station", "StationResult", "UiRunner"]

_log = logging.getLogger("swarmctl.station")

#: After a graceful quit (``q``, end of ``--duration``), stop the motors anyway after this long.
QUIT_LANDING_TIMEOUT_S = 20.0


class _Finished(Exception):  # noqa: N818 - a control-flow signal, not an error
    """Raised inside the TaskGroup to end the flight once ``done`` is set."""


class Station:
    """One flight of the configured swarm (see the module docstring)."""

    def __init__(
        self,
        config: StationConfig,
        backends: Backends,
        *,
        toc_cache: TocCache,
        sink: CsvSink | None = None,
        duration_s: float | None = None,
        ui: UiRunner | None = None,
        extras: Sequence[Callable[[StationHandle], Coroutine[Any, Any, None]]] = (),
    ) -> None:
        self.config, self.backends, self.toc_cache, self.sink = config, backends, toc_cache, sink
        self.duration_s, self.ui, self.extras = duration_s, ui, tuple(extras)
        self.commands: asyncio.Queue[Command] = asyncio.Queue(maxsize=256)
        self.steps: asyncio.Queue[ScriptStep] = asyncio.Queue(maxsize=256)
        self.done = asyncio.Event()
        self.core: SwarmCore | None = None
        self._ready = asyncio.Event()
        self._wake = asyncio.Event()
        self._fallback: asyncio.TimerHandle | None = None
        self._vehicles: list[VehicleRuntime] = []
        self._records: asyncio.Queue[Record | None] = asyncio.Queue()
        self._snapshot: SwarmSnapshot | None = None
        self.handle = StationHandle(
            self.commands,
            self.steps,
            self._ready,
            self.done,
            self._note,
            self.snapshot,
            self._link_stats,
        )

    def snapshot(self) -> SwarmSnapshot | None:
        """The newest snapshot (None until the first one): what the UI renders."""
        return self._snapshot

    async def run(self) -> StationResult:
        """Fly until quit; always end with the safety stop.

        Raises:
            SwarmctlError: the first error that ended the flight (mocap unreachable, no
                dongle …), after the safety stop.
        """
        loop = asyncio.get_running_loop()
        started = loop.time()
        reports: list[StopReport] = []
        try:
            async with asyncio.TaskGroup() as outer:
                outer.create_task(self._consume())
                try:
                    await self._fly(reports)
                finally:
                    self._records.put_nowait(None)
        except* SwarmctlError as group:
            raise _first(group) from None
        core = self.core
        return StationResult(
            duration_s=loop.time() - started,
            final_states={} if core is None else core.final_states(),
            stop_reports=tuple(reports),
            alerts=() if core is None else tuple(core.alerts),
            timing=LoopTiming() if core is None else core.timing(),
        )

    async def _consume(self) -> None:
        if self.sink is not None:
            await run_sink(self.sink, self._records, asyncio.get_running_loop().time)
            return
        while await self._records.get() is not None:
            pass

    async def _fly(self, reports: list[StopReport]) -> None:
        loop = asyncio.get_running_loop()
        async with self.backends.open_mocap() as mocap, self.backends.open_radios() as radios:
            links = {link.name: link for sched in radios.values() for link in sched.links}
            vehicles = [
                VehicleRuntime(i, v, links[v.name]) for i, v in enumerate(self.config.vehicles)
            ]
            self._vehicles = vehicles
            self.core = core = SwarmCore(self.config, loop.time(), time.perf_counter)
            self._feed(Note("station started"))
            try:
                async with asyncio.TaskGroup() as group:
                    for vehicle in vehicles:
                        group.create_task(vehicle.run(self.toc_cache))
                        group.create_task(problems(vehicle, self._feed))
                    group.create_task(self._frames(mocap))
                    group.create_task(self._timer())
                    group.create_task(self._pump(self.commands, OperatorCommand))
                    group.create_task(self._pump(self.steps, lambda step: step))
                    group.create_task(poll(self.config, vehicles, mocap, core, self._feed))
                    if self.duration_s is not None:
                        group.create_task(self._end_after(self.duration_s))
                    if self.ui is not None:
                        group.create_task(self.ui(self.snapshot, self.commands, self.done))
                    for extra in self.extras:
                        group.create_task(extra(self.handle))
                    group.create_task(self._finish_when_done())
                    group.create_task(watch_recording(self.sink, self._feed))
            except* _Finished:
                pass
            finally:
                if self._fallback is not None:
                    self._fallback.cancel()
                reports.extend(await self._safety_stop(radios))
                self._feed(SnapshotDue(mocap.snapshot(loop.time()), final=True))
                self.done.set()

    # -- events in, outputs out -------------------------------------------------------------

    def _feed(self, event: Event) -> None:
        """Hand one event to the core and send each output where it goes."""
        core = self.core
        assert core is not None
        loop = asyncio.get_running_loop()
        for output in core.handle(event, loop.time()):
            if isinstance(output, SendSetpoints):
                lost = LinkState.LOST
                for vehicle, packet in zip(self._vehicles, output.packets, strict=True):
                    link = vehicle.link
                    if link.state is not lost:
                        link.set_setpoint(packet)
            elif isinstance(output, WriteRecord):
                self._records.put_nowait(output.record)
            elif isinstance(output, RaiseAlert):
                self._records.put_nowait(EventRecord.from_alert(output.alert))
            elif isinstance(output, PublishSnapshot):
                self._snapshot = output.snapshot
            elif isinstance(output, Finish):
                self.done.set()
        deadline = core.next_deadline()
        if deadline is not None and (self._fallback is None or self._fallback.when() != deadline):
            if self._fallback is not None:
                self._fallback.cancel()
            self._fallback = loop.call_at(deadline, self._wake.set)
        if core.ready is not self._ready.is_set():
            (self._ready.set if core.ready else self._ready.clear)()

    def _note(self, text: str) -> None:
        if self.core is not None:
            self._feed(Note(f"script: {text}"))

    def _link_stats(self) -> dict[str, Any]:
        return {v.name: v.link.statistics() for v in self._vehicles}

    async def _frames(self, mocap: VrpnClient) -> None:
        async for frame in mocap.frames():
            new_telemetry(self._vehicles, self._feed)
            self._feed(PoseFrame(frame.poses))

    async def _timer(self) -> None:
        while True:
            await self._wake.wait()
            self._wake.clear()
            new_telemetry(self._vehicles, self._feed)
            self._feed(Tick())

    async def _pump(self, queue: asyncio.Queue[Any], event: Callable[[Any], Event]) -> None:
        while True:
            self._feed(event(await queue.get()))

    async def _finish_when_done(self) -> None:
        await self.done.wait()
        raise _Finished

    async def _end_after(self, duration_s: float) -> None:
        await asyncio.sleep(duration_s)
        await self.commands.put(Quit())
        await asyncio.sleep(QUIT_LANDING_TIMEOUT_S)
        await self.commands.put(Quit(immediate=True))

    async def _safety_stop(self, radios: Mapping[int, RadioScheduler]) -> list[StopReport]:
        """Stop setpoints and the e-stop broadcast to every vehicle on every dongle."""
        self._feed(Note("safety stop: stop setpoints + e-stop to all"))
        results = await asyncio.gather(*(sched.stop_all() for sched in radios.values()))
        for report in results:
            text = f"stopped {', '.join(report.reached) or 'none'} in {report.duration_s:.3f} s"
            if report.unreached:
                text += f"; NOT reached: {', '.join(report.unreached)}"
            if report.errors:
                text += f"; {'; '.join(report.errors)}"
            self._feed(Note(text))
            getattr(_log, "warning" if report.unreached else "info")("safety stop: %s", text)
        return list(results)


def _first(group: BaseExceptionGroup[SwarmctlError]) -> SwarmctlError:
    """The first swarmctl error in a (possibly nested) exception group."""
    first = group.exceptions[0]
    while isinstance(first, BaseExceptionGroup):
        first = first.exceptions[0]
    return first
