"""Localization service records, port 6: feeding motion-capture poses to the estimator.

Single-vehicle packets (``ExternalPosition``, ``ExternalPose``) go unicast. The packed forms
carry several vehicles per packet, each item tagged with the lowest byte of that vehicle's radio
address, and are meant for broadcast to 0xFFE7E7E7E7 without ack (crtp.md §5).
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol._wire import check_range, expect_byte, pack, to_enum, unpack
from swarmctl.protocol.ports import (
    PACKED_POSE_MAX_ITEMS,
    PACKED_POSITION_MAX_ITEMS,
    LocalizationChannel,
    LocalizationType,
    Port,
)
from swarmctl.protocol.quaternion import Quaternion, compress_quaternion, decompress_quaternion

if TYPE_CHECKING:
    from collections.abc import Iterable, Sequence

    from swarmctl.model import Vec3

__all__ = [
    "ExternalPose",
    "ExternalPosition",
    "LegacyEmergencyStop",
    "LegacyEmergencyStopWatchdog",
    "LocalizationGeneric",
    "PackedExternalPose",
    "PackedExternalPosition",
    "PackedPoseItem",
    "PackedPositionItem",
    "decode_localization_generic",
    "pack_external_poses",
    "pack_external_positions",
    "packed_pose_payloads",
    "packed_position_payloads",
]

# ch 0 external position: 3 × float x, y, z in metres, 12 bytes (crtp.md §5).
_POSITION = struct.Struct("<fff")
# ch 1 type 8 external pose: type byte + 7 × float x y z qx qy qz qw, 29 bytes (crtp.md §5).
_POSE = struct.Struct("<B7f")
# ch 2 packed position item: u8 id, 3 × int16 mm, 7 bytes (crtp.md §5).
_POSITION_ITEM = struct.Struct("<B3h")
# ch 1 type 9 packed pose item: u8 id, 3 × int16 mm, u32 compressed quaternion, 11 bytes.
_POSE_ITEM = struct.Struct("<B3hI")
# Whole packed payloads of k items (index k), packed in one call each (``packed_*_payloads``).
_POSITION_PAYLOADS = tuple(
    struct.Struct("<" + "B3h" * k) for k in range(PACKED_POSITION_MAX_ITEMS + 1)
)
_POSE_PAYLOADS = tuple(struct.Struct("<B" + "B3hI" * k) for k in range(PACKED_POSE_MAX_ITEMS + 1))


def _millimetres(position: Vec3, what: str) -> tuple[int, int, int]:
    x, y, z = position
    try:
        return (round(x * 1000.0), round(y * 1000.0), round(z * 1000.0))
    except (OverflowError, ValueError) as exc:
        raise EncodeError(f"{what}: {position!r} is not finite") from exc


@dataclass(frozen=True, slots=True)
class ExternalPosition:
    """Port 6 ch 0: position in metres, fused with std-dev ``locSrv.extPosStdDev`` (§5)."""

    PORT: ClassVar[Port] = Port.LOCALIZATION
    CHANNEL: ClassVar[int] = LocalizationChannel.EXTERNAL_POSITION

    x: float
    y: float
    z: float

    def encode(self) -> bytes:
        """Pack as ``<fff``.

        Raises:
            EncodeError: when a value overflows f32.
        """
        return pack(_POSITION, self.x, self.y, self.z, what="external position")

    @classmethod
    def decode(cls, data: bytes) -> ExternalPosition:
        """Parse the 12-byte payload.

        Raises:
            DecodeError: for any other length.
        """
        x, y, z = unpack(_POSITION, data, "external position")
        return cls(x, y, z)


@dataclass(frozen=True, slots=True)
class ExternalPose:
    """Port 6 ch 1 type 8: position (m) and attitude quaternion (x, y, z, w), crtp.md §5."""

    PORT: ClassVar[Port] = Port.LOCALIZATION
    CHANNEL: ClassVar[int] = LocalizationChannel.GENERIC

    x: float
    y: float
    z: float
    qx: float
    qy: float
    qz: float
    qw: float

    def encode(self) -> bytes:
        """Type byte and seven floats.

        Raises:
            EncodeError: when a value overflows f32.
        """
        values = (self.x, self.y, self.z, self.qx, self.qy, self.qz, self.qw)
        return pack(_POSE, LocalizationType.EXT_POSE, *values, what="external pose")

    @classmethod
    def decode(cls, data: bytes) -> ExternalPose:
        """Parse the 29-byte payload.

        Raises:
            DecodeError: for another type or length.
        """
        expect_byte(data, 0, LocalizationType.EXT_POSE, "external pose")
        _, x, y, z, qx, qy, qz, qw = unpack(_POSE, data, "external pose")
        return cls(x, y, z, qx, qy, qz, qw)


@dataclass(frozen=True, slots=True)
class PackedPositionItem:
    """One vehicle in a packed external position packet: id and int16 millimetres (§5)."""

    vehicle_id: int
    x_mm: int
    y_mm: int
    z_mm: int

    @classmethod
    def from_host(cls, vehicle_id: int, position: Vec3) -> PackedPositionItem:
        """Build from metres, rounded to the nearest millimetre.

        Raises:
            EncodeError: for a non-finite position.
        """
        x, y, z = _millimetres(position, "packed position")
        return cls(vehicle_id, x, y, z)

    @property
    def position(self) -> Vec3:
        """Position in metres."""
        return (self.x_mm / 1000.0, self.y_mm / 1000.0, self.z_mm / 1000.0)

    def encode(self) -> bytes:
        """The 7-byte item.

        Raises:
            EncodeError: when the id is not a u8 or a coordinate is not an int16.
        """
        return pack(
            _POSITION_ITEM, self.vehicle_id, self.x_mm, self.y_mm, self.z_mm, what="position item"
        )

    @classmethod
    def decode(cls, data: bytes) -> PackedPositionItem:
        """Parse one 7-byte item.

        Raises:
            DecodeError: for any other length.
        """
        vehicle_id, x, y, z = unpack(_POSITION_ITEM, data, "packed position item")
        return cls(vehicle_id, x, y, z)


@dataclass(frozen=True, slots=True)
class PackedExternalPosition:
    """Port 6 ch 2: 1-4 position items back to back, **no type byte** (crtp.md §5)."""

    PORT: ClassVar[Port] = Port.LOCALIZATION
    CHANNEL: ClassVar[int] = LocalizationChannel.PACKED_EXTERNAL_POSITION

    items: tuple[PackedPositionItem, ...]

    def encode(self) -> bytes:
        """Concatenate the items.

        Raises:
            EncodeError: for 0 or more than 4 items, or an item out of range.
        """
        check_range(len(self.items), 1, PACKED_POSITION_MAX_ITEMS, "packed position item count")
        return b"".join(item.encode() for item in self.items)

    @classmethod
    def decode(cls, data: bytes) -> PackedExternalPosition:
        """Split the payload into 7-byte items.

        Raises:
            DecodeError: unless the length is 7, 14, 21 or 28 bytes.
        """
        size = _POSITION_ITEM.size
        if len(data) % size or not 1 <= len(data) // size <= PACKED_POSITION_MAX_ITEMS:
            raise DecodeError(
                f"packed external position: expected 1-{PACKED_POSITION_MAX_ITEMS} items of "
                f"{size} bytes, got {len(data)} bytes"
            )
        items = tuple(
            PackedPositionItem.decode(data[i : i + size]) for i in range(0, len(data), size)
        )
        return cls(items)


def pack_external_positions(items: Iterable[PackedPositionItem]) -> list[PackedExternalPosition]:
    """Split any number of items into full packets of 4 (the last may hold fewer), §5."""
    listed = tuple(items)
    step = PACKED_POSITION_MAX_ITEMS
    return [PackedExternalPosition(listed[i : i + step]) for i in range(0, len(listed), step)]


@dataclass(frozen=True, slots=True)
class PackedPoseItem:
    """One vehicle in a packed external pose packet: id, int16 mm, compressed quaternion (§5)."""

    vehicle_id: int
    x_mm: int
    y_mm: int
    z_mm: int
    quaternion: int

    @classmethod
    def from_host(cls, vehicle_id: int, position: Vec3, orientation: Quaternion) -> PackedPoseItem:
        """Build from metres and a quaternion (x, y, z, w).

        Raises:
            EncodeError: for a non-finite position or a zero quaternion.
        """
        x, y, z = _millimetres(position, "packed pose")
        return cls(vehicle_id, x, y, z, compress_quaternion(orientation))

    @property
    def position(self) -> Vec3:
        """Position in metres."""
        return (self.x_mm / 1000.0, self.y_mm / 1000.0, self.z_mm / 1000.0)

    @property
    def orientation(self) -> Quaternion:
        """The decompressed unit quaternion (x, y, z, w)."""
        return decompress_quaternion(self.quaternion)

    def encode(self) -> bytes:
        """The 11-byte item.

        Raises:
            EncodeError: when a field does not fit its wire type.
        """
        return pack(
            _POSE_ITEM,
            self.vehicle_id,
            self.x_mm,
            self.y_mm,
            self.z_mm,
            self.quaternion,
            what="pose item",
        )

    @classmethod
    def decode(cls, data: bytes) -> PackedPoseItem:
        """Parse one 11-byte item.

        Raises:
            DecodeError: for any other length.
        """
        vehicle_id, x, y, z, quaternion = unpack(_POSE_ITEM, data, "packed pose item")
        return cls(vehicle_id, x, y, z, quaternion)


@dataclass(frozen=True, slots=True)
class PackedExternalPose:
    """Port 6 ch 1 type 9: ``09`` then 1-2 pose items of 11 bytes (crtp.md §5)."""

    PORT: ClassVar[Port] = Port.LOCALIZATION
    CHANNEL: ClassVar[int] = LocalizationChannel.GENERIC

    items: tuple[PackedPoseItem, ...]

    def encode(self) -> bytes:
        """Type byte and the items.

        Raises:
            EncodeError: for 0 or more than 2 items, or an item out of range.
        """
        check_range(len(self.items), 1, PACKED_POSE_MAX_ITEMS, "packed pose item count")
        body = b"".join(item.encode() for item in self.items)
        return bytes((LocalizationType.EXT_POSE_PACKED,)) + body

    @classmethod
    def decode(cls, data: bytes) -> PackedExternalPose:
        """Parse the type byte and split the rest into 11-byte items.

        Raises:
            DecodeError: for another type or a body that is not 1-2 whole items.
        """
        expect_byte(data, 0, LocalizationType.EXT_POSE_PACKED, "packed external pose")
        body = data[1:]
        size = _POSE_ITEM.size
        if len(body) % size or not 1 <= len(body) // size <= PACKED_POSE_MAX_ITEMS:
            raise DecodeError(
                f"packed external pose: expected 1-{PACKED_POSE_MAX_ITEMS} items of {size} "
                f"bytes after the type byte, got {len(body)} bytes"
            )
        items = tuple(PackedPoseItem.decode(body[i : i + size]) for i in range(0, len(body), size))
        return cls(items)


def pack_external_poses(items: Iterable[PackedPoseItem]) -> list[PackedExternalPose]:
    """Split any number of items into packets of 2 (the last may hold one), crtp.md §5."""
    listed = tuple(items)
    step = PACKED_POSE_MAX_ITEMS
    return [PackedExternalPose(listed[i : i + step]) for i in range(0, len(listed), step)]


@dataclass(frozen=True, slots=True)
class LegacyEmergencyStop:
    """Port 6 ch 1 type 3: emergency stop, deprecated in favour of the supervisor (§5, §4.4)."""

    PORT: ClassVar[Port] = Port.LOCALIZATION
    CHANNEL: ClassVar[int] = LocalizationChannel.GENERIC

    def encode(self) -> bytes:
        """The type byte alone."""
        return bytes((LocalizationType.EMERGENCY_STOP,))

    @classmethod
    def decode(cls, data: bytes) -> LegacyEmergencyStop:
        """Parse ``03``.

        Raises:
            DecodeError: for anything else.
        """
        if len(data) != 1:
            raise DecodeError(f"legacy emergency stop: expected 1 byte, got {len(data)}")
        expect_byte(data, 0, LocalizationType.EMERGENCY_STOP, "legacy emergency stop")
        return cls()


@dataclass(frozen=True, slots=True)
class LegacyEmergencyStopWatchdog:
    """Port 6 ch 1 type 4: e-stop watchdog keepalive, deprecated (use the supervisor), §5."""

    PORT: ClassVar[Port] = Port.LOCALIZATION
    CHANNEL: ClassVar[int] = LocalizationChannel.GENERIC

    def encode(self) -> bytes:
        """The type byte alone."""
        return bytes((LocalizationType.EMERGENCY_STOP_WATCHDOG,))

    @classmethod
    def decode(cls, data: bytes) -> LegacyEmergencyStopWatchdog:
        """Parse ``04``.

        Raises:
            DecodeError: for anything else.
        """
        if len(data) != 1:
            raise DecodeError(f"legacy e-stop watchdog: expected 1 byte, got {len(data)}")
        expect_byte(data, 0, LocalizationType.EMERGENCY_STOP_WATCHDOG, "legacy e-stop watchdog")
        return cls()


LocalizationGeneric = (
    ExternalPose | PackedExternalPose | LegacyEmergencyStop | LegacyEmergencyStopWatchdog
)

_GENERIC_DECODERS: dict[LocalizationType, type[LocalizationGeneric]] = {
    LocalizationType.EXT_POSE: ExternalPose,
    LocalizationType.EXT_POSE_PACKED: PackedExternalPose,
    LocalizationType.EMERGENCY_STOP: LegacyEmergencyStop,
    LocalizationType.EMERGENCY_STOP_WATCHDOG: LegacyEmergencyStopWatchdog,
}


def decode_localization_generic(data: bytes) -> LocalizationGeneric:
    """Decode a port 6 ch 1 payload we implement (types 3, 4, 8, 9) by its type byte.

    Raises:
        DecodeError: for an empty payload, a type we do not implement (range streams,
            Lighthouse, LPP) or a malformed body.
    """
    if not data:
        raise DecodeError("localization generic: expected a type byte, got 0 bytes")
    kind = to_enum(LocalizationType, data[0], "localization type")
    decoder = _GENERIC_DECODERS.get(kind)
    if decoder is None:
        implemented = ", ".join(str(int(k)) for k in _GENERIC_DECODERS)
        raise DecodeError(f"localization generic: expected type {implemented}, got {int(kind)}")
    return decoder.decode(data)


def packed_position_payloads(items: Sequence[tuple[int, Vec3]]) -> list[bytes]:
    """The payloads of ``pack_external_positions`` for (vehicle id, metres) pairs.

    The same bytes, and the same errors, as encoding the packets of
    ``PackedPositionItem.from_host`` items, in one ``struct`` call per packet and without the
    records: the onboard mode packs every mocap frame of the whole swarm (``core.onboard``).

    Raises:
        EncodeError: for a non-finite position, or an id or coordinate out of range.
    """
    values: list[int] = []
    for vehicle_id, position in items:
        values.append(vehicle_id)
        values.extend(_millimetres(position, "packed position"))
    return _payloads(values, 4, PACKED_POSITION_MAX_ITEMS, _POSITION_PAYLOADS, items, False)


def packed_pose_payloads(
    items: Sequence[tuple[int, Vec3, Quaternion]],
) -> list[bytes]:
    """The payloads of ``pack_external_poses`` for (vehicle id, metres, quaternion) triples:
    as ``packed_position_payloads``, with the type byte and compressed quaternions.

    Raises:
        EncodeError: for a non-finite position, a zero quaternion, or a field out of range.
    """
    values: list[int] = []
    for vehicle_id, position, orientation in items:
        values.append(vehicle_id)
        values.extend(_millimetres(position, "packed pose"))
        values.append(compress_quaternion(orientation))
    return _payloads(values, 5, PACKED_POSE_MAX_ITEMS, _POSE_PAYLOADS, items, True)


def _payloads(
    values: list[int],
    width: int,
    step: int,
    layouts: tuple[struct.Struct, ...],
    items: Sequence[tuple[Any, ...]],
    poses: bool,
) -> list[bytes]:
    """Pack ``values`` (``width`` per item) into payloads of up to ``step`` items."""
    payloads = []
    prefix = (LocalizationType.EXT_POSE_PACKED,) if poses else ()
    for start in range(0, len(items), step):
        count = min(step, len(items) - start)
        fields = values[start * width : (start + count) * width]
        try:
            payloads.append(layouts[count].pack(*prefix, *fields))
        except (struct.error, OverflowError, TypeError):
            # Out of range: the records' own encoding raises the error that names the field.
            chunk = items[start : start + count]
            if poses:
                PackedExternalPose(tuple(PackedPoseItem.from_host(*i) for i in chunk)).encode()
            else:
                listed = tuple(PackedPositionItem.from_host(*i) for i in chunk)
                PackedExternalPosition(listed).encode()
            raise  # not reached: the records refuse what ``struct`` refused
    return payloads
