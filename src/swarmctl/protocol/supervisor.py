"""Supervisor records, port 9 (protocol version 12 and later), crtp.md §4.4.

Channel 1 carries commands (arm, crash recovery, emergency stop, e-stop watchdog keepalive) and
their replies; channel 0 answers state queries. A reply is the command byte with bit 7 set. The
e-stop and the watchdog keepalive get no reply; once the first keepalive has been sent the
vehicle needs one every 1000 ms or it stops and locks.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import check_range, expect_byte, expect_length, pack, to_enum, unpack
from swarmctl.protocol.ports import Port, SupervisorChannel, SupervisorCommand, SupervisorQuery

__all__ = [
    "SUPERVISOR_REPLY_BIT",
    "ArmReply",
    "ArmRequest",
    "EmergencyStopRequest",
    "EmergencyStopWatchdog",
    "InfoFlagReply",
    "InfoQuery",
    "RecoverReply",
    "RecoverRequest",
    "StateBitfieldReply",
    "SupervisorCommandMessage",
    "SupervisorFlag",
    "SupervisorInfo",
    "SupervisorInfoReply",
    "decode_supervisor_command",
    "decode_supervisor_info_reply",
]

#: Replies carry the command id with bit 7 set (FW ``CMD_RESPONSE``), crtp.md §4.4.
SUPERVISOR_REPLY_BIT = 0x80

# Command replies: u8 cmd|0x80, u8 success, u8 state (armed / recovered), crtp.md §4.4.
_COMMAND_REPLY = struct.Struct("<BBB")
# State bitfield reply: u8 0x8C, u16 bitfield (crtp.md §4.4).
_BITFIELD_REPLY = struct.Struct("<BH")


class SupervisorFlag(enum.IntFlag):
    """Bits of the supervisor state bitfield (FW supervisor.c ``updateLogData``), §4.4."""

    CAN_BE_ARMED = 1 << 0
    IS_ARMED = 1 << 1
    AUTO_ARMED = 1 << 2
    CAN_FLY = 1 << 3
    IS_FLYING = 1 << 4
    IS_TUMBLED = 1 << 5
    IS_LOCKED = 1 << 6
    IS_CRASHED = 1 << 7
    HL_CONTROL_ACTIVE = 1 << 8
    HL_TRAJ_FINISHED = 1 << 9
    HL_CONTROL_DISABLED = 1 << 10
    DECK_FAULT = 1 << 11


_KNOWN_FLAGS = 0x0FFF


@dataclass(frozen=True, slots=True)
class SupervisorInfo:
    """The decoded u16 supervisor bitfield (also log variable ``supervisor.info``), §4.4.

    ``reserved`` keeps bits 12-15 so decoding and re-encoding never loses information.
    """

    can_be_armed: bool = False
    is_armed: bool = False
    auto_armed: bool = False
    can_fly: bool = False
    is_flying: bool = False
    is_tumbled: bool = False
    is_locked: bool = False
    is_crashed: bool = False
    hl_control_active: bool = False
    hl_traj_finished: bool = False
    hl_control_disabled: bool = False
    deck_fault: bool = False
    reserved: int = 0

    @classmethod
    def from_bitfield(cls, bits: int) -> SupervisorInfo:
        """Decode a u16 bitfield.

        Raises:
            DecodeError: when ``bits`` is not a u16.
        """
        if not 0 <= bits <= 0xFFFF:
            raise DecodeError(f"supervisor bitfield: expected a u16, got {bits}")
        flags = SupervisorFlag(bits & _KNOWN_FLAGS)
        return cls(
            can_be_armed=SupervisorFlag.CAN_BE_ARMED in flags,
            is_armed=SupervisorFlag.IS_ARMED in flags,
            auto_armed=SupervisorFlag.AUTO_ARMED in flags,
            can_fly=SupervisorFlag.CAN_FLY in flags,
            is_flying=SupervisorFlag.IS_FLYING in flags,
            is_tumbled=SupervisorFlag.IS_TUMBLED in flags,
            is_locked=SupervisorFlag.IS_LOCKED in flags,
            is_crashed=SupervisorFlag.IS_CRASHED in flags,
            hl_control_active=SupervisorFlag.HL_CONTROL_ACTIVE in flags,
            hl_traj_finished=SupervisorFlag.HL_TRAJ_FINISHED in flags,
            hl_control_disabled=SupervisorFlag.HL_CONTROL_DISABLED in flags,
            deck_fault=SupervisorFlag.DECK_FAULT in flags,
            reserved=bits >> 12,
        )

    @property
    def bitfield(self) -> int:
        """Encode back to the u16 bitfield.

        Raises:
            EncodeError: when ``reserved`` does not fit 4 bits.
        """
        check_range(self.reserved, 0, 0xF, "supervisor reserved bits")
        pairs = (
            (self.can_be_armed, SupervisorFlag.CAN_BE_ARMED),
            (self.is_armed, SupervisorFlag.IS_ARMED),
            (self.auto_armed, SupervisorFlag.AUTO_ARMED),
            (self.can_fly, SupervisorFlag.CAN_FLY),
            (self.is_flying, SupervisorFlag.IS_FLYING),
            (self.is_tumbled, SupervisorFlag.IS_TUMBLED),
            (self.is_locked, SupervisorFlag.IS_LOCKED),
            (self.is_crashed, SupervisorFlag.IS_CRASHED),
            (self.hl_control_active, SupervisorFlag.HL_CONTROL_ACTIVE),
            (self.hl_traj_finished, SupervisorFlag.HL_TRAJ_FINISHED),
            (self.hl_control_disabled, SupervisorFlag.HL_CONTROL_DISABLED),
            (self.deck_fault, SupervisorFlag.DECK_FAULT),
        )
        bits = sum(int(flag) for present, flag in pairs if present)
        return bits | (self.reserved << 12)

    @property
    def flags(self) -> SupervisorFlag:
        """The known bits as a flag set."""
        return SupervisorFlag(self.bitfield & _KNOWN_FLAGS)


def _single_byte(data: bytes, command: int, what: str) -> None:
    expect_length(data, 1, what)
    expect_byte(data, 0, command, what)


@dataclass(frozen=True, slots=True)
class ArmRequest:
    """``01 <0|1>``: arm or disarm; the reply is ``ArmReply`` (crtp.md §4.4)."""

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.COMMAND

    arm: bool

    def encode(self) -> bytes:
        """Command byte and the arm flag."""
        return bytes((SupervisorCommand.ARM_SYSTEM, int(self.arm)))

    @classmethod
    def decode(cls, data: bytes) -> ArmRequest:
        """Parse the 2-byte request; any non-zero flag means arm, as the firmware reads it.

        Raises:
            DecodeError: for another length or command.
        """
        expect_length(data, 2, "arm request")
        expect_byte(data, 0, SupervisorCommand.ARM_SYSTEM, "arm request")
        return cls(bool(data[1]))


@dataclass(frozen=True, slots=True)
class RecoverRequest:
    """``02``: crash recovery; the reply is ``RecoverReply`` (crtp.md §4.4)."""

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.COMMAND

    def encode(self) -> bytes:
        """The command byte."""
        return bytes((SupervisorCommand.RECOVER_SYSTEM,))

    @classmethod
    def decode(cls, data: bytes) -> RecoverRequest:
        """Parse ``02``.

        Raises:
            DecodeError: for anything else.
        """
        _single_byte(data, SupervisorCommand.RECOVER_SYSTEM, "recover request")
        return cls()


@dataclass(frozen=True, slots=True)
class EmergencyStopRequest:
    """``03``: emergency stop, latched until reboot, no reply (crtp.md §4.4)."""

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.COMMAND

    def encode(self) -> bytes:
        """The command byte."""
        return bytes((SupervisorCommand.EMERGENCY_STOP,))

    @classmethod
    def decode(cls, data: bytes) -> EmergencyStopRequest:
        """Parse ``03``.

        Raises:
            DecodeError: for anything else.
        """
        _single_byte(data, SupervisorCommand.EMERGENCY_STOP, "emergency stop")
        return cls()


@dataclass(frozen=True, slots=True)
class EmergencyStopWatchdog:
    """``04``: e-stop watchdog keepalive, no reply; starts the 1000 ms watchdog (§4.4)."""

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.COMMAND

    def encode(self) -> bytes:
        """The command byte."""
        return bytes((SupervisorCommand.EMERGENCY_STOP_WATCHDOG,))

    @classmethod
    def decode(cls, data: bytes) -> EmergencyStopWatchdog:
        """Parse ``04``.

        Raises:
            DecodeError: for anything else.
        """
        _single_byte(data, SupervisorCommand.EMERGENCY_STOP_WATCHDOG, "e-stop watchdog")
        return cls()


@dataclass(frozen=True, slots=True)
class ArmReply:
    """``81 success armed``: the result of an ``ArmRequest`` (crtp.md §4.4)."""

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.COMMAND

    success: bool
    armed: bool

    def encode(self) -> bytes:
        """Reply byte, success, armed state."""
        code = SUPERVISOR_REPLY_BIT | SupervisorCommand.ARM_SYSTEM
        return pack(_COMMAND_REPLY, code, int(self.success), int(self.armed), what="arm reply")

    @classmethod
    def decode(cls, data: bytes) -> ArmReply:
        """Parse the 3-byte reply.

        Raises:
            DecodeError: for another length or reply code.
        """
        expect_byte(data, 0, SUPERVISOR_REPLY_BIT | SupervisorCommand.ARM_SYSTEM, "arm reply")
        _, success, armed = unpack(_COMMAND_REPLY, data, "arm reply")
        return cls(bool(success), bool(armed))


@dataclass(frozen=True, slots=True)
class RecoverReply:
    """``82 success recovered``: the result of a ``RecoverRequest`` (crtp.md §4.4)."""

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.COMMAND

    success: bool
    recovered: bool

    def encode(self) -> bytes:
        """Reply byte, success, recovered state."""
        code = SUPERVISOR_REPLY_BIT | SupervisorCommand.RECOVER_SYSTEM
        return pack(
            _COMMAND_REPLY, code, int(self.success), int(self.recovered), what="recover reply"
        )

    @classmethod
    def decode(cls, data: bytes) -> RecoverReply:
        """Parse the 3-byte reply.

        Raises:
            DecodeError: for another length or reply code.
        """
        code = SUPERVISOR_REPLY_BIT | SupervisorCommand.RECOVER_SYSTEM
        expect_byte(data, 0, code, "recover reply")
        _, success, recovered = unpack(_COMMAND_REPLY, data, "recover reply")
        return cls(bool(success), bool(recovered))


SupervisorCommandMessage = (
    ArmRequest
    | RecoverRequest
    | EmergencyStopRequest
    | EmergencyStopWatchdog
    | ArmReply
    | RecoverReply
)

_COMMAND_DECODERS: dict[int, type[SupervisorCommandMessage]] = {
    SupervisorCommand.ARM_SYSTEM: ArmRequest,
    SupervisorCommand.RECOVER_SYSTEM: RecoverRequest,
    SupervisorCommand.EMERGENCY_STOP: EmergencyStopRequest,
    SupervisorCommand.EMERGENCY_STOP_WATCHDOG: EmergencyStopWatchdog,
    SUPERVISOR_REPLY_BIT | SupervisorCommand.ARM_SYSTEM: ArmReply,
    SUPERVISOR_REPLY_BIT | SupervisorCommand.RECOVER_SYSTEM: RecoverReply,
}


def decode_supervisor_command(data: bytes) -> SupervisorCommandMessage:
    """Decode a port 9 ch 1 payload, request or reply, by its first byte.

    Raises:
        DecodeError: for an empty payload, an unknown code or a malformed body.
    """
    if not data:
        raise DecodeError("supervisor command: expected a command byte, got 0 bytes")
    decoder = _COMMAND_DECODERS.get(data[0])
    if decoder is None:
        known = ", ".join(f"{code:#04x}" for code in _COMMAND_DECODERS)
        raise DecodeError(f"supervisor command: expected one of {known}, got {data[0]:#04x}")
    return decoder.decode(data)


@dataclass(frozen=True, slots=True)
class InfoQuery:
    """Port 9 ch 0 query: one ``SupervisorQuery`` byte (crtp.md §4.4)."""

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.INFO

    query: SupervisorQuery

    def encode(self) -> bytes:
        """The query byte."""
        return bytes((int(self.query),))

    @classmethod
    def decode(cls, data: bytes) -> InfoQuery:
        """Parse the one-byte query.

        Raises:
            DecodeError: for another length or an unknown query.
        """
        expect_length(data, 1, "supervisor query")
        return cls(to_enum(SupervisorQuery, data[0], "supervisor query"))


@dataclass(frozen=True, slots=True)
class InfoFlagReply:
    """``(query|0x80) <0|1>``: the answer to one of the single-flag queries 01-0B (§4.4).

    Raises:
        EncodeError: from the constructor for ``GET_STATE_BITFIELD``, which has its own reply.
    """

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.INFO

    query: SupervisorQuery
    value: bool

    def __post_init__(self) -> None:
        if self.query is SupervisorQuery.GET_STATE_BITFIELD:
            raise EncodeError("supervisor flag reply: the bitfield query has its own reply")

    def encode(self) -> bytes:
        """Reply byte and the flag."""
        return bytes((SUPERVISOR_REPLY_BIT | self.query, int(self.value)))

    @classmethod
    def decode(cls, data: bytes) -> InfoFlagReply:
        """Parse the 2-byte reply.

        Raises:
            DecodeError: for another length, a missing reply bit or an unknown query.
        """
        expect_length(data, 2, "supervisor flag reply")
        if not data[0] & SUPERVISOR_REPLY_BIT:
            raise DecodeError(f"supervisor flag reply: expected bit 7 set, got {data[0]:#04x}")
        query = to_enum(SupervisorQuery, data[0] & 0x7F, "supervisor flag reply query")
        if query is SupervisorQuery.GET_STATE_BITFIELD:
            raise DecodeError("supervisor flag reply: expected a flag query, got the bitfield")
        return cls(query, bool(data[1]))


@dataclass(frozen=True, slots=True)
class StateBitfieldReply:
    """``8C u16``: the answer to ``GET_STATE_BITFIELD`` (crtp.md §4.4)."""

    PORT: ClassVar[Port] = Port.SUPERVISOR
    CHANNEL: ClassVar[int] = SupervisorChannel.INFO

    info: SupervisorInfo

    def encode(self) -> bytes:
        """Reply byte and the little-endian bitfield."""
        code = SUPERVISOR_REPLY_BIT | SupervisorQuery.GET_STATE_BITFIELD
        return pack(_BITFIELD_REPLY, code, self.info.bitfield, what="supervisor bitfield")

    @classmethod
    def decode(cls, data: bytes) -> StateBitfieldReply:
        """Parse the 3-byte reply.

        Raises:
            DecodeError: for another length or reply code.
        """
        code = SUPERVISOR_REPLY_BIT | SupervisorQuery.GET_STATE_BITFIELD
        expect_byte(data, 0, code, "supervisor bitfield reply")
        _, bits = unpack(_BITFIELD_REPLY, data, "supervisor bitfield reply")
        return cls(SupervisorInfo.from_bitfield(bits))


SupervisorInfoReply = InfoFlagReply | StateBitfieldReply


def decode_supervisor_info_reply(data: bytes) -> SupervisorInfoReply:
    """Decode a port 9 ch 0 reply: the bitfield, or one of the flag answers.

    Raises:
        DecodeError: for an empty payload or a malformed reply.
    """
    if not data:
        raise DecodeError("supervisor info reply: expected a reply byte, got 0 bytes")
    if data[0] == SUPERVISOR_REPLY_BIT | SupervisorQuery.GET_STATE_BITFIELD:
        return StateBitfieldReply.decode(data)
    return InfoFlagReply.decode(data)
