"""Param records, port 2: types, read, write and the misc channel (crtp.md §8)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    Errno,
    ParamMiscCommand,
    ParamMiscReply,
    ParamMiscRequest,
    ParamReadReply,
    ParamReadRequest,
    ParamType,
    ParamTypeByte,
    ParamWrite,
    SetByNameReply,
    SetByNameRequest,
    ValueUpdated,
    decode_param_misc_reply,
    decode_param_misc_request,
    to_packet,
)
from tests.protocol.strategies import f16, f32, f64, name_text, u8, u16

ID_COMMANDS = sorted(
    {
        ParamMiscCommand.PERSISTENT_STORE,
        ParamMiscCommand.PERSISTENT_GET_STATE,
        ParamMiscCommand.PERSISTENT_CLEAR,
        ParamMiscCommand.GET_EXTENDED_TYPE_V2,
        ParamMiscCommand.GET_DEFAULT_VALUE_V2,
    }
)


def test_type_codes_follow_the_bit_layout() -> None:
    sizes = {t: t.size for t in ParamType}
    assert sizes == {
        ParamType.I8: 1, ParamType.I16: 2, ParamType.I32: 4, ParamType.I64: 8,
        ParamType.FP16: 2, ParamType.FLOAT: 4, ParamType.DOUBLE: 8,
        ParamType.U8: 1, ParamType.U16: 2, ParamType.U32: 4, ParamType.U64: 8,
    }  # fmt: skip
    assert ParamType.FP16.is_float
    assert not ParamType.U32.is_float
    assert ParamType.U8.is_unsigned
    assert not ParamType.I8.is_unsigned
    # 0x46 = read-only (bit 6) + float (code 6); 0x28 = core (bit 5) + u8; 0x18 = extended + u8.
    assert ParamTypeByte.from_byte(0x46) == ParamTypeByte(ParamType.FLOAT, read_only=True)
    assert ParamTypeByte.from_byte(0x28) == ParamTypeByte(ParamType.U8, core=True)
    assert ParamTypeByte.from_byte(0x18).extended
    with pytest.raises(DecodeError, match="bit 7"):
        ParamTypeByte.from_byte(0x88)
    with pytest.raises(DecodeError, match="type code"):
        ParamTypeByte.from_byte(0x04)  # code 4 is not a param type


def test_value_packing_goldens() -> None:
    assert ParamType.FLOAT.pack(1.0) == bytes.fromhex("0000803f")
    assert ParamType.FP16.pack(1.0) == bytes.fromhex("003c")  # IEEE half 0x3C00
    assert ParamType.U16.pack(36000) == bytes.fromhex("a08c")  # 0x8CA0
    assert ParamType.I8.unpack(b"\xff") == -1
    with pytest.raises(EncodeError):
        ParamType.U8.pack(256)
    with pytest.raises(EncodeError, match="expected an int"):
        ParamType.U8.pack(1.5)
    with pytest.raises(DecodeError):
        ParamType.U16.unpack(b"\x00")


def test_read_and_write_goldens() -> None:
    assert ParamReadRequest(0x0102).encode() == b"\x02\x01"
    assert to_packet(ParamReadRequest(1)).encode()[0] == 0x2D  # cflib golden set_header(2, 1)
    # u16 id 3, status 0, float 1.0.
    reply = ParamReadReply.of(3, ParamType.FLOAT, 1.0)
    assert reply.encode() == bytes.fromhex("0300000000803f")
    assert reply.typed_value(ParamType.FLOAT) == 1.0
    # Unknown id: u16 id, 02 (ENOENT), no value.
    missing = ParamReadReply(3, Errno.ENOENT)
    assert missing.encode() == b"\x03\x00\x02"
    with pytest.raises(DecodeError, match="status 0"):
        missing.typed_value(ParamType.U8)
    assert ParamWrite.of(3, ParamType.U16, 36000).encode() == b"\x03\x00\xa0\x8c"


def test_misc_goldens() -> None:
    request = SetByNameRequest.of("stabilizer.estimator", ParamType.U8, 2)
    assert request.encode() == b"\x00stabilizer\x00estimator\x00\x08\x02"
    reply = SetByNameReply("stabilizer", "estimator", Errno.OK)
    assert reply.encode() == b"\x00stabilizer\x00estimator\x00\x00"
    assert ValueUpdated(4, b"\x01").encode() == b"\x01\x04\x00\x01"
    extended = ParamMiscRequest(ParamMiscCommand.GET_EXTENDED_TYPE_V2, 9)
    assert extended.encode() == b"\x07\x09\x00"
    # Firmware unit test format: [CMD, ID_L, ID_H, 0x00, EXTENDED_TYPE]; error: [.., errno].
    ok = ParamMiscReply(ParamMiscCommand.GET_EXTENDED_TYPE_V2, 9, Errno.OK, b"\x01")
    assert ok.encode() == b"\x07\x09\x00\x00\x01"
    error = ParamMiscReply(ParamMiscCommand.GET_DEFAULT_VALUE_V2, 9, Errno.ENOENT)
    assert error.encode() == b"\x08\x09\x00\x02"
    assert decode_param_misc_request(request.encode()) == request
    assert decode_param_misc_reply(reply.encode()) == reply
    assert decode_param_misc_reply(ok.encode()) == ok


def test_misc_validation() -> None:
    with pytest.raises(EncodeError, match=r"group\.name"):
        SetByNameRequest.of("nodot", ParamType.U8, 1)
    with pytest.raises(EncodeError, match="1-byte"):
        SetByNameRequest("a", "b", ParamType.U8, b"\x01\x02").encode()
    with pytest.raises(DecodeError, match="U16 value"):
        SetByNameRequest.decode(b"\x00a\x00b\x00\x09\x01")
    with pytest.raises(EncodeError, match="id command"):
        ParamMiscRequest(ParamMiscCommand.SET_BY_NAME, 1)
    with pytest.raises(DecodeError, match="expected one of 3, 4, 5, 7, 8"):
        ParamMiscRequest.decode(b"\x01\x00\x00")


def _value(param_type: ParamType) -> st.SearchStrategy[int | float]:
    if param_type is ParamType.FP16:
        return f16
    if param_type is ParamType.FLOAT:
        return f32
    if param_type is ParamType.DOUBLE:
        return f64
    bits = param_type.size * 8
    if param_type.is_unsigned:
        return st.integers(0, (1 << bits) - 1)
    return st.integers(-(1 << (bits - 1)), (1 << (bits - 1)) - 1)


typed_values = st.sampled_from(list(ParamType)).flatmap(lambda t: st.tuples(st.just(t), _value(t)))


@given(typed_values, u16)
def test_typed_value_round_trip(typed: tuple[ParamType, int | float], ident: int) -> None:
    param_type, value = typed
    decoded = ParamReadReply.decode(ParamReadReply.of(ident, param_type, value).encode())
    result = decoded.typed_value(param_type)
    assert result == value
    write = ParamWrite.of(ident, param_type, value)
    assert ParamWrite.decode(write.encode()) == write
    by_name = SetByNameRequest.of("group.name", param_type, value)
    assert decode_param_misc_request(by_name.encode()) == by_name


@given(st.builds(ParamTypeByte, st.sampled_from(list(ParamType)), *[st.booleans()] * 3))
def test_type_byte_round_trip(type_byte: ParamTypeByte) -> None:
    assert ParamTypeByte.from_byte(type_byte.to_byte()) == type_byte


@given(name_text, name_text, u8)
def test_set_by_name_reply_round_trip(group: str, name: str, errno: int) -> None:
    reply = SetByNameReply(group, name, errno)
    assert decode_param_misc_reply(reply.encode()) == reply


@given(st.sampled_from(ID_COMMANDS), u16, u8, st.binary(max_size=26))
def test_misc_id_round_trip(
    command: ParamMiscCommand, ident: int, status: int, value: bytes
) -> None:
    request = ParamMiscRequest(command, ident)
    assert decode_param_misc_request(request.encode()) == request
    reply = ParamMiscReply(command, ident, status, value)
    assert decode_param_misc_reply(reply.encode()) == reply


@given(u16, st.binary(min_size=1, max_size=27))
def test_value_updated_round_trip(ident: int, value: bytes) -> None:
    record = ValueUpdated(ident, value)
    assert decode_param_misc_reply(record.encode()) == record
