"""CRTP packet header packing, link bits, null packets and empty acks (crtp.md §2.1-§2.3)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    EMPTY_ACK_DOWN_0,
    EMPTY_ACK_DOWN_1,
    NULL_PACKET,
    CrtpPacket,
    LinkChannel,
    Port,
    Rpyt,
    empty_ack,
    is_empty_ack,
    is_null_header,
    stamp_link_bits,
    to_packet,
)


def test_cflib_golden_headers() -> None:
    # cflib test_crtpstack: set_header(2, 1) -> 0x2D = 2<<4 | 0x0C | 1.
    assert CrtpPacket(Port.PARAM, 1).encode() == b"\x2d"
    # Link source request as cflib sends it: 15<<4 | 0x0C | 1 = 0xFD, data 00.
    assert CrtpPacket(Port.LINK, LinkChannel.SOURCE, b"\x00").encode() == b"\xfd\x00"
    # cflib empty packet header 0x0C: port 0, channel 0, both link bits set.
    assert CrtpPacket(Port.CONSOLE, 0).header == 0x0C


def test_vehicle_role_headers_leave_link_bits_clear() -> None:
    # The firmware's CRTP_HEADER(port, ch) = port<<4 | ch: log data (5, 2) -> 0x52.
    packet = CrtpPacket(Port.LOG, 2, b"\x01", up=False, down=False)
    assert packet.encode() == b"\x52\x01"
    assert packet.encode(down=True) == b"\x56\x01"


def test_decode_keeps_link_bits_and_masks_them_out_of_port_and_channel() -> None:
    packet = CrtpPacket.decode(b"\x3a\x01\x02")  # 0x3A = port 3, up=1, down=0, channel 2
    assert packet == CrtpPacket(Port.COMMANDER, 2, b"\x01\x02", up=True, down=False)
    assert packet.header == 0x3A


def test_null_packets_and_empty_acks() -> None:
    assert NULL_PACKET == b"\xff"
    assert CrtpPacket.decode(NULL_PACKET).is_null
    for header in (0xF3, 0xF7, 0xFB, 0xFF):
        assert is_null_header(header)
    assert not is_null_header(0xF2)  # port 15 channel 2 is the sink, not null
    assert empty_ack(False) == EMPTY_ACK_DOWN_0 == b"\xf3"
    assert empty_ack(True) == EMPTY_ACK_DOWN_1 == b"\xf7"
    assert is_empty_ack(b"\xf3")
    assert is_empty_ack(b"\xf7")
    assert is_empty_ack(b"")
    assert not is_empty_ack(b"\xf3\x01\x40")  # RSSI ack variant carries statistics
    assert not is_empty_ack(b"\x52")


def test_stamp_link_bits_replaces_bits_2_and_3_only() -> None:
    assert stamp_link_bits(b"\x3c\xaa", up=False, down=True) == b"\x34\xaa"
    assert stamp_link_bits(b"\x30", up=True, down=False) == b"\x38"
    assert stamp_link_bits(b"", up=True, down=True) == b""


def test_to_packet_uses_the_record_route() -> None:
    packet = to_packet(Rpyt(0.0, 0.0, 0.0, 0))
    assert packet.port is Port.COMMANDER
    assert packet.channel == 0
    assert packet.encode()[0] == 0x3C


def test_invalid_packets_are_rejected() -> None:
    with pytest.raises(DecodeError, match="at least 1 byte"):
        CrtpPacket.decode(b"")
    with pytest.raises(DecodeError, match="at most 31"):
        CrtpPacket.decode(bytes(32))
    with pytest.raises(DecodeError, match="port"):
        CrtpPacket.decode(b"\x10")  # port 1 is unused
    with pytest.raises(EncodeError):
        CrtpPacket(Port.LINK, 4)
    with pytest.raises(EncodeError, match="30"):
        CrtpPacket(Port.LINK, 0, bytes(31))


packets = st.builds(
    CrtpPacket,
    port=st.sampled_from(list(Port)),
    channel=st.integers(0, 3),
    data=st.binary(max_size=30),
    up=st.booleans(),
    down=st.booleans(),
)


@given(packets)
def test_packet_round_trip(packet: CrtpPacket) -> None:
    assert CrtpPacket.decode(packet.encode()) == packet


@given(st.binary(max_size=40))
def test_packet_decoder_fuzz(raw: bytes) -> None:
    try:
        packet = CrtpPacket.decode(raw)
    except DecodeError:
        return
    assert packet.encode() == raw
