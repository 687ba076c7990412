"""Vehicle links (requests, streams, queues, statistics), the backend registry, the executors."""

from __future__ import annotations

import asyncio
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor

import pytest

from swarmctl.config.schema import FlightConfig, RadioConfig
from swarmctl.errors import ConfigError, RadioTimeout
from swarmctl.protocol import CrtpPacket, Port
from swarmctl.radio.base import RadioTarget, open_radio, radio_backend
from swarmctl.radio.crazyradio_link import open_crazyradio_link
from swarmctl.radio.executors import LoopClock
from swarmctl.radio.link import LinkConfig
from swarmctl.radio.link.stats import LinkCounters
from swarmctl.radio.scheduler import open_scheduler
from swarmctl.radio.streams import reply_to
from swarmctl.runtime import run_lockstep
from swarmctl.sim.air import Air
from swarmctl.sim.clock import ManualClock
from swarmctl.sim.usb.backend import SimUsbBackend
from tests.vehicle.fakes import SafelinkPeer, echo, make_rig, schedulers

ECHO_ANY = reply_to(Port.LINK, 0)


def test_a_request_is_sent_again_when_its_reply_does_not_come() -> None:
    async def main() -> tuple[bytes, float, int, int]:
        peers = {"A": SafelinkPeer(ignore_echoes=1)}
        rig = make_rig(peers)
        loop = asyncio.get_running_loop()
        async with schedulers(rig, [["A"]]) as (sched,):
            link = sched.link("A")
            await link.wait_ready()
            start = loop.time()
            reply = await link.request(echo(b"hi"), reply_to(Port.LINK, 0, b"hi"), timeout=0.2)
            stats = link.statistics()
            echoes = len(peers["A"].packets(Port.LINK))
        return reply.data, loop.time() - start, stats.request_timeouts, echoes

    data, elapsed, timeouts, echoes = run_lockstep(main())
    assert data == b"hi"
    assert timeouts == 1
    assert echoes == 2
    assert elapsed == pytest.approx(0.2, abs=0.02)


def test_a_request_gives_up_with_radio_timeout() -> None:
    async def main() -> float:
        rig = make_rig({"A": SafelinkPeer(ignore_echoes=100)})
        loop = asyncio.get_running_loop()
        async with schedulers(rig, [["A"]]) as (sched,):
            link = sched.link("A")
            await link.wait_ready()
            start = loop.time()
            with pytest.raises(RadioTimeout, match="3 tries"):
                await link.request(echo(b"x"), ECHO_ANY, timeout=0.1, retries=2)
            assert link.ready  # a vehicle that does not answer one request is not lost
            return loop.time() - start

    assert run_lockstep(main()) == pytest.approx(0.3, abs=0.03)


def test_downlink_goes_to_subscribers_then_to_the_inbox() -> None:
    async def main() -> tuple[list[bytes], list[bytes], int]:
        rig = make_rig({"A": SafelinkPeer()})
        async with schedulers(rig, [["A"]]) as (sched,):
            link = sched.link("A")
            await link.wait_ready()
            with link.subscribe(Port.LINK, 0, maxsize=3) as stream:
                for i in range(5):
                    await link.send(echo(bytes((i,))))
                await asyncio.sleep(0.05)  # five echoes arrive; the stream keeps the newest 3
                streamed = [stream.receive_nowait() for _ in range(3)]
                dropped = stream.dropped
            await link.send(echo(b"\x09"))  # no subscriber any more: the inbox gets it
            inboxed = await link.receive()
        return [p.data for p in streamed if p], [inboxed.data], dropped

    streamed, inboxed, dropped = run_lockstep(main())
    assert streamed == [b"\x02", b"\x03", b"\x04"]
    assert dropped == 2
    assert inboxed == [b"\x09"]


def test_bounded_queues_refuse_or_wait() -> None:
    async def main() -> int:
        rig = make_rig({"A": SafelinkPeer()})
        async with schedulers(rig, [["A"]], config=LinkConfig(queue_size=4)) as (sched,):
            link = sched.link("A")
            await link.wait_ready()
            for i in range(4):
                link.send_nowait(echo(bytes((i,))))
            with pytest.raises(asyncio.QueueFull):
                link.send_nowait(echo(b"full"))
            await link.send(echo(b"waits"))  # blocks until there is room, then until acked
        return len(rig.peers["A"].packets(Port.LINK))

    assert run_lockstep(main()) == 5


def test_statistics_count_transactions_latency_and_rates() -> None:
    async def main() -> object:
        rig = make_rig({"A": SafelinkPeer()})
        async with schedulers(rig, [["A"]]) as (sched,):
            link = sched.link("A")
            await link.wait_ready()
            for i in range(100):
                await link.request(echo(bytes((i,))), ECHO_ANY)
            return link.statistics()

    stats = run_lockstep(main())
    assert stats.ack_rate == 1.0  # type: ignore[attr-defined]
    assert stats.latency_p50_ms == pytest.approx(2.0, abs=0.1)  # type: ignore[attr-defined]
    assert stats.request_p95_ms == pytest.approx(2.0, abs=0.5)  # type: ignore[attr-defined]
    assert stats.down_pps == 100  # type: ignore[attr-defined]  # all within the last second
    assert stats.up_pps > 250  # type: ignore[attr-defined]  # three transactions per echo
    assert stats.rejected_replies == 0  # type: ignore[attr-defined]


def test_loop_clock_charges_each_task_separately() -> None:
    async def main() -> tuple[float, float, float]:
        loop = asyncio.get_running_loop()
        clock = LoopClock(loop.time)

        async def transfer(seconds: float) -> float:
            clock.sleep_until(clock.now() + seconds)  # what a simulated transfer does
            charged = clock.now()
            await asyncio.sleep(charged - loop.time())
            return charged

        first, second = await asyncio.gather(transfer(0.002), transfer(0.003))
        return first, second, loop.time()

    first, second, end = run_lockstep(main())
    assert (first, second) == (pytest.approx(0.002), pytest.approx(0.003))  # side by side
    assert end == pytest.approx(0.003)


def test_the_registry_opens_crazyradios_and_rejects_unknown_kinds() -> None:
    assert radio_backend("crazyradio") is open_crazyradio_link
    with pytest.raises(ConfigError, match="not known"):
        radio_backend("carrier-pigeon")


def test_importing_the_link_layer_does_not_load_pyusb() -> None:
    code = (
        "import sys, swarmctl.radio.base, swarmctl.radio.scheduler, swarmctl.vehicle;"
        "print('usb' in sys.modules)"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "False"


async def test_the_default_executor_is_one_worker_thread_per_dongle() -> None:
    peer = SafelinkPeer()
    air = Air()
    air.add(peer)
    backend = SimUsbBackend(air, ManualClock())  # the simulated transfers take no real time
    threads_before = threading.active_count()
    async with (
        open_radio(RadioConfig(0), backend=backend) as radio,
        open_scheduler(radio, {"A": RadioTarget(80, peer.datarate, peer.address)}) as sched,
    ):
        assert threading.active_count() == threads_before + 1
        link = sched.link("A")
        await link.wait_ready()
        reply = await link.request(echo(b"thread"), ECHO_ANY)
    assert reply.data == b"thread"
    assert threading.active_count() == threads_before


def test_open_radio_applies_the_radio_settings() -> None:
    async def main() -> tuple[int, int, int]:
        rig = make_rig({"A": SafelinkPeer()})
        config = RadioConfig(0, power=1, arc=7, ard_us=1000)
        async with schedulers(rig, [["A"]], radio_config=config):
            registers = rig.backend.dongles[0].registers
            return registers.power, registers.arc, registers.ard

    assert run_lockstep(main()) == (1, 7, 3)  # ARD 1000 µs = (3 + 1) × 250 µs


def test_packets_keep_their_payload_through_the_link() -> None:
    async def main() -> list[CrtpPacket]:
        rig = make_rig({"A": SafelinkPeer()})
        async with schedulers(rig, [["A"]]) as (sched,):
            link = sched.link("A")
            await link.wait_ready()
            await link.send(CrtpPacket(Port.PARAM, 2, bytes(range(30))))
        return rig.peers["A"].packets(Port.PARAM)

    (packet,) = run_lockstep(main())
    assert packet.channel == 2
    assert packet.data == bytes(range(30))


def test_link_config_takes_link_lost_after_from_the_flight_config() -> None:
    config = LinkConfig.from_flight(FlightConfig(link_lost_after=7), keepalive_s=0.2)
    assert (config.link_lost_after, config.keepalive_s) == (7, 0.2)
    with pytest.raises(TypeError):
        LinkConfig.from_flight(FlightConfig(), no_such_knob=1)


async def test_an_adopted_worker_thread_serves_the_dongle_and_is_shut_down() -> None:
    peer = SafelinkPeer()
    air = Air()
    air.add(peer)
    backend = SimUsbBackend(air, ManualClock())
    worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="adopted")
    async with (
        open_radio(RadioConfig(0), backend=backend, executor=worker) as radio,
        open_scheduler(radio, {"A": RadioTarget(80, peer.datarate, peer.address)}) as sched,
    ):
        await sched.link("A").wait_ready()
        names = await asyncio.get_running_loop().run_in_executor(
            worker, lambda: threading.current_thread().name
        )
    assert names.startswith("adopted")
    with pytest.raises(RuntimeError):  # closing the dongle shut the adopted worker down
        worker.submit(print)


def test_an_error_in_the_scheduler_block_propagates_unchanged() -> None:
    async def main() -> None:
        rig = make_rig({"A": SafelinkPeer()})
        async with schedulers(rig, [["A"]]) as (sched,):
            await sched.link("A").wait_ready()
            raise KeyError("from the body")

    with pytest.raises(KeyError, match="from the body"):
        run_lockstep(main())


def test_setpoint_rates_are_the_snapshots_rates() -> None:
    counters = LinkCounters(rate_window_s=1.0)
    for k in range(300):
        now = k * 0.01
        counters.setpoint_submitted(now, superseded=k % 3 == 0)
        if k % 3:
            counters.setpoint_sent(now + 0.002)
    for now in (2.0, 2.995, 3.5):
        stats = counters.snapshot(now, "ready", None)
        assert counters.setpoint_rates(now) == (stats.setpoint_rate_hz, stats.setpoint_submit_hz)
    # 2.5 s .. 3.0 s: 50 submissions, 34 of them delivered (every k with k % 3 != 0).
    assert counters.setpoint_rates(3.5) == (34.0, 50.0)
