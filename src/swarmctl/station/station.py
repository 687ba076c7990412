"""``Station``: the root TaskGroup of a flight, and the safety stop that always ends it.

``Station(config, backends, ...).run()`` opens the mocap client and one radio scheduler per
dongle (through the injected ``Backends`` — real hardware or the simulated lab, the station
cannot tell), then runs every long-lived task as a child of one ``asyncio.TaskGroup``: a
session per vehicle, the 100 Hz control tick, the operator's commands, the snapshot publisher,
the recorder and the UI. Whatever ends the flight — ``q``, ``--duration``, Ctrl-C, SIGTERM, a
dongle unplugged, a bug — the ``finally`` sends every vehicle stop setpoints and an
emergency-stop broadcast before the radios close, and the records of that stop reach the CSV.

The control tick follows the mocap: each new frame triggers a tick, and a timer fallback at 1.5
periods keeps the loop going (and the failsafes watching) when the mocap falls silent.
"""

from __future__ import annotations

import asyncio
import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeAlias

from swarmctl.commands import Quit
from swarmctl.errors import IllegalTransition, SwarmctlError
from swarmctl.flight import states as ev
from swarmctl.model import LoopTiming, SwarmSnapshot
from swarmctl.recording.csv_sink import run_sink
from swarmctl.recording.records import EventKind
from swarmctl.station.control_loop import ControlLoop
from swarmctl.station.operator import Operator, QuitMode
from swarmctl.station.vehicles import VehicleRuntime

if TYPE_CHECKING:
    from collections.abc import Callable, Coroutine, Mapping, Sequence
    from contextlib import AbstractAsyncContextManager

    from swarmctl.commands import Command
    from swarmctl.config.schema import StationConfig
    from swarmctl.mocap.client import VrpnClient
    from swarmctl.model import Alert
    from swarmctl.radio.scheduler import RadioScheduler, StopReport
    from swarmctl.recording.csv_sink import CsvSink
    from swarmctl.recording.records import Record
    from swarmctl.vehicle.toc_cache import TocCache

__all__ = ["MIN_TICK_SPACING", "Backends", "Station", "StationResult", "UiRunner", "next_tick"]

_log = logging.getLogger("swarmctl.station")

SNAPSHOT_PERIOD_S = 0.1
#: A mocap frame triggers a tick only this many control periods after the previous one. Half a
#: period still keeps a 240 Hz mocap from ticking at 240 Hz, and lets the frame that follows a
#: late one (network or mocap-PC jitter: 3 ms late, the next one on time) tick at once; at 0.8
#: that frame was skipped and its pose used 8 ms old by the fallback tick.
MIN_TICK_SPACING = 0.5
#: After a graceful quit (``q``, end of ``--duration``), stop the motors anyway after this long.
QUIT_LANDING_TIMEOUT_S = 20.0
_SETTLED = frozenset({ev.FlightState.GROUNDED, ev.FlightState.EMERGENCY})

#: ``ui(snapshots, commands, done)``: the terminal UI, the headless logger, or a test's driver.
UiRunner: TypeAlias = (
    "Callable[[Callable[[], SwarmSnapshot | None], asyncio.Queue[Command], asyncio.Event], "
    "Coroutine[Any, Any, None]]"
)


@dataclass(frozen=True, slots=True)
class Backends:
    """How the station reaches the outside world (real or simulated)."""

    open_mocap: Callable[[], AbstractAsyncContextManager[VrpnClient]]
    open_radios: Callable[[], AbstractAsyncContextManager[Mapping[int, RadioScheduler]]]


@dataclass(frozen=True, slots=True)
class StationResult:
    """How a flight ended."""

    duration_s: float
    final_states: Mapping[str, str]
    stop_reports: tuple[StopReport, ...]
    alerts: tuple[Alert, ...]
    timing: LoopTiming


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
        extras: Sequence[Callable[[Station], Coroutine[Any, Any, None]]] = (),
    ) -> None:
        self.config = config
        self.backends = backends
        self.toc_cache = toc_cache
        self.sink = sink
        self.duration_s = duration_s
        self.ui = ui
        self.extras = tuple(extras)
        self.commands: asyncio.Queue[Command] = asyncio.Queue(maxsize=256)
        self.done = asyncio.Event()
        self.operator = Operator([v.name for v in config.vehicles])
        self.control: ControlLoop | None = None
        self._snapshot: SwarmSnapshot | None = None

    def snapshot(self) -> SwarmSnapshot | None:
        """The newest snapshot (None until the first one): what the UI renders."""
        return self._snapshot

    # -- the flight -------------------------------------------------------------------------

    async def run(self) -> StationResult:
        """Fly until quit; always end with the safety stop.

        Raises:
            SwarmctlError: the first error that ended the flight (mocap unreachable, no
                dongle …), after the safety stop.
        """
        loop = asyncio.get_running_loop()
        started = loop.time()
        records: asyncio.Queue[Record | None] = asyncio.Queue()
        reports: list[StopReport] = []
        try:
            async with asyncio.TaskGroup() as outer:
                outer.create_task(self._consume(records))
                try:
                    await self._fly(records, reports)
                finally:
                    records.put_nowait(None)
        except* SwarmctlError as group:
            raise _first(group) from None
        control = self.control
        return StationResult(
            duration_s=loop.time() - started,
            final_states={}
            if control is None or control.last_tick is None
            else {v.name: control.last_tick.states[i].name for i, v in enumerate(control.vehicles)},
            stop_reports=tuple(reports),
            alerts=() if control is None else tuple(control.alerts),
            timing=control.timer.snapshot() if control is not None else LoopTiming(),
        )

    async def _consume(self, records: asyncio.Queue[Record | None]) -> None:
        if self.sink is not None:
            await run_sink(self.sink, records, asyncio.get_running_loop().time)
            return
        while await records.get() is not None:
            pass

    async def _fly(self, records: asyncio.Queue[Record | None], reports: list[StopReport]) -> None:
        async with self.backends.open_mocap() as mocap, self.backends.open_radios() as radios:
            links = {link.name: link for sched in radios.values() for link in sched.links}
            vehicles = [
                VehicleRuntime(i, v, links[v.name]) for i, v in enumerate(self.config.vehicles)
            ]
            control = ControlLoop(self.config, vehicles, mocap, records)
            self.control = control
            control.event(asyncio.get_running_loop().time(), EventKind.NOTE, "station started")
            try:
                async with asyncio.TaskGroup() as group:
                    frames = asyncio.Event()
                    for vehicle in vehicles:
                        group.create_task(vehicle.run(self.toc_cache))
                        group.create_task(self._problems(control, vehicle))
                    group.create_task(_watch_frames(mocap, frames))
                    group.create_task(self._control_task(control, frames))
                    group.create_task(self._command_task(control))
                    group.create_task(self._snapshot_task(control))
                    if self.duration_s is not None:
                        group.create_task(self._end_after(self.duration_s))
                    if self.ui is not None:
                        group.create_task(self.ui(self.snapshot, self.commands, self.done))
                    for extra in self.extras:
                        group.create_task(extra(self))
                    group.create_task(self._finish_when_done())
                    group.create_task(self._alert_when_recording_fails(control))
            except* _Finished:
                pass
            finally:
                reports.extend(await self._safety_stop(control, radios))
                control.flush_alerts(asyncio.get_running_loop().time())
                self._publish(control)
                self.done.set()

    async def _safety_stop(
        self, control: ControlLoop, radios: Mapping[int, RadioScheduler]
    ) -> list[StopReport]:
        """Stop setpoints and the e-stop broadcast to every vehicle on every dongle."""
        loop = asyncio.get_running_loop()
        control.event(loop.time(), EventKind.NOTE, "safety stop: stop setpoints + e-stop to all")
        results = await asyncio.gather(*(sched.stop_all() for sched in radios.values()))
        for report in results:
            text = f"stopped {', '.join(report.reached) or 'none'} in {report.duration_s:.3f} s"
            if report.unreached:
                text += f"; NOT reached: {', '.join(report.unreached)}"
            if report.errors:
                text += f"; {'; '.join(report.errors)}"
            control.event(loop.time(), EventKind.NOTE, text)
            level = "warning" if report.unreached else "info"
            getattr(_log, level)("safety stop: %s", text)
        return list(results)

    async def _alert_when_recording_fails(self, control: ControlLoop) -> None:
        """One alert when the flight log stops being written; the flight itself goes on."""
        if self.sink is None:
            return
        failed = asyncio.Event()
        self.sink.on_error = lambda _error: failed.set()
        if self.sink.statistics().error is None:
            await failed.wait()
        error = self.sink.statistics().error
        control.alert(
            asyncio.get_running_loop().time(),
            "error",
            f"{error}: recording stopped, flying on; the events go to stderr at exit",
        )

    async def _finish_when_done(self) -> None:
        await self.done.wait()
        raise _Finished

    async def _end_after(self, duration_s: float) -> None:
        await asyncio.sleep(duration_s)
        await self.commands.put(Quit())
        await asyncio.sleep(QUIT_LANDING_TIMEOUT_S)
        await self.commands.put(Quit(immediate=True))

    async def _problems(self, control: ControlLoop, vehicle: VehicleRuntime) -> None:
        loop = asyncio.get_running_loop()
        while True:
            problem = await vehicle.problems.get()
            control.alert(loop.time(), "warning", problem, vehicle.name)

    # -- the 100 Hz tick --------------------------------------------------------------------

    async def _control_task(self, control: ControlLoop, frames: asyncio.Event) -> None:
        loop = asyncio.get_running_loop()
        period = 1.0 / self.config.mocap.rate_hz
        last = loop.time()
        while True:
            now = await next_tick(frames, last, period)
            result = control.tick(now, deadline=last + period)
            last = now
            for event in control.take_gesture_events():
                self._swarm_event(control, event, now)
            quit_mode = self.operator.quit
            settled = all(state in _SETTLED for state in result.states)
            if quit_mode is QuitMode.NOW or (quit_mode is QuitMode.LANDING and settled):
                self.done.set()

    # -- operator commands ------------------------------------------------------------------

    async def _command_task(self, control: ControlLoop) -> None:
        loop = asyncio.get_running_loop()
        while True:
            command = await self.commands.get()
            now = loop.time()
            control.event(now, EventKind.COMMAND, type(command).__name__)
            decision = self.operator.apply(command, control.leader())
            for note in decision.notes:
                control.alert(now, "info", note)
            if decision.broadcast is not None:
                self._swarm_event(control, decision.broadcast, now)
            for index, event in decision.events:
                self._give(control, index, event, now, quiet=False)
            if self.operator.quit is QuitMode.NOW:
                self.done.set()

    def _swarm_event(self, control: ControlLoop, event: ev.FlightEvent, now: float) -> None:
        """An event for every vehicle that can take it (a swarm-wide key or a gesture).

        Take-off goes vehicle by vehicle through the readiness rule; follow on/off also sets
        the operator's follow state, so ``f`` afterwards toggles from what is really flying.
        """
        if isinstance(event, ev.FollowOn | ev.FollowOff):
            self.operator.follow = isinstance(event, ev.FollowOn)
        if isinstance(event, ev.Takeoff):
            for index in range(len(control.vehicles)):
                self._give(control, index, event, now, quiet=True)
            return
        for index, actions in control.pilot.broadcast(event, now).items():
            control.carry_out(now, index, actions)

    def _give(
        self, control: ControlLoop, index: int, event: ev.FlightEvent, now: float, quiet: bool
    ) -> None:
        vehicle = control.vehicles[index]
        if isinstance(event, ev.Takeoff):
            reason = vehicle.not_ready_reason(control.mocap_fresh(index, now))
            if reason is not None:
                control.alert(now, "warning", f"not ready to fly: {reason}", vehicle.name)
                return
        machine = control.pilot.machines[index]
        # A swarm-wide key skips the vehicles it does not concern (take off: those already in
        # the air) without an alert each; a grounded vehicle that refuses says why.
        concerned = machine.state is ev.FlightState.GROUNDED or not isinstance(event, ev.Takeoff)
        if quiet and not concerned:
            return
        try:
            control.carry_out(now, index, control.pilot.handle(index, event, now))
        except IllegalTransition as exc:
            text = str(exc).removeprefix(f"{vehicle.name}: ")
            control.alert(now, "warning", text, vehicle.name)

    # -- snapshots --------------------------------------------------------------------------

    async def _snapshot_task(self, control: ControlLoop) -> None:
        links = [v.link_state for v in control.vehicles]
        while True:
            control.refresh_link_statistics()
            now = asyncio.get_running_loop().time()
            for i, vehicle in enumerate(control.vehicles):
                if vehicle.link_state != links[i]:
                    links[i] = vehicle.link_state
                    control.event(now, EventKind.LINK, links[i], vehicle.name)
            self._publish(control)
            await asyncio.sleep(SNAPSHOT_PERIOD_S)

    def _publish(self, control: ControlLoop) -> None:
        now = asyncio.get_running_loop().time()
        self._snapshot = SwarmSnapshot(
            t_s=now,
            vehicles=control.vehicle_snapshots(now),
            alerts=tuple(control.alerts)[-8:],
            timing=control.timer.snapshot(),
            selected=self.operator.selected_name,
            follow=self.operator.follow,
            quitting=self.operator.quit is not QuitMode.RUNNING or self.done.is_set(),
        )


async def next_tick(frames: asyncio.Event, last: float, period: float) -> float:
    """Wait until the control tick after the one at ``last`` is due; return the loop time.

    Tick as soon as a frame arrives, so the pose used is as fresh as it gets. A frame that comes
    much sooner than the control period (a 240 Hz mocap, or the first frame after start-up) is
    skipped rather than waited out: waiting would lock the tick into a phase several
    milliseconds behind every later frame. Without frames the fallback timer wakes the same
    wait 1.5 periods after the last tick, so a silent mocap cannot stall the loop (a timer
    handle per tick costs less than an ``asyncio.timeout`` context every 10 ms).
    """
    loop = asyncio.get_running_loop()
    fallback = loop.call_at(last + 1.5 * period, frames.set)
    try:
        while True:
            await frames.wait()
            frames.clear()
            now = loop.time()
            if now - last >= MIN_TICK_SPACING * period:
                return now
    finally:
        fallback.cancel()


async def _watch_frames(mocap: VrpnClient, frames: asyncio.Event) -> None:
    """Signal the control task whenever a new mocap frame arrives (newest wins)."""
    async for _frame in mocap.frames():
        frames.set()


def _first(group: BaseExceptionGroup[SwarmctlError]) -> SwarmctlError:
    """The first swarmctl error in a (possibly nested) exception group."""
    first = group.exceptions[0]
    while isinstance(first, BaseExceptionGroup):
        first = first.exceptions[0]
    return first
