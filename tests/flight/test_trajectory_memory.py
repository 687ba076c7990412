"""Uploading a trajectory: the poly4d image, the memory writes and define_trajectory."""

from __future__ import annotations

import re
import struct

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl import protocol as p
from swarmctl.errors import ConfigError
from swarmctl.flight.trajectory import PolyPiece, Trajectory
from swarmctl.flight.trajectory_memory import (
    MAX_WRITE_DATA,
    PIECE_BYTES,
    MemoryWrite,
    decode_poly4d,
    encode_poly4d,
    plan_upload,
)

_float32 = st.floats(-100.0, 100.0, width=32)
_pieces = st.builds(
    PolyPiece, st.floats(0.0, 10.0, width=32), *(st.tuples(*([_float32] * 8)) for _ in range(4))
)
#: Trajectories whose values a float32 holds exactly (they survive an upload unchanged).
FLOAT32_TRAJECTORIES = st.lists(_pieces, min_size=1, max_size=31).map(
    lambda p: Trajectory(tuple(p))
)


def test_the_image_is_the_firmware_struct_x_y_z_yaw_then_duration() -> None:
    piece = PolyPiece(
        1.5,
        tuple(float(k) for k in range(8)),
        tuple(float(10 + k) for k in range(8)),
        tuple(float(20 + k) for k in range(8)),
        tuple(float(30 + k) for k in range(8)),
    )
    image = encode_poly4d(Trajectory((piece,)))
    assert len(image) == PIECE_BYTES == 132
    assert image[:8] == bytes.fromhex("00000000 0000803f")  # x^0 = 0.0, x^1 = 1.0
    assert struct.unpack_from("<f", image, 32)[0] == 10.0  # y^0 after the 8 x coefficients
    assert struct.unpack_from("<f", image, 96)[0] == 30.0  # yaw^0
    assert image[128:] == bytes.fromhex("0000c03f")  # duration 1.5


@settings(max_examples=60, deadline=None)
@given(FLOAT32_TRAJECTORIES, st.integers(0, 9), st.integers(0, 3).map(lambda k: 132 * k))
def test_the_plan_is_the_image_in_25_byte_writes_then_define(
    trajectory: Trajectory, ident: int, offset: int
) -> None:
    room = (4096 - offset) // PIECE_BYTES
    trajectory = Trajectory(trajectory.pieces[:room])
    upload = plan_upload(trajectory, ident, offset=offset)
    assert upload.define == p.HlDefineTrajectory(ident, offset, len(trajectory.pieces))
    starts = range(offset, offset + len(upload.image), MAX_WRITE_DATA)
    assert [w.address for w in upload.writes] == list(starts)
    assert all(len(w.data) == MAX_WRITE_DATA == 25 for w in upload.writes[:-1])
    assert all(len(w.encode(3)) <= p.MAX_DATA for w in upload.writes)
    assert b"".join(w.data for w in upload.writes) == upload.image
    assert upload.flown == trajectory == decode_poly4d(upload.image, 0, len(trajectory.pieces))


def test_a_write_is_id_address_data_and_its_reply_carries_the_status() -> None:
    write = MemoryWrite(0x0102, b"\xaa\xbb")
    assert write.encode(2) == bytes.fromhex("02 02010000 aabb")
    assert write.reply_ok(2, bytes.fromhex("02 02010000 00"))
    assert not write.reply_ok(2, bytes.fromhex("02 02010000 05"))  # EIO
    assert not write.reply_ok(1, bytes.fromhex("02 02010000 00"))  # another memory
    assert not write.reply_ok(2, b"")


def test_float64_values_are_rounded_to_what_the_vehicle_flies() -> None:
    piece = PolyPiece(0.1, (0.1,) + (0.0,) * 7, (0.0,) * 8, (0.0,) * 8, (0.0,) * 8)
    upload = plan_upload(Trajectory((piece,)), 0)
    assert upload.flown.pieces[0].x[0] == struct.unpack("<f", struct.pack("<f", 0.1))[0]


_ONE = PolyPiece(1.0, (0.0,) * 8, (0.0,) * 8, (0.0,) * 8, (0.0,) * 8)


@pytest.mark.parametrize(
    ("pieces", "ident", "offset", "message"),
    [
        (32, 0, 0, "trajectory of 32 pieces (4224 bytes) does not fit the 4096-byte"),
        (31, 0, 132, "at most 30 pieces"),
        (1, 10, 0, "trajectory id 10: the firmware keeps ids 0..9"),
        (1, 0, -1, "does not fit"),
    ],
)
def test_what_does_not_fit_is_refused(pieces: int, ident: int, offset: int, message: str) -> None:
    with pytest.raises(ConfigError, match=re.escape(message)):
        plan_upload(Trajectory((_ONE,) * pieces), ident, offset=offset)


def test_values_a_float32_cannot_hold_are_refused() -> None:
    huge = PolyPiece(1.0, (1e39,) + (0.0,) * 7, (0.0,) * 8, (0.0,) * 8, (0.0,) * 8)
    with pytest.raises(ConfigError, match="piece 1: does not fit float32"):
        encode_poly4d(Trajectory((huge,)))
    backwards = PolyPiece(-1.0, (0.0,) * 8, (0.0,) * 8, (0.0,) * 8, (0.0,) * 8)
    with pytest.raises(ConfigError, match=re.escape("piece 2: duration -1.0 < 0")):
        encode_poly4d(Trajectory((_ONE, backwards)))


def test_decoding_refuses_what_the_firmware_refuses() -> None:
    image = encode_poly4d(Trajectory((_ONE,)))
    assert decode_poly4d(image, 0, 2) is None
    assert decode_poly4d(image, 0, 0) is None
    assert decode_poly4d(image[:128] + struct.pack("<f", -1.0), 0, 1) is None
    assert decode_poly4d(struct.pack("<f", float("nan")) + image[4:], 0, 1) is None
