"""Localization records, port 6: external position/pose, packed forms, legacy e-stop (§5)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    ExternalPose,
    ExternalPosition,
    LegacyEmergencyStop,
    LegacyEmergencyStopWatchdog,
    LocalizationGeneric,
    PackedExternalPose,
    PackedExternalPosition,
    PackedPoseItem,
    PackedPositionItem,
    decode_localization_generic,
    pack_external_poses,
    pack_external_positions,
    packed_pose_payloads,
    packed_position_payloads,
    to_packet,
)
from tests.protocol.strategies import f32, i16, u8, u32

if TYPE_CHECKING:
    from collections.abc import Callable


def test_external_position_and_pose_goldens() -> None:
    assert ExternalPosition(1.0, 2.0, 3.0).encode().hex() == "0000803f0000004000004040"
    assert to_packet(ExternalPosition(0.0, 0.0, 0.0)).encode()[0] == 0x6C  # port 6 ch 0
    pose = ExternalPose(0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)
    raw = pose.encode()
    assert len(raw) == 29  # 08 + 7 floats
    assert raw.hex() == "08" + "00000000" * 2 + "0000803f" + "00000000" * 3 + "0000803f"
    assert to_packet(pose).encode()[0] == 0x6D  # port 6 ch 1


def test_packed_position_golden() -> None:
    # id 01; 1000 mm = e8 03; -1000 = 0xFC18 → 18 fc; 500 = f4 01 (7 bytes, no type byte).
    item = PackedPositionItem.from_host(0x01, (1.0, -1.0, 0.5))
    assert item == PackedPositionItem(1, 1000, -1000, 500)
    assert PackedExternalPosition((item,)).encode().hex() == "01e80318fcf401"
    assert to_packet(PackedExternalPosition((item,))).encode()[0] == 0x6E  # port 6 ch 2
    assert item.position == (1.0, -1.0, 0.5)


def test_packed_pose_golden() -> None:
    # 09, then id e7, three zero int16, identity quaternion 0xC0000000 (11-byte item).
    item = PackedPoseItem.from_host(0xE7, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))
    assert PackedExternalPose((item,)).encode().hex() == "09" + "e7" + "00" * 6 + "000000c0"


def test_splitters_fill_packets_to_the_item_limit() -> None:
    items = [PackedPositionItem(n, n, n, n) for n in range(9)]
    packets = pack_external_positions(items)
    assert [len(p.items) for p in packets] == [4, 4, 1]
    assert [len(p.encode()) for p in packets] == [28, 28, 7]
    poses = pack_external_poses(PackedPoseItem(n, 0, 0, 0, 0) for n in range(3))
    assert [len(p.encode()) for p in poses] == [23, 12]
    assert pack_external_positions([]) == []


def test_packed_limits() -> None:
    with pytest.raises(EncodeError):
        PackedExternalPosition(()).encode()
    with pytest.raises(EncodeError):
        PackedExternalPosition(tuple(PackedPositionItem(0, 0, 0, 0) for _ in range(5))).encode()
    with pytest.raises(EncodeError):
        PackedPositionItem.from_host(1, (40.0, 0.0, 0.0)).encode()  # 40 m overflows int16 mm
    with pytest.raises(DecodeError, match="7 bytes"):
        PackedExternalPosition.decode(bytes(8))


def test_legacy_stop_goldens_and_dispatch() -> None:
    assert LegacyEmergencyStop().encode() == b"\x03"
    assert LegacyEmergencyStopWatchdog().encode() == b"\x04"
    assert decode_localization_generic(b"\x03") == LegacyEmergencyStop()
    assert decode_localization_generic(b"\x04") == LegacyEmergencyStopWatchdog()
    with pytest.raises(DecodeError, match="expected type"):
        decode_localization_generic(b"\x0b\x55\x55\xaa\xaa")  # LH persist: not implemented


position_items = st.builds(PackedPositionItem, u8, i16, i16, i16)
pose_items = st.builds(PackedPoseItem, u8, i16, i16, i16, u32)
generic: st.SearchStrategy[LocalizationGeneric] = st.one_of(
    st.builds(ExternalPose, f32, f32, f32, f32, f32, f32, f32),
    st.builds(PackedExternalPose, st.lists(pose_items, min_size=1, max_size=2).map(tuple)),
    st.just(LegacyEmergencyStop()),
    st.just(LegacyEmergencyStopWatchdog()),
)


@given(st.builds(ExternalPosition, f32, f32, f32))
def test_external_position_round_trip(record: ExternalPosition) -> None:
    assert ExternalPosition.decode(record.encode()) == record


@given(st.lists(position_items, min_size=1, max_size=4).map(tuple))
def test_packed_position_round_trip(items: tuple[PackedPositionItem, ...]) -> None:
    record = PackedExternalPosition(items)
    assert PackedExternalPosition.decode(record.encode()) == record


@given(generic)
def test_generic_channel_round_trip(record: LocalizationGeneric) -> None:
    assert decode_localization_generic(record.encode()) == record


_metres = st.floats(min_value=-40.0, max_value=40.0)
_position = st.tuples(_metres, _metres, _metres)
_quaternion = st.tuples(*(st.floats(min_value=-1.0, max_value=1.0) for _ in range(4))).filter(
    lambda q: sum(v * v for v in q) > 1e-6
)


def _same_outcome(fast: Callable[[], list[bytes]], slow: Callable[[], list[bytes]]) -> None:
    """Both calls give the same payloads, or raise the same error message."""
    results: list[object] = []
    for call in (fast, slow):
        try:
            results.append(call())
        except EncodeError as exc:
            results.append(str(exc))
    assert results[0] == results[1]


@given(st.lists(st.tuples(st.integers(0, 300), _position), max_size=11))
def test_packed_position_payloads_are_the_records_bytes_and_errors(
    items: list[tuple[int, tuple[float, float, float]]],
) -> None:
    # Up to ±40 m and ids past 255: some items do not fit, and both say which the same way.
    _same_outcome(
        lambda: packed_position_payloads(items),
        lambda: [
            packet.encode()
            for packet in pack_external_positions(
                PackedPositionItem.from_host(i, p) for i, p in items
            )
        ],
    )


@given(st.lists(st.tuples(st.integers(0, 300), _position, _quaternion), max_size=7))
def test_packed_pose_payloads_are_the_records_bytes_and_errors(
    items: list[tuple[int, tuple[float, float, float], tuple[float, float, float, float]]],
) -> None:
    _same_outcome(
        lambda: packed_pose_payloads(items),
        lambda: [
            packet.encode()
            for packet in pack_external_poses(PackedPoseItem.from_host(*item) for item in items)
        ],
    )


def test_packed_payloads_refuse_a_position_that_is_not_finite() -> None:
    with pytest.raises(EncodeError, match=r"packed position: .* is not finite"):
        packed_position_payloads([(1, (0.0, 0.0, 0.0)), (2, (float("nan"), 0.0, 0.0))])
    assert packed_position_payloads([]) == []
    assert packed_position_payloads([(1, (1.0, -1.0, 0.5))]) == [bytes.fromhex("01e80318fcf401")]
