"""The state machine behind one ``VehicleLink``: queues, safelink, connect/lost, downlink routing.

Synchronous bookkeeping with ``now`` arguments: no IO, no clock, nothing awaited. It is not
sans-IO in h11's sense, though: it holds the asyncio objects its users wait on and settles them
itself — a job's ``done`` future, a request's reply future, the ``changed`` event, the downlink
``PacketStream`` queues — so it needs a running event loop and lives in ``radio``, not in
``protocol``. The ``VehicleLink`` facade puts work in; the dongle's ``RadioScheduler`` asks
``level``/``hungry``/``poll_due`` to pick a link, then ``take_job`` → ``wire`` →
(transaction) → ``settle``.

Safelink (crtp.md §2.5): one ``HostSafelink`` per engine, i.e. per (dongle, address). The packet
a failed transaction leaves *in flight* must go again with the same bits before anything new;
the one exception is a failed setpoint when a newer setpoint is waiting — the newer one takes the
failed one's bits (the vehicle takes it, or drops it as a retransmission if the failed one did
arrive after all: at worst one tick stale, never a backlog). Every ack payload passes the down-bit
check; a repeat or a stale reply is discarded and counted in ``rejected_replies``.
"""

from __future__ import annotations

import asyncio
import logging
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, LinkLost, SwarmctlError
from swarmctl.protocol import SAFELINK_ENABLE, CrtpPacket, HostSafelink, stamp_link_bits
from swarmctl.protocol.packet import NULL_HEADER, NULL_PACKET
from swarmctl.radio.link.config import POLL_LEVEL, JobKind, LinkConfig, LinkState, Priority
from swarmctl.radio.link.stats import LinkCounters
from swarmctl.radio.streams import PacketStream

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.radio.base import Ack

__all__ = ["Job", "LinkEngine", "Waiter"]

_log = logging.getLogger("swarmctl.radio")
_INF = float("inf")
# Plain ints: ``level`` is asked of every link before every transaction. With them it takes
# 0.7 µs a call, with ``Priority`` members 1.6 µs (a class look-up per read on Python 3.11;
# best of 60 runs of tools/bench/bench_link_pick.py each way).
_EMERGENCY, _SETPOINT, _NORMAL = (
    int(Priority.EMERGENCY),
    int(Priority.SETPOINT),
    int(Priority.NORMAL),
)
#: A vehicle whose last setpoint went out this recently counts as streaming (2.5 ticks at 100 Hz).
_STREAMING_S = 0.025


@dataclass(slots=True, eq=False)
class Job:
    """One packet waiting for, or on, the air."""

    kind: JobKind
    raw: bytes
    priority: int
    submitted: float
    done: asyncio.Future[None] | None = None

    def complete(self, error: BaseException | None = None) -> None:
        """Resolve the job's future (if anyone waits on it)."""
        done = self.done
        if done is None or done.done():
            return
        if error is None:
            done.set_result(None)
        else:
            done.set_exception(error)


@dataclass(slots=True, eq=False)
class Waiter:
    """A ``request`` waiting for its reply."""

    match: Callable[[CrtpPacket], bool]
    reply: asyncio.Future[CrtpPacket]


@dataclass(slots=True)
class _Timing:
    last_tx: float = float("-inf")
    poll_interval: float = 0.0
    next_reconnect: float = 0.0
    handshake_tries: int = 0
    ever_ready: bool = False
    last_setpoint: float = float("-inf")


class LinkEngine:
    """The mutable state of one vehicle link (see the module docstring)."""

    def __init__(self, name: str, config: LinkConfig, wake: Callable[[], None]) -> None:
        """Start CONNECTING; ``wake`` tells the scheduler there is new work."""
        self.name = name
        self.config = config
        self.wake = wake
        self.safelink = HostSafelink()
        self.state = LinkState.CONNECTING
        self.lost_reason: str | None = None
        self.closed: SwarmctlError | None = None
        self.changed = asyncio.Event()
        self.current: Job | None = None
        self.setpoint: Job | None = None
        self.halted = False
        self.queues: tuple[deque[Job], ...] = (deque(), deque(), deque())
        self.waiters: list[Waiter] = []
        self.streams: list[PacketStream] = []
        self.inbox = PacketStream(None, None, None, config.receive_queue_size)
        self.counters = LinkCounters(config.stats_window, config.rate_window_s)
        self._t = _Timing()

    def notify(self) -> None:
        """Wake everything waiting for a state change or for room in a queue."""
        self.changed.set()
        self.changed = asyncio.Event()

    # -- work in -----------------------------------------------------------------------------

    def submit_setpoint(self, raw: bytes, now: float) -> None:
        """Replace the pending setpoint (newest wins); ignored while lost, closed or halted."""
        if self.closed is not None or self.halted or self.state is LinkState.LOST:
            return
        pending = self.setpoint
        self.counters.setpoint_submitted(now, pending is not None)
        # A replacement keeps the time the vehicle started waiting, so that under saturation
        # the vehicle served longest ago goes first and every vehicle degrades evenly.
        since = pending.submitted if pending is not None else now
        self.setpoint = Job(JobKind.SETPOINT, raw, Priority.SETPOINT, since)
        self.wake()

    def enqueue(self, raw: bytes, priority: Priority, now: float, done: bool) -> Job:
        """Queue a packet at ``priority``.

        Raises:
            asyncio.QueueFull: when that queue is full.
            LinkLost: while LOST; the scheduler's error once closed.
        """
        if self.closed is not None:
            raise self.closed
        if self.state is LinkState.LOST:
            raise LinkLost(f"{self.name}: link lost ({self.lost_reason})")
        queue = self.queues[priority]
        if len(queue) >= self.config.queue_size:
            raise asyncio.QueueFull(f"{self.name}: {priority.name} queue full")
        future = asyncio.get_running_loop().create_future() if done else None
        job = Job(JobKind.PACKET, raw, priority, now, future)
        queue.append(job)
        self.wake()
        return job

    # -- what the scheduler asks -------------------------------------------------------------

    def level(self, now: float) -> int | None:
        """The most urgent waiting work (a ``Priority``), or None (polls are asked separately)."""
        state = self.state
        if self.closed is not None or state is LinkState.LOST:
            return None
        if state is LinkState.CONNECTING:
            return Priority.NORMAL
        queues = self.queues
        if queues[_EMERGENCY]:
            return Priority.EMERGENCY
        best = self.current.priority if self.current is not None else POLL_LEVEL + 1
        if best > _SETPOINT and (self.setpoint is not None or queues[_SETPOINT]):
            return Priority.SETPOINT
        if best > _NORMAL and queues[_NORMAL]:
            return Priority.NORMAL
        return best if best < POLL_LEVEL else None

    def setpoint_rank(self) -> tuple[float, float]:
        """Fairness key among setpoint-level work: waiting since when, then served when.

        The oldest waiting work goes first; on a tie, the vehicle whose last setpoint went out
        longest ago, so a saturated dongle rotates evenly instead of by configuration order.
        """
        oldest = _INF
        for job in (self.current, self.setpoint):
            if job is not None and job.submitted < oldest:
                oldest = job.submitted
        queue = self.queues[Priority.SETPOINT]
        if queue and queue[0].submitted < oldest:
            oldest = queue[0].submitted
        return oldest, self._t.last_setpoint

    def hungry(self, now: float) -> bool:
        """True when downlink is likely waiting: a reply is awaited or the last ack had data.

        A vehicle that is being streamed setpoints is not polled for leftover data: its next
        setpoint, a tick away, brings that data anyway, and the extra poll would only push the
        other vehicles' setpoints late. A reply being awaited is still fetched at once.
        """
        if self.waiters:
            return True
        return self._t.poll_interval == 0.0 and now - self._t.last_setpoint > _STREAMING_S

    def poll_due(self, now: float) -> float:
        """When an idle poll (a keep-alive at the latest, or a reconnect attempt) is due.

        Streaming vehicles (see ``hungry``) get no idle polls, only the keep-alive.
        """
        t = self._t
        if self.closed is not None:
            return _INF
        if self.state is LinkState.LOST:
            return t.next_reconnect
        if self.state is LinkState.CONNECTING:
            return float("-inf")
        if now - t.last_setpoint <= _STREAMING_S:
            return t.last_tx + self.config.keepalive_s
        return t.last_tx + min(t.poll_interval, self.config.keepalive_s)

    def keepalive_due(self) -> float:
        """When this vehicle must get a packet, whatever else is waiting (READY links only)."""
        if self.state is not LinkState.READY or self.closed is not None:
            return _INF
        return self._t.last_tx + self.config.keepalive_s

    # -- one transaction ---------------------------------------------------------------------

    def take_job(self, now: float) -> Job:
        """Choose what this vehicle sends now; it becomes the current (in-flight) job."""
        if self.state is not LinkState.READY:
            if self.config.safelink:
                return Job(JobKind.HANDSHAKE, SAFELINK_ENABLE, Priority.NORMAL, now)
            return Job(JobKind.POLL, NULL_PACKET, POLL_LEVEL, now)
        current, setpoint, queues = self.current, self.setpoint, self.queues
        if current is not None:
            if current.kind is JobKind.SETPOINT and setpoint is not None:
                self.setpoint, self.current = None, setpoint
                self.counters.setpoints_superseded += 1
                return setpoint
            return current
        if setpoint is not None and not queues[Priority.EMERGENCY]:
            job, self.setpoint = setpoint, None
        else:
            for queue in queues:
                if queue:
                    job = queue.popleft()
                    self.notify()  # room in a queue: wake blocked senders
                    break
            else:
                job = Job(JobKind.POLL, NULL_PACKET, POLL_LEVEL, now)
        self.current = job
        return job

    def wire(self, job: Job) -> bytes:
        """The bytes to put on the air for ``job``, with this link's safelink bits."""
        if job.kind is JobKind.HANDSHAKE:
            return job.raw
        safelink = self.safelink
        if safelink.in_flight is None:
            return safelink.transmit(job.raw)
        self.counters.resends += 1
        if not safelink.enabled:
            return job.raw
        return stamp_link_bits(job.raw, up=safelink.up, down=safelink.down)

    def settle(self, job: Job, ack: Ack | None, now: float, duration: float) -> None:
        """Account for one transaction of ``job``; ``ack`` None means the transfer failed."""
        acked = ack is not None and ack.ack
        counters = self.counters
        counters.transaction(now, duration, acked, ack.retries if ack is not None else 0)
        self._t.last_tx = now
        if job.kind is JobKind.HANDSHAKE or self.state is not LinkState.READY:
            self._settle_connect(job, ack if acked else None, now)
            return
        if ack is None or not acked:
            if counters.consecutive_failures >= self.config.link_lost_after:
                failures = counters.consecutive_failures
                self.go_lost(f"{failures} consecutive packets unacknowledged", now)
            return
        payload = self.safelink.on_ack(ack.payload)
        self.current = None
        if job.kind is JobKind.SETPOINT:
            counters.setpoint_sent(now)
            self._t.last_setpoint = now
        job.complete()
        if payload is None:
            if ack.payload:
                counters.rejected_replies += 1
            self._back_off()
        elif payload and payload[0] & NULL_HEADER != NULL_HEADER:
            self._t.poll_interval = 0.0
            self.deliver(payload, now)
        else:
            self._back_off()

    def _back_off(self) -> None:
        t = self._t
        t.poll_interval = min(self.config.poll_interval_max_s, max(2 * t.poll_interval, 0.001))

    def _settle_connect(self, job: Job, ack: Ack | None, now: float) -> None:
        t = self._t
        if ack is None:
            if self.state is LinkState.LOST:
                t.next_reconnect = now + self.config.reconnect_interval_s
            elif self.counters.consecutive_failures >= self.config.link_lost_after:
                failures = self.counters.consecutive_failures
                self.go_lost(f"no answer to {failures} connection attempts", now)
            return
        if self.state is LinkState.LOST:
            self.state, t.handshake_tries = LinkState.CONNECTING, 0
        if job.kind is JobKind.HANDSHAKE:
            t.handshake_tries += 1
            if not self.safelink.on_handshake_ack(ack.payload):
                if t.handshake_tries < self.config.handshake_attempts:
                    return
                tries = t.handshake_tries
                _log.warning("%s: no safelink echo after %d tries; plain ESB", self.name, tries)
        self._go_ready()

    def _go_ready(self) -> None:
        t = self._t
        if t.ever_ready:
            self.counters.reconnects += 1
        t.ever_ready, t.poll_interval = True, 0.0
        self.state, self.lost_reason = LinkState.READY, None
        self.notify()
        self.wake()

    def go_lost(self, reason: str, now: float) -> None:
        """Give up on the vehicle for now: fail everything waiting, retry the handshake later."""
        _log.warning("%s: link lost: %s", self.name, reason)
        self.state, self.lost_reason = LinkState.LOST, reason
        self._t.next_reconnect = now + self.config.reconnect_interval_s
        self._fail_pending(LinkLost(f"{self.name}: link lost ({reason})"))
        self.notify()

    def _fail_pending(self, error: SwarmctlError) -> None:
        self.safelink.reset()
        for job in (self.current, self.setpoint):
            if job is not None:
                job.complete(error)
        self.current = self.setpoint = None
        for queue in self.queues:
            while queue:
                queue.popleft().complete(error)
        for waiter in self.waiters:
            if not waiter.reply.done():
                waiter.reply.set_exception(error)
        self.waiters.clear()

    def close(self, error: SwarmctlError) -> None:
        """The scheduler ended: LOST for good, every waiter and stream gets ``error``."""
        if self.closed is not None:
            return
        self.closed = error
        self.state, self.lost_reason = LinkState.LOST, str(error)
        self._fail_pending(error)
        self.inbox.close_with(error)
        for stream in list(self.streams):
            stream.close_with(error)
        self.notify()

    # -- the emergency path ------------------------------------------------------------------

    def halt_setpoints(self, halted: bool) -> None:
        """``stop_all`` latch: drop the pending setpoint and ignore new ones while halted."""
        self.halted = halted
        if halted:
            self.setpoint = None

    def emergency_wires(self, raw: bytes) -> tuple[bytes, ...]:
        """Wire copies of an emergency packet that get through whatever our safelink state is.

        With safelink up, the packet takes the next (or the in-flight packet's) bits and the
        abandoned in-flight job fails. Without it — connecting, lost, or plain ESB — it goes
        twice, once with each value of the up bit: a vehicle with safelink on accepts exactly
        the copy whose bit differs from its own (crtp.md §2.5), one without takes both.
        """
        safelink = self.safelink
        if self.state is LinkState.READY and safelink.enabled:
            current, self.current = self.current, None
            if current is not None:
                current.complete(LinkLost(f"{self.name}: abandoned for an emergency stop"))
            if safelink.in_flight is None:
                return (safelink.transmit(raw),)
            return (stamp_link_bits(raw, up=safelink.up, down=safelink.down),)
        return (
            stamp_link_bits(raw, up=True, down=False),
            stamp_link_bits(raw, up=False, down=False),
        )

    def settle_emergency(self, ack: Ack | None, now: float, duration: float) -> bool:
        """Account for one emergency transmission; True when it was acked."""
        acked = ack is not None and ack.ack
        self.counters.transaction(now, duration, acked, ack.retries if ack is not None else 0)
        self._t.last_tx = now
        safelink = self.safelink
        if ack is not None and acked and safelink.enabled and safelink.in_flight is not None:
            payload = safelink.on_ack(ack.payload)
            if payload and payload[0] & NULL_HEADER != NULL_HEADER:
                self.deliver(payload, now)
        return acked

    # -- downlink ----------------------------------------------------------------------------

    def deliver(self, payload: bytes, now: float) -> None:
        """Route one accepted downlink payload: a waiting request, a subscription, the inbox."""
        try:
            packet = CrtpPacket.decode(payload)
        except DecodeError:
            self.counters.undecodable += 1
            return
        self.counters.downlink(now)
        for index, waiter in enumerate(self.waiters):
            if not waiter.reply.done() and waiter.match(packet):
                del self.waiters[index]
                waiter.reply.set_result(packet)
                return
        for stream in self.streams:
            if stream.accepts(packet):
                self.counters.downlink_dropped += stream.offer(packet)
                return
        self.counters.downlink_dropped += self.inbox.offer(packet)
