"""Regression: the seed's packet swap between two vehicles on one dongle, and the drain fix.

Seed §4.5: "an ack that arrives after the ARD window stays buffered in the dongle and is read
as the reply for the next vehicle". With the late-ack fault on vehicle A, a naive loop that
alternates A and B without draining reads A's late reply as B's (and from then on every reply
belongs to the vehicle before); the same loop with a drain before each callback never does.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest

from swarmctl.model import DataRate
from swarmctl.protocol.crazyradio import InlineMode, RadioModel
from swarmctl.radio.crazyradio import Crazyradio
from swarmctl.sim.usb.backend import SimDongleSpec
from swarmctl.sim.usb.faults import DongleFaults, LinkFaults
from tests.radio.helpers import sim_bus
from tests.radio.peers import ECHO_HEADER, LinkPeer

if TYPE_CHECKING:
    from collections.abc import Callable

A = LinkPeer(channel=80, address=0xE7E7E7E7A1)
B = LinkPeer(channel=90, address=0xE7E7E7E7B2)
CALLBACKS = 400


def _fly(model: RadioModel, before_each: Callable[[Crazyradio], object]) -> tuple[int, int]:
    """Alternate A and B with one echo request each; returns (misdelivered, delivered)."""
    peers = [LinkPeer(p.channel, p.datarate, p.address) for p in (A, B)]
    faults = DongleFaults().with_link(peers[0].pipe, LinkFaults(late_ack=0.05))
    bus = sim_bus(SimDongleSpec(model=model, faults=faults), peers=peers, seed=11)
    radio = bus.open()
    if model is RadioModel.CR2:
        radio.set_inline_mode(InlineMode.ON)
    misdelivered = delivered = 0
    for i in range(CALLBACKS):
        name, peer = ("A", peers[0]) if i % 2 == 0 else ("B", peers[1])
        before_each(radio)
        radio.configure(peer.channel, DataRate.RATE_2M, peer.address)
        request = bytes((ECHO_HEADER,)) + name.encode() + i.to_bytes(2, "little")
        reply = radio.send(request).payload
        if len(reply) == 4 and reply[0] == ECHO_HEADER:
            if reply[1:2] == name.encode():
                delivered += 1
            else:
                misdelivered += 1
    radio.close()
    return misdelivered, delivered


@pytest.mark.parametrize("model", [RadioModel.PA, RadioModel.CR2], ids=["PA", "CR2"])
def test_naive_loop_swaps_replies_between_vehicles(model: RadioModel) -> None:
    misdelivered, _ = _fly(model, lambda radio: None)
    assert misdelivered > CALLBACKS // 4


@pytest.mark.parametrize("model", [RadioModel.PA, RadioModel.CR2], ids=["PA", "CR2"])
@pytest.mark.parametrize("drain", [Crazyradio.drain, Crazyradio.drain_if_needed])
def test_draining_first_never_misdelivers(
    model: RadioModel, drain: Callable[[Crazyradio], object]
) -> None:
    misdelivered, delivered = _fly(model, drain)
    assert misdelivered == 0
    assert delivered > CALLBACKS * 0.8  # the fix must not lose the good replies


def test_drain_if_needed_costs_nothing_on_a_clean_link() -> None:
    bus = sim_bus()
    radio = bus.open()
    radio.configure(80, DataRate.RATE_2M, 0xE7E7E7E7E7)
    start = bus.clock.now()
    for _ in range(100):
        assert radio.drain_if_needed() == 0
        assert radio.send(b"\xff").ack
    assert (bus.clock.now() - start) / 100 == pytest.approx(0.002, rel=0.02)
    assert bus.dongle.bulk_in_count == 100
