"""The simulated dongle at the byte level, through plain pyusb (below our driver).

Each test pins one behaviour crtp.md §1 documents for the real firmwares.
"""

from __future__ import annotations

import errno
import struct

import pytest
import usb.core
import usb.util

from swarmctl.model import BROADCAST_ADDRESS, DataRate
from swarmctl.protocol.crazyradio import (
    ENDPOINT_IN,
    ENDPOINT_OUT,
    InlineOutFrame,
    RadioModel,
    VendorRequest,
    ard_value_for_delay_us,
)
from swarmctl.radio.crazyradio import find_crazyradios
from tests.radio.helpers import sim_bus
from tests.radio.peers import LinkPeer

OUT, IN = 0x40, 0xC0


def _vendor(device: usb.core.Device, request: int, value: int = 0, data: bytes = b"") -> None:
    device.ctrl_transfer(OUT, request, value, 0, data)


def _aim(device: usb.core.Device, channel: int = 80, address: bytes = b"\xe7" * 5) -> None:
    _vendor(device, VendorRequest.SET_RADIO_CHANNEL, channel)
    _vendor(device, VendorRequest.SET_RADIO_ADDRESS, data=address)


def _transact(device: usb.core.Device, packet: bytes) -> bytes:
    device.write(ENDPOINT_OUT, packet)
    return bytes(device.read(ENDPOINT_IN, 64))


# -- descriptors ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("model", "bcd", "product", "subclass"),
    [
        (RadioModel.PA, 0x9955, "Crazyradio PA USB Dongle", 0xFF),
        (RadioModel.CR2, 0x0504, "Crazyradio 2.0", 0x00),
    ],
)
def test_descriptors_look_like_the_real_dongle(
    model: RadioModel, bcd: int, product: str, subclass: int
) -> None:
    device = sim_bus(model).raw_device()
    assert (device.idVendor, device.idProduct, device.bcdDevice) == (0x1915, 0x7777, bcd)
    assert device.manufacturer == "Bitcraze AB"
    assert device.product == product
    assert device.serial_number == "CAFE000000"
    assert device.bMaxPacketSize0 == 64
    config = device.get_active_configuration()
    assert config.bConfigurationValue == 1
    interface = config[(0, 0)]
    assert (interface.bInterfaceClass, interface.bInterfaceSubClass) == (0xFF, subclass)
    endpoints = {e.bEndpointAddress: e for e in interface}
    assert set(endpoints) == {0x81, 0x01}
    assert all(e.wMaxPacketSize == 64 and e.bmAttributes == 2 for e in endpoints.values())


def test_device_descriptor_bytes_over_the_control_pipe() -> None:
    device = sim_bus().raw_device()
    raw = bytes(device.ctrl_transfer(0x80, 0x06, 0x0100, 0, 18))
    fields = struct.unpack("<BBHBBBBHHHBBBB", raw)
    assert fields[0:2] == (18, 1)
    assert fields[7:10] == (0x1915, 0x7777, 0x9955)
    assert usb.util.get_string(device, 3) == "CAFE000000"
    with pytest.raises(usb.core.USBError) as stall:
        device.ctrl_transfer(0x80, 0x06, 0x0309, 0x0409, 64)  # string 9 does not exist
    assert stall.value.errno == errno.EPIPE


def test_several_dongles_enumerate_in_order_with_their_models() -> None:
    bus = sim_bus(RadioModel.PA, RadioModel.CR2, RadioModel.PA)
    infos = find_crazyradios(bus.backend)
    assert [(i.index, i.serial, i.model) for i in infos] == [
        (0, "CAFE000000", RadioModel.PA),
        (1, "CAFE000001", RadioModel.CR2),
        (2, "CAFE000002", RadioModel.PA),
    ]
    assert [str(i.version) for i in infos] == ["99.55", "5.4", "99.55"]


# -- the legacy data path -------------------------------------------------------------------------


def test_status_byte_then_ack_payload() -> None:
    device = sim_bus().raw_device()
    _aim(device)
    assert _transact(device, b"\xff") == b"\x03\xf3"  # ack + power detector (-45 dBm), F3


def test_a_single_zero_byte_when_nobody_acks() -> None:
    device = sim_bus().raw_device()
    _aim(device, channel=40)
    assert _transact(device, b"\xff") == b"\x00"


def test_retry_count_in_the_high_nibble() -> None:
    peer = LinkPeer()
    bus = sim_bus(peers=[peer])
    device = bus.raw_device()
    _aim(device)
    bus.dongle.radio.faults = bus.dongle.radio.faults.with_link(
        peer.pipe, type(bus.dongle.radio.faults.for_pipe(peer.pipe))(uplink_loss=0.6)
    )
    statuses = {_transact(device, b"\xff")[0] for _ in range(200)}
    assert statuses >= {0x03, 0x13, 0x23, 0x33, 0x00}
    assert all(s == 0 or s & 0x0F == 0x03 for s in statuses)


def test_no_in_transfer_at_all_when_the_ack_is_off() -> None:
    peer = LinkPeer()
    bus = sim_bus(peers=[peer])
    device = bus.raw_device()
    _vendor(device, VendorRequest.SET_RADIO_CHANNEL, 80)
    _vendor(device, VendorRequest.SET_RADIO_ADDRESS, data=BROADCAST_ADDRESS.to_bytes(5, "big"))
    _vendor(device, VendorRequest.ACK_ENABLE, 0)
    device.write(ENDPOINT_OUT, b"\x60\x01")
    start = bus.clock.now()
    with pytest.raises(usb.core.USBTimeoutError):
        device.read(ENDPOINT_IN, 64, 50)
    assert bus.clock.now() - start == pytest.approx(0.050)
    assert [p for _, p in peer.broadcasts] == [b"\x60\x01"]


def test_a_long_no_ack_out_becomes_two_half_packets() -> None:
    peer = LinkPeer()
    bus = sim_bus(peers=[peer])
    device = bus.raw_device()
    _vendor(device, VendorRequest.SET_RADIO_CHANNEL, 80)
    _vendor(device, VendorRequest.SET_RADIO_ADDRESS, data=BROADCAST_ADDRESS.to_bytes(5, "big"))
    _vendor(device, VendorRequest.ACK_ENABLE, 0)
    device.write(ENDPOINT_OUT, bytes(range(56)))
    assert [p for _, p in peer.broadcasts] == [bytes(range(28)), bytes(range(28, 56))]


def test_broadcast_reaches_every_vehicle_on_the_channel() -> None:
    peers = [LinkPeer(address=0xE7E7E7E701), LinkPeer(address=0xE7E7E7E702), LinkPeer(channel=81)]
    bus = sim_bus(peers=peers)
    device = bus.raw_device()
    _vendor(device, VendorRequest.SET_RADIO_CHANNEL, 80)
    _vendor(device, VendorRequest.SET_RADIO_ADDRESS, data=BROADCAST_ADDRESS.to_bytes(5, "big"))
    _vendor(device, VendorRequest.ACK_ENABLE, 0)
    device.write(ENDPOINT_OUT, b"\x60\x02")
    assert [len(p.broadcasts) for p in peers] == [1, 1, 0]
    assert all(not p.received for p in peers)


def test_two_vehicles_on_one_address_collide_unless_their_acks_match() -> None:
    twins = [LinkPeer(), LinkPeer()]
    device = sim_bus(peers=twins).raw_device()
    _aim(device)
    assert _transact(device, b"\xff") == b"\x03\xf3"  # two identical F3 acks superpose
    twins[0].downlink.append(b"\x00hello")
    # The acks differ, the CRC fails; the retry finds both idle again: "hello" is lost.
    assert _transact(device, b"\xff") == b"\x13\xf3"
    twins[0].downlink.extend(b"\x00%d" % i for i in range(4))
    twins[1].downlink.extend(b"\x01%d" % i for i in range(4))
    assert _transact(device, b"\xff") == b"\x00"  # every one of the 4 attempts collides
    assert len(twins[0].received) == len(twins[1].received) == 1 + 2 + 4


# -- ack windows ----------------------------------------------------------------------------------


def test_a_long_ack_does_not_fit_a_short_ard_on_the_pa() -> None:
    peer = LinkPeer()
    device = sim_bus(peers=[peer]).raw_device()
    _aim(device)
    _vendor(device, VendorRequest.SET_RADIO_ARD, ard_value_for_delay_us(250))
    peer.downlink.append(b"\x00" + bytes(15))  # 16 bytes: over the datasheet's 15 at 250 µs
    assert _transact(device, b"\xff") == b"\x00"
    _vendor(device, VendorRequest.SET_RADIO_ARD, 0x80 | 32)
    peer.downlink.append(b"\x00" + bytes(15))
    answer = _transact(device, b"\xff")
    assert answer[0] & 1
    assert answer[1:] == b"\x00" + bytes(15)


def test_250k_with_a_250_us_ard_never_acks_on_the_pa() -> None:
    device = sim_bus(peers=[LinkPeer(datarate=DataRate.RATE_250K)]).raw_device()
    _aim(device)
    _vendor(device, VendorRequest.SET_DATA_RATE, 0)
    _vendor(device, VendorRequest.SET_RADIO_ARD, 0)
    assert _transact(device, b"\xff") == b"\x00"
    _vendor(device, VendorRequest.SET_RADIO_ARD, 0x80 | 32)  # 1500 µs at 250K
    assert _transact(device, b"\xff")[0] & 1


# -- requests each model accepts, ignores or stalls -----------------------------------------------


def _stalls(device: usb.core.Device, request: int, value: int = 0, data: bytes = b"") -> bool:
    try:
        _vendor(device, request, value, data)
    except usb.core.USBError as exc:
        return exc.errno == errno.EPIPE
    return False


def test_pa_request_quirks() -> None:
    bus = sim_bus(RadioModel.PA)
    device, regs = bus.raw_device(), bus.dongle.registers
    assert _stalls(device, VendorRequest.SET_INLINE_MODE, 1)
    assert _stalls(device, VendorRequest.SET_PACKET_LOSS_SIMULATION, data=b"\x10\x10")
    assert _stalls(device, VendorRequest.SET_RADIO_ADDRESS, data=bytes(6))
    assert _stalls(device, VendorRequest.SET_MODE, 2)  # PRX mode is not simulated
    assert _stalls(device, 0x07)
    assert not _stalls(device, VendorRequest.SET_MODE, 0)
    assert not _stalls(device, VendorRequest.SET_RADIO_ADDRESS, data=b"\xe7\xe7\x42")
    assert regs.address == 0xE7E742
    _vendor(device, VendorRequest.SET_RADIO_CHANNEL, 126)
    _vendor(device, VendorRequest.SET_DATA_RATE, 3)
    _vendor(device, VendorRequest.SET_RADIO_ARC, 0x13)
    assert (regs.channel, regs.datarate, regs.arc) == (2, DataRate.RATE_2M, 3)


def test_cr2_request_quirks() -> None:
    bus = sim_bus(RadioModel.CR2)
    device, regs = bus.raw_device(), bus.dongle.registers
    assert _stalls(device, VendorRequest.SET_INLINE_MODE, 3)
    assert _stalls(device, VendorRequest.SET_RADIO_MODE, 2)
    assert not _stalls(device, VendorRequest.SET_MODE, 2)  # accepted as a no-op
    assert not _stalls(device, VendorRequest.SET_RADIO_ADDRESS, data=b"\x01\x02\x03")
    assert regs.address == 0xE7E7E7E7E7  # ignored: the CR2 wants exactly 5 bytes
    assert bytes(device.ctrl_transfer(IN, VendorRequest.GET_SNIFFER_DROP_COUNT, 0, 0, 4)) == bytes(
        4
    )
    _vendor(device, VendorRequest.SET_RADIO_CHANNEL, 110)
    assert regs.channel == 110
    _aim(device, channel=110)
    assert _transact(device, b"\xff") == b"\x00"  # stored, but the CR2 never transmits there


def test_cr2_leaves_inline_mode_on_a_legacy_setting() -> None:
    bus = sim_bus(RadioModel.CR2)
    device = bus.raw_device()
    _vendor(device, VendorRequest.SET_INLINE_MODE, 1)
    frame = InlineOutFrame(80, DataRate.RATE_2M, 0xE7E7E7E7E7, b"\xff").encode()
    assert _transact(device, frame) == bytes.fromhex("03 01 F3")  # bit 1 clear: strong signal
    assert (bus.dongle.registers.channel, bus.dongle.registers.address) == (80, 0xE7E7E7E7E7)
    _vendor(device, VendorRequest.SET_RADIO_CHANNEL, 80)
    assert _transact(device, b"\xff") == b"\x03\xf3"


def test_cr2_inline_invalid_settings_flag() -> None:
    device = sim_bus(RadioModel.CR2).raw_device()
    _vendor(device, VendorRequest.SET_INLINE_MODE, 2)
    frame = InlineOutFrame(80, DataRate.RATE_250K, 0xE7E7E7E7E7, b"\xff").encode()
    assert _transact(device, frame) == bytes.fromhex("03 04 00")
    frame = InlineOutFrame(80, DataRate.RATE_2M, 0xE7E7E7E7E7, b"\xff").encode()
    assert _transact(device, frame) == bytes.fromhex("04 01 2D F3")


@pytest.mark.parametrize(("model", "found"), [(RadioModel.PA, (80,)), (RadioModel.CR2, (80, 81))])
def test_firmware_scan(model: RadioModel, found: tuple[int, ...]) -> None:
    bus = sim_bus(model, peers=[LinkPeer(channel=80), LinkPeer(channel=81)])
    device = bus.raw_device()
    device.ctrl_transfer(OUT, VendorRequest.SCAN_CHANNELS, 78, 83, b"\xff")
    assert tuple(device.ctrl_transfer(IN, VendorRequest.SCAN_CHANNELS, 0, 0, 64)) == found
    assert bus.dongle.registers.channel in (82, 83)  # left on the last channel probed


def test_bootloader_request() -> None:
    bus = sim_bus(RadioModel.PA, RadioModel.CR2)
    pa, cr2 = bus.raw_device(0), bus.raw_device(1)
    _vendor(cr2, VendorRequest.LAUNCH_BOOTLOADER)
    _vendor(pa, VendorRequest.LAUNCH_BOOTLOADER)
    pa.reset()
    assert find_crazyradios(bus.backend) == []
    bootloaders = list(usb.core.find(find_all=True, idProduct=0x0101, backend=bus.backend))
    assert len(bootloaders) == 1
    with pytest.raises(usb.core.USBError) as gone:
        pa.write(ENDPOINT_OUT, b"\xff")
    assert gone.value.errno == errno.ENODEV
