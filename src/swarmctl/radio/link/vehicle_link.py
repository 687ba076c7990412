"""``VehicleLink``: one Crazyflie's share of a dongle, as its users see it.

A link never touches the dongle. Its user (a vehicle session, the connect sequence) puts work
in — ``set_setpoint`` (newest wins, never a backlog), ``send_nowait``/``send`` (bounded queues
by ``Priority``), ``request`` (send and wait for the matching reply, resending on timeout as
cflib does, crtp.md §2.5) — and takes downlink out — ``receive`` / ``async for`` /
``subscribe(port, channel)``. The dongle's ``RadioScheduler`` decides when each piece goes on
the air, through the link's ``engine`` (``swarmctl.radio.link.engine``).

Stale-ack protection has two layers. The backend drains the dongle after any failed
transaction before it aims anywhere (``radio.base``), and every ack payload is checked against
this link's own safelink counters — one set per (dongle, address), because the counters belong
to the vehicle link (crtp.md §2.5) — so a repeated or foreign payload is discarded and counted
in ``rejected_replies`` instead of being delivered.

States: CONNECTING (safelink handshake ``FF 05 01``, up to ``handshake_attempts`` echoes
awaited, crtp.md §2.5) → READY → LOST after ``link_lost_after`` consecutive failures (every
waiter fails with ``LinkLost``), then a handshake every ``reconnect_interval_s`` until the
vehicle answers again. A closed link (its scheduler ended) raises the scheduler's error.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.errors import RadioTimeout
from swarmctl.radio.link.config import LinkConfig, LinkState, Priority
from swarmctl.radio.link.engine import LinkEngine, Waiter
from swarmctl.radio.streams import PacketStream

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable

    from swarmctl.protocol import CrtpPacket, Port
    from swarmctl.radio.base import RadioTarget
    from swarmctl.radio.link.stats import LinkStatistics

__all__ = ["VehicleLink"]


class VehicleLink:
    """One vehicle's link through one dongle (see the module docstring)."""

    def __init__(
        self,
        name: str,
        target: RadioTarget,
        *,
        config: LinkConfig,
        clock: Callable[[], float],
        wake: Callable[[], None],
    ) -> None:
        """Create a link; only ``RadioScheduler`` does this."""
        self.name = name
        self.target = target
        self._clock = clock
        self.engine = LinkEngine(name, config, wake)
        """The scheduler's side of the link."""

    @property
    def state(self) -> LinkState:
        """CONNECTING, READY or LOST."""
        return self.engine.state

    @property
    def ready(self) -> bool:
        """True while the link is READY."""
        return self.engine.state is LinkState.READY

    @property
    def lost_reason(self) -> str | None:
        """Why the link is LOST (None otherwise)."""
        engine = self.engine
        return engine.lost_reason if engine.state is LinkState.LOST else None

    @property
    def safelink(self) -> bool:
        """True when the safelink handshake succeeded (exactly-once delivery both ways)."""
        return self.engine.safelink.enabled

    def statistics(self) -> LinkStatistics:
        """Link quality now (a frozen snapshot)."""
        engine = self.engine
        return engine.counters.snapshot(self._clock(), engine.state.value, self.lost_reason)

    def set_setpoint(self, packet: CrtpPacket) -> None:
        """Make ``packet`` the setpoint to send next; an unsent older one is replaced.

        Ignored while the link is LOST or closed, and after ``stop_all`` (the next tick's
        setpoint follows anyway).
        """
        self.engine.submit_setpoint(packet.encode(), self._clock())

    def send_nowait(self, packet: CrtpPacket, priority: Priority = Priority.NORMAL) -> None:
        """Queue ``packet``; it goes out in order within its priority.

        Raises:
            asyncio.QueueFull: when that priority's queue is full.
            LinkLost: while the link is LOST; the scheduler's error once it ended.
        """
        self.engine.enqueue(packet.encode(), priority, self._clock(), done=False)

    async def send(self, packet: CrtpPacket, priority: Priority = Priority.NORMAL) -> None:
        """Queue ``packet`` (waiting for room) and return once the vehicle acked it.

        Raises:
            LinkLost: when the link is lost before the packet got through.
        """
        engine, raw = self.engine, packet.encode()
        while True:
            try:
                job = engine.enqueue(raw, priority, self._clock(), done=True)
                break
            except asyncio.QueueFull:
                await engine.changed.wait()
        assert job.done is not None
        await job.done

    async def request(
        self,
        packet: CrtpPacket,
        match: Callable[[CrtpPacket], bool],
        *,
        timeout: float = 0.2,  # noqa: ASYNC109 - per try, followed by a resend
        retries: int = 5,
    ) -> CrtpPacket:
        """Send ``packet`` and return the first downlink packet ``match`` accepts.

        The reply is awaited for ``timeout`` seconds after the packet was acked; then the
        packet is sent again, up to ``retries`` more times (cflib's 0.2 s resend rule,
        crtp.md §2.5). ``match`` must be a cheap pure predicate (see ``reply_to``).

        Raises:
            RadioTimeout: no reply after every try.
            LinkLost: the link was lost meanwhile.
        """
        engine = self.engine
        reply: asyncio.Future[CrtpPacket] = asyncio.get_running_loop().create_future()
        waiter = Waiter(match, reply)
        engine.waiters.append(waiter)
        try:
            for _ in range(retries + 1):
                await self.send(packet)
                sent_at = self._clock()
                done, _pending = await asyncio.wait((reply,), timeout=timeout)
                if done:
                    engine.counters.request_latencies.append(self._clock() - sent_at)
                    return reply.result()
                engine.counters.request_timeouts += 1
            raise RadioTimeout(
                f"{self.name}: no reply to port {packet.port.name} ch {packet.channel} after "
                f"{retries + 1} tries"
            )
        finally:
            if waiter in engine.waiters:
                engine.waiters.remove(waiter)
            if not reply.done():
                reply.cancel()
            elif not reply.cancelled():
                reply.exception()  # mark a LinkLost nobody awaited as retrieved

    async def receive(self) -> CrtpPacket:
        """The next unsolicited downlink packet (log data, console …) nobody subscribed to.

        Raises:
            SwarmctlError: the scheduler's error once it ended.
        """
        return await self.engine.inbox.receive()

    def __aiter__(self) -> AsyncIterator[CrtpPacket]:
        return self.engine.inbox

    def subscribe(
        self, port: Port, channel: int | None = None, *, maxsize: int = 64
    ) -> PacketStream:
        """A stream of this link's downlink packets on ``port`` (and ``channel``), newest kept.

        Close it (``with`` / ``close()``) when done; unclaimed packets go to ``receive``.
        """
        engine = self.engine
        stream = PacketStream(engine.streams, port, channel, maxsize)
        if engine.closed is not None:
            stream.close_with(engine.closed)
        else:
            engine.streams.append(stream)
        return stream

    async def wait_state(self, state: LinkState) -> None:
        """Return once the link is in ``state``.

        Raises:
            SwarmctlError: the scheduler's error (e.g. ``RadioUnplugged``) once it ended.
        """
        engine = self.engine
        while engine.state is not state:
            if engine.closed is not None:
                raise engine.closed
            await engine.changed.wait()

    async def wait_ready(self) -> None:
        """Return once the link is READY (handshake done); see ``wait_state``.

        Raises:
            SwarmctlError: the scheduler's error (e.g. ``RadioUnplugged``) once it ended.
        """
        await self.wait_state(LinkState.READY)
