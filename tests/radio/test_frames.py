"""Mocap frames through ``RadioScheduler.broadcast_frame``: priority, drops, pairing, age.

Every scheduler test runs on the virtual-time loop against simulated dongles (calibrated PA/CR2
timing) with safelink test peers, as ``test_scheduler.py`` does.
"""

from __future__ import annotations

import asyncio
import contextlib
from typing import TYPE_CHECKING

import pytest

from swarmctl.errors import RadioTimeout
from swarmctl.model import BROADCAST_ADDRESS, DataRate
from swarmctl.protocol import CrtpPacket, Port
from swarmctl.protocol.crazyradio import RadioModel
from swarmctl.radio.frames import FrameQueue
from swarmctl.radio.link import Priority, VehicleLink
from swarmctl.radio.streams import reply_to
from swarmctl.radio.timing import PA_TIMING
from swarmctl.runtime import run_lockstep
from swarmctl.sim.usb.backend import SimDongleSpec
from tests.radio.helpers import sim_bus
from tests.radio.peers import LinkPeer
from tests.vehicle.fakes import SafelinkPeer, echo, make_rig, schedulers

if TYPE_CHECKING:
    from swarmctl.radio.scheduler import SchedulerStatistics

RATE = DataRate.RATE_2M


def _peers(count: int, channel: int = 80) -> dict[str, SafelinkPeer]:
    return {f"v{i}": SafelinkPeer(channel=channel, address=0xE7E7E7E700 + i) for i in range(count)}


def _frame(tag: int, count: int = 1, size: int = 29) -> list[CrtpPacket]:
    """``count`` packed-position-sized packets whose first data byte is ``tag``."""
    return [
        CrtpPacket(Port.LOCALIZATION, 2, bytes((tag, i)) + bytes(size - 3)) for i in range(count)
    ]


def _tags(peer: SafelinkPeer) -> list[int]:
    return [raw[1] for _, raw in peer.broadcasts]


def test_a_newer_frame_discards_the_unsent_older_one() -> None:
    async def main() -> tuple[dict[str, list[int]], SchedulerStatistics]:
        rig = make_rig(_peers(2))
        async with schedulers(rig, [list(rig.peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            now = asyncio.get_running_loop().time()
            # Both in one turn of the loop: the scheduler cannot send the first in between.
            sched.broadcast_frame(80, RATE, _frame(1, 3), stamp=now)
            sched.broadcast_frame(80, RATE, _frame(2, 3), stamp=now + 0.001)
            await asyncio.sleep(0.05)
            stats = sched.statistics()
        return {name: _tags(peer) for name, peer in rig.peers.items()}, stats

    received, stats = run_lockstep(main())
    assert received == {"v0": [2, 2, 2], "v1": [2, 2, 2]}  # nothing of frame 1
    assert stats.frames_broadcast == 1
    assert stats.frames_dropped == 1


def test_frames_on_other_channels_do_not_replace_each_other() -> None:
    async def main() -> tuple[dict[str, list[int]], int, int]:
        peers = _peers(1, channel=80) | {"far": SafelinkPeer(channel=90, address=0xE7E7E7E7F0)}
        rig = make_rig(peers)
        async with schedulers(rig, [list(peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            now = asyncio.get_running_loop().time()
            sched.broadcast_frame(80, RATE, _frame(1), stamp=now)
            sched.broadcast_frame(90, RATE, _frame(2), stamp=now)
            await asyncio.sleep(0.05)
            stats = sched.statistics()
        return {n: _tags(p) for n, p in peers.items()}, stats.frames_broadcast, stats.frames_dropped

    received, sent, dropped = run_lockstep(main())
    assert received == {"v0": [1], "far": [2]}
    assert (sent, dropped) == (2, 0)


@pytest.mark.parametrize("model", [RadioModel.PA, RadioModel.CR2])
def test_frames_go_before_polls_setpoints_and_traffic_but_after_emergencies(
    model: RadioModel,
) -> None:
    async def main() -> tuple[list[tuple[float, str]], float]:
        rig = make_rig(_peers(3), [SimDongleSpec(model=model)])
        async with schedulers(rig, [list(rig.peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            await asyncio.sleep(0.05)  # idle polls running
            loop = asyncio.get_running_loop()
            for i, link in enumerate(sched.links):
                for tag in range(4):
                    link.send_nowait(CrtpPacket(Port.PARAM, 1, bytes((10 * i + tag, 0))))
                link.set_setpoint(CrtpPacket(Port.COMMANDER, 0, bytes(14)))
            sched.link("v1").send_nowait(CrtpPacket(Port.PARAM, 1, b"\x63\x00"), Priority.EMERGENCY)
            submitted = loop.time()
            sched.broadcast_frame(80, RATE, _frame(7, 2), stamp=submitted)
            await asyncio.sleep(0.1)
        events = [
            (t, f"{name}:{raw[0] >> 4}:{raw[1]}")
            for name, peer in rig.peers.items()
            for t, raw in peer.delivered
            if t >= submitted
        ]
        events += [(t, "frame") for t, _ in rig.peers["v0"].broadcasts]
        return sorted(events), submitted

    events, _ = run_lockstep(main())
    kinds = [kind for _, kind in events]
    assert kinds[0] == "v1:2:99"  # the emergency packet first
    assert kinds[1:3] == ["frame", "frame"]  # then both packets of the frame
    assert len(kinds) == 3 + 3 + 12  # then the setpoints and the param traffic


def test_a_pa_pairs_equal_packets_in_one_transfer_and_a_cr2_does_not() -> None:
    async def count(model: RadioModel) -> tuple[int, int]:
        rig = make_rig(_peers(1), [SimDongleSpec(model=model)])
        # A scheduler serving nobody: every bulk OUT it makes is a broadcast.
        async with schedulers(rig, [[]]) as (sched,):
            dongle = rig.backend.dongles[0]
            before = dongle.bulk_out_count
            # Five packets: two pairs of 29 bytes and an 8-byte rest (17 vehicles' positions).
            packets = [*_frame(1, 4), *_frame(1, 1, size=8)]
            sched.broadcast_frame(80, RATE, packets, stamp=asyncio.get_running_loop().time())
            await asyncio.sleep(0.02)
            assert sched.statistics().frames_broadcast == 1
            return len(rig.peers["v0"].broadcasts), dongle.bulk_out_count - before

    async def main() -> tuple[tuple[int, int], tuple[int, int]]:
        return await count(RadioModel.PA), await count(RadioModel.CR2)

    pa, cr2 = run_lockstep(main())
    assert pa == (5, 3)  # every packet on the air, in three OUT transfers
    assert cr2 == (5, 5)  # inline mode: one packet per OUT


def test_pairing_follows_the_budgets_grouping() -> None:
    queue = FrameQueue(inline=False)
    raws = [bytes(29)] * 4 + [bytes(8)]
    queue.submit(80, RATE, raws, stamp=0.0)
    frame = queue.head()
    assert frame is not None
    assert [len(t) for t in frame.transfers] == [58, 58, 8]
    inline = FrameQueue(inline=True)
    inline.submit(80, RATE, raws, stamp=0.0)
    head = inline.head()
    assert head is not None
    assert [len(t) for t in head.transfers] == [29, 29, 29, 29, 8]
    assert head.target.address == BROADCAST_ADDRESS


def test_age_statistics_are_the_time_from_stamp_to_the_last_packet() -> None:
    """Ages 1, 2, …, 100 ms: nearest-rank p50 is the 50th (50 ms), p99 the 99th (99 ms)."""
    queue = FrameQueue(inline=True)
    for i in range(1, 101):
        queue.submit(80, RATE, [bytes(24), bytes(24)], stamp=float(i))
        frame = queue.head()
        assert frame is not None
        queue.take(frame)
        queue.sent(frame, float(i))
        assert queue.head() is frame  # one packet still to go
        queue.take(frame)
        assert queue.head() is None  # its last packet is on its way
        queue.sent(frame, i + i / 1000)
    stats = queue.statistics()
    assert stats.frames_broadcast == 100
    assert stats.frames_dropped == 0
    assert stats.frame_age_p50_s == pytest.approx(0.050)
    assert stats.frame_age_p99_s == pytest.approx(0.099)
    assert stats.frame_age_max_s == pytest.approx(0.100)


def test_a_frame_superseded_while_its_packets_go_out() -> None:
    """A newer frame drops the older one only if some of its packets were still unsent."""
    queue = FrameQueue(inline=True)
    queue.submit(80, RATE, [bytes(24), bytes(24)], stamp=0.0)
    first = queue.head()
    assert first is not None
    queue.take(first)
    queue.submit(80, RATE, [bytes(24)], stamp=0.01)  # one packet of the first still unsent
    queue.sent(first, 0.001)  # the one on its way lands, but the frame is not complete
    second = queue.head()
    assert second is not None
    assert second is not first
    queue.take(second)
    queue.submit(80, RATE, [bytes(24)], stamp=0.02)  # the second's last packet is on its way
    queue.sent(second, 0.021)
    stats = queue.statistics()
    assert (stats.frames_broadcast, stats.frames_dropped) == (1, 1)
    assert stats.frame_age_max_s == pytest.approx(0.011)


def test_unicasts_are_held_only_when_they_would_delay_the_next_frame() -> None:
    queue = FrameQueue(inline=False)
    assert queue.hold_until(0.0) is None  # no stream yet
    queue.submit(80, RATE, [bytes(29)], stamp=0.0)
    queue.submit(80, RATE, [bytes(29)], stamp=0.010)  # a 10 ms period; the first is dropped
    assert queue.hold_until(0.012) is None  # no unicast measured yet
    queue.note_unicast(0.004)
    assert queue.hold_until(0.015) is None  # 4 ms end at 19 ms, before the frame at 20 ms
    assert queue.hold_until(0.0165) == pytest.approx(0.0225)  # would end at 20.5 ms: wait
    assert queue.hold_until(0.0225) is None  # the hold ends there (no wake-up loop at its end)
    assert queue.hold_until(0.023) is None  # the frame is late: stop holding
    assert queue.statistics().frames_dropped == 1
    queue.note_unicast(0.025)  # a lost packet's retries and drain: longer than a period
    assert queue.hold_until(0.0145) is None  # at most half a period (5 ms) is held for
    assert queue.hold_until(0.0155) == pytest.approx(0.0225)


def test_the_simulated_dongle_charges_a_broadcast_what_the_timing_model_says() -> None:
    """A paired 58-byte broadcast, then a control transfer that waits for its radio time:
    bulk OUT 0.825 ms + 58 B at 12 Mbit/s + 2 × (29 µs upload + 130 µs + 152.5 µs air + 6 µs
    IRQ) = 1.4987 ms, plus the 1 ms control transfer, and no ack window, no IN transfer."""
    bus = sim_bus(RadioModel.PA, peers=[LinkPeer()])
    radio = bus.open()
    radio.configure(80, RATE, BROADCAST_ADDRESS)
    radio.set_ack_enable(False)
    start = bus.clock.now()
    radio.send_no_ack(bytes(58))
    radio.set_ack_enable(True)
    elapsed = bus.clock.now() - start
    expected = PA_TIMING.broadcast_s(RATE, [29, 29]) + PA_TIMING.control_transfer_s
    assert expected == pytest.approx(1.4987e-3 + 1e-3, abs=1e-7)
    assert elapsed == pytest.approx(expected, abs=1e-9)
    radio.close()


def test_keepalives_still_reach_every_vehicle_while_frames_stream() -> None:
    async def main() -> tuple[dict[str, float], SchedulerStatistics]:
        rig = make_rig(_peers(3))
        loop = asyncio.get_running_loop()
        async with schedulers(rig, [list(rig.peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            start = loop.time()
            for peer in rig.peers.values():
                peer.arrivals.clear()
            for _ in range(100):  # 1 s of 100 Hz frames, three vehicles' positions each
                sched.broadcast_frame(80, RATE, _frame(3, 1, size=22), stamp=loop.time())
                await asyncio.sleep(0.01)
            stats = sched.statistics()
        gaps = {
            name: max(b - a for a, b in zip([start, *p.arrivals], p.arrivals, strict=False))
            for name, p in rig.peers.items()
        }
        return gaps, stats

    gaps, stats = run_lockstep(main())
    for name, gap in gaps.items():
        assert gap <= 0.1 + 0.01, name  # keepalive_s, plus one frame period
    assert stats.frames_broadcast >= 99
    assert stats.frames_dropped == 0
    assert stats.frame_age_max_s is not None
    assert stats.frame_age_max_s < 0.01


async def _unanswered(link: VehicleLink) -> None:
    """An echo request whose reply never comes: the link polls for it until it times out."""
    with contextlib.suppress(RadioTimeout):
        await link.request(
            echo(b"never"), reply_to(Port.LINK, 0, b"never"), timeout=0.05, retries=0
        )


def test_a_frame_goes_ahead_of_pending_reply_polls() -> None:
    """Each vehicle awaits an echo its Crazyflie never sends, so reply polls are due all the
    time; a frame submitted meanwhile waits at most for the transaction already under way."""

    async def main() -> tuple[list[float], list[float]]:
        peers = {
            name: SafelinkPeer(channel=80, address=0xE7E7E7E700 + i, ignore_echoes=1)
            for i, name in enumerate(("v0", "v1", "v2"))
        }
        rig = make_rig(peers)
        loop = asyncio.get_running_loop()
        async with schedulers(rig, [list(peers)]) as (sched,), asyncio.TaskGroup() as group:
            for link in sched.links:
                await link.wait_ready()
            for link in sched.links:
                group.create_task(_unanswered(link))
            await asyncio.sleep(0.01)  # reply polls running
            submitted = loop.time()
            sched.broadcast_frame(80, RATE, _frame(5, 3), stamp=submitted)
            await asyncio.sleep(0.02)
        polls = sorted(t for peer in peers.values() for t in peer.arrivals if t >= submitted)
        frame = [t for t, _ in peers["v0"].broadcasts]
        return polls, frame

    polls, frame = run_lockstep(main())
    assert len(frame) == 3
    before = [t for t in polls if t < frame[0]]
    assert len(before) <= 1  # only the poll already on its way
    assert not [t for t in polls if frame[0] <= t <= frame[-1]]  # nothing between the packets
    assert len([t for t in polls if t > frame[-1]]) > 3  # and the polls resume afterwards


def test_small_packets_reach_a_pa_vehicle_whole() -> None:
    """Two 8-byte packets would make a 16-byte OUT, which the dongle sends as one packet: they
    go in two transfers and arrive as sent."""

    async def main() -> list[bytes]:
        rig = make_rig(_peers(1))
        async with schedulers(rig, [[]]) as (sched,):
            packets = [*_frame(1, 1, size=8), *_frame(2, 1, size=8)]
            sched.broadcast_frame(80, RATE, packets, stamp=asyncio.get_running_loop().time())
            await asyncio.sleep(0.02)
        return [raw for _, raw in rig.peers["v0"].broadcasts]

    received = run_lockstep(main())
    assert [len(raw) for raw in received] == [8, 8]
    assert [raw[1] for raw in received] == [1, 2]


def test_unicasts_resume_when_the_frames_stop() -> None:
    """A PA's unicasts are held before each expected frame; once frames stop coming, the hold
    ends a quarter period after the missing one and the param traffic flows again."""

    async def main() -> tuple[float, list[float]]:
        rig = make_rig(_peers(2))
        loop = asyncio.get_running_loop()
        async with schedulers(rig, [list(rig.peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            for _ in range(20):
                sched.broadcast_frame(80, RATE, _frame(1, 1, size=15), stamp=loop.time())
                await asyncio.sleep(0.01)
            last = loop.time() - 0.01
            for tag in range(10):
                await sched.link("v0").send(CrtpPacket(Port.PARAM, 1, bytes((tag, 0))))
        return last, [t for t, _ in rig.peers["v0"].delivered]

    last, delivered = run_lockstep(main())
    assert len(delivered) == 10
    assert delivered[-1] - last < 0.1  # ten 3 ms transactions, not stuck behind a hold
