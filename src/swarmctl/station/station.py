"""``Station``: the IO shell around the swarm core, and the safety stop that always ends a flight.

``Station(config, backends, ...).run()`` opens the mocap client and one radio scheduler per
dongle (through the injected ``Backends`` — real hardware or the simulated lab, the station
cannot tell) and runs every long-lived task in one ``asyncio.TaskGroup``: a session per vehicle,
the mocap frames, the fallback timer, the command and script queues, the status poll, the UI.
Each task only turns what it hears into an event for ``SwarmCore.handle`` (core/), and
``_feed`` sends every output where it goes: setpoints to the links, records to the recorder,
snapshots to the UI. A dongle unplugged mid-flight has its vehicles stopped at once by
another dongle (``station.safety_stop.stop_when_gone``, ``radio.takeover``).
Whatever ends the flight — ``q``, ``--duration``, a signal, a dongle
unplugged, a bug — the ``finally`` runs the safety stop before the radios close: stop setpoints
to every vehicle, and the e-stop broadcast only where a vehicle is not confirmed landed with its
motors stopped (``station.stop_plan``, from the core's ``at_stop()``), shielded from
cancellation and bounded in time (``station.safety_stop``); the records of that stop reach the
CSV through the core, as notes. After an onboard flight, the vehicles that stop confirmed
landed are rebooted over the radio (``station.rebooting``, ``flight.reboot_after_onboard``):
their e-stop watchdog would lock them otherwise.

A graceful quit (``q``, the end of ``--duration`` or of a script, a first signal through
``request_quit``) lands every airborne vehicle and exits once all are down (the core's rule), or
after ``flight.quit_timeout_s`` (this shell's timer) with the motors of the rest stopped; a
second quit stops the motors at once.
"""

from __future__ import annotations

import asyncio
import time
from typing import TYPE_CHECKING, Any

from swarmctl.commands import Quit
from swarmctl.core import (
    BroadcastFrame,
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
    TrajectoryUploaded,
    UploadTrajectory,
    WriteRecord,
)
from swarmctl.errors import SwarmctlError
from swarmctl.flight.states import FlightState
from swarmctl.model import LoopTiming, SwarmSnapshot
from swarmctl.radio.link import LinkState
from swarmctl.recording.csv_sink import run_sink
from swarmctl.recording.records import EventRecord
from swarmctl.station.backends import Backends, StationResult, UiRunner
from swarmctl.station.handle import StationHandle
from swarmctl.station.inputs import new_telemetry, poll, problems, watch_recording
from swarmctl.station.reboot_plan import RebootOutcome, plan_reboot, reboot_lines
from swarmctl.station.rebooting import confirm_reboots, send_reboots
from swarmctl.station.safety_stop import stop_and_record, stop_when_gone, vehicles_at_stop
from swarmctl.station.sending import kick_watchdogs, send_onboard
from swarmctl.station.vehicles import VehicleRuntime
from swarmctl.vehicle.trajectory_upload import upload_trajectory

if TYPE_CHECKING:
    from collections.abc import Callable, Coroutine, Mapping, Sequence

    from swarmctl.commands import Command
    from swarmctl.config.schema import StationConfig
    from swarmctl.core import Event, ScriptStep
    from swarmctl.mocap.client import VrpnClient
    from swarmctl.radio.scheduler import RadioScheduler, StopReport
    from swarmctl.recording.csv_sink import CsvSink
    from swarmctl.recording.records import Record
    from swarmctl.station.rebooting import PendingReboots
    from swarmctl.station.stop_plan import SafetyStopReport, VehicleAtStop
    from swarmctl.vehicle.toc_cache import TocCache

__all__ = ["Backends", "Station", "StationResult", "UiRunner"]

_SETTLED = frozenset({FlightState.GROUNDED, FlightState.EMERGENCY})
#: A trajectory upload (≈ 40 confirmed writes for the 8-piece figure-8) gets this long.
UPLOAD_TIMEOUT_S = 30.0
#: Trajectory uploads a dongle runs at once.
UPLOADS_PER_DONGLE = 4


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
        self._radios: Mapping[int, RadioScheduler] = {}
        self._group: asyncio.TaskGroup | None = None
        self._upload_slots: dict[int, asyncio.Semaphore] = {}
        self._records: asyncio.Queue[Record | None] = asyncio.Queue()
        self._snapshot: SwarmSnapshot | None = None
        self._quit_deadline: asyncio.TimerHandle | None = None
        self._stopping = False
        self._stop_report: SafetyStopReport | None = None
        self._reboots: PendingReboots | None = None
        self._reboot_outcome: RebootOutcome | None = None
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
                    if self._reboots is not None:
                        await self._confirm_reboots(self._reboots)
                    self._records.put_nowait(None)
        except* SwarmctlError as group:
            raise _first(group) from None
        core = self.core
        return StationResult(
            duration_s=loop.time() - started,
            final_states={} if core is None else core.flight_states(),
            stop_reports=tuple(reports),
            alerts=() if core is None else tuple(core.alerts),
            timing=LoopTiming() if core is None else core.timing(),
            safety_stop=self._stop_report,
            reboot=self._reboot_outcome,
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
                VehicleRuntime(
                    i,
                    v,
                    links[v.name],
                    onboard=self.config.onboard,
                    firmware_params=self.config.control.firmware_params,
                )
                for i, v in enumerate(self.config.vehicles)
            ]
            self._radios = radios
            self._vehicles = vehicles
            self.core = core = SwarmCore(self.config, loop.time(), time.perf_counter)
            self._feed(Note("station started"))
            try:
                async with asyncio.TaskGroup() as group:
                    self._group = group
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
                    if core.onboard is not None:
                        group.create_task(kick_watchdogs(radios, core.onboard.command_pipes()))
                    for index in radios:
                        group.create_task(stop_when_gone(radios, index, self._note_radio))
            except* _Finished:
                pass
            finally:
                self._stopping = True
                for timer in (self._fallback, self._quit_deadline):
                    if timer is not None:
                        timer.cancel()
                at_stop = vehicles_at_stop([v.link for v in vehicles], core.at_stop())
                report = await stop_and_record(
                    at_stop,
                    radios,
                    lambda text: self._feed(Note(text)),
                    watchdog_armed=self.config.onboard,
                )
                self._stop_report = report
                reports.extend(report.dongles)
                self._feed(SnapshotDue(mocap.snapshot(loop.time()), final=True))
                self.done.set()
                if core.onboard is not None:
                    await self._send_reboots(vehicles, at_stop, report)
                if report.interruptions:
                    raise asyncio.CancelledError  # held off until the stop had finished

    # -- after an onboard flight: reboot what the watchdog would lock (station.rebooting) -----

    async def _send_reboots(
        self,
        vehicles: Sequence[VehicleRuntime],
        at_stop: Sequence[VehicleAtStop],
        report: SafetyStopReport,
    ) -> None:
        """Reboot what the stop confirmed, unless the configuration or a cancellation the
        stop held off (the program is being torn down) says not to; the latter is reported
        at once."""
        core = self.core
        assert core is not None
        infos = [v.supervisor_info for v in core.vehicles]
        plan = plan_reboot(at_stop, report, infos, enabled=self.config.flight.reboot_after_onboard)
        if report.interruptions and plan.reboot:
            self._reboot_outcome = RebootOutcome(plan, skipped="the stop was interrupted")
            for line in reboot_lines(self._reboot_outcome):
                self._feed(Note(f"reboot: {line}"))
            return
        self._reboots = await send_reboots(plan, {v.link.name: v.link for v in vehicles})

    async def _confirm_reboots(self, pending: PendingReboots) -> None:
        outcome = await confirm_reboots(pending, self.config, self.backends)
        self._reboot_outcome = outcome
        for line in reboot_lines(outcome):
            self._feed(Note(f"reboot: {line}"))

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
            elif isinstance(output, UploadTrajectory):
                if self._group is not None and not self._stopping:
                    self._group.create_task(self._upload(output))
            elif not self._stopping or (
                not isinstance(output, BroadcastFrame) and output.emergency
            ):
                send_onboard(output, self._radios, self._vehicles)
        if self._stopping:
            return  # the flight's tasks are gone: no fallback tick, no quit timer
        deadline = core.next_deadline()
        if deadline is not None and (self._fallback is None or self._fallback.when() != deadline):
            if self._fallback is not None:
                self._fallback.cancel()
            self._fallback = loop.call_at(deadline, self._wake.set)
        if core.ready is not self._ready.is_set():
            (self._ready.set if core.ready else self._ready.clear)()
        if self._quit_deadline is None and core.quitting:
            self._arm_quit_deadline(core)

    # -- quitting ---------------------------------------------------------------------------

    def request_quit(self, *, immediate: bool, reason: str) -> bool:
        """Quit from outside the station's tasks (a signal handler); False before it flies.

        Not ``immediate``: a quit as ``q`` gives it (land every airborne vehicle, then exit,
        bounded by ``flight.quit_timeout_s``; a quit already under way turns into a stop now).
        ``immediate``: stop the motors now. Once the station has begun to stop, a request only
        adds a note. Before the core exists (connecting) nothing has flown and the caller may
        simply cancel.
        """
        if self.core is None:
            return False
        if self.done.is_set() or self._stopping:
            self._feed(Note(f"{reason}: already stopping"))
            return True
        if not immediate:
            limit = self.config.flight.quit_timeout_s
            self._feed(Note(f"{reason}: landing (at most {limit:g} s)"))
            self._feed(OperatorCommand(Quit()))
            return True
        self._feed(Note(f"{reason}: stopping the motors now"))
        self._feed(OperatorCommand(Quit(immediate=True)))
        self.done.set()
        return True

    def _arm_quit_deadline(self, core: SwarmCore) -> None:
        """The landing of a graceful quit ends after ``flight.quit_timeout_s`` at the latest."""
        loop = asyncio.get_running_loop()
        limit = self.config.flight.quit_timeout_s

        def expired() -> None:
            if self.done.is_set() or self._stopping:
                return
            airborne = [
                f"{vehicle.name} {state.name}"
                for vehicle, (state, _flew) in zip(self._vehicles, core.at_stop(), strict=True)
                if state not in _SETTLED
            ]
            self._feed(
                Note(
                    f"quit: not landed after {limit:g} s ({', '.join(airborne) or 'none'}): "
                    "stopping the motors now"
                )
            )
            self.done.set()

        self._quit_deadline = loop.call_later(limit, expired)

    def _note_radio(self, text: str) -> None:
        self._feed(Note(text))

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

    async def _upload(self, output: UploadTrajectory) -> None:
        """Onboard mode: one vehicle's trajectory upload, reported back to the core."""
        runtime = self._vehicles[output.vehicle]
        core = self.core
        assert core is not None
        assert core.onboard is not None
        # A few uploads at a time per dongle: each gets more of the dongle's little unicast air.
        slot = self._upload_slots.setdefault(
            core.onboard.routes[output.vehicle].radio, asyncio.Semaphore(UPLOADS_PER_DONGLE)
        )
        error = None
        try:
            if runtime.vehicle is None:
                raise SwarmctlError("not connected")
            async with slot:
                async with asyncio.timeout(UPLOAD_TIMEOUT_S):  # its own time, not the queue's
                    await upload_trajectory(runtime.vehicle, output.upload)
        except SwarmctlError as exc:
            error = str(exc)
        except TimeoutError:
            error = f"not confirmed within {UPLOAD_TIMEOUT_S:g} s"
        if not self._stopping:
            self._feed(TrajectoryUploaded(output.vehicle, error))

    async def _pump(self, queue: asyncio.Queue[Any], event: Callable[[Any], Event]) -> None:
        while True:
            self._feed(event(await queue.get()))

    async def _finish_when_done(self) -> None:
        await self.done.wait()
        raise _Finished

    async def _end_after(self, duration_s: float) -> None:
        await asyncio.sleep(duration_s)
        await self.commands.put(Quit())  # the landing is bounded by quit_timeout_s


def _first(group: BaseExceptionGroup[SwarmctlError]) -> SwarmctlError:
    """The first swarmctl error in a (possibly nested) exception group."""
    first = group.exceptions[0]
    while isinstance(first, BaseExceptionGroup):
        first = first.exceptions[0]
    return first
