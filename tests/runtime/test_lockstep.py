"""The virtual-time loop: timers fire in order at their virtual times, instantly, and real
loopback IO still flows between tasks."""

from __future__ import annotations

import asyncio
import math

import pytest

from swarmctl.runtime import VirtualTimeLoop, run_lockstep


def test_sleeps_advance_virtual_time_not_wall_time() -> None:
    async def main() -> tuple[float, float, int]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, VirtualTimeLoop)
        t0, jumps = loop.time(), loop.idle_jumps
        await asyncio.sleep(3600.0)
        return t0, loop.time(), loop.idle_jumps - jumps

    t0, t1, jumps = run_lockstep(main())
    assert t1 - t0 >= 3600.0
    assert t1 - t0 < 3600.01
    # The hour went by in one or two clock jumps (an hour of real waiting would hit the
    # per-test timeout long before). Counted, not timed, so load cannot fail it.
    assert 1 <= jumps <= 3


def test_timers_interleave_in_virtual_time_order() -> None:
    async def ticker(name: str, period: float, count: int, out: list[tuple[float, str]]) -> None:
        loop = asyncio.get_running_loop()
        for _ in range(count):
            await asyncio.sleep(period)
            out.append((round(loop.time(), 6), name))

    async def main() -> list[tuple[float, str]]:
        out: list[tuple[float, str]] = []
        async with asyncio.TaskGroup() as tg:
            tg.create_task(ticker("fast", 0.010, 10, out))
            tg.create_task(ticker("slow", 0.025, 4, out))
        return out

    events = run_lockstep(main())
    times = [t for t, _ in events]
    assert times == sorted(times)
    assert [t for t, name in events if name == "slow"] == [0.025, 0.05, 0.075, 0.1]
    assert len(events) == 14


def test_runs_are_deterministic() -> None:
    async def main() -> list[float]:
        loop = asyncio.get_running_loop()
        seen: list[float] = []
        for i in range(50):
            await asyncio.sleep(0.001 * (i % 7))
            seen.append(loop.time())
        return seen

    assert run_lockstep(main()) == run_lockstep(main())


def test_loopback_socket_io_flows_in_virtual_time() -> None:
    async def main() -> tuple[list[bytes], float]:
        received: list[bytes] = []

        async def handle(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
            for i in range(5):
                writer.write(b"frame%d\n" % i)
                await writer.drain()
                await asyncio.sleep(0.01)
            writer.close()
            await writer.wait_closed()

        server = await asyncio.start_server(handle, "127.0.0.1", 0)
        port = server.sockets[0].getsockname()[1]
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        while line := await reader.readline():
            received.append(line.strip())
        writer.close()
        await writer.wait_closed()
        server.close()
        await server.wait_closed()
        return received, asyncio.get_running_loop().time()

    frames, end = run_lockstep(main())
    assert frames == [b"frame%d" % i for i in range(5)]
    assert 0.04 <= end < 1.0


def test_idle_jumps_are_counted() -> None:
    loop = VirtualTimeLoop(start=10.0)
    try:
        assert loop.time() == 10.0
        loop.run_until_complete(asyncio.sleep(1.5))
        assert loop.time() >= 11.5
        assert loop.idle_jumps >= 1
    finally:
        loop.close()


def test_a_timer_a_few_ulps_ahead_is_reached_not_spun_on() -> None:
    """A deadline computed as ``t + period`` and waited for as ``deadline - now`` must be
    reached: adding a sub-ulp timeout to the clock would leave it where it was forever."""

    async def main() -> float:
        loop = asyncio.get_running_loop()
        await asyncio.sleep(0.5)
        deadline = loop.time() + 1e-17  # less than one ulp of 0.5
        deadline = max(deadline, math.nextafter(loop.time(), math.inf))
        while loop.time() < deadline:  # noqa: ASYNC110 - the pattern under test
            await asyncio.sleep(deadline - loop.time())
        return loop.time()

    assert run_lockstep(main()) >= 0.5


def test_waiting_for_an_accumulated_deadline_with_wait_for_terminates() -> None:
    """The pattern of a periodic flusher: deadlines accumulate float error, ``wait_for``
    timeouts fire up to asyncio's clock resolution early, and the clock must still move."""

    async def main() -> tuple[float, int]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, VirtualTimeLoop)
        queue: asyncio.Queue[int] = asyncio.Queue()
        deadline = 0.0
        for _ in range(400):
            deadline += 0.01
            while loop.time() < deadline:
                try:
                    await asyncio.wait_for(queue.get(), deadline - loop.time())
                except TimeoutError:
                    continue
        return loop.time(), loop.idle_jumps

    end, jumps = run_lockstep(main())
    assert end >= 3.99
    # A handful of clock jumps per deadline (6 today), not a spin: a clock that stopped moving
    # would loop here millions of times. Counted, not timed.
    assert jumps <= 400 * 10


def test_advance_to_jumps_at_once_when_nothing_else_could_run_first() -> None:
    async def main() -> tuple[bool, float, int, int]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, VirtualTimeLoop)
        jumps = loop.idle_jumps
        jumped = loop.advance_to(loop.time() + 0.25)
        return jumped, loop.time(), loop.shortcuts, loop.idle_jumps - jumps

    jumped, now, shortcuts, idle_jumps = run_lockstep(main(), start=1.0)
    assert jumped
    assert now == pytest.approx(1.25, abs=1e-12)
    assert shortcuts == 1
    assert idle_jumps == 0  # no loop iteration was needed


def test_advance_to_declines_past_an_earlier_timer_and_the_timer_still_fires_first() -> None:
    async def main() -> list[tuple[str, float]]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, VirtualTimeLoop)
        seen: list[tuple[str, float]] = []
        loop.call_later(0.1, lambda: seen.append(("timer", loop.time())))
        if not loop.advance_to(loop.time() + 0.2):
            seen.append(("declined", loop.time()))
            await asyncio.sleep(0.2)
        seen.append(("after", loop.time()))
        return seen

    seen = run_lockstep(main())
    assert [name for name, _ in seen] == ["declined", "timer", "after"]
    assert seen[0][1] == pytest.approx(0.0, abs=1e-12)
    assert seen[1][1] == pytest.approx(0.1, abs=1e-12)


def test_advance_to_declines_while_another_task_is_ready() -> None:
    async def main() -> tuple[bool, float, float]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, VirtualTimeLoop)
        ran_at: list[float] = []

        async def other() -> None:
            ran_at.append(loop.time())

        task = asyncio.ensure_future(other())  # ready to run, not yet run
        jumped = loop.advance_to(1.0)
        await task
        return jumped, ran_at[0], loop.time()

    jumped, other_ran_at, now = run_lockstep(main())
    assert not jumped
    assert other_ran_at == pytest.approx(0.0, abs=1e-12)  # when it became ready, not later
    assert now == pytest.approx(0.0, abs=1e-12)


def test_advance_to_declines_while_real_io_is_waiting() -> None:
    async def main() -> tuple[bool, bool]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, VirtualTimeLoop)
        server_side: list[asyncio.StreamWriter] = []
        accepted = asyncio.Event()

        async def handle(reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
            server_side.append(writer)
            accepted.set()

        server = await asyncio.start_server(handle, "127.0.0.1", 0)
        port = server.sockets[0].getsockname()[1]
        reader, writer = await asyncio.open_connection("127.0.0.1", port)
        await accepted.wait()
        server_side[0].write(b"x")  # sent: the client's socket is readable at once
        with_io = loop.advance_to(loop.time() + 1.0)
        assert await reader.read(1) == b"x"
        without_io = loop.advance_to(loop.time() + 1.0)
        for w in (writer, server_side[0]):
            w.close()
            await w.wait_closed()
        server.close()
        await server.wait_closed()
        return with_io, without_io

    assert run_lockstep(main()) == (False, True)


def test_advance_to_drops_cancelled_timers_instead_of_waiting_for_them() -> None:
    async def main() -> tuple[bool, float]:
        loop = asyncio.get_running_loop()
        assert isinstance(loop, VirtualTimeLoop)
        loop.call_later(0.1, lambda: None).cancel()
        return loop.advance_to(0.5), loop.time()

    jumped, now = run_lockstep(main())
    assert jumped
    assert now == 0.5
