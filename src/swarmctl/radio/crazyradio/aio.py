"""The asyncio face of the Crazyradio driver: one single-worker executor per dongle.

Blocking pyusb calls must never run on the event loop, and a dongle must see one caller at a
time, so each ``AsyncCrazyradio`` owns one ``ThreadPoolExecutor(max_workers=1)`` — the only
thread swarmctl creates (design.md lesson 8) — and every call queues on it. Lockstep runs on a
virtual-time loop use ``inline=True`` instead: calls run on the loop thread and the loop then
sleeps, in its own time, for as long as the simulated transfer took (``device_time``).
"""

from __future__ import annotations

import asyncio
import functools
from concurrent.futures import ThreadPoolExecutor
from contextlib import asynccontextmanager
from typing import TYPE_CHECKING, TypeVar

from swarmctl.radio.crazyradio.driver import DEFAULT_TIMEOUT_MS, DRAIN_TIMEOUT_MS, Crazyradio

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable

    from swarmctl.model import DataRate
    from swarmctl.protocol.crazyradio import RadioAck
    from swarmctl.radio.crazyradio.driver import CrazyradioStatistics

__all__ = ["AsyncCrazyradio", "open_crazyradio"]

T = TypeVar("T")


class AsyncCrazyradio:
    """A ``Crazyradio`` whose calls run on its own single worker thread (or inline).

    ``inline=True`` runs each call directly on the event loop thread — for lockstep runs on a
    virtual-time loop, where a thread would let simulated time race ahead. Then
    ``device_time`` (the simulated dongle's clock) lets the loop catch up: after each call the
    caller sleeps, in loop time, until the device's time — or, on a loop with ``advance_to``
    (``swarmctl.runtime.VirtualTimeLoop``), jumps there at once when nothing else would run
    before that time, so a dongle's owner task can do several transactions in one turn.
    """

    def __init__(
        self,
        radio: Crazyradio,
        *,
        inline: bool = False,
        device_time: Callable[[], float] | None = None,
        executor: ThreadPoolExecutor | None = None,
    ) -> None:
        """Wrap an open driver; ``executor`` adopts an existing single-worker executor."""
        self.radio = radio
        self._device_time = device_time
        self._executor = executor
        if executor is None and not inline:
            self._executor = _executor_for(radio.info.index)

    @classmethod
    async def open(
        cls,
        index: int | None = None,
        serial: str | None = None,
        backend: object | None = None,
        *,
        inline: bool = False,
        device_time: Callable[[], float] | None = None,
        timeout_ms: int = DEFAULT_TIMEOUT_MS,
    ) -> AsyncCrazyradio:
        """Open a dongle (``Crazyradio.open``) without blocking the loop.

        Raises:
            RadioError: as ``Crazyradio.open``.
        """
        opener = functools.partial(Crazyradio.open, index, serial, backend, timeout_ms=timeout_ms)
        if inline:
            return cls(opener(), inline=True, device_time=device_time)
        executor = _executor_for(index if index is not None else 0)
        try:
            radio = await asyncio.get_running_loop().run_in_executor(executor, opener)
        except BaseException:
            executor.shutdown(wait=True)  # the failed job is done: this returns at once
            raise
        return cls(radio, device_time=device_time, executor=executor)

    async def run(self, call: Callable[[Crazyradio], T]) -> T:
        """Run ``call(radio)`` on the dongle's thread: batch several steps in one hop."""
        loop = asyncio.get_running_loop()
        if self._executor is not None:
            return await loop.run_in_executor(self._executor, call, self.radio)
        result = call(self.radio)
        if self._device_time is None:
            await asyncio.sleep(0)
            return result
        device_now = self._device_time()
        delay = device_now - loop.time()
        if delay > 0:
            # A virtual-time loop can jump straight there when nothing else would run first:
            # the same instant as the sleep, without its loop iterations.
            advance_to: Callable[[float], bool] | None = getattr(loop, "advance_to", None)
            if advance_to is not None and advance_to(device_now):
                return result
        await asyncio.sleep(max(0.0, delay))
        return result

    async def configure(self, channel: int, datarate: DataRate, address: int) -> int:
        """``Crazyradio.configure`` off the loop."""
        return await self.run(lambda r: r.configure(channel, datarate, address))

    async def send(self, packet: bytes) -> RadioAck:
        """``Crazyradio.send`` off the loop."""
        return await self.run(lambda r: r.send(packet))

    async def send_no_ack(self, packet: bytes) -> None:
        """``Crazyradio.send_no_ack`` off the loop."""
        await self.run(lambda r: r.send_no_ack(packet))

    async def drain(self, timeout_ms: int = DRAIN_TIMEOUT_MS) -> int:
        """``Crazyradio.drain`` off the loop."""
        return await self.run(lambda r: r.drain(timeout_ms))

    async def drain_if_needed(self) -> int:
        """``Crazyradio.drain_if_needed`` off the loop."""
        return await self.run(Crazyradio.drain_if_needed)

    def statistics(self) -> CrazyradioStatistics:
        """Counters (reading them never blocks)."""
        return self.radio.statistics()

    async def aclose(self) -> None:
        """Close the dongle on its thread, then stop the thread."""
        try:
            await self.run(Crazyradio.close)
        finally:
            if self._executor is not None:
                self._executor.shutdown(wait=True)
                self._executor = None


def _executor_for(index: int) -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=1, thread_name_prefix=f"crazyradio-{index}")


@asynccontextmanager
async def open_crazyradio(
    index: int | None = None,
    serial: str | None = None,
    backend: object | None = None,
    *,
    inline: bool = False,
    device_time: Callable[[], float] | None = None,
    timeout_ms: int = DEFAULT_TIMEOUT_MS,
) -> AsyncIterator[AsyncCrazyradio]:
    """``async with open_crazyradio(...) as radio``: open, use, always close (trio naming).

    Raises:
        RadioError: as ``Crazyradio.open``.
    """
    radio = await AsyncCrazyradio.open(
        index, serial, backend, inline=inline, device_time=device_time, timeout_ms=timeout_ms
    )
    try:
        yield radio
    finally:
        await radio.aclose()
