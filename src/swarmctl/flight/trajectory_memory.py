"""A trajectory as the bytes of a Crazyflie's trajectory memory, and the writes that put it there.

The firmware's poly4d layout (pptraj.h ``struct poly4d``, packed little-endian): per piece the
8 x coefficients, then y, z and yaw (radians), each a float32, then the duration (float32, s)
— 132 bytes a piece. The trajectory memory (memory type 0x12, 4096 bytes on a Crazyflie 2.x)
is written over port 4 channel 2 with ``id addr:u32 data`` (crtp_mem.c), at most 25 data bytes
a packet (the 30-byte CRTP payload less the 5-byte head, crtp.md §2.2); the vehicle answers
``id addr:u32 status`` with status 0 when the bytes are stored. ``define_trajectory`` (port 8,
crtp.md §6) then names the pieces at that offset so ``start_trajectory`` can fly them.

:func:`plan_upload` returns the whole plan as values; the station sends it (and checks every
status) and this module stays pure. Values are rounded to float32 on the way in, so a decoded
trajectory is the one the vehicle flies, not the float64 one that was planned.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

from swarmctl.errors import ConfigError
from swarmctl.flight.trajectory import DEGREE, PolyPiece, Trajectory
from swarmctl.protocol import HlDefineTrajectory
from swarmctl.protocol.ports import MAX_DATA

__all__ = [
    "MAX_WRITE_DATA",
    "PIECE_BYTES",
    "TRAJECTORY_ID_LIMIT",
    "TRAJECTORY_MEMORY_BYTES",
    "TRAJECTORY_MEMORY_TYPE",
    "MemoryWrite",
    "TrajectoryUpload",
    "decode_poly4d",
    "encode_poly4d",
    "plan_upload",
]

_PIECE = struct.Struct(f"<{4 * (DEGREE + 1)}ff")
#: Bytes of one poly4d piece.
PIECE_BYTES = _PIECE.size
#: Memory type code of the trajectory memory in the memory details (crtp_mem.c).
TRAJECTORY_MEMORY_TYPE = 0x12
#: Size of the trajectory memory of a Crazyflie 2.x (FW TRAJECTORY_MEMORY_SIZE).
TRAJECTORY_MEMORY_BYTES = 4096
#: Trajectory ids the firmware keeps definitions for (NUM_TRAJECTORY_DEFINITIONS).
TRAJECTORY_ID_LIMIT = 10
_WRITE_HEAD = struct.Struct("<BI")
#: Data bytes one memory write carries (the CRTP payload less ``id addr:u32``).
MAX_WRITE_DATA = MAX_DATA - _WRITE_HEAD.size
_MAX_PIECES = 255  # define_trajectory's n_pieces is a u8


def encode_poly4d(trajectory: Trajectory) -> bytes:
    """The trajectory-memory image of ``trajectory`` (132 bytes a piece).

    Raises:
        ConfigError: for a coefficient or duration that is not finite as a float32, or a
            negative duration.
    """
    raw = bytearray()
    for number, piece in enumerate(trajectory.pieces, start=1):
        values = [c for axis in piece.axes for c in axis] + [piece.duration_s]
        try:
            raw += _PIECE.pack(*values)
        except (OverflowError, struct.error) as exc:
            raise ConfigError(f"trajectory piece {number}: does not fit float32: {exc}") from exc
        if not all(math.isfinite(v) for v in _PIECE.unpack_from(raw, len(raw) - PIECE_BYTES)):
            raise ConfigError(f"trajectory piece {number}: a value is not finite")
        if piece.duration_s < 0.0:
            raise ConfigError(f"trajectory piece {number}: duration {piece.duration_s} < 0")
    return bytes(raw)


def decode_poly4d(memory: bytes, offset: int, n_pieces: int) -> Trajectory | None:
    """The ``n_pieces`` pieces at ``offset``, or None (the firmware's refusal) when they do not
    fit the memory, a value is not finite or a duration is negative."""
    end = offset + n_pieces * PIECE_BYTES
    if n_pieces <= 0 or offset < 0 or end > len(memory):
        return None
    pieces = _pieces(memory, offset, n_pieces)
    for piece in pieces:
        values = (piece.duration_s, *(c for axis in piece.axes for c in axis))
        if not all(math.isfinite(v) for v in values) or piece.duration_s < 0.0:
            return None
    return Trajectory(pieces)


def _pieces(memory: bytes, offset: int, n_pieces: int) -> tuple[PolyPiece, ...]:
    pieces = []
    size = DEGREE + 1
    for k in range(n_pieces):
        *coefficients, duration = _PIECE.unpack_from(memory, offset + k * PIECE_BYTES)
        axes = [tuple(coefficients[size * a : size * (a + 1)]) for a in range(4)]
        pieces.append(PolyPiece(duration, *axes))
    return tuple(pieces)


@dataclass(frozen=True, slots=True)
class MemoryWrite:
    """One port 4 channel 2 write: ``data`` (≤ 25 bytes) at ``address`` of a memory."""

    address: int
    data: bytes

    def encode(self, memory_id: int) -> bytes:
        """The CRTP payload ``id addr:u32 data`` for the memory with id ``memory_id``."""
        return _WRITE_HEAD.pack(memory_id, self.address) + self.data

    def reply_ok(self, memory_id: int, reply: bytes) -> bool:
        """True when ``reply`` is this write's answer (``id addr:u32 status``) with status 0."""
        head = _WRITE_HEAD.pack(memory_id, self.address)
        return len(reply) == len(head) + 1 and reply[: len(head)] == head and reply[-1] == 0


@dataclass(frozen=True, slots=True)
class TrajectoryUpload:
    """Everything that puts one trajectory on a vehicle: the writes, then ``define``."""

    image: bytes
    """The bytes written, from ``define.offset`` on."""
    writes: tuple[MemoryWrite, ...]
    define: HlDefineTrajectory

    @property
    def flown(self) -> Trajectory:
        """The trajectory as the vehicle stores and flies it (float32 coefficients): give this
        to a ground :class:`~swarmctl.flight.hl_planner.HlPlanner` to replay it exactly."""
        return Trajectory(_pieces(self.image, 0, self.define.n_pieces))


def plan_upload(
    trajectory: Trajectory,
    trajectory_id: int,
    *,
    offset: int = 0,
    memory_bytes: int = TRAJECTORY_MEMORY_BYTES,
    chunk: int = MAX_WRITE_DATA,
) -> TrajectoryUpload:
    """The memory writes (in address order, ``chunk`` bytes each but the last) and the
    ``define_trajectory`` command for ``trajectory`` at ``offset``.

    Raises:
        ConfigError: when the trajectory does not fit the memory from ``offset`` (a Crazyflie
            2.x holds 31 pieces), has more than 255 pieces, the id is not below 10, or a value
            is not finite as a float32.
    """
    if not 0 <= trajectory_id < TRAJECTORY_ID_LIMIT:
        raise ConfigError(
            f"trajectory id {trajectory_id}: the firmware keeps ids 0..{TRAJECTORY_ID_LIMIT - 1}"
        )
    if not 0 < chunk <= MAX_WRITE_DATA:
        raise ConfigError(f"memory write size {chunk}: expected 1..{MAX_WRITE_DATA} bytes")
    n = len(trajectory.pieces)
    image = encode_poly4d(trajectory)
    if n > _MAX_PIECES or offset < 0 or offset + len(image) > memory_bytes:
        room = max(0, (memory_bytes - max(offset, 0)) // PIECE_BYTES)
        raise ConfigError(
            f"trajectory of {n} pieces ({len(image)} bytes) does not fit the {memory_bytes}-byte "
            f"trajectory memory from offset {offset}: at most {min(room, _MAX_PIECES)} pieces"
        )
    writes = tuple(
        MemoryWrite(offset + start, image[start : start + chunk])
        for start in range(0, len(image), chunk)
    )
    return TrajectoryUpload(image, writes, HlDefineTrajectory(trajectory_id, offset, n))
