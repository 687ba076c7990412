"""The simulated Crazyflie's radio side: acks, safelink, "one up, one down", the F3 side
channel, the link and platform services (crtp.md §2.3-§2.5, §9)."""

from __future__ import annotations

import struct

import pytest

from swarmctl import protocol as p
from swarmctl.model import DataRate
from swarmctl.sim.firmware.nrf import NRF_QUEUE_CAPACITY, RSSI_SAMPLE
from swarmctl.sim.firmware.param_table import FirmwareBuild
from swarmctl.sim.firmware.stats import IgnoreReason
from tests.sim._firmware_host import PIPE, HostLink, make_vehicle, packet


def test_every_unicast_packet_is_acked_and_null_pings_get_the_empty_ack() -> None:
    _, vehicle = make_vehicle()
    rssi_ack = bytes((0xF3, 0x01, RSSI_SAMPLE))  # RSSI_ACK_PACKET: header, 01, −dBm
    assert vehicle.on_unicast(b"\xff", 0.01) == rssi_ack
    assert vehicle.on_unicast(b"", 0.02) == rssi_ack
    assert vehicle.statistics().ignored_for(IgnoreReason.NULL_PACKET) == 1


def test_a_reply_arrives_two_packets_after_its_request() -> None:
    _, vehicle = make_vehicle()
    vehicle.on_unicast(b"\xff", 0.01)  # the radio is up: the banner gets queued …
    vehicle.on_unicast(b"\xff", 0.01)
    while vehicle.tx_queued:  # … drain it, safelink off
        vehicle.on_unicast(b"\xff", 0.02)
    for _ in range(NRF_QUEUE_CAPACITY + 1):
        vehicle.on_unicast(b"\xff", 0.02)
    request = p.to_packet(p.VersionRequest(p.VersionCommand.GET_DEVICE_TYPE)).encode()
    # Without safelink the empty ack alternates F3/F7 (the nRF's down bit still toggles); it
    # carries the RSSI sample (F3 01 rssi).
    assert (vehicle.on_unicast(request, 0.03) or b"?")[:2] in (b"\xf3\x01", b"\xf7\x01")
    assert (vehicle.on_unicast(b"\xff", 0.04) or b"?")[:2] in (b"\xf3\x01", b"\xf7\x01")
    reply = vehicle.on_unicast(b"\xff", 0.05)  # … and the nRF sends it in the next ack
    assert reply is not None
    assert p.CrtpPacket.decode(reply) == p.CrtpPacket(
        p.Port.PLATFORM, 1, b"\x02CF21", up=False, down=False
    )


def test_safelink_drops_retransmissions_and_resends_lost_acks() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.settle()
    thrust_zero = link.link.transmit(p.to_packet(p.Rpyt(0.0, 0.0, 0.0, 0)).encode())
    vehicle.on_unicast(thrust_zero, link.t)
    vehicle.on_unicast(thrust_zero, link.t + 0.001)  # the host missed the ack: same bytes
    link.link.on_ack(b"\xf3")
    assert vehicle.statistics().ignored_for(IgnoreReason.DUPLICATE) == 1
    # An echo whose ack is lost is resent unchanged until the host moves on.
    link.send(p.LinkEcho(b"once"))
    link.poll(1)  # the STM32 hands the echo to the nRF: it rides the next ack
    raw = link.link.transmit(b"\xff")
    first = vehicle.on_unicast(raw, link.t + 0.01)
    again = vehicle.on_unicast(raw, link.t + 0.02)
    assert again is not None
    assert first == again
    assert first is not None
    assert first.endswith(b"once")
    assert link.link.on_ack(again) is not None
    assert swarm.t > 0


def test_tx_queue_overflow_is_counted() -> None:
    _, vehicle = make_vehicle(build=FirmwareBuild(tx_queue_size=5))
    echo = p.to_packet(p.LinkEcho(b"x")).encode()
    for k in range(10):
        vehicle.on_unicast(echo, 0.001 * (k + 1))
    stats = vehicle.statistics()
    assert stats.tx_overflows > 0
    assert vehicle.tx_queued == 5


def test_radio_control_moves_the_vehicle_to_another_channel_and_rate() -> None:
    _, vehicle = make_vehicle()
    vehicle.on_unicast(b"\xf3\x03\x01\x2a", 0.01)
    vehicle.on_unicast(b"\xf3\x03\x02\x00", 0.02)
    assert (vehicle.pipe.channel, vehicle.pipe.datarate) == (42, DataRate.RATE_250K)
    assert vehicle.pipe.address == PIPE.address
    vehicle.on_unicast(b"\xf3\x03\x01\xc8", 0.03)  # channel 200 does not exist
    assert vehicle.pipe.channel == 42
    assert vehicle.statistics().side_channel == 2
    vehicle.reboot(0.04)
    assert vehicle.pipe == PIPE


def test_bootloader_commands_reset_init_vbat_and_power() -> None:
    swarm, vehicle = make_vehicle()
    vehicle.on_unicast(b"\xf3\xfe\xff", 0.01)  # reset-init: the reply carries the address
    reply = vehicle.on_unicast(b"\xff", 0.02)
    assert reply is not None
    assert reply[:3] == b"\xf3\xfe\xff"
    assert reply[3:] == PIPE.address.to_bytes(6, "little")
    for k in range(20):  # the radio is up: let the boot banner through first
        vehicle.on_unicast(b"\xff", 0.02 + k * 1e-4)
    vehicle.on_unicast(b"\xf3\xfe\x04", 0.03)
    vbat = vehicle.on_unicast(b"\xff", 0.04)
    assert vbat is not None
    assert vbat[:3] == b"\xf3\xfe\x04"
    (volts,) = struct.unpack("<f", vbat[3:])
    assert volts == pytest.approx(float(swarm.vbat[0]), rel=1e-6)
    vehicle.on_unicast(b"\xf3\xfe\x02", 0.05)  # STM32 off: the nRF still acks, CRTP is dropped
    assert bool(swarm.locked[0])
    assert vehicle.on_unicast(p.to_packet(p.LinkEcho(b"a")).encode(), 0.06) is not None
    assert vehicle.statistics().ignored_for(IgnoreReason.STM_OFF) == 1
    vehicle.on_unicast(b"\xf3\xfe\x03", 0.07)  # STM32 on: it boots
    assert not swarm.locked[0]
    assert vehicle.statistics().reboots == 1
    vehicle.on_unicast(b"\xf3\xfe\xf0", 0.08)  # reset must be exactly 4 bytes
    assert vehicle.statistics().reboots == 1
    vehicle.on_unicast(b"\xf3\xfe\xf0\x00", 0.09)  # into the bootloader: CRTP is dropped
    vehicle.on_unicast(p.to_packet(p.LinkEcho(b"b")).encode(), 0.10)
    assert vehicle.statistics().ignored_for(IgnoreReason.STM_OFF) == 2
    vehicle.on_unicast(b"\xf3\xfe\xf0\x01", 0.11)  # back into the firmware
    assert vehicle.statistics().reboots == 2
    vehicle.on_unicast(b"\xf3\xfe\x01", 0.12)  # everything off: silence
    assert vehicle.on_unicast(b"\xff", 0.13) is None
    vehicle.on_broadcast(b"\x30" + bytes(14), 0.14)
    assert vehicle.statistics().broadcast_packets == 0


def test_link_and_platform_services() -> None:
    _, vehicle = make_vehicle(build=FirmwareBuild(version="2025.12 +42"))
    link = HostLink(vehicle)
    echo = link.request(p.LinkEcho(b"\x00" + bytes(8)), port=p.Port.LINK, channel=0)
    assert echo.data == b"\x00" + bytes(8)
    link.send(packet(p.Port.LINK, 2, b"sink"))
    assert link.nothing_on(p.Port.LINK, 2)
    firmware = link.request(
        p.VersionRequest(p.VersionCommand.GET_FIRMWARE_VERSION), port=p.Port.PLATFORM, channel=1
    )
    assert p.decode_version_reply(firmware.data) == p.FirmwareVersionReply("2025.12 +42")
    notification = p.PlatformMessage(p.PlatformCommand.USER_NOTIFICATION, b"\x01")
    echoed = link.request(notification, port=p.Port.PLATFORM, channel=0)
    assert p.PlatformMessage.decode(echoed.data) == notification
    link.send(packet(p.Port.PLATFORM, 1, b"\x09"))
    assert link.nothing_on(p.Port.PLATFORM, 1)
    assert vehicle.statistics().ignored_for(IgnoreReason.UNKNOWN_COMMAND) == 1


def test_radio_counters_and_connection_state_are_logged() -> None:
    _, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.poll(20)
    vehicle.on_broadcast(p.to_packet(p.LinkEcho(b"bc")).encode(), link.t)
    ids = {i.complete_name: i.ident for i in vehicle.log.toc_items}
    names = ("radio.numRxUc", "radio.numRxBc", "radio.isConnected", "radio.rssi")
    entries = tuple(p.LogBlockEntry.of(ids[n], p.LogType.UINT16) for n in names)
    link.request(p.CreateBlock(1, entries), port=p.Port.LOG, channel=1)
    link.request(p.StartBlock(1, 0), port=p.Port.LOG, channel=1)
    data = link.take(lambda r: r.port is p.Port.LOG and r.channel == 2)
    unicast, broadcast, connected, rssi = p.LogBlockLayout.from_entries(entries).decode_values(
        p.LogData.decode(data.data).values
    )
    assert unicast >= 20
    assert (broadcast, connected, rssi) == (1, 1, 40)
