"""``RadioScheduler``: the one task that owns a dongle and shares it among its vehicles.

cflib's ``_SharedRadio`` idea without the thread (design.md lesson 8): every channel, address
and rate change, every transaction and every drain of one dongle happens here, one at a time.
Each turn picks one thing to put on the air, in this order:

1. emergency packets (``Priority.EMERGENCY``, e-stop broadcasts);
2. mocap frames (``broadcast_frame``, onboard mode): the newest frame per channel and rate,
   never queued behind an older one (``radio.frames``);
3. a vehicle that has heard nothing for ``keepalive_s`` — so the firmware's 500 ms setpoint
   watchdog and 1 s radio-activity rule never fire because of us (crtp.md §2.4, §4.3);
   while frames stream, nothing below starts when it would still hold the dongle as the next
   frame is due;
4. setpoint-level work, oldest first: each vehicle's *newest* setpoint (``set_setpoint``; a
   newer one replaces an unsent older one), setpoint-priority packets, non-urgent broadcasts;
5. param/log traffic, and polls (``FF``) to vehicles whose downlink is likely waiting (a reply
   is awaited, or the last ack carried data) — downlink only ever arrives inside acks
   (crtp.md §2.4) — in one rotation over the vehicles, in short bursts (``burst``);
6. idle polls, backing off up to ``poll_interval_max_s`` while only empty acks come back.

When the dongle cannot carry every setpoint every tick, each vehicle simply gets fewer — evenly,
because the oldest pending setpoint goes first — and the shortfall is explicit: per-vehicle
``setpoint_rate_hz`` against ``setpoint_submit_hz`` in ``statistics()`` (the station turns it
into an alert that says whether the dongle or the station is the bottleneck).

A lost vehicle never blocks the others: failed packets are retried on that vehicle's next turn,
not in a loop. An unplugged dongle (``RadioUnplugged``) ends ``run()`` *normally* — its links go
LOST with the error as the reason and raise it to their users — so a station's TaskGroup and the
other dongles carry on. ``stop_all()`` is the safety path (``radio.scheduler_safety``).
"""

from __future__ import annotations

import asyncio
import logging
from collections import deque
from contextlib import asynccontextmanager
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, RadioError, RadioUnplugged, SwarmctlError
from swarmctl.radio.base import RadioTarget
from swarmctl.radio.frames import FrameQueue, PendingFrame
from swarmctl.radio.link import VehicleLink
from swarmctl.radio.link.config import JobKind, LinkConfig, Priority
from swarmctl.radio.scheduler_safety import SchedulerSafetyPath
from swarmctl.radio.scheduler_statistics import SchedulerStatistics
from swarmctl.radio.service_order import Broadcast, ServiceOrder
from swarmctl.radio.stopping import StopReport
from swarmctl.runtime.service import STATUS_IGNORED, run_service

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable, Mapping, Sequence

    from swarmctl.model import DataRate
    from swarmctl.protocol import CrtpPacket
    from swarmctl.radio.base import Ack, RadioLink
    from swarmctl.radio.scheduler_safety import StopRequest
    from swarmctl.runtime.service import ServiceStatus

__all__ = ["RadioScheduler", "SchedulerStatistics", "StopReport", "open_scheduler"]

_log = logging.getLogger("swarmctl.radio")
_DEGRADED_WARNING_EVERY_S = 5.0
_INF = float("inf")


class RadioScheduler(SchedulerSafetyPath):
    """The owner task of one dongle (see the module docstring)."""

    def __init__(
        self,
        radio: RadioLink,
        vehicles: Mapping[str, RadioTarget],
        *,
        clock: Callable[[], float] | None = None,
        config: LinkConfig | None = None,
    ) -> None:
        """Serve ``vehicles`` (name → target) through ``radio``; ``clock`` defaults to loop time.

        Must be called with an event loop running (``open_scheduler`` does).
        """
        self.radio = radio
        self.config = config or LinkConfig()
        self._clock = clock or asyncio.get_running_loop().time
        self._wake_event = asyncio.Event()
        self._links = {
            name: VehicleLink(
                name, target, config=self.config, clock=self._clock, wake=self._wake_event.set
            )
            for name, target in vehicles.items()
        }
        self._order = list(self._links.values())
        # In CR2 inline mode a switch costs nothing, so bursts would only add latency.
        self._service = ServiceOrder(self._order, 1 if radio.info.inline else self.config.burst)
        self._broadcasts: deque[Broadcast] = deque()
        self._frames = FrameQueue(inline=radio.info.inline)
        self._broadcast_count = 0
        self._stop: StopRequest | None = None
        self._running = False
        self._closing = False
        self._started_at: float | None = None
        self._busy_s = 0.0
        self._warned_at = float("-inf")
        self._held_until: float | None = None
        self.error: SwarmctlError | None = None
        """Why the scheduler ended (``RadioUnplugged`` …), None while it runs or if closed."""

    # -- public API --------------------------------------------------------------------------

    def link(self, name: str) -> VehicleLink:
        """The link of vehicle ``name``.

        Raises:
            KeyError: for a vehicle this dongle does not serve.
        """
        return self._links[name]

    @property
    def links(self) -> tuple[VehicleLink, ...]:
        """Every vehicle link, in configuration order."""
        return tuple(self._order)

    def statistics(self) -> SchedulerStatistics:
        """Counters of the dongle and of every link."""
        now = self._clock()
        elapsed = now - self._started_at if self._started_at is not None else 0.0
        frames = self._frames.statistics()
        return SchedulerStatistics(
            radio=self.radio.statistics(),
            vehicles={link.name: link.statistics() for link in self._order},
            busy_fraction=min(1.0, self._busy_s / elapsed) if elapsed > 0 else 0.0,
            broadcasts=self._broadcast_count,
            error=str(self.error) if self.error is not None else None,
            frames_broadcast=frames.frames_broadcast,
            frames_dropped=frames.frames_dropped,
            frame_age_p50_s=frames.frame_age_p50_s,
            frame_age_p99_s=frames.frame_age_p99_s,
            frame_age_max_s=frames.frame_age_max_s,
        )

    def broadcast_frame(
        self,
        channel: int,
        datarate: DataRate,
        packets: Sequence[CrtpPacket],
        *,
        stamp: float,
    ) -> None:
        """Put one mocap frame's packets on the air ahead of every unicast; never blocks.

        ``packets`` are the frame's packed positions or poses for the vehicles on ``channel``
        and ``datarate`` (crtp.md §5), sent once each to the broadcast address; ``stamp`` is the
        frame's receive time on this scheduler's clock. Whatever of an older frame for the same
        channel and rate is still unsent is discarded and counted in ``frames_dropped``. Only
        emergency packets go first; keep-alives still reach every vehicle in time.

        Raises:
            SwarmctlError: the scheduler's error once it ended.
        """
        if self.error is not None:
            raise self.error
        self._frames.submit(channel, datarate, [packet.encode() for packet in packets], stamp)
        self._wake_event.set()

    def broadcast_nowait(
        self,
        channel: int,
        datarate: DataRate,
        packet: CrtpPacket,
        *,
        repeat: int = 3,
        priority: Priority = Priority.SETPOINT,
    ) -> None:
        """Queue a no-ack packet to every Crazyflie on a channel/rate (``0xFFE7E7E7E7``, §1.7).

        Used for e-stop-all and packed external positions; sent ``repeat`` times because
        nothing acks it.

        Raises:
            asyncio.QueueFull: when ``queue_size`` broadcasts are already waiting.
            SwarmctlError: the scheduler's error once it ended.
        """
        self._queue_broadcast(channel, datarate, packet, repeat, priority, done=False)

    async def broadcast(
        self,
        channel: int,
        datarate: DataRate,
        packet: CrtpPacket,
        *,
        repeat: int = 3,
        priority: Priority = Priority.SETPOINT,
    ) -> None:
        """``broadcast_nowait``, then wait until the packets are out.

        Raises:
            asyncio.QueueFull: when ``queue_size`` broadcasts are already waiting.
            SwarmctlError: the scheduler's error once it ended.
        """
        job = self._queue_broadcast(channel, datarate, packet, repeat, priority, done=True)
        assert job.done is not None
        await job.done

    def _queue_broadcast(
        self,
        channel: int,
        datarate: DataRate,
        packet: CrtpPacket,
        repeat: int,
        priority: Priority,
        *,
        done: bool,
    ) -> Broadcast:
        if self.error is not None:
            raise self.error
        if len(self._broadcasts) >= self.config.queue_size:
            raise asyncio.QueueFull("broadcast queue full")
        future = asyncio.get_running_loop().create_future() if done else None
        target = RadioTarget.broadcast(channel, datarate)
        job = Broadcast(target, packet.encode(), repeat, priority, self._clock(), future)
        self._broadcasts.append(job)
        self._wake_event.set()
        return job

    def close(self) -> None:
        """Ask ``run()`` to return after the current transaction."""
        self._closing = True
        self._wake_event.set()

    # -- the owner loop ----------------------------------------------------------------------

    async def run(self, status: ServiceStatus = STATUS_IGNORED) -> None:
        """Serve the dongle until ``close()`` or until it is unplugged (then return normally).

        ``status.started()`` is called once the scheduler is running (see ``run_service``).

        Raises:
            RadioError: when called while already running.
        """
        if self._running:
            raise RadioError(f"Crazyradio {self.radio.info.index}: scheduler already running")
        self._running, self._started_at = True, self._clock()
        status.started()
        ending: SwarmctlError = RadioError(f"radio {self.radio.info.index}: scheduler closed")
        try:
            while not self._closing:
                self._wake_event.clear()
                now = self._clock()
                stop = self._stop
                if stop is not None:
                    self._stop = None
                    report = await self._send_stop(stop)
                    if not stop.done.done():
                        stop.done.set_result(report)
                    continue
                if not await self._step(now):
                    await self._idle(now)
        except RadioUnplugged as exc:
            _log.error("radio %d: %s", self.radio.info.index, exc)
            self.error = ending = exc
        finally:
            self._running = False
            self._end(ending)

    async def _step(self, now: float) -> bool:
        """Put one thing on the air; False when nothing is due."""
        broadcasts = self._broadcasts
        frames = self._frames
        self._held_until = frames.hold_until(now)
        chosen = self._service.choose(
            now, broadcasts[0] if broadcasts else None, frames.head(),
            hold=self._held_until is not None,
        )  # fmt: skip
        if chosen is None:
            return False
        self._service.served(chosen)
        if isinstance(chosen, Broadcast):
            await self._send_broadcast(chosen)
            return True
        if isinstance(chosen, PendingFrame):
            await self._send_frame(chosen)
            return True
        engine = chosen.engine
        job = engine.take_job(now)
        wire = engine.wire(job)
        start = self._clock()
        ack: Ack | None
        try:
            ack = await self.radio.send(chosen.target, wire)
        except RadioUnplugged:
            raise
        except (RadioError, DecodeError) as exc:  # a garbled IN transfer is a failure too
            _log.debug("%s: transaction failed: %s", chosen.name, exc)
            ack = None
        end = self._clock()
        self._busy_s += end - start
        frames.note_unicast(end - start)
        engine.settle(job, ack, end, end - start)
        if job.kind is JobKind.SETPOINT:
            self._check_degraded(end)
        return True

    async def _idle(self, now: float) -> None:
        """Sleep until the next poll is due (or unicasts are no longer held) or work arrives."""
        if self._held_until is not None:
            keepalive = min((link.engine.keepalive_due() for link in self._order), default=_INF)
            deadline = min(self._held_until, keepalive)
        else:
            deadline = min((link.engine.poll_due(now) for link in self._order), default=_INF)
        delay = deadline - now
        if delay == _INF:
            await self._wake_event.wait()
            return
        # A timer that raises the wake flag itself: the same wake-up as ``asyncio.timeout``
        # without a cancellation and a TimeoutError on every idle poll.
        timer = asyncio.get_running_loop().call_later(max(delay, 0.0), self._wake_event.set)
        try:
            await self._wake_event.wait()
        finally:
            timer.cancel()

    async def _send_broadcast(self, job: Broadcast) -> None:
        self._broadcasts.popleft()
        start = self._clock()
        try:
            await self.radio.send_no_ack(job.target, job.raw, repeat=job.repeat)
        except RadioUnplugged as exc:
            if job.done is not None and not job.done.done():
                job.done.set_exception(exc)
            raise
        except RadioError as exc:
            if job.done is not None and not job.done.done():
                job.done.set_exception(exc)
            return
        finally:
            self._busy_s += self._clock() - start
        self._broadcast_count += 1
        if job.done is not None and not job.done.done():
            job.done.set_result(None)

    async def _send_frame(self, frame: PendingFrame) -> None:
        raw = self._frames.take(frame)
        start = self._clock()
        try:
            await self.radio.send_no_ack(frame.target, raw)
        except RadioUnplugged:
            raise
        except RadioError as exc:
            _log.debug("radio %d: frame transfer failed: %s", self.radio.info.index, exc)
            self._frames.failed(frame)
            return
        finally:
            self._busy_s += self._clock() - start
        self._frames.sent(frame, self._clock())

    def _check_degraded(self, now: float) -> None:
        if now - self._warned_at < _DEGRADED_WARNING_EVERY_S:
            return
        for link in self._order:
            counters = link.engine.counters
            if counters.setpoints_superseded and counters.setpoints_sent > 100:
                rate_hz, submit_hz = counters.setpoint_rates(self._clock())
                if rate_hz < 0.9 * submit_hz:
                    self._warned_at = now
                    # Debug only: the station raises the operator's alert, with its cause
                    # and repeats counted (``radio.saturation``, ``swarmctl.alerts``).
                    _log.debug(
                        "radio %d saturated: %s gets %.0f of %.0f setpoints/s",
                        self.radio.info.index, link.name, rate_hz, submit_hz,
                    )  # fmt: skip

    def _end(self, error: SwarmctlError) -> None:
        self._frames.clear()
        for link in self._order:
            link.engine.close(error)
        while self._broadcasts:
            job = self._broadcasts.popleft()
            if job.done is not None and not job.done.done():
                job.done.set_exception(error)
        stop, self._stop = self._stop, None
        if stop is not None and not stop.done.done():
            stop.done.set_result(stop.progress.report(self._clock(), str(error)))


@asynccontextmanager
async def open_scheduler(
    radio: RadioLink,
    vehicles: Mapping[str, RadioTarget],
    *,
    clock: Callable[[], float] | None = None,
    config: LinkConfig | None = None,
) -> AsyncIterator[RadioScheduler]:
    """``async with open_scheduler(radio, {name: target}) as sched``: run a scheduler meanwhile.

    The scheduler's ``run()`` is a service of :func:`~swarmctl.runtime.service.run_service`
    (design.md lesson 8): on exit it is closed and awaited; an exception from the body
    propagates unchanged, one from ``run()`` is raised in its place.
    """
    scheduler = RadioScheduler(radio, vehicles, clock=clock, config=config)
    async with run_service(
        scheduler.run, name=f"radio {radio.info.index} scheduler", stop=scheduler.close
    ):
        yield scheduler
