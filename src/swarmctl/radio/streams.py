"""Downlink as streams: bounded packet queues a link fills and its users iterate.

Data flows as async iterators rather than callback registries (design.md lesson 9):
``async for packet in link.subscribe(Port.LOG, LogChannel.DATA)``. A stream keeps the newest
``maxsize`` packets — a slow reader loses the oldest log samples, never the freshest — and
counts what it dropped. ``reply_to`` builds the reply matchers ``VehicleLink.request`` takes,
after cflib's rule of matching a reply by port, channel and leading bytes (crtp.md §2.5).
"""

from __future__ import annotations

import asyncio
from collections import deque
from typing import TYPE_CHECKING, Self

if TYPE_CHECKING:
    from collections.abc import Callable
    from types import TracebackType

    from swarmctl.protocol import CrtpPacket, Port

__all__ = ["PacketStream", "reply_to"]


def reply_to(port: Port, channel: int, prefix: bytes = b"") -> Callable[[CrtpPacket], bool]:
    """A matcher for replies on ``port``/``channel`` whose payload starts with ``prefix``."""

    def match(packet: CrtpPacket) -> bool:
        return (
            packet.port == port
            and packet.channel == channel
            and packet.data[: len(prefix)] == prefix
        )

    return match


class PacketStream:
    """A bounded queue of downlink packets with an async iterator face."""

    def __init__(
        self,
        registry: list[PacketStream] | None,
        port: Port | None,
        channel: int | None,
        maxsize: int,
    ) -> None:
        """A stream for ``port``/``channel`` (None = any) kept in ``registry`` until closed."""
        self._registry = registry
        self.port = port
        self.channel = channel
        self._packets: deque[CrtpPacket] = deque(maxlen=maxsize)
        self._ready: asyncio.Future[None] | None = None
        self._error: BaseException | None = None
        self.dropped = 0

    def accepts(self, packet: CrtpPacket) -> bool:
        """Whether ``packet`` belongs to this stream."""
        if self.port is not None and packet.port != self.port:
            return False
        return self.channel is None or packet.channel == self.channel

    def offer(self, packet: CrtpPacket) -> int:
        """Append ``packet``; returns 1 when the oldest packet had to make room, else 0."""
        packets = self._packets
        dropped = int(len(packets) == packets.maxlen)
        self.dropped += dropped
        packets.append(packet)
        ready = self._ready
        if ready is not None and not ready.done():
            ready.set_result(None)
        return dropped

    def receive_nowait(self) -> CrtpPacket | None:
        """The oldest waiting packet, or None."""
        return self._packets.popleft() if self._packets else None

    async def receive(self) -> CrtpPacket:
        """The oldest waiting packet, waiting for one if needed.

        Raises:
            SwarmctlError: the error the stream was closed with (its scheduler's).
        """
        while not self._packets:
            if self._error is not None:
                raise self._error
            self._ready = asyncio.get_running_loop().create_future()
            await self._ready
        return self._packets.popleft()

    def close_with(self, error: BaseException) -> None:
        """End the stream: waiting and later ``receive`` calls raise ``error`` once drained."""
        self._error = error
        if self._registry is not None and self in self._registry:
            self._registry.remove(self)
        ready = self._ready
        if ready is not None and not ready.done():
            ready.set_result(None)

    def close(self) -> None:
        """Stop receiving (the link routes these packets elsewhere again)."""
        if self._registry is not None and self in self._registry:
            self._registry.remove(self)

    def __enter__(self) -> Self:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()

    def __aiter__(self) -> Self:
        return self

    async def __anext__(self) -> CrtpPacket:
        return await self.receive()
