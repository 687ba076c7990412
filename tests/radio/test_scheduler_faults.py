"""The scheduler under faults: late acks, loss, lost vehicles, an unplugged dongle, stop_all."""

from __future__ import annotations

import asyncio
from contextlib import AsyncExitStack

import pytest

from swarmctl.config.schema import RadioConfig
from swarmctl.errors import LinkLost, RadioUnplugged
from swarmctl.protocol import CrtpPacket, Port, Rpyt, to_packet
from swarmctl.protocol.crazyradio import RadioModel
from swarmctl.radio.crazyradio_link import open_crazyradio_link
from swarmctl.radio.executors import InlineExecutor
from swarmctl.radio.link import LinkConfig, LinkState
from swarmctl.radio.scheduler import open_scheduler
from swarmctl.radio.streams import reply_to
from swarmctl.runtime import run_lockstep
from swarmctl.sim.usb.backend import SimDongleSpec
from swarmctl.sim.usb.faults import DongleFaults, LinkFaults
from tests.vehicle.fakes import SafelinkPeer, echo, make_rig, schedulers

ECHO_ANY = reply_to(Port.LINK, 0)


def _pair() -> dict[str, SafelinkPeer]:
    return {
        "A": SafelinkPeer(channel=80, address=0xE7E7E7E7A1),
        "B": SafelinkPeer(channel=90, address=0xE7E7E7E7B2),
    }


async def _swap_run(model: RadioModel, *, drain: bool) -> tuple[int, int, int, int]:
    """Both vehicles echo their own tags under 5 % late acks; count whose replies arrive where."""
    peers = _pair()
    late = LinkFaults(late_ack=0.05)
    faults = DongleFaults().with_link(peers["A"].pipe, late).with_link(peers["B"].pipe, late)
    rig = make_rig(peers, [SimDongleSpec(model=model, faults=faults)], seed=5)
    own = foreign = 0
    async with (
        open_crazyradio_link(
            RadioConfig(0),
            backend=rig.backend,
            executor=InlineExecutor(rig.clock.now),
            drain_stale=drain,
        ) as radio,
        open_scheduler(radio, rig.targets(["A", "B"])) as sched,
    ):

        async def talk(name: str) -> None:
            nonlocal own, foreign
            link = sched.link(name)
            await link.wait_ready()
            for i in range(150):
                try:
                    reply = await link.request(echo(f"{name}{i:03d}".encode()), ECHO_ANY)
                except (LinkLost, TimeoutError):
                    await link.wait_ready()
                    continue
                if reply.data[:1] == name.encode():
                    own += 1
                else:
                    foreign += 1

        async with asyncio.TaskGroup() as group:
            group.create_task(talk("A"))
            group.create_task(talk("B"))
        rejected = sum(link.statistics().rejected_replies for link in sched.links)
        drained = radio.statistics().drained_frames
    return own, foreign, rejected, drained


@pytest.mark.parametrize("model", [RadioModel.PA, RadioModel.CR2], ids=["PA", "CR2"])
def test_packet_swap_regression(model: RadioModel) -> None:
    """Without the drain, late acks put one vehicle's replies into the other's link; with it
    (our scheduler), never — and the stale frames are counted as drained, not delivered."""
    own, foreign, rejected, _ = run_lockstep(_swap_run(model, drain=False))
    assert foreign > 10  # the seed's packet swap: replies reach the wrong VehicleLink
    assert rejected > 10  # safelink alone catches only about half of them
    own, foreign, rejected, drained = run_lockstep(_swap_run(model, drain=True))
    assert foreign == 0
    assert own == 300
    assert drained > 5


def test_ack_rate_statistics_match_the_configured_loss() -> None:
    async def main() -> float | None:
        peers = {"A": SafelinkPeer()}
        faults = DongleFaults().with_link(peers["A"].pipe, LinkFaults(uplink_loss=0.30))
        rig = make_rig(peers, [SimDongleSpec(faults=faults)], seed=9)
        config = LinkConfig(stats_window=2000)
        async with schedulers(rig, [["A"]], config=config, radio_config=RadioConfig(0, arc=0)) as (
            sched,
        ):
            link = sched.link("A")
            await link.wait_ready()
            for tick in range(2000):
                link.set_setpoint(to_packet(Rpyt(0.0, 0.0, 0.0, tick)))
                await asyncio.sleep(0.01)
            stats = link.statistics()
            assert stats.transactions > 2000
            assert stats.state == "ready"
        return stats.ack_rate

    ack_rate = run_lockstep(main())
    assert ack_rate == pytest.approx(0.70, abs=0.03)


def test_a_lost_vehicle_fails_its_waiters_reconnects_and_never_blocks_the_others() -> None:
    async def main() -> dict[str, object]:
        peers = {"A": SafelinkPeer(address=0xE7E7E7E701), "B": SafelinkPeer(address=0xE7E7E7E702)}
        rig = make_rig(peers)
        loop = asyncio.get_running_loop()
        result: dict[str, object] = {}
        async with schedulers(rig, [["A", "B"]]) as (sched,):
            a, b = sched.link("A"), sched.link("B")
            await a.wait_ready()
            await b.wait_ready()
            peers["A"].silent = True
            peers["A"].ignore_echoes = 0
            with pytest.raises(LinkLost):
                await a.request(echo(b"lost"), ECHO_ANY, timeout=1.0)
            result["lost_after_s"] = loop.time()
            result["reason"] = a.lost_reason
            with pytest.raises(LinkLost):
                a.send_nowait(echo(b"x"))
            sent_before = b.statistics().setpoints_sent
            for tick in range(100):  # B flies on while A is gone
                b.set_setpoint(to_packet(Rpyt(0.0, 0.0, 0.0, tick)))
                await asyncio.sleep(0.01)
            result["b_rate"] = b.statistics().setpoints_sent - sent_before
            result["state"] = a.state
            peers["A"].silent = False
            await a.wait_ready()
            reply = await a.request(echo(b"back"), ECHO_ANY)
            result["reply"] = reply.data
            result["reconnects"] = a.statistics().reconnects
        return result

    result = run_lockstep(main())
    assert "consecutive" in str(result["reason"])
    assert result["state"] is LinkState.LOST
    assert result["b_rate"] == 100  # every one of B's setpoints went out meanwhile
    assert result["reply"] == b"back"
    assert result["reconnects"] == 1


def test_an_unplugged_dongle_loses_its_vehicles_only() -> None:
    async def main() -> dict[str, object]:
        peers = {
            "A": SafelinkPeer(channel=80, address=0xE7E7E7E701),
            "B": SafelinkPeer(channel=80, address=0xE7E7E7E702),
            "C": SafelinkPeer(channel=90, address=0xE7E7E7E703),
        }
        dongles = [SimDongleSpec(faults=DongleFaults(unplug_at_s=0.5)), SimDongleSpec()]
        rig = make_rig(peers, dongles)
        loop = asyncio.get_running_loop()
        async with AsyncExitStack() as stack:
            scheds = await stack.enter_async_context(schedulers(rig, [["A", "B"], ["C"]]))
            first, second = scheds
            for sched in scheds:
                for link in sched.links:
                    await link.wait_ready()
            for tick in range(100):
                for sched in scheds:
                    for link in sched.links:
                        link.set_setpoint(to_packet(Rpyt(0.0, 0.0, 0.0, tick)))
                await asyncio.sleep(0.01)
            with pytest.raises(RadioUnplugged):
                await first.link("A").wait_ready()
            with pytest.raises(RadioUnplugged):
                await first.link("B").request(echo(b"?"), ECHO_ANY)
            late_c = [t for t, _ in peers["C"].delivered if t > 0.6]
            report = await first.stop_all()
            return {
                "states": [link.state for link in first.links],
                "reason": first.link("A").lost_reason,
                "error": first.error,
                "c_ready": second.link("C").ready,
                "late_c": len(late_c),
                "late_a": len([t for t, _ in peers["A"].delivered if t > 0.5]),
                "report": report,
                "now": loop.time(),
            }

    result = run_lockstep(main())
    assert result["states"] == [LinkState.LOST, LinkState.LOST]
    assert "unplugged" in str(result["reason"])
    assert isinstance(result["error"], RadioUnplugged)
    assert result["c_ready"]
    assert result["late_c"] > 30  # the other dongle kept serving C after the unplug
    assert result["late_a"] == 0
    report = result["report"]
    assert report.reached == ()  # type: ignore[attr-defined]  # stop_all never raises


def test_stop_all_reaches_every_vehicle_bypassing_the_queues() -> None:
    async def main() -> tuple[object, dict[str, SafelinkPeer], float, int]:
        peers = {f"v{i}": SafelinkPeer(address=0xE7E7E7E700 + i) for i in range(3)}
        peers["far"] = SafelinkPeer(channel=90, address=0xE7E7E7E7F0)
        peers["dead"] = SafelinkPeer(address=0xE7E7E7E7DE)
        rig = make_rig(peers)
        loop = asyncio.get_running_loop()
        async with schedulers(rig, [list(peers)]) as (sched,):
            for link in sched.links:
                await link.wait_ready()
            peers["dead"].silent = True
            for link in sched.links:  # a backlog that stop_all must not wait behind
                for tag in range(20):
                    link.send_nowait(CrtpPacket(Port.PARAM, 1, bytes((tag, 0))))
                link.set_setpoint(to_packet(Rpyt(5.0, 5.0, 0.0, 40000)))
            start = loop.time()
            report = await sched.stop_all()
            elapsed = loop.time() - start
            sched.link("v0").set_setpoint(to_packet(Rpyt(5.0, 5.0, 0.0, 40000)))
            await asyncio.sleep(0.05)
            late = len(rig.peers["v0"].packets(Port.COMMANDER))
        return report, peers, elapsed, late

    report, peers, elapsed, commander_packets = run_lockstep(main())
    assert set(report.reached) == {"v0", "v1", "v2", "far"}  # type: ignore[attr-defined]
    assert report.unreached == ("dead",)  # type: ignore[attr-defined]
    assert report.broadcast  # type: ignore[attr-defined]
    assert elapsed < 0.5
    for name in ("v0", "v1", "v2", "far"):
        peer = peers[name]
        stops = [p for p in peer.packets(Port.GENERIC_SETPOINT) if p.data == b"\x00"]
        zeros = [p for p in peer.packets(Port.COMMANDER) if p.data == bytes(14)]
        assert len(stops) == 3, name
        assert len(zeros) == 3, name
        params = [t for t, raw in peer.delivered if CrtpPacket.decode(raw).port == Port.PARAM]
        first_stop = min(t for t, raw in peer.delivered if raw[0] >> 4 == Port.GENERIC_SETPOINT)
        assert all(t > first_stop for t in params[1:]), name  # the backlog waited
        estops = {raw[0] >> 4 for _, raw in peer.broadcasts}
        assert estops == {Port.SUPERVISOR, Port.LOCALIZATION}
    assert commander_packets == 3  # setpoints after stop_all are ignored


def test_stop_all_gets_through_to_a_vehicle_whose_safelink_state_we_lost() -> None:
    async def main() -> list[CrtpPacket]:
        peers = {"A": SafelinkPeer()}
        rig = make_rig(peers)
        config = LinkConfig(reconnect_interval_s=10.0)
        async with schedulers(rig, [["A"]], config=config) as (sched,):
            link = sched.link("A")
            await link.wait_ready()
            peers["A"].silent = True
            await link.wait_state(LinkState.LOST)
            peers["A"].silent = False  # back, but we have not handshaken again yet
            report = await sched.stop_all()
            assert report.reached == ("A",)
        return peers["A"].packets(Port.GENERIC_SETPOINT)

    stops = run_lockstep(main())
    assert len(stops) >= 3  # one copy of each pair gets past the vehicle's safelink check
