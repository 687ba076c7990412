"""Supervisor records, port 9: commands, replies and the state bitfield (crtp.md §4.4)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    ArmReply,
    ArmRequest,
    EmergencyStopRequest,
    EmergencyStopWatchdog,
    InfoFlagReply,
    InfoQuery,
    RecoverReply,
    RecoverRequest,
    StateBitfieldReply,
    SupervisorCommandMessage,
    SupervisorFlag,
    SupervisorInfo,
    SupervisorInfoReply,
    SupervisorQuery,
    decode_supervisor_command,
    decode_supervisor_info_reply,
    to_packet,
)
from tests.protocol.strategies import u16


def test_command_goldens() -> None:
    assert ArmRequest(True).encode() == b"\x01\x01"
    assert ArmRequest(False).encode() == b"\x01\x00"
    assert RecoverRequest().encode() == b"\x02"
    assert EmergencyStopRequest().encode() == b"\x03"
    assert EmergencyStopWatchdog().encode() == b"\x04"
    assert to_packet(EmergencyStopRequest()).encode() == b"\x9d\x03"  # port 9 ch 1 | 0x0C
    # Replies set bit 7 of the command: 81 success armed, 82 success recovered.
    assert ArmReply(success=True, armed=True).encode() == b"\x81\x01\x01"
    assert RecoverReply(success=True, recovered=False).encode() == b"\x82\x01\x00"


def test_info_goldens() -> None:
    assert InfoQuery(SupervisorQuery.GET_STATE_BITFIELD).encode() == b"\x0c"
    # can_fly (bit 3) + is_flying (bit 4) + HL active (bit 8) = 0x0118 → 8C 18 01.
    info = SupervisorInfo(can_fly=True, is_flying=True, hl_control_active=True)
    assert info.bitfield == 0x0118
    assert StateBitfieldReply(info).encode() == b"\x8c\x18\x01"
    assert InfoFlagReply(SupervisorQuery.IS_FLYING, True).encode() == b"\x85\x01"
    assert decode_supervisor_info_reply(b"\x8c\x18\x01") == StateBitfieldReply(info)
    assert decode_supervisor_info_reply(b"\x87\x00") == InfoFlagReply(
        SupervisorQuery.IS_LOCKED, False
    )


def test_bitfield_bits_follow_the_firmware() -> None:
    assert SupervisorInfo.from_bitfield(1 << 6).is_locked
    assert SupervisorInfo.from_bitfield(1 << 7).is_crashed
    assert SupervisorInfo.from_bitfield(1 << 11).deck_fault
    info = SupervisorInfo.from_bitfield(0x0003)
    assert info.can_be_armed
    assert info.is_armed
    assert not info.auto_armed
    assert info.flags == SupervisorFlag.CAN_BE_ARMED | SupervisorFlag.IS_ARMED
    assert SupervisorInfo.from_bitfield(0xF000).reserved == 0xF


def test_malformed_supervisor_payloads() -> None:
    with pytest.raises(DecodeError, match="expected one of"):
        decode_supervisor_command(b"\x05")
    with pytest.raises(DecodeError, match="expected 2 bytes"):
        ArmRequest.decode(b"\x01")
    with pytest.raises(DecodeError, match="bit 7"):
        InfoFlagReply.decode(b"\x05\x01")
    with pytest.raises(EncodeError):
        InfoFlagReply(SupervisorQuery.GET_STATE_BITFIELD, True)
    with pytest.raises(DecodeError):
        SupervisorInfo.from_bitfield(0x1_0000)


commands: st.SearchStrategy[SupervisorCommandMessage] = st.one_of(
    st.builds(ArmRequest, st.booleans()),
    st.just(RecoverRequest()),
    st.just(EmergencyStopRequest()),
    st.just(EmergencyStopWatchdog()),
    st.builds(ArmReply, st.booleans(), st.booleans()),
    st.builds(RecoverReply, st.booleans(), st.booleans()),
)
flag_queries = st.sampled_from(
    [q for q in SupervisorQuery if q is not SupervisorQuery.GET_STATE_BITFIELD]
)
info_replies: st.SearchStrategy[SupervisorInfoReply] = st.one_of(
    st.builds(InfoFlagReply, flag_queries, st.booleans()),
    u16.map(lambda bits: StateBitfieldReply(SupervisorInfo.from_bitfield(bits))),
)


@given(commands)
def test_command_round_trip(record: SupervisorCommandMessage) -> None:
    assert decode_supervisor_command(record.encode()) == record


@given(info_replies)
def test_info_reply_round_trip(record: SupervisorInfoReply) -> None:
    assert decode_supervisor_info_reply(record.encode()) == record


@given(st.sampled_from(list(SupervisorQuery)))
def test_query_round_trip(query: SupervisorQuery) -> None:
    assert InfoQuery.decode(InfoQuery(query).encode()) == InfoQuery(query)


@given(u16)
def test_bitfield_round_trip(bits: int) -> None:
    assert SupervisorInfo.from_bitfield(bits).bitfield == bits
