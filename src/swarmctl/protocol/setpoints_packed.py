"""Generic setpoints with packed integer bodies: full state (type 6) and CPPM emulation (type 3).

Kept apart from ``commander`` because their bodies are fixed-point rather than floats and they
carry unit conversions of their own (crtp.md §4.2).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import expect_byte, pack, unpack
from swarmctl.protocol.ports import GenericSetpointChannel, Port, SetpointType
from swarmctl.protocol.quaternion import Quaternion, compress_quaternion, decompress_quaternion

if TYPE_CHECKING:
    from swarmctl.model import Vec3

__all__ = ["CPPM_MAX_AUX_CHANNELS", "CppmSetpoint", "FullStateSetpoint"]

# Full state, type 6: 9 × int16 (x y z mm, vx vy vz mm/s, ax ay az mm/s²), u32 compressed
# quaternion, 3 × int16 roll/pitch/yaw rate in milliradians/s: 1 + 28 = 29 bytes (crtp.md §4.2).
_FULL_STATE = struct.Struct("<B9hI3h")
#: Aux channels a CPPM emulation packet may carry (FW ``MAX_AUX_RC_CHANNELS``), crtp.md §4.2.
CPPM_MAX_AUX_CHANNELS = 10
# CPPM emulation, type 3: u8 type, u8 header (low nibble = aux count), u16 roll pitch yaw thrust
# (µs), then the aux channels; one layout per aux count.
_CPPM_LAYOUTS = tuple(struct.Struct(f"<BB4H{n}H") for n in range(CPPM_MAX_AUX_CHANNELS + 1))
_CPPM_HEAD = _CPPM_LAYOUTS[0]

IntVec3 = tuple[int, int, int]


def _milli(values: Vec3, what: str) -> IntVec3:
    """Scale SI values by 1000 to the nearest integer (metres → millimetres, rad → mrad)."""
    try:
        x, y, z = (round(v * 1000.0) for v in values)
    except (OverflowError, ValueError) as exc:
        raise EncodeError(f"{what}: {values!r} is not finite") from exc
    return (x, y, z)


@dataclass(frozen=True, slots=True)
class FullStateSetpoint:
    """Generic type 6: position, velocity, acceleration, attitude and body rates, fixed-point.

    Fields are wire values (int16 mm, mm/s, mm/s², compressed u32 quaternion, int16 mrad/s).
    Note that cflib's ``send_full_state_setpoint`` documents the rates as deg/s but sends
    ``deg/s × 1000`` where the firmware reads mrad/s, 57.3× too large (crtp.md §4.2);
    ``from_host`` takes rad/s and gets it right.
    """

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    position_mm: IntVec3
    velocity_mm_s: IntVec3
    acceleration_mm_s2: IntVec3
    quaternion: int
    angular_rate_mrad_s: IntVec3

    @classmethod
    def from_host(
        cls,
        position: Vec3,
        velocity: Vec3,
        acceleration: Vec3,
        orientation: Quaternion,
        angular_rate: Vec3,
    ) -> FullStateSetpoint:
        """Build from SI units: m, m/s, m/s², quaternion (x, y, z, w), rad/s.

        Raises:
            EncodeError: for non-finite values or a zero quaternion.
        """
        return cls(
            position_mm=_milli(position, "full state position"),
            velocity_mm_s=_milli(velocity, "full state velocity"),
            acceleration_mm_s2=_milli(acceleration, "full state acceleration"),
            quaternion=compress_quaternion(orientation),
            angular_rate_mrad_s=_milli(angular_rate, "full state angular rate"),
        )

    @property
    def position(self) -> Vec3:
        """Position in metres."""
        x, y, z = self.position_mm
        return (x / 1000.0, y / 1000.0, z / 1000.0)

    @property
    def velocity(self) -> Vec3:
        """Velocity in m/s."""
        x, y, z = self.velocity_mm_s
        return (x / 1000.0, y / 1000.0, z / 1000.0)

    @property
    def acceleration(self) -> Vec3:
        """Acceleration in m/s²."""
        x, y, z = self.acceleration_mm_s2
        return (x / 1000.0, y / 1000.0, z / 1000.0)

    @property
    def orientation(self) -> Quaternion:
        """The decompressed unit quaternion (x, y, z, w)."""
        return decompress_quaternion(self.quaternion)

    @property
    def angular_rate(self) -> Vec3:
        """Roll, pitch and yaw rate in rad/s."""
        x, y, z = self.angular_rate_mrad_s
        return (x / 1000.0, y / 1000.0, z / 1000.0)

    def encode(self) -> bytes:
        """Pack the 29-byte payload.

        Raises:
            EncodeError: when a field does not fit int16 / u32.
        """
        return pack(
            _FULL_STATE,
            SetpointType.FULL_STATE,
            *self.position_mm,
            *self.velocity_mm_s,
            *self.acceleration_mm_s2,
            self.quaternion,
            *self.angular_rate_mrad_s,
            what="full state setpoint",
        )

    @classmethod
    def decode(cls, data: bytes) -> FullStateSetpoint:
        """Parse type 6.

        Raises:
            DecodeError: for another type or length.
        """
        expect_byte(data, 0, SetpointType.FULL_STATE, "full state setpoint")
        fields = unpack(_FULL_STATE, data, "full state setpoint")
        return cls(
            position_mm=(fields[1], fields[2], fields[3]),
            velocity_mm_s=(fields[4], fields[5], fields[6]),
            acceleration_mm_s2=(fields[7], fields[8], fields[9]),
            quaternion=fields[10],
            angular_rate_mrad_s=(fields[11], fields[12], fields[13]),
        )


@dataclass(frozen=True, slots=True)
class CppmSetpoint:
    """Generic type 3: RC-style channels in microseconds (1000-2000), plus up to 10 aux.

    Layout: u8 header whose low 4 bits count the aux channels (high bits reserved, 0), then u16
    roll, pitch, yaw, thrust, then the aux channels (crtp.md §4.2).
    """

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    roll: int
    pitch: int
    yaw: int
    thrust: int
    aux: tuple[int, ...] = ()

    def encode(self) -> bytes:
        """Pack the header, four channels and the aux channels.

        Raises:
            EncodeError: for more than 10 aux channels or a value that is not a u16.
        """
        if len(self.aux) > CPPM_MAX_AUX_CHANNELS:
            raise EncodeError(
                f"CPPM setpoint: expected at most {CPPM_MAX_AUX_CHANNELS} aux channels, "
                f"got {len(self.aux)}"
            )
        return pack(
            _CPPM_LAYOUTS[len(self.aux)],
            SetpointType.CPPM_EMULATION,
            len(self.aux),
            self.roll,
            self.pitch,
            self.yaw,
            self.thrust,
            *self.aux,
            what="CPPM setpoint",
        )

    @classmethod
    def decode(cls, data: bytes) -> CppmSetpoint:
        """Parse type 3; the length must match the aux count in the header.

        Raises:
            DecodeError: for another type, reserved bits set, too many aux channels or a length
                that disagrees with the header.
        """
        expect_byte(data, 0, SetpointType.CPPM_EMULATION, "CPPM setpoint")
        if len(data) < _CPPM_HEAD.size:
            raise DecodeError(
                f"CPPM setpoint: expected at least {_CPPM_HEAD.size} bytes, got {len(data)}"
            )
        header = data[1]
        if header & 0xF0:
            raise DecodeError(f"CPPM setpoint: expected reserved header bits 0, got {header:#04x}")
        count = header & 0x0F
        if count > CPPM_MAX_AUX_CHANNELS:
            raise DecodeError(
                f"CPPM setpoint: expected at most {CPPM_MAX_AUX_CHANNELS} aux, got {count}"
            )
        fields = unpack(_CPPM_LAYOUTS[count], data, "CPPM setpoint")
        return cls(fields[2], fields[3], fields[4], fields[5], tuple(fields[6:]))
