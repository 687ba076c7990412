"""Log records, port 5: types, block entries, control, data and layouts (crtp.md §7)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    AppendBlock,
    CreateBlock,
    DeleteBlock,
    Errno,
    LogBlockEntry,
    LogBlockLayout,
    LogControlCommand,
    LogControlReply,
    LogControlRequest,
    LogData,
    LogType,
    ResetLog,
    StartBlock,
    StartBlockV2,
    StopBlock,
    block_packets,
    decode_log_control_request,
    layout_errno,
    to_packet,
)
from tests.protocol.strategies import f16, f32, u8, u16, u24


def test_type_sizes() -> None:
    assert {t: t.size for t in LogType} == {
        LogType.UINT8: 1, LogType.UINT16: 2, LogType.UINT32: 4, LogType.INT8: 1,
        LogType.INT16: 2, LogType.INT32: 4, LogType.FLOAT: 4, LogType.FP16: 2,
    }  # fmt: skip


def test_entry_goldens() -> None:
    # Same code in both nibbles, as cflib: float (7) → 0x77, then u16 id 0x0102 → 02 01.
    assert LogBlockEntry.of(0x0102, LogType.FLOAT).encode() == b"\x77\x02\x01"
    # Stored as float (high nibble 7), fetched as FP16 (low nibble 8) → 0x78.
    assert LogBlockEntry(5, LogType.FLOAT, LogType.FP16).encode() == b"\x78\x05\x00"
    with pytest.raises(DecodeError, match="fetch type"):
        LogBlockEntry.decode(b"\x70\x05\x00")


def test_control_goldens() -> None:
    entry = LogBlockEntry.of(0x0102, LogType.FLOAT)
    assert CreateBlock(1, (entry,)).encode() == b"\x06\x01\x77\x02\x01"
    assert AppendBlock(1, (entry,)).encode() == b"\x07\x01\x77\x02\x01"
    assert DeleteBlock(1).encode() == b"\x02\x01"
    assert StartBlock.from_period_ms(1, 100).encode() == b"\x03\x01\x0a"  # 100 ms = 10 units
    assert StartBlockV2(1, 100).encode() == b"\x08\x01\x64\x00"
    assert StopBlock(1).encode() == b"\x04\x01"
    assert ResetLog().encode() == b"\x05"
    assert to_packet(ResetLog()).encode() == b"\x5d\x05"  # port 5 ch 1
    assert LogControlReply(LogControlCommand.CREATE_BLOCK_V2, 1).encode() == b"\x06\x01\x00"
    too_big = LogControlReply(LogControlCommand.CREATE_BLOCK_V2, 1, Errno.E2BIG)
    assert too_big.encode() == b"\x06\x01\x07"


def test_block_packets_split_at_nine_entries() -> None:
    entries = [LogBlockEntry.of(n, LogType.UINT8) for n in range(10)]
    packets = block_packets(3, entries)
    assert [type(p) for p in packets] == [CreateBlock, AppendBlock]
    assert [len(p.encode()) for p in packets] == [29, 5]  # 2 + 9 × 3, 2 + 1 × 3
    assert block_packets(3, []) == [CreateBlock(3, ())]
    with pytest.raises(EncodeError, match="at most 9"):
        CreateBlock(1, tuple(entries)).encode()


def test_data_golden() -> None:
    # block 1, timestamp 0x123456 as u24 LE → 56 34 12, then values.
    assert LogData(1, 0x123456, b"\x01").encode() == b"\x01\x56\x34\x12\x01"
    with pytest.raises(EncodeError, match="timestamp"):
        LogData(1, 1 << 24, b"").encode()
    with pytest.raises(DecodeError, match=r"4\.\.30"):
        LogData.decode(b"\x01\x00")


def test_layout_packs_values_in_order() -> None:
    layout = LogBlockLayout((LogType.FLOAT, LogType.UINT16, LogType.FP16))
    assert layout.size == 8
    # 1.0 → 00 00 80 3f; 0x1234 → 34 12; FP16 -2.0 = 0xC000 → 00 c0.
    raw = layout.encode_values([1.0, 0x1234, -2.0])
    assert raw == bytes.fromhex("0000803f341200c0")
    assert layout.decode_values(raw) == (1.0, 0x1234, -2.0)
    packet = layout.data_packet(2, (1 << 24) + 5, [1.0, 1, 0.5])
    assert packet.timestamp_ms == 5  # the u24 timestamp wraps every 2^24 ms
    with pytest.raises(EncodeError, match="expected 3 values"):
        layout.encode_values([1.0])


def test_layout_enforces_the_26_byte_limit() -> None:
    six_floats_one_u16 = (LogType.FLOAT,) * 6 + (LogType.UINT16,)  # 26 bytes: fits
    assert LogBlockLayout(six_floats_one_u16).size == 26
    assert layout_errno(six_floats_one_u16) is Errno.OK
    assert layout_errno((LogType.FLOAT,) * 7) is Errno.E2BIG  # 28 bytes
    with pytest.raises(EncodeError, match="E2BIG"):
        LogBlockLayout((LogType.FLOAT,) * 7)
    entries = [LogBlockEntry(n, LogType.FLOAT, LogType.FP16) for n in range(13)]
    assert LogBlockLayout.from_entries(entries).size == 26  # fetched as FP16: 13 × 2


log_types = st.sampled_from(list(LogType))
entries = st.builds(LogBlockEntry, u16, log_types, log_types)
entry_tuples = st.lists(entries, max_size=9).map(tuple)
requests: st.SearchStrategy[LogControlRequest] = st.one_of(
    st.builds(CreateBlock, u8, entry_tuples),
    st.builds(AppendBlock, u8, entry_tuples),
    st.builds(DeleteBlock, u8),
    st.builds(StartBlock, u8, u8),
    st.builds(StopBlock, u8),
    st.just(ResetLog()),
    st.builds(StartBlockV2, u8, u16),
)


@given(requests)
def test_control_request_round_trip(record: LogControlRequest) -> None:
    assert decode_log_control_request(record.encode()) == record


@given(st.builds(LogControlReply, st.sampled_from(list(LogControlCommand)), u8, u8))
def test_control_reply_round_trip(record: LogControlReply) -> None:
    assert LogControlReply.decode(record.encode()) == record


@given(u8, u24, st.binary(max_size=26))
def test_data_round_trip(block_id: int, timestamp: int, values: bytes) -> None:
    record = LogData(block_id, timestamp, values)
    assert LogData.decode(record.encode()) == record


def _sample(log_type: LogType) -> st.SearchStrategy[int | float]:
    if log_type is LogType.FLOAT:
        return f32
    if log_type is LogType.FP16:
        return f16
    bits = log_type.size * 8
    if log_type in (LogType.UINT8, LogType.UINT16, LogType.UINT32):
        return st.integers(0, (1 << bits) - 1)
    return st.integers(-(1 << (bits - 1)), (1 << (bits - 1)) - 1)


@st.composite
def layouts_and_samples(draw: st.DrawFn) -> tuple[LogBlockLayout, list[int | float]]:
    types: list[LogType] = []
    while draw(st.booleans()):
        candidate = draw(log_types)
        if sum(t.size for t in types) + candidate.size > 26:
            break
        types.append(candidate)
    return LogBlockLayout(tuple(types)), [draw(_sample(t)) for t in types]


@given(layouts_and_samples(), u8, u24)
def test_layout_round_trip(
    case: tuple[LogBlockLayout, list[int | float]], block_id: int, timestamp: int
) -> None:
    layout, values = case
    packet = layout.data_packet(block_id, timestamp, values)
    decoded = LogData.decode(packet.encode())
    assert layout.decode_values(decoded.values) == tuple(values)
