"""High-level commander records, port 8 ch 0: on-board trajectory planning (crtp.md §6).

These are the "_2" commands (protocol version ≥ 8; start_trajectory_2 needs ≥ 10) plus stop and
define-trajectory. Every command carries a group mask: 0 (``ALL_GROUPS``) reaches every vehicle,
otherwise only vehicles whose ``hlCommander.groupmask`` shares a bit. Yaw is in **radians** here,
unlike the generic position setpoint. The firmware answers each command with
``[cmd, byte1, byte2, errno]`` (``HighLevelReply``): 0 ok, EBUSY 16 when the supervisor blocks
it, ENOEXEC 8 for an unknown command.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar, Self

from swarmctl.errors import DecodeError
from swarmctl.protocol._wire import expect_byte, pack, to_enum, unpack
from swarmctl.protocol.ports import Errno, HighLevelChannel, HighLevelCommand, Port

__all__ = [
    "ALL_GROUPS",
    "HighLevelMessage",
    "HighLevelReply",
    "HlDefineTrajectory",
    "HlGoTo",
    "HlLand",
    "HlSpiral",
    "HlStartTrajectory",
    "HlStop",
    "HlTakeoff",
    "decode_high_level_command",
]

#: Group mask that addresses every vehicle (crtp.md §6).
ALL_GROUPS = 0

# stop: cmd, group mask (crtp.md §6).
_STOP = struct.Struct("<BB")
# takeoff_2 / land_2: cmd, gm, f32 height (m), f32 yaw (rad), u8 useCurrentYaw, f32 duration.
_TAKEOFF_LAND = struct.Struct("<BBffBf")
# go_to_2: cmd, gm, u8 relative, u8 linear, f32 x y z (m), f32 yaw (rad), f32 duration (s).
_GO_TO = struct.Struct("<BBBB5f")
# spiral: cmd, gm, u8 sideways, u8 clockwise, f32 phi (rad), r0, rF, dz (m), duration (s).
_SPIRAL = struct.Struct("<BBBB5f")
# start_trajectory_2: cmd, gm, u8 relPos, u8 relYaw, u8 reversed, u8 id, f32 timescale.
_START_TRAJECTORY = struct.Struct("<BBBBBBf")
# define_trajectory: cmd, u8 id, u8 location (1 = memory), u8 type, u32 offset, u8 n_pieces.
_DEFINE_TRAJECTORY = struct.Struct("<BBBBIB")
# reply: the command's first three bytes, then the errno (crtp.md §6).
_REPLY = struct.Struct("<BBBB")

_TRAJECTORY_LOCATION_MEMORY = 1


@dataclass(frozen=True, slots=True)
class HlStop:
    """``03 gm``: stop the planner and turn the motors off (crtp.md §6)."""

    PORT: ClassVar[Port] = Port.HIGH_LEVEL
    CHANNEL: ClassVar[int] = HighLevelChannel.COMMAND

    group_mask: int = ALL_GROUPS

    def encode(self) -> bytes:
        """Command and group mask.

        Raises:
            EncodeError: when the mask is not a u8.
        """
        return pack(_STOP, HighLevelCommand.STOP, self.group_mask, what="HL stop")

    @classmethod
    def decode(cls, data: bytes) -> HlStop:
        """Parse the 2-byte command.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, HighLevelCommand.STOP, "HL stop")
        _, group_mask = unpack(_STOP, data, "HL stop")
        return cls(group_mask)


@dataclass(frozen=True, slots=True)
class _VerticalCommand:
    """takeoff_2 and land_2 share one 15-byte layout; only the command byte differs (§6)."""

    PORT: ClassVar[Port] = Port.HIGH_LEVEL
    CHANNEL: ClassVar[int] = HighLevelChannel.COMMAND
    COMMAND: ClassVar[HighLevelCommand]
    WHAT: ClassVar[str]

    height: float
    duration: float
    yaw: float = 0.0
    use_current_yaw: bool = False
    group_mask: int = ALL_GROUPS

    def encode(self) -> bytes:
        """Pack the 15-byte command.

        Raises:
            EncodeError: when a value does not fit its wire type.
        """
        return pack(
            _TAKEOFF_LAND,
            self.COMMAND,
            self.group_mask,
            self.height,
            self.yaw,
            int(self.use_current_yaw),
            self.duration,
            what=self.WHAT,
        )

    @classmethod
    def decode(cls, data: bytes) -> Self:
        """Parse the 15-byte command.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, cls.COMMAND, cls.WHAT)
        _, mask, height, yaw, current, duration = unpack(_TAKEOFF_LAND, data, cls.WHAT)
        return cls(height, duration, yaw, bool(current), mask)


@dataclass(frozen=True, slots=True)
class HlTakeoff(_VerticalCommand):
    """``07``: rise vertically to the absolute ``height`` (m) in ``duration`` (s), §6.

    cflib passes ``yaw=None`` as ``use_current_yaw=True`` (keep the current heading).
    """

    COMMAND: ClassVar[HighLevelCommand] = HighLevelCommand.TAKEOFF_2
    WHAT: ClassVar[str] = "HL takeoff"


@dataclass(frozen=True, slots=True)
class HlLand(_VerticalCommand):
    """``08``: descend vertically to the absolute ``height`` (m) in ``duration`` (s), §6."""

    COMMAND: ClassVar[HighLevelCommand] = HighLevelCommand.LAND_2
    WHAT: ClassVar[str] = "HL land"


@dataclass(frozen=True, slots=True)
class HlGoTo:
    """``0C`` go_to_2: fly to (x, y, z) m with yaw (rad) in ``duration`` s (crtp.md §6)."""

    PORT: ClassVar[Port] = Port.HIGH_LEVEL
    CHANNEL: ClassVar[int] = HighLevelChannel.COMMAND

    x: float
    y: float
    z: float
    yaw: float
    duration: float
    relative: bool = False
    linear: bool = False
    group_mask: int = ALL_GROUPS

    def encode(self) -> bytes:
        """Pack the 24-byte command.

        Raises:
            EncodeError: when a value does not fit its wire type.
        """
        return pack(
            _GO_TO,
            HighLevelCommand.GO_TO_2,
            self.group_mask,
            int(self.relative),
            int(self.linear),
            self.x,
            self.y,
            self.z,
            self.yaw,
            self.duration,
            what="HL go to",
        )

    @classmethod
    def decode(cls, data: bytes) -> HlGoTo:
        """Parse the 24-byte command.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, HighLevelCommand.GO_TO_2, "HL go to")
        _, mask, relative, linear, x, y, z, yaw, duration = unpack(_GO_TO, data, "HL go to")
        return cls(x, y, z, yaw, duration, bool(relative), bool(linear), mask)


@dataclass(frozen=True, slots=True)
class HlSpiral:
    """``0B``: a spiral segment of angle ``phi`` (rad), radii r0 → rF, climb dz (m), §6."""

    PORT: ClassVar[Port] = Port.HIGH_LEVEL
    CHANNEL: ClassVar[int] = HighLevelChannel.COMMAND

    phi: float
    r0: float
    r_final: float
    dz: float
    duration: float
    sideways: bool = False
    clockwise: bool = False
    group_mask: int = ALL_GROUPS

    def encode(self) -> bytes:
        """Pack the 24-byte command.

        Raises:
            EncodeError: when a value does not fit its wire type.
        """
        return pack(
            _SPIRAL,
            HighLevelCommand.SPIRAL,
            self.group_mask,
            int(self.sideways),
            int(self.clockwise),
            self.phi,
            self.r0,
            self.r_final,
            self.dz,
            self.duration,
            what="HL spiral",
        )

    @classmethod
    def decode(cls, data: bytes) -> HlSpiral:
        """Parse the 24-byte command.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, HighLevelCommand.SPIRAL, "HL spiral")
        _, mask, sideways, clockwise, phi, r0, r_f, dz, duration = unpack(
            _SPIRAL, data, "HL spiral"
        )
        return cls(phi, r0, r_f, dz, duration, bool(sideways), bool(clockwise), mask)


@dataclass(frozen=True, slots=True)
class HlStartTrajectory:
    """``0D`` start_trajectory_2: run trajectory ``trajectory_id`` scaled in time (§6)."""

    PORT: ClassVar[Port] = Port.HIGH_LEVEL
    CHANNEL: ClassVar[int] = HighLevelChannel.COMMAND

    trajectory_id: int
    time_scale: float = 1.0
    relative_position: bool = False
    relative_yaw: bool = False
    reversed: bool = False
    group_mask: int = ALL_GROUPS

    def encode(self) -> bytes:
        """Pack the 10-byte command.

        Raises:
            EncodeError: when a value does not fit its wire type.
        """
        return pack(
            _START_TRAJECTORY,
            HighLevelCommand.START_TRAJECTORY_2,
            self.group_mask,
            int(self.relative_position),
            int(self.relative_yaw),
            int(self.reversed),
            self.trajectory_id,
            self.time_scale,
            what="HL start trajectory",
        )

    @classmethod
    def decode(cls, data: bytes) -> HlStartTrajectory:
        """Parse the 10-byte command.

        Raises:
            DecodeError: for another length or command.
        """
        expect_byte(data, 0, HighLevelCommand.START_TRAJECTORY_2, "HL start trajectory")
        _, mask, rel_pos, rel_yaw, rev, ident, scale = unpack(
            _START_TRAJECTORY, data, "HL start trajectory"
        )
        return cls(ident, scale, bool(rel_pos), bool(rel_yaw), bool(rev), mask)


@dataclass(frozen=True, slots=True)
class HlDefineTrajectory:
    """``06``: declare a trajectory already uploaded to memory at ``offset`` (crtp.md §6).

    ``trajectory_type`` is 0 for poly4d, 1 for compressed; the location is always memory (1).
    """

    PORT: ClassVar[Port] = Port.HIGH_LEVEL
    CHANNEL: ClassVar[int] = HighLevelChannel.COMMAND

    trajectory_id: int
    offset: int
    n_pieces: int
    trajectory_type: int = 0

    def encode(self) -> bytes:
        """Pack the 9-byte command.

        Raises:
            EncodeError: when a value does not fit its wire type.
        """
        return pack(
            _DEFINE_TRAJECTORY,
            HighLevelCommand.DEFINE_TRAJECTORY,
            self.trajectory_id,
            _TRAJECTORY_LOCATION_MEMORY,
            self.trajectory_type,
            self.offset,
            self.n_pieces,
            what="HL define trajectory",
        )

    @classmethod
    def decode(cls, data: bytes) -> HlDefineTrajectory:
        """Parse the 9-byte command.

        Raises:
            DecodeError: for another length, command or a location other than memory.
        """
        expect_byte(data, 0, HighLevelCommand.DEFINE_TRAJECTORY, "HL define trajectory")
        _, ident, location, kind, offset, pieces = unpack(
            _DEFINE_TRAJECTORY, data, "HL define trajectory"
        )
        if location != _TRAJECTORY_LOCATION_MEMORY:
            raise DecodeError(f"HL define trajectory: expected location 1, got {location}")
        return cls(ident, offset, pieces, kind)


HighLevelMessage = (
    HlStop | HlTakeoff | HlLand | HlGoTo | HlSpiral | HlStartTrajectory | (HlDefineTrajectory)
)

_DECODERS: dict[HighLevelCommand, type[HighLevelMessage]] = {
    HighLevelCommand.STOP: HlStop,
    HighLevelCommand.TAKEOFF_2: HlTakeoff,
    HighLevelCommand.LAND_2: HlLand,
    HighLevelCommand.GO_TO_2: HlGoTo,
    HighLevelCommand.SPIRAL: HlSpiral,
    HighLevelCommand.START_TRAJECTORY_2: HlStartTrajectory,
    HighLevelCommand.DEFINE_TRAJECTORY: HlDefineTrajectory,
}


def decode_high_level_command(data: bytes) -> HighLevelMessage:
    """Decode a port 8 command we implement, by its command byte (the vehicle role).

    Raises:
        DecodeError: for an empty payload, a deprecated or unknown command, or a bad body.
    """
    if not data:
        raise DecodeError("HL command: expected a command byte, got 0 bytes")
    command = to_enum(HighLevelCommand, data[0], "HL command")
    decoder = _DECODERS.get(command)
    if decoder is None:
        known = ", ".join(f"{int(c):#04x}" for c in _DECODERS)
        raise DecodeError(f"HL command: expected one of {known}, got {int(command):#04x}")
    return decoder.decode(data)


@dataclass(frozen=True, slots=True)
class HighLevelReply:
    """``[cmd, byte1, byte2, errno]``: the firmware's answer to every HL command (§6).

    ``byte1``/``byte2`` are the command's own second and third bytes, echoed.
    """

    PORT: ClassVar[Port] = Port.HIGH_LEVEL
    CHANNEL: ClassVar[int] = HighLevelChannel.COMMAND

    command: int
    byte1: int
    byte2: int
    errno: int = Errno.OK

    @classmethod
    def for_request(cls, request: bytes, errno: int) -> HighLevelReply:
        """The reply the firmware builds from a request's first three bytes (zero-padded).

        Raises:
            DecodeError: for an empty request.
        """
        if not request:
            raise DecodeError("HL reply: expected a request with a command byte, got 0 bytes")
        padded = bytes(request[:3]).ljust(3, b"\0")
        return cls(padded[0], padded[1], padded[2], errno)

    def encode(self) -> bytes:
        """The 4-byte reply.

        Raises:
            EncodeError: when a field is not a u8.
        """
        return pack(_REPLY, self.command, self.byte1, self.byte2, self.errno, what="HL reply")

    @classmethod
    def decode(cls, data: bytes) -> HighLevelReply:
        """Parse the 4-byte reply.

        Raises:
            DecodeError: for any other length.
        """
        command, byte1, byte2, errno = unpack(_REPLY, data, "HL reply")
        return cls(command, byte1, byte2, errno)
