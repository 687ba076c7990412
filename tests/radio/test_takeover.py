"""A gone dongle's vehicles stopped by another one (``radio.takeover``), over simulated dongles."""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.errors import RadioUnplugged
from swarmctl.model import DataRate
from swarmctl.protocol import Port, Rpyt, to_packet
from swarmctl.radio.takeover import TakeoverReport, adopter, take_over
from swarmctl.runtime import run_lockstep
from swarmctl.sim.usb.backend import SimDongleSpec
from swarmctl.sim.usb.faults import DongleFaults
from tests.vehicle.fakes import SafelinkPeer, make_rig, schedulers

if TYPE_CHECKING:
    from swarmctl.radio.scheduler import RadioScheduler

UNPLUG_AT_S = 0.5


def _stops(peer: SafelinkPeer) -> int:
    return len([p for p in peer.packets(Port.GENERIC_SETPOINT) if p.data == b"\x00"])


def _estops(peer: SafelinkPeer) -> set[int]:
    return {raw[0] >> 4 for _, raw in peer.broadcasts}


async def _unplug_then_take_over(
    peers: dict[str, SafelinkPeer], *, deaf: tuple[str, ...] = (), both_gone: bool = False
) -> tuple[TakeoverReport, object, int, int]:
    """Dongle 0 serves A and B, dongle 1 serves C; dongle 0 (or both) leaves the bus, and the
    ``deaf`` vehicles stop answering (out of range) just then.

    Returns the takeover's report, dongle 0's ``wait_ended()``, the setpoints C got after the
    takeover started, and the adopter's index as ``adopter`` sees it.
    """
    unplug = SimDongleSpec(faults=DongleFaults(unplug_at_s=UNPLUG_AT_S))
    rig = make_rig(peers, [unplug, unplug if both_gone else SimDongleSpec()])
    async with schedulers(rig, [["A", "B"], ["C"]]) as scheds:
        radios: dict[int, RadioScheduler] = dict(enumerate(scheds))
        for sched in scheds:
            for link in sched.links:
                await link.wait_ready()
        for _ in range(100):
            for sched in scheds:
                for link in sched.links:
                    if sched.error is None:
                        link.set_setpoint(to_packet(Rpyt(0.0, 0.0, 0.0, 43681)))
            await asyncio.sleep(0.01)
            if scheds[0].error is not None:
                break
        error = await asyncio.wait_for(scheds[0].wait_ended(), 5.0)
        for name in deaf:
            peers[name].silent = True
        before = len(peers["C"].packets(Port.COMMANDER))
        report = await take_over(radios, 0)
        for _ in range(10):
            if scheds[1].error is None:
                scheds[1].link("C").set_setpoint(to_packet(Rpyt(0.0, 0.0, 0.0, 40000)))
            await asyncio.sleep(0.01)
        after = len(peers["C"].packets(Port.COMMANDER)) - before
        return report, error, after, adopter(radios, (0,)) or -1


def _peers(b_channel: int = 90) -> dict[str, SafelinkPeer]:
    return {
        "A": SafelinkPeer(channel=90, address=0xE7E7E7E703),
        "B": SafelinkPeer(channel=b_channel, address=0xE7E7E7E704),
        "C": SafelinkPeer(channel=80, address=0xE7E7E7E701),
    }


def test_the_other_dongle_stops_the_orphans_on_their_channel_and_confirms_each() -> None:
    peers = _peers()
    report, error, c_setpoints, index = run_lockstep(_unplug_then_take_over(peers))
    assert isinstance(error, RadioUnplugged)
    assert index == 1
    assert report.gone == 0
    assert report.by == 1
    assert report.report.reached == ("A", "B")
    assert report.report.pipes == ()  # every stop acked: no e-stop, nothing locked
    # One round acked whole is enough (the adopter's own vehicles wait meanwhile): its two
    # copies, one per up-bit value, of which the vehicle's safelink takes one or both.
    assert _stops(peers["A"]) in (1, 2)
    assert _stops(peers["B"]) in (1, 2)
    assert _estops(peers["A"]) == set()
    assert _stops(peers["C"]) == 0  # dongle 1's own vehicle is not stopped
    assert c_setpoints > 0  # and keeps getting its setpoints
    assert report.lines() == ["A, B: stopped by radio 1 (acked)"]


def test_an_orphan_that_does_not_ack_gets_the_estop_on_its_channel() -> None:
    peers = _peers()
    report, _error, _c, _index = run_lockstep(_unplug_then_take_over(peers, deaf=("B",)))
    assert report.report.reached == ("A",)
    assert report.report.unreached == ("B",)
    assert report.report.pipes == ((90, DataRate.RATE_2M),)
    assert _estops(peers["A"]) == {Port.SUPERVISOR, Port.LOCALIZATION}
    assert _estops(peers["C"]) == set()  # another channel: not locked
    lines = report.lines()
    assert lines[0] == "A: stopped by radio 1 (acked)"
    assert lines[1].startswith("B: stop not confirmed (no ack to ")
    assert lines[2].startswith("e-stop broadcast on 90/2M by radio 1")


def test_no_estop_on_a_channel_a_running_vehicle_listens_on() -> None:
    peers = _peers(b_channel=80)  # B shares C's channel, C is still flying
    report, _error, c_setpoints, _index = run_lockstep(_unplug_then_take_over(peers, deaf=("B",)))
    assert report.report.reached == ("A",)
    assert report.report.pipes == ()
    assert report.withheld == ((80, DataRate.RATE_2M),)
    assert _estops(peers["C"]) == set()
    assert c_setpoints > 0
    assert report.lines()[-1] == (
        "e-stop NOT sent on 80/2M: vehicles of a running dongle listen there"
    )


def test_with_no_dongle_left_nothing_is_claimed() -> None:
    peers = _peers()
    report, _error, _c, index = run_lockstep(_unplug_then_take_over(peers, both_gone=True))
    assert index == -1
    assert report.by is None
    assert report.report.reached == ()
    assert [line.split(" (")[0] for line in report.lines()] == [
        "A: stop not confirmed",
        "B: stop not confirmed",
    ]
