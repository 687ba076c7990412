"""The per-dongle scheduler: priorities, round robin, newest setpoint, keep-alive, lockstep.

Every test runs on the virtual-time loop (``run_lockstep``) against the simulated dongle
(``SimUsbBackend``, calibrated PA/CR2 timing) with safelink test peers: no real sleeping.
"""

from __future__ import annotations

import asyncio
import itertools

import pytest

from swarmctl.model import DataRate
from swarmctl.protocol import CrtpPacket, Port, Rpyt, to_packet
from swarmctl.protocol.crazyradio import RadioModel
from swarmctl.radio.link import LinkConfig, LinkState, Priority
from swarmctl.radio.streams import reply_to
from swarmctl.runtime import run_lockstep
from swarmctl.sim.usb.backend import SimDongleSpec
from tests.vehicle.fakes import SafelinkPeer, echo, make_rig, schedulers


def _peers(count: int, channel: int = 80) -> dict[str, SafelinkPeer]:
    return {f"v{i}": SafelinkPeer(channel=channel, address=0xE7E7E7E700 + i) for i in range(count)}


def _param(tag: int) -> CrtpPacket:
    return CrtpPacket(Port.PARAM, 1, bytes((tag, 0)))


def _setpoint(thrust: int) -> CrtpPacket:
    return to_packet(Rpyt(0.0, 0.0, 0.0, thrust))


def _thrusts(peer: SafelinkPeer) -> list[int]:
    return [int.from_bytes(p.data[12:14], "little") for p in peer.packets(Port.COMMANDER)]


@pytest.mark.parametrize("burst", [1, 8])
def test_emergency_then_setpoints_then_round_robin_traffic(burst: int) -> None:
    async def main() -> list[tuple[float, str, CrtpPacket]]:
        rig = make_rig(_peers(3))
        async with schedulers(rig, [["v0", "v1", "v2"]], config=LinkConfig(burst=burst)) as (
            sched,
        ):
            for link in sched.links:
                await link.wait_ready()
            for i, link in enumerate(sched.links):
                for tag in range(3):
                    link.send_nowait(_param(10 * i + tag))
                link.set_setpoint(_setpoint(1000 + i))
            sched.link("v2").send_nowait(_param(99), Priority.EMERGENCY)
            await asyncio.sleep(0.1)
        return sorted(
            (t, name, CrtpPacket.decode(raw))
            for name, peer in rig.peers.items()
            for t, raw in peer.delivered
        )

    events = run_lockstep(main())
    kinds = [(name, p.port, p.data[:1]) for _, name, p in events]
    assert kinds[0] == ("v2", Port.PARAM, b"\x63")  # the emergency packet first
    assert {k[0] for k in kinds[1:4]} == {"v0", "v1", "v2"}
    assert all(k[1] == Port.COMMANDER for k in kinds[1:4])  # then every setpoint
    normal = [name for name, port, _ in kinds[4:] if port == Port.PARAM]
    assert len(normal) == 9
    turns = [normal[i] for i in range(0, 9, burst if burst < 3 else 3)]
    assert turns[:3] in (["v0", "v1", "v2"], ["v1", "v2", "v0"], ["v2", "v0", "v1"])
    if burst == 1:
        assert normal[:3] * 3 == normal  # round robin, one packet per vehicle per turn
    else:  # a turn lasts up to ``burst`` packets, saving the address switches in between
        assert normal == [name for name in turns for _ in range(3)]
    for name in ("v0", "v1", "v2"):  # within a vehicle, queue order is kept
        tags = [p.data[0] for _, n, p in events[1:] if n == name and p.port == Port.PARAM]
        assert tags == sorted(tags)


def test_newest_setpoint_wins_and_is_sent_once() -> None:
    async def main() -> tuple[list[int], int, int]:
        rig = make_rig(_peers(1))
        async with schedulers(rig, [["v0"]]) as (sched,):
            link = sched.link("v0")
            await link.wait_ready()
            for thrust in range(1, 6):  # five setpoints within one tick: only the last counts
                link.set_setpoint(_setpoint(thrust))
            await asyncio.sleep(0.05)
            stats = link.statistics()
        return _thrusts(rig.peers["v0"]), stats.setpoints_superseded, stats.setpoints_sent

    thrusts, superseded, sent = run_lockstep(main())
    assert thrusts == [5]
    assert (superseded, sent) == (4, 1)


def test_every_vehicle_is_served_each_tick_and_degrades_evenly() -> None:
    """A PA serves 3 vehicles at 100 Hz; with 6 each gets about half, never a backlog."""

    async def fly(count: int) -> dict[str, tuple[float, float, int]]:
        rig = make_rig(_peers(count))
        loop = asyncio.get_running_loop()
        async with schedulers(rig, [list(rig.peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            start = loop.time()
            for tick in range(200):
                for link in sched.links:
                    link.set_setpoint(_setpoint(tick + 1))
                await asyncio.sleep(start + (tick + 1) * 0.01 - loop.time())
            return {
                link.name: (s.setpoint_rate_hz, s.setpoint_submit_hz, s.setpoints_superseded)
                for link in sched.links
                for s in (link.statistics(),)
            }

    three = run_lockstep(fly(3))
    six = run_lockstep(fly(6))
    for rate, submitted, superseded in three.values():
        assert rate == pytest.approx(100, abs=2)
        assert submitted == pytest.approx(100, abs=2)
        assert superseded == 0
    rates = [rate for rate, _, _ in six.values()]
    assert all(40 < rate < 70 for rate in rates), rates  # degraded, explicitly...
    assert max(rates) - min(rates) < 10  # ...and evenly
    assert all(superseded > 50 for _, _, superseded in six.values())


def test_keepalive_reaches_every_idle_vehicle_well_within_500_ms() -> None:
    async def main() -> dict[str, list[float]]:
        rig = make_rig(_peers(4))
        async with schedulers(rig, [list(rig.peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            # v0 streams setpoints at 100 Hz for 2 s; the others stay idle.
            for tick in range(200):
                sched.link("v0").set_setpoint(_setpoint(tick))
                await asyncio.sleep(0.01)
        return {name: peer.arrivals for name, peer in rig.peers.items()}

    arrivals = run_lockstep(main())
    for name, times in arrivals.items():
        gaps = [b - a for a, b in itertools.pairwise(times)]
        assert max(gaps) <= 0.1 + 0.005, name  # keepalive_s, plus one transaction
        assert len(times) > 50  # idle polls keep the downlink flowing


def test_broadcast_reaches_every_vehicle_on_the_channel_without_acks() -> None:
    async def main() -> tuple[dict[str, int], int]:
        peers = _peers(2) | {"far": SafelinkPeer(channel=90, address=0xE7E7E7E7F0)}
        rig = make_rig(peers)
        async with schedulers(rig, [list(peers)]) as (sched,):
            await sched.link("v0").wait_ready()
            await sched.broadcast(80, DataRate.RATE_2M, CrtpPacket(Port.LOCALIZATION, 2, b"x"))
            count = sched.statistics().broadcasts
        return {name: len(peer.broadcasts) for name, peer in peers.items()}, count

    received, count = run_lockstep(main())
    assert received == {"v0": 3, "v1": 3, "far": 0}
    assert count == 1


async def _four_on_two(model: RadioModel) -> tuple[list[tuple[str, float, bytes]], float]:
    peers = _peers(2, channel=80) | {
        f"w{i}": SafelinkPeer(channel=90, address=0xE7E7E7E710 + i) for i in range(2)
    }
    rig = make_rig(peers, [SimDongleSpec(model=model), SimDongleSpec(model=model)], seed=3)
    loop = asyncio.get_running_loop()
    async with schedulers(rig, [["v0", "v1"], ["w0", "w1"]]) as scheds:
        links = [link for sched in scheds for link in sched.links]
        for link in links:
            await link.wait_ready()
        start = loop.time()

        async def talk(link_index: int) -> None:
            link = links[link_index]
            for i in range(40):
                tag = f"{link.name}{i:02d}".encode()
                reply = await link.request(echo(tag), reply_to(Port.LINK, 0, tag))
                assert reply.data == tag

        async with asyncio.TaskGroup() as group:
            for index in range(len(links)):
                group.create_task(talk(index))
        elapsed = loop.time() - start
    trace = sorted((name, t, raw) for name, peer in peers.items() for t, raw in peer.delivered)
    return trace, elapsed


def test_four_vehicles_on_two_dongles_run_in_lockstep_deterministically() -> None:
    first, elapsed = run_lockstep(_four_on_two(RadioModel.PA))
    second, _ = run_lockstep(_four_on_two(RadioModel.PA))
    assert first == second  # same bytes at the same virtual instants
    assert len(first) == 4 * 40
    # The two dongles work side by side in virtual time: 80 echoes per dongle at about three
    # 2 ms transactions each, not 160.
    assert elapsed == pytest.approx(80 * 3 * 0.002, rel=0.2)


def test_cr2_inline_mode_needs_no_control_transfers_between_vehicles() -> None:
    async def main() -> tuple[int, int, bool]:
        rig = make_rig(_peers(3), [SimDongleSpec(model=RadioModel.CR2)])
        async with schedulers(rig, [list(rig.peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            before = rig.backend.dongles[0].control_transfer_count
            for tick in range(100):
                for link in sched.links:
                    link.set_setpoint(_setpoint(tick))
                await asyncio.sleep(0.01)
            after = rig.backend.dongles[0].control_transfer_count
            inline = sched.radio.info.inline
        return before, after, inline

    before, after, inline = run_lockstep(main())
    assert inline
    assert after == before


def test_links_report_their_state() -> None:
    async def main() -> tuple[list[LinkState], list[LinkState]]:
        rig = make_rig(_peers(2))
        async with schedulers(rig, [list(rig.peers)]) as (sched,):
            initial = [link.state for link in sched.links]
            for link in sched.links:
                await link.wait_ready()
            return initial, [link.state for link in sched.links]

    initial, later = run_lockstep(main())
    assert initial == [LinkState.CONNECTING] * 2
    assert later == [LinkState.READY] * 2
