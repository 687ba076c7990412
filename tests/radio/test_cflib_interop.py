"""cflib's own Crazyradio driver runs unchanged against the simulated dongle.

cflib (0.1.34, a test-only peer) is an independent implementation of the host side of the
Crazyradio USB protocol (crtp.md §1), so it checks our simulator from outside: if cflib's
vendor requests, bulk transfers and status-byte decoding work against ``SimUsbBackend``, the
simulator speaks the protocol cflib was written against. We only call cflib; nothing of it is
copied.
"""

from __future__ import annotations

import pytest
import usb.core

from swarmctl.model import DataRate
from swarmctl.protocol.crazyradio import RadioModel, ard_value_for_delay_us
from tests.radio.helpers import sim_bus
from tests.radio.peers import LinkPeer

crazyradio = pytest.importorskip("cflib.drivers.crazyradio")


@pytest.mark.parametrize("model", [RadioModel.PA, RadioModel.CR2], ids=["PA", "CR2"])
def test_cflib_talks_to_the_simulated_dongle(model: RadioModel) -> None:
    peer = LinkPeer()
    bus = sim_bus(model, peers=[peer])
    device = usb.core.find(idVendor=0x1915, idProduct=0x7777, backend=bus.backend)
    radio = crazyradio.Crazyradio(device=device)
    assert radio.version == (99.55 if model is RadioModel.PA else 5.4)
    radio.set_channel(80)
    ack = radio.send_packet((0xFF,))
    assert ack.ack
    assert bytes(ack.data) == b"\xf3"
    assert ack.retry == 0
    radio.set_channel(40)
    lost = radio.send_packet((0xFF,))
    assert not lost.ack
    assert lost.retry == 3  # cflib reports ARC when the dongle answers a lone 00
    radio.set_ard_time(2000)
    assert bus.dongle.registers.ard == ard_value_for_delay_us(2000) == 7
    assert radio.scan_channels(78, 82, (0xFF,)) == (80,)
    radio.close()


def test_cflib_blocks_a_second_when_the_ack_is_off() -> None:
    bus = sim_bus()
    device = usb.core.find(idVendor=0x1915, idProduct=0x7777, backend=bus.backend)
    radio = crazyradio.Crazyradio(device=device)
    radio.set_channel(80)
    radio.set_ack_enable(False)
    start = bus.clock.now()
    assert radio.send_packet((0x60, 0x00)) is None  # crtp.md §1.3: cflib waits out 1000 ms
    assert bus.clock.now() - start == pytest.approx(1.0, abs=0.01)
    assert bus.dongle.registers.datarate is DataRate.RATE_2M
    radio.close()
