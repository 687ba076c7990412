"""High-level commander (port 8, crtp.md §6) and memory info (port 4) records."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    HighLevelMessage,
    HighLevelReply,
    HlDefineTrajectory,
    HlGoTo,
    HlLand,
    HlSpiral,
    HlStartTrajectory,
    HlStop,
    HlTakeoff,
    MemoryCountReply,
    MemoryCountRequest,
    MemoryDetailsReply,
    MemoryDetailsRequest,
    decode_high_level_command,
    to_packet,
)
from tests.protocol.strategies import f32, u8, u32

ONE, TWO, THREE, HALF, ZERO = "0000803f", "00000040", "00004040", "0000003f", "00000000"


def test_high_level_goldens() -> None:
    assert HlStop().encode() == b"\x03\x00"
    assert to_packet(HlStop()).encode() == b"\x8c\x03\x00"  # port 8 ch 0 | 0x0C
    # takeoff_2: 07, gm 0, height 0.5, yaw 0, useCurrentYaw 0, duration 2.0 (15 bytes).
    takeoff = HlTakeoff(height=0.5, duration=2.0)
    assert takeoff.encode().hex() == "0700" + HALF + ZERO + "00" + TWO
    land = HlLand(height=0.0, duration=3.0, use_current_yaw=True, group_mask=2)
    assert land.encode().hex() == "0802" + ZERO + ZERO + "01" + THREE
    # go_to_2: 0c, gm, relative, linear, x y z yaw duration (24 bytes).
    go_to = HlGoTo(1.0, 2.0, 3.0, 0.0, 4.0, relative=True)
    assert go_to.encode().hex() == "0c000100" + ONE + TWO + THREE + ZERO + "00008040"
    trajectory = HlStartTrajectory(1, 1.0)
    assert trajectory.encode().hex() == "0d0000000001" + ONE
    define = HlDefineTrajectory(trajectory_id=1, offset=0, n_pieces=5)
    assert define.encode().hex() == "06010100" + "00000000" + "05"
    spiral = HlSpiral(phi=1.0, r0=0.5, r_final=0.5, dz=0.0, duration=2.0, clockwise=True)
    assert spiral.encode().hex() == "0b000001" + ONE + HALF + HALF + ZERO + TWO


def test_high_level_reply_echoes_the_first_bytes() -> None:
    request = HlTakeoff(0.5, 2.0, group_mask=3).encode()
    reply = HighLevelReply.for_request(request, 16)  # EBUSY
    assert reply.encode() == bytes((0x07, 0x03, request[2], 16))
    assert HighLevelReply.for_request(b"\x03", 0).encode() == b"\x03\x00\x00\x00"
    with pytest.raises(DecodeError):
        HighLevelReply.for_request(b"", 0)


def test_high_level_dispatch_rejects_deprecated_commands() -> None:
    with pytest.raises(DecodeError, match="expected one of"):
        decode_high_level_command(b"\x04" + bytes(22))  # go_to v1
    with pytest.raises(DecodeError, match="location 1"):
        HlDefineTrajectory.decode(bytes.fromhex("060102000000000005"))


def test_memory_goldens() -> None:
    assert MemoryCountRequest().encode() == b"\x01"
    assert MemoryCountReply(0).encode() == b"\x01\x00"
    assert MemoryDetailsRequest(2).encode() == b"\x02\x02"
    # 02, id 0, type 0x10, size 0x1000 as u32 LE, 8-byte zero serial: 15 bytes.
    details = MemoryDetailsReply(0, 0x10, 0x1000)
    assert details.encode() == bytes.fromhex("02001000100000") + bytes(8)
    with pytest.raises(EncodeError, match="serial"):
        MemoryDetailsReply(0, 0, 0, b"\x01").encode()


booleans = st.booleans()
messages: st.SearchStrategy[HighLevelMessage] = st.one_of(
    st.builds(HlStop, u8),
    st.builds(HlTakeoff, f32, f32, f32, booleans, u8),
    st.builds(HlLand, f32, f32, f32, booleans, u8),
    st.builds(HlGoTo, f32, f32, f32, f32, f32, booleans, booleans, u8),
    st.builds(HlSpiral, f32, f32, f32, f32, f32, booleans, booleans, u8),
    st.builds(HlStartTrajectory, u8, f32, booleans, booleans, booleans, u8),
    st.builds(HlDefineTrajectory, u8, u32, u8, u8),
)


@given(messages)
def test_high_level_round_trip(record: HighLevelMessage) -> None:
    assert decode_high_level_command(record.encode()) == record


@given(u8, u8, u8, u8)
def test_high_level_reply_round_trip(command: int, b1: int, b2: int, errno: int) -> None:
    record = HighLevelReply(command, b1, b2, errno)
    assert HighLevelReply.decode(record.encode()) == record


@given(u8, u8, u32, st.binary(min_size=8, max_size=23))
def test_memory_round_trip(memory_id: int, kind: int, size: int, serial: bytes) -> None:
    assert MemoryCountReply.decode(MemoryCountReply(memory_id).encode()).count == memory_id
    request = MemoryDetailsRequest(memory_id)
    assert MemoryDetailsRequest.decode(request.encode()) == request
    details = MemoryDetailsReply(memory_id, kind, size, serial)
    assert MemoryDetailsReply.decode(details.encode()) == details
