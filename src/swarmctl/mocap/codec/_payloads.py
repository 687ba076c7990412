"""VRPN message payloads: system descriptions, tracker reports and text (vrpn.md §6, §9, §10).

Each record encodes and decodes only the payload bytes that follow the 24-byte header; the
header parameter that belongs to some system messages (the id a description defines, the port
of a UDP description) travels in :attr:`Message.sender_id` and is handled by the endpoint.
Decoders check the exact sizes the reference client checks and raise only ``DecodeError``;
encoders raise ``ProtocolError`` for values that cannot be put on the wire.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, Final

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.mocap.codec._wire import DESCRIPTION_MAX_PAYLOAD

if TYPE_CHECKING:
    from swarmctl.model import Vec3

__all__ = [
    "POS_QUAT_STRUCT",
    "VECTOR_QUAT_DT_STRUCT",
    "AccelerationPayload",
    "LogNamesPayload",
    "NamePayload",
    "PosQuatPayload",
    "Quat",
    "TextPayload",
    "TextSeverity",
    "UdpHostPayload",
    "VelocityPayload",
    "check_empty",
    "check_size",
]

#: A unit quaternion stored x, y, z, w as VRPN does (vrpn.md §9).
Quat = tuple[float, float, float, float]

_NAME_LENGTH = struct.Struct(">I")
_LOG_LENGTHS = struct.Struct(">ii")
#: sensor, filler (a copy of the sensor), pos[3], quat[4] — vrpn.md §9.
POS_QUAT_STRUCT = struct.Struct(">ii3d4d")
#: sensor, filler, vector[3], quat[4], quat_dt — shared by Velocity and Acceleration (§9).
VECTOR_QUAT_DT_STRUCT = struct.Struct(">ii3d4dd")
#: severity, level, then a fixed 1024-byte NUL-terminated string (vrpn.md §10).
_TEXT = struct.Struct(">II1024s")
_TEXT_CAPACITY: Final = 1024


def check_empty(payload: bytes, what: str) -> None:
    """Check that a message which carries no payload (ping, pong, disconnect) really has none.

    Raises:
        DecodeError: the payload is not empty.
    """
    if payload:
        raise DecodeError(f"{what} payload: expected 0 bytes, got {len(payload)}")


def check_size(payload: bytes, expected: int, what: str) -> None:
    """Check the exact payload size the reference client checks (vrpn.md §9).

    Raises:
        DecodeError: the size differs.
    """
    if len(payload) != expected:
        raise DecodeError(f"{what} payload: expected {expected} bytes, got {len(payload)}")


def _c_string(raw: bytes, what: str) -> str:
    """Decode a NUL-terminated field that must hold exactly one string and its terminator."""
    if not raw.endswith(b"\0"):
        raise DecodeError(f"{what}: expected a NUL terminator, got {raw[-8:]!r}")
    body = raw[:-1]
    if b"\0" in body:
        raise DecodeError(f"{what}: expected one NUL at the end, got one at {body.index(0)}")
    try:
        return body.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise DecodeError(f"{what}: expected UTF-8 text, got {body[:16]!r}") from exc


def _c_bytes(text: str, what: str) -> bytes:
    """Encode a string for a NUL-terminated field, refusing embedded NULs."""
    raw = text.encode("utf-8")
    if b"\0" in raw:
        raise ProtocolError(f"{what}: a NUL inside {text!r} would cut the string short")
    return raw


@dataclass(frozen=True, slots=True)
class NamePayload:
    """Payload of a sender (−1) or type (−2) description: u32 BE ``n`` then the name and NUL.

    ``n`` counts the NUL; the whole payload may be at most 100 bytes, so names are at most 95
    bytes long (vrpn.md §4, §6).
    """

    name: str

    def encode(self) -> bytes:
        """The length word, the name and its NUL.

        Raises:
            ProtocolError: the name contains a NUL or is longer than 95 bytes.
        """
        raw = _c_bytes(self.name, "description name")
        if _NAME_LENGTH.size + len(raw) + 1 > DESCRIPTION_MAX_PAYLOAD:
            raise ProtocolError(f"description name: expected at most 95 bytes, got {len(raw)}")
        return _NAME_LENGTH.pack(len(raw) + 1) + raw + b"\0"

    @classmethod
    def decode(cls, payload: bytes) -> NamePayload:
        """Take the name from the payload using its explicit length.

        Raises:
            DecodeError: the length word disagrees with the payload size, the payload is over
                100 bytes, or the name is not one NUL-terminated UTF-8 string.
        """
        if len(payload) > DESCRIPTION_MAX_PAYLOAD:
            raise DecodeError(
                f"description payload: expected at most {DESCRIPTION_MAX_PAYLOAD} bytes, "
                f"got {len(payload)}"
            )
        if len(payload) < _NAME_LENGTH.size + 1:
            raise DecodeError(f"description payload: expected at least 5 bytes, got {len(payload)}")
        (count,) = _NAME_LENGTH.unpack_from(payload, 0)
        if count != len(payload) - _NAME_LENGTH.size:
            raise DecodeError(
                f"description name length: expected {len(payload) - _NAME_LENGTH.size} "
                f"(payload size - 4), got {count}"
            )
        return cls(_c_string(bytes(payload[_NAME_LENGTH.size :]), "description name"))


@dataclass(frozen=True, slots=True)
class UdpHostPayload:
    """Payload of a UDP description (−3): this side's IPv4 address as a C string (vrpn.md §6).

    The port the peer should send to is the header's ``sender_id``, not part of this payload.
    """

    host: str

    def encode(self) -> bytes:
        """The host text and its NUL.

        Raises:
            ProtocolError: the host is empty or contains a NUL.
        """
        if not self.host:
            raise ProtocolError("UDP description host: expected a non-empty address")
        return _c_bytes(self.host, "UDP description host") + b"\0"

    @classmethod
    def decode(cls, payload: bytes) -> UdpHostPayload:
        """Read the NUL-terminated host.

        Raises:
            DecodeError: no terminating NUL, an embedded NUL, an empty host or non-UTF-8 bytes.
        """
        host = _c_string(bytes(payload), "UDP description host")
        if not host:
            raise DecodeError("UDP description host: expected an address, got an empty string")
        return cls(host)


@dataclass(frozen=True, slots=True)
class LogNamesPayload:
    """Payload of a log description (−4): the two log file names a peer asks us to write.

    Layout: i32 BE in-name length, i32 BE out-name length, in-name, NUL, out-name, NUL; the
    lengths exclude the NULs (vrpn.md §6). We decode it to report it; we never send one.
    """

    incoming: str
    outgoing: str

    def encode(self) -> bytes:
        """Both lengths, then both names with their NULs (used by tests only).

        Raises:
            ProtocolError: a name contains a NUL.
        """
        inc = _c_bytes(self.incoming, "log description name")
        out = _c_bytes(self.outgoing, "log description name")
        return _LOG_LENGTHS.pack(len(inc), len(out)) + inc + b"\0" + out + b"\0"

    @classmethod
    def decode(cls, payload: bytes) -> LogNamesPayload:
        """Read both names using their explicit lengths.

        Raises:
            DecodeError: negative lengths, a size mismatch or missing NULs.
        """
        payload = bytes(payload)
        if len(payload) < _LOG_LENGTHS.size + 2:
            raise DecodeError(
                f"log description payload: expected at least 10 bytes, got {len(payload)}"
            )
        in_length, out_length = _LOG_LENGTHS.unpack_from(payload, 0)
        expected = _LOG_LENGTHS.size + in_length + 1 + out_length + 1
        if in_length < 0 or out_length < 0 or expected != len(payload):
            raise DecodeError(
                f"log description lengths ({in_length}, {out_length}): expected a payload of "
                f"{expected} bytes, got {len(payload)}"
            )
        split = _LOG_LENGTHS.size + in_length + 1
        incoming = _c_string(payload[_LOG_LENGTHS.size : split], "log description in-name")
        outgoing = _c_string(payload[split:], "log description out-name")
        return cls(incoming, outgoing)


@dataclass(frozen=True, slots=True)
class PosQuatPayload:
    """``vrpn_Tracker Pos_Quat``: one sensor's position (m) and orientation (vrpn.md §9).

    64 bytes: i32 sensor, i32 filler, f64 pos[3], f64 quat (x, y, z, w). The filler is written
    as a copy of the sensor number, as the real server does; decoding ignores it.
    """

    sensor: int
    pos: Vec3
    quat: Quat

    def encode(self) -> bytes:
        """The 64 payload bytes.

        Raises:
            ProtocolError: the sensor does not fit an i32.
        """
        try:
            return POS_QUAT_STRUCT.pack(self.sensor, self.sensor, *self.pos, *self.quat)
        except struct.error as exc:
            raise ProtocolError(f"Pos_Quat fields do not fit the wire format: {self}") from exc

    @classmethod
    def decode(cls, payload: bytes) -> PosQuatPayload:
        """Read sensor, position and quaternion.

        Raises:
            DecodeError: the payload is not exactly 64 bytes.
        """
        check_size(payload, POS_QUAT_STRUCT.size, "Pos_Quat")
        sensor, _filler, x, y, z, qx, qy, qz, qw = POS_QUAT_STRUCT.unpack(payload)
        return cls(sensor, (x, y, z), (qx, qy, qz, qw))


def _pack_vector_quat_dt(what: str, sensor: int, vector: Vec3, quat: Quat, dt: float) -> bytes:
    try:
        return VECTOR_QUAT_DT_STRUCT.pack(sensor, sensor, *vector, *quat, dt)
    except struct.error as exc:
        raise ProtocolError(f"{what} fields do not fit the wire format") from exc


def _unpack_vector_quat_dt(payload: bytes, what: str) -> tuple[int, Vec3, Quat, float]:
    check_size(payload, VECTOR_QUAT_DT_STRUCT.size, what)
    sensor, _filler, x, y, z, qx, qy, qz, qw, dt = VECTOR_QUAT_DT_STRUCT.unpack(payload)
    return sensor, (x, y, z), (qx, qy, qz, qw), dt


@dataclass(frozen=True, slots=True)
class VelocityPayload:
    """``vrpn_Tracker Velocity``: linear velocity (m/s) and a rotation over ``dt`` s (§9).

    72 bytes: i32 sensor, i32 filler, f64 vel[3], f64 vel_quat (x, y, z, w), f64 vel_quat_dt.
    The quaternion is the rotation the sensor makes in ``dt`` seconds.
    """

    sensor: int
    velocity: Vec3
    quat: Quat
    dt: float

    def encode(self) -> bytes:
        """The 72 payload bytes.

        Raises:
            ProtocolError: the sensor does not fit an i32.
        """
        return _pack_vector_quat_dt("Velocity", self.sensor, self.velocity, self.quat, self.dt)

    @classmethod
    def decode(cls, payload: bytes) -> VelocityPayload:
        """Read sensor, velocity, rotation quaternion and its interval.

        Raises:
            DecodeError: the payload is not exactly 72 bytes.
        """
        return cls(*_unpack_vector_quat_dt(payload, "Velocity"))


@dataclass(frozen=True, slots=True)
class AccelerationPayload:
    """``vrpn_Tracker Acceleration``: linear acceleration (m/s²) and an angular term (§9).

    Same 72-byte layout as Velocity: sensor, filler, acc[3], acc_quat (x, y, z, w), acc_quat_dt.
    """

    sensor: int
    acceleration: Vec3
    quat: Quat
    dt: float

    def encode(self) -> bytes:
        """The 72 payload bytes.

        Raises:
            ProtocolError: the sensor does not fit an i32.
        """
        return _pack_vector_quat_dt(
            "Acceleration", self.sensor, self.acceleration, self.quat, self.dt
        )

    @classmethod
    def decode(cls, payload: bytes) -> AccelerationPayload:
        """Read sensor, acceleration, quaternion and its interval.

        Raises:
            DecodeError: the payload is not exactly 72 bytes.
        """
        return cls(*_unpack_vector_quat_dt(payload, "Acceleration"))


class TextSeverity(enum.IntEnum):
    """Severity word of a ``vrpn_Base text_message`` (vrpn.md §10)."""

    NORMAL = 0
    WARNING = 1
    ERROR = 2


@dataclass(frozen=True, slots=True)
class TextPayload:
    """``vrpn_Base text_message``: severity, level and a string in a fixed 1024-byte field (§10).

    The payload is always 1032 bytes whatever the string length; bytes after the NUL are
    undefined, so decoding ignores them and encoding writes zeros. Text that is not valid UTF-8
    is decoded with replacement characters rather than rejected, because it is only logged.
    """

    severity: TextSeverity
    level: int
    text: str

    def encode(self) -> bytes:
        """The 1032 payload bytes.

        Raises:
            ProtocolError: the text has a NUL or more than 1023 bytes, or level is not a u32.
        """
        raw = _c_bytes(self.text, "text message")
        if len(raw) >= _TEXT_CAPACITY:
            raise ProtocolError(f"text message: expected at most 1023 bytes, got {len(raw)}")
        try:
            return _TEXT.pack(int(self.severity), self.level, raw)
        except struct.error as exc:
            raise ProtocolError(f"text message level: expected a u32, got {self.level}") from exc

    @classmethod
    def decode(cls, payload: bytes) -> TextPayload:
        """Read severity, level and the string up to its NUL.

        Raises:
            DecodeError: not 1032 bytes, an unknown severity or no NUL in the string field.
        """
        check_size(payload, _TEXT.size, "text message")
        severity, level, field = _TEXT.unpack(payload)
        try:
            known_severity = TextSeverity(severity)
        except ValueError as exc:
            raise DecodeError(f"text message severity: expected 0, 1 or 2, got {severity}") from exc
        end = field.find(b"\0")
        if end < 0:
            raise DecodeError("text message: expected a NUL inside the 1024-byte field, got none")
        return cls(known_severity, level, field[:end].decode("utf-8", errors="replace"))
