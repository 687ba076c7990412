"""The asyncio wrapper: one worker thread per dongle, inline mode for virtual-time runs."""

from __future__ import annotations

import asyncio
import threading

import pytest

from swarmctl.errors import RadioNotFound
from swarmctl.model import DataRate
from swarmctl.radio.crazyradio import AsyncCrazyradio, open_crazyradio
from swarmctl.runtime import VirtualTimeLoop, run_lockstep
from swarmctl.sim.air import Air
from swarmctl.sim.clock import ManualClock
from swarmctl.sim.usb.backend import SimUsbBackend
from tests.radio.peers import LinkPeer


class RecordingBackend(SimUsbBackend):
    """The simulated backend, noting which thread makes each transfer and any overlap."""

    def __init__(self) -> None:
        air = Air()
        air.add(LinkPeer())
        super().__init__(air, ManualClock())
        self.threads: set[int] = set()
        self.overlaps = 0
        self._busy = False

    def _enter(self) -> None:
        self.threads.add(threading.get_ident())
        if self._busy:
            self.overlaps += 1
        self._busy = True

    def bulk_write(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        self._enter()
        try:
            return super().bulk_write(*args, **kwargs)
        finally:
            self._busy = False

    def bulk_read(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        self._enter()
        try:
            return super().bulk_read(*args, **kwargs)
        finally:
            self._busy = False


async def test_concurrent_calls_run_one_at_a_time_on_one_worker_thread() -> None:
    backend = RecordingBackend()
    async with open_crazyradio(backend=backend) as radio:
        await radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
        results = await asyncio.gather(*(radio.send(b"\xff") for _ in range(50)))
        drained = await asyncio.gather(*(radio.drain_if_needed() for _ in range(5)))
        assert radio.statistics().acks == 50
    assert all(r.ack for r in results)
    assert drained == [0] * 5
    assert len(backend.threads) == 1
    assert threading.get_ident() not in backend.threads
    assert backend.overlaps == 0


async def test_closing_stops_the_worker_and_releases_the_dongle() -> None:
    backend = RecordingBackend()
    before = threading.active_count()
    async with open_crazyradio(backend=backend) as radio:
        await radio.send_no_ack(b"\x60\x00")
    assert threading.active_count() == before
    async with open_crazyradio(backend=backend) as again:  # not busy: the first one let go
        assert (await again.run(lambda r: r.info.index)) == 0


async def test_a_failed_open_leaves_no_thread_behind() -> None:
    before = threading.active_count()
    with pytest.raises(RadioNotFound):
        await AsyncCrazyradio.open(index=3, backend=RecordingBackend())
    assert threading.active_count() == before


def test_inline_mode_runs_on_the_virtual_loop_and_spends_device_time() -> None:
    ticks: list[float] = []

    async def ticker() -> None:
        loop = asyncio.get_running_loop()
        while loop.time() < 1.0:
            await asyncio.sleep(0.010)
            ticks.append(loop.time())

    async def main() -> tuple[float, int]:
        loop = asyncio.get_running_loop()
        air = Air()
        air.add(LinkPeer())
        clock = ManualClock(floor=loop.time)
        backend = SimUsbBackend(air, clock)
        threads = threading.active_count()
        async with asyncio.TaskGroup() as group:
            group.create_task(ticker())
            async with open_crazyradio(
                backend=backend, inline=True, device_time=clock.now
            ) as radio:
                await radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
                start = loop.time()
                for _ in range(250):
                    assert (await radio.send(b"\xff")).ack
                elapsed = loop.time() - start
        return elapsed, threading.active_count() - threads

    elapsed, new_threads = run_lockstep(main())
    assert elapsed == pytest.approx(250 * 0.002, rel=0.02)  # loop time followed the dongle
    assert new_threads == 0
    assert len(ticks) >= 99  # the other task kept running in between transfers


def test_inline_mode_alone_on_the_loop_jumps_to_the_device_time_without_sleeping() -> None:
    """With nothing else due before a transfer ends, the loop's clock jumps there at once
    (``VirtualTimeLoop.advance_to``): the same time is charged, in no loop iterations."""

    async def main() -> tuple[float, int, int]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, VirtualTimeLoop)
        air = Air()
        air.add(LinkPeer())
        clock = ManualClock(floor=loop.time)
        backend = SimUsbBackend(air, clock)
        async with open_crazyradio(backend=backend, inline=True, device_time=clock.now) as radio:
            await radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
            start, jumps, shortcuts = loop.time(), loop.idle_jumps, loop.shortcuts
            for _ in range(250):
                assert (await radio.send(b"\xff")).ack
            return loop.time() - start, loop.idle_jumps - jumps, loop.shortcuts - shortcuts

    elapsed, idle_jumps, shortcuts = run_lockstep(main())
    assert elapsed == pytest.approx(250 * 0.002, rel=0.02)
    assert shortcuts == 250
    assert idle_jumps == 0
