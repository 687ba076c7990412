"""Generic commander setpoints with float bodies (port 7 ch 0) and the type-byte dispatcher.

Records hold *wire* values. The legacy types 1, 2 and 5 have their yaw rate negated by the
firmware, so cflib sends ``-yawrate`` for them; types 8, 9 and 10 pass it through. The
``from_host`` constructors take a counter-clockwise-positive yaw rate (seen from above) and
negate it for the legacy types, so the vehicle turns the same way either way (crtp.md §4.2).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar

from swarmctl.errors import DecodeError
from swarmctl.protocol._wire import pack, to_enum, unpack
from swarmctl.protocol.commander import ManualSetpoint, StopSetpoint
from swarmctl.protocol.ports import GenericSetpointChannel, Port, SetpointType
from swarmctl.protocol.setpoints_packed import CppmSetpoint, FullStateSetpoint

__all__ = [
    "AltHoldSetpoint",
    "GenericSetpoint",
    "HoverSetpoint",
    "PositionSetpoint",
    "VelocityWorldSetpoint",
    "ZDistanceSetpoint",
    "decode_generic_setpoint",
]

# Generic setpoint with four floats after the type byte: types 1, 2, 4, 5, 7, 8, 9, 10 (§4.2).
_TYPE_FOUR_FLOATS = struct.Struct("<Bffff")


def _encode_four(kind: SetpointType, values: tuple[float, float, float, float], what: str) -> bytes:
    return pack(_TYPE_FOUR_FLOATS, kind, *values, what=what)


def _decode_four(
    data: bytes, kinds: tuple[SetpointType, ...], what: str
) -> tuple[SetpointType, float, float, float, float]:
    if not data:
        raise DecodeError(f"{what}: expected a type byte, got 0 bytes")
    if data[0] not in kinds:
        expected = "/".join(str(int(k)) for k in kinds)
        raise DecodeError(f"{what}: expected type {expected}, got {data[0]}")
    kind, a, b, c, d = unpack(_TYPE_FOUR_FLOATS, data, what)
    return SetpointType(kind), a, b, c, d


@dataclass(frozen=True, slots=True)
class VelocityWorldSetpoint:
    """Generic type 8 (``legacy``: type 1): world-frame velocity m/s and yaw rate deg/s.

    ``yawrate`` is the wire value; with ``legacy`` the firmware negates it (crtp.md §4.2).
    """

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    vx: float
    vy: float
    vz: float
    yawrate: float
    legacy: bool = False

    @classmethod
    def from_host(
        cls, vx: float, vy: float, vz: float, yawrate: float, *, legacy: bool = False
    ) -> VelocityWorldSetpoint:
        """Build with a counter-clockwise-positive yaw rate; negated on the wire when legacy."""
        return cls(vx, vy, vz, -yawrate if legacy else yawrate, legacy)

    @property
    def setpoint_type(self) -> SetpointType:
        """Type byte on the wire."""
        return SetpointType.VELOCITY_WORLD_LEGACY if self.legacy else SetpointType.VELOCITY_WORLD

    def encode(self) -> bytes:
        """Type byte and four floats.

        Raises:
            EncodeError: when a value overflows f32.
        """
        values = (self.vx, self.vy, self.vz, self.yawrate)
        return _encode_four(self.setpoint_type, values, "velocity world setpoint")

    @classmethod
    def decode(cls, data: bytes) -> VelocityWorldSetpoint:
        """Parse type 1 or 8.

        Raises:
            DecodeError: for another type or length.
        """
        kinds = (SetpointType.VELOCITY_WORLD, SetpointType.VELOCITY_WORLD_LEGACY)
        kind, vx, vy, vz, yawrate = _decode_four(data, kinds, "velocity world setpoint")
        return cls(vx, vy, vz, yawrate, kind is SetpointType.VELOCITY_WORLD_LEGACY)


@dataclass(frozen=True, slots=True)
class ZDistanceSetpoint:
    """Generic type 9 (``legacy``: type 2): roll, pitch (deg), yaw rate (deg/s), height z (m).

    Roll and pitch pass through unchanged (cflib does not negate them here); the legacy type
    negates the yaw rate in the firmware (crtp.md §4.2).
    """

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    roll: float
    pitch: float
    yawrate: float
    z: float
    legacy: bool = False

    @classmethod
    def from_host(
        cls, roll: float, pitch: float, yawrate: float, z: float, *, legacy: bool = False
    ) -> ZDistanceSetpoint:
        """Build with a counter-clockwise-positive yaw rate; negated on the wire when legacy."""
        return cls(roll, pitch, -yawrate if legacy else yawrate, z, legacy)

    @property
    def setpoint_type(self) -> SetpointType:
        """Type byte on the wire."""
        return SetpointType.Z_DISTANCE_LEGACY if self.legacy else SetpointType.Z_DISTANCE

    def encode(self) -> bytes:
        """Type byte and four floats.

        Raises:
            EncodeError: when a value overflows f32.
        """
        values = (self.roll, self.pitch, self.yawrate, self.z)
        return _encode_four(self.setpoint_type, values, "z-distance setpoint")

    @classmethod
    def decode(cls, data: bytes) -> ZDistanceSetpoint:
        """Parse type 2 or 9.

        Raises:
            DecodeError: for another type or length.
        """
        kinds = (SetpointType.Z_DISTANCE, SetpointType.Z_DISTANCE_LEGACY)
        kind, roll, pitch, yawrate, z = _decode_four(data, kinds, "z-distance setpoint")
        return cls(roll, pitch, yawrate, z, kind is SetpointType.Z_DISTANCE_LEGACY)


@dataclass(frozen=True, slots=True)
class AltHoldSetpoint:
    """Generic type 4: roll, pitch (deg), yaw rate (deg/s), vertical speed vz (m/s), §4.2."""

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    roll: float
    pitch: float
    yawrate: float
    vz: float

    def encode(self) -> bytes:
        """Type byte and four floats.

        Raises:
            EncodeError: when a value overflows f32.
        """
        values = (self.roll, self.pitch, self.yawrate, self.vz)
        return _encode_four(SetpointType.ALT_HOLD, values, "alt-hold setpoint")

    @classmethod
    def decode(cls, data: bytes) -> AltHoldSetpoint:
        """Parse type 4.

        Raises:
            DecodeError: for another type or length.
        """
        _, roll, pitch, yawrate, vz = _decode_four(data, (SetpointType.ALT_HOLD,), "alt-hold")
        return cls(roll, pitch, yawrate, vz)


@dataclass(frozen=True, slots=True)
class HoverSetpoint:
    """Generic type 10 (legacy: 5): body-frame vx, vy (m/s), yaw rate, height z (m), §4.2."""

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    vx: float
    vy: float
    yawrate: float
    z: float
    legacy: bool = False

    @classmethod
    def from_host(
        cls, vx: float, vy: float, yawrate: float, z: float, *, legacy: bool = False
    ) -> HoverSetpoint:
        """Build with a counter-clockwise-positive yaw rate; negated on the wire when legacy."""
        return cls(vx, vy, -yawrate if legacy else yawrate, z, legacy)

    @property
    def setpoint_type(self) -> SetpointType:
        """Type byte on the wire."""
        return SetpointType.HOVER_LEGACY if self.legacy else SetpointType.HOVER

    def encode(self) -> bytes:
        """Type byte and four floats.

        Raises:
            EncodeError: when a value overflows f32.
        """
        values = (self.vx, self.vy, self.yawrate, self.z)
        return _encode_four(self.setpoint_type, values, "hover setpoint")

    @classmethod
    def decode(cls, data: bytes) -> HoverSetpoint:
        """Parse type 5 or 10.

        Raises:
            DecodeError: for another type or length.
        """
        kinds = (SetpointType.HOVER, SetpointType.HOVER_LEGACY)
        kind, vx, vy, yawrate, z = _decode_four(data, kinds, "hover setpoint")
        return cls(vx, vy, yawrate, z, kind is SetpointType.HOVER_LEGACY)


@dataclass(frozen=True, slots=True)
class PositionSetpoint:
    """Generic type 7: world position x, y, z (m) and absolute yaw in **degrees** (§4.2)."""

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    x: float
    y: float
    z: float
    yaw: float

    def encode(self) -> bytes:
        """Type byte and four floats.

        Raises:
            EncodeError: when a value overflows f32.
        """
        values = (self.x, self.y, self.z, self.yaw)
        return _encode_four(SetpointType.POSITION, values, "position setpoint")

    @classmethod
    def decode(cls, data: bytes) -> PositionSetpoint:
        """Parse type 7.

        Raises:
            DecodeError: for another type or length.
        """
        _, x, y, z, yaw = _decode_four(data, (SetpointType.POSITION,), "position setpoint")
        return cls(x, y, z, yaw)


GenericSetpoint = (
    StopSetpoint
    | VelocityWorldSetpoint
    | ZDistanceSetpoint
    | CppmSetpoint
    | AltHoldSetpoint
    | HoverSetpoint
    | FullStateSetpoint
    | PositionSetpoint
    | ManualSetpoint
)

_DECODERS: dict[SetpointType, type[GenericSetpoint]] = {
    SetpointType.STOP: StopSetpoint,
    SetpointType.VELOCITY_WORLD_LEGACY: VelocityWorldSetpoint,
    SetpointType.Z_DISTANCE_LEGACY: ZDistanceSetpoint,
    SetpointType.CPPM_EMULATION: CppmSetpoint,
    SetpointType.ALT_HOLD: AltHoldSetpoint,
    SetpointType.HOVER_LEGACY: HoverSetpoint,
    SetpointType.FULL_STATE: FullStateSetpoint,
    SetpointType.POSITION: PositionSetpoint,
    SetpointType.VELOCITY_WORLD: VelocityWorldSetpoint,
    SetpointType.Z_DISTANCE: ZDistanceSetpoint,
    SetpointType.HOVER: HoverSetpoint,
    SetpointType.MANUAL: ManualSetpoint,
}


def decode_generic_setpoint(data: bytes) -> GenericSetpoint:
    """Decode a port 7 ch 0 payload by its type byte (crtp.md §4.2).

    Raises:
        DecodeError: for an empty payload, an unknown type or a malformed body.
    """
    if not data:
        raise DecodeError("generic setpoint: expected a type byte, got 0 bytes")
    kind = to_enum(SetpointType, data[0], "generic setpoint type")
    return _DECODERS[kind].decode(data)
