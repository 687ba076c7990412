"""Direct-control setpoints: legacy RPYT (port 3), manual, stop and notify-stop (port 7).

Every record holds *wire* values, exactly what the firmware reads. Where cflib transforms the
caller's values, a ``from_host`` constructor applies cflib's convention and says so (crtp.md
§4.1, §4.2; summarised in docs/protocol.md):

* RPYT and manual: cflib sends ``-pitch`` so that a positive host pitch accelerates towards +x.
* RPYT yaw rate is negated by the firmware ("legacy rate input is inverted") and cflib does
  *not* compensate, so a positive RPYT yaw rate turns clockwise seen from above.
  ``Rpyt.from_host`` keeps cflib's behaviour.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import expect_byte, pack, unpack
from swarmctl.protocol.packet import CrtpPacket
from swarmctl.protocol.ports import (
    CommanderChannel,
    GenericSetpointChannel,
    MetaCommand,
    Port,
    SetpointType,
)

__all__ = [
    "ManualSetpoint",
    "NotifySetpointStop",
    "Rpyt",
    "StopSetpoint",
    "manual_thrust_from_percent",
    "rpyt_packet",
]

# Legacy RPYT, port 3 ch 0: float roll, float pitch, float yawrate, u16 thrust (crtp.md §4.1).
_RPYT = struct.Struct("<fffH")
# Manual setpoint, type 11: float roll, pitch, yawrate, u16 thrust, u8 rate flag (§4.2).
_MANUAL = struct.Struct("<BfffHB")
# Notify setpoint stop, port 7 ch 1: u8 meta command 0, u32 remain-valid ms (§4.2).
_NOTIFY_STOP = struct.Struct("<BI")

_MANUAL_THRUST_MIN = 10001
_MANUAL_THRUST_MAX = 60000


@dataclass(frozen=True, slots=True)
class Rpyt:
    """Legacy roll/pitch/yaw-rate/thrust setpoint, port 3 ch 0, 14 bytes (crtp.md §4.1).

    Fields are wire values: roll and pitch in degrees (angle mode), yaw rate in deg/s, thrust
    0-65535 (the firmware zeroes values below 1000 and caps at 60000). Send one packet with
    thrust 0 first: the firmware keeps thrust locked until it sees one.
    """

    PORT: ClassVar[Port] = Port.COMMANDER
    CHANNEL: ClassVar[int] = CommanderChannel.SETPOINT

    roll: float
    pitch: float
    yawrate: float
    thrust: int

    @classmethod
    def from_host(cls, roll: float, pitch: float, yawrate: float, thrust: int) -> Rpyt:
        """Build from cflib-convention values: the wire pitch is ``-pitch`` (crtp.md §4.1).

        So a positive ``pitch`` tips the nose down and accelerates towards +x. ``yawrate`` is
        sent unchanged, as cflib does; the firmware negates it.
        """
        return cls(roll=roll, pitch=-pitch, yawrate=yawrate, thrust=thrust)

    @property
    def host_pitch(self) -> float:
        """The pitch in cflib's convention (the inverse of ``from_host``)."""
        return -self.pitch

    def encode(self) -> bytes:
        """Pack as ``<fffH``.

        Raises:
            EncodeError: when thrust is not 0-65535 or a float overflows f32.
        """
        return pack(_RPYT, self.roll, self.pitch, self.yawrate, self.thrust, what="RPYT")

    @classmethod
    def decode(cls, data: bytes) -> Rpyt:
        """Parse the 14-byte payload.

        Raises:
            DecodeError: for any other length.
        """
        roll, pitch, yawrate, thrust = unpack(_RPYT, data, "RPYT")
        return cls(roll, pitch, yawrate, thrust)


def rpyt_packet(roll: float, pitch: float, yawrate: float, thrust: int) -> CrtpPacket:
    """``to_packet(Rpyt.from_host(roll, pitch, yawrate, thrust))``, without the record.

    The same bytes (cflib's convention: the wire pitch is ``-pitch``); the ground station
    sends one per vehicle per control tick, and the intermediate frozen record was about a
    third of that packet's cost (``tools/bench/bench_station.py``).

    Raises:
        EncodeError: when thrust is not 0-65535 or a float overflows f32.
    """
    data = pack(_RPYT, roll, -pitch, yawrate, thrust, what="RPYT")
    return CrtpPacket(Port.COMMANDER, CommanderChannel.SETPOINT, data)


@dataclass(frozen=True, slots=True)
class StopSetpoint:
    """Generic type 0: all-zero setpoint, motors off (crtp.md §4.2)."""

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    def encode(self) -> bytes:
        """The type byte alone."""
        return bytes((SetpointType.STOP,))

    @classmethod
    def decode(cls, data: bytes) -> StopSetpoint:
        """Parse ``00``.

        Raises:
            DecodeError: for anything else.
        """
        if len(data) != 1:
            raise DecodeError(f"stop setpoint: expected 1 byte, got {len(data)}")
        expect_byte(data, 0, SetpointType.STOP, "stop setpoint")
        return cls()


def manual_thrust_from_percent(percent: float) -> int:
    """cflib's manual-setpoint thrust mapping: 10001 + p/100 × (60000 − 10001) (crtp.md §4.2).

    Raises:
        EncodeError: when ``percent`` is outside 0-100.
    """
    if not 0.0 <= percent <= 100.0:
        raise EncodeError(f"thrust percentage must be 0-100, got {percent}")
    return int(_MANUAL_THRUST_MIN + 0.01 * percent * (_MANUAL_THRUST_MAX - _MANUAL_THRUST_MIN))


@dataclass(frozen=True, slots=True)
class ManualSetpoint:
    """Generic type 11: roll, pitch (deg, or deg/s when ``rate``), yaw rate, u16 thrust (§4.2).

    Fields are wire values; use ``from_host`` for cflib's convention.
    """

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.SETPOINT

    roll: float
    pitch: float
    yawrate: float
    thrust: int
    rate: bool = False

    @classmethod
    def from_host(
        cls, roll: float, pitch: float, yawrate: float, thrust_percent: float, rate: bool = False
    ) -> ManualSetpoint:
        """Build as cflib does: wire pitch ``-pitch``, thrust mapped from a percentage.

        Raises:
            EncodeError: when ``thrust_percent`` is outside 0-100.
        """
        thrust = manual_thrust_from_percent(thrust_percent)
        return cls(roll, -pitch, yawrate, thrust, rate)

    def encode(self) -> bytes:
        """Pack as ``<BfffHB``.

        Raises:
            EncodeError: when thrust is not 0-65535 or a float overflows f32.
        """
        return pack(
            _MANUAL,
            SetpointType.MANUAL,
            self.roll,
            self.pitch,
            self.yawrate,
            self.thrust,
            int(self.rate),
            what="manual setpoint",
        )

    @classmethod
    def decode(cls, data: bytes) -> ManualSetpoint:
        """Parse type 11; any non-zero rate byte means rate mode, as the firmware reads it.

        Raises:
            DecodeError: for another type or length.
        """
        expect_byte(data, 0, SetpointType.MANUAL, "manual setpoint")
        _, roll, pitch, yawrate, thrust, rate = unpack(_MANUAL, data, "manual setpoint")
        return cls(roll, pitch, yawrate, thrust, bool(rate))


@dataclass(frozen=True, slots=True)
class NotifySetpointStop:
    """Port 7 ch 1 meta-command ``00 u32``: hand control back to the high-level commander.

    The firmware ignores the number and drops the commander priority to LOWEST (crtp.md §4.2).
    """

    PORT: ClassVar[Port] = Port.GENERIC_SETPOINT
    CHANNEL: ClassVar[int] = GenericSetpointChannel.META

    remain_valid_ms: int = 0

    def encode(self) -> bytes:
        """Pack as ``<BI``.

        Raises:
            EncodeError: when the time is not a u32.
        """
        return pack(
            _NOTIFY_STOP,
            MetaCommand.NOTIFY_SETPOINT_STOP,
            self.remain_valid_ms,
            what="notify setpoint stop",
        )

    @classmethod
    def decode(cls, data: bytes) -> NotifySetpointStop:
        """Parse the 5-byte meta-command.

        Raises:
            DecodeError: for another length or meta command.
        """
        expect_byte(data, 0, MetaCommand.NOTIFY_SETPOINT_STOP, "notify setpoint stop")
        _, remain = unpack(_NOTIFY_STOP, data, "notify setpoint stop")
        return cls(remain)
