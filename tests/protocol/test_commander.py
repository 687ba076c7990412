"""RPYT and generic setpoint records: golden bytes, sign conventions, round trips (§4.1-§4.2)."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st

from swarmctl.errors import DecodeError, EncodeError
from swarmctl.protocol import (
    AltHoldSetpoint,
    CppmSetpoint,
    FullStateSetpoint,
    GenericSetpoint,
    HoverSetpoint,
    ManualSetpoint,
    NotifySetpointStop,
    PositionSetpoint,
    Rpyt,
    StopSetpoint,
    VelocityWorldSetpoint,
    ZDistanceSetpoint,
    decode_generic_setpoint,
    manual_thrust_from_percent,
    rpyt_packet,
    to_packet,
)
from tests.protocol.strategies import f32, i16, u16, u32

ONE, MINUS_ONE, HALF, QUARTER = "0000803f", "000080bf", "0000003f", "0000803e"
TWO, THREE, ZERO = "00000040", "00004040", "00000000"


def test_rpyt_golden() -> None:
    # roll=1.0 → 00 00 80 3f; all else 0 → 14 bytes in all (<fffH).
    assert Rpyt(1.0, 0.0, 0.0, 0).encode().hex() == ONE + ZERO + ZERO + "0000"
    # from_host negates pitch: 2.0 → -2.0 = 00 00 00 c0; yawrate -0.5 = 00 00 00 bf;
    # thrust 10001 = 0x2711 → 11 27.
    record = Rpyt.from_host(roll=1.0, pitch=2.0, yawrate=-0.5, thrust=10001)
    assert record.encode().hex() == ONE + "000000c0" + "000000bf" + "1127"
    assert record.host_pitch == 2.0
    assert to_packet(record).encode()[0] == 0x3C  # port 3 ch 0 with cflib's 0x0C bits


@given(f32, f32, f32, u16)
def test_rpyt_packet_is_the_packet_of_the_host_record(
    roll: float, pitch: float, yawrate: float, thrust: int
) -> None:
    packet = rpyt_packet(roll, pitch, yawrate, thrust)
    assert packet == to_packet(Rpyt.from_host(roll, pitch, yawrate, thrust))
    assert packet.encode() == to_packet(Rpyt.from_host(roll, pitch, yawrate, thrust)).encode()


def test_rpyt_packet_rejects_what_the_record_rejects() -> None:
    with pytest.raises(EncodeError):
        rpyt_packet(0.0, 0.0, 0.0, 70000)
    with pytest.raises(EncodeError):
        rpyt_packet(1e39, 0.0, 0.0, 0)


def test_rpyt_rejects_out_of_range_thrust() -> None:
    with pytest.raises(EncodeError, match="RPYT"):
        Rpyt(0.0, 0.0, 0.0, 70000).encode()
    with pytest.raises(EncodeError):
        Rpyt(1e39, 0.0, 0.0, 0).encode()  # overflows f32


def test_generic_setpoint_goldens() -> None:
    assert StopSetpoint().encode() == b"\x00"
    # type 8, vx 1, vy -1, vz 0.5, yawrate 10.0 = 0x41200000.
    velocity = VelocityWorldSetpoint(1.0, -1.0, 0.5, 10.0)
    assert velocity.encode().hex() == "08" + ONE + MINUS_ONE + HALF + "00002041"
    # Legacy type 1: cflib sends -yawrate so the firmware's negation cancels (crtp.md §4.2).
    legacy = VelocityWorldSetpoint.from_host(1.0, -1.0, 0.5, 10.0, legacy=True)
    assert legacy.encode().hex() == "01" + ONE + MINUS_ONE + HALF + "000020c1"
    assert ZDistanceSetpoint(0.0, 0.0, 0.0, 0.5).encode().hex() == "09" + ZERO * 3 + HALF
    assert ZDistanceSetpoint.from_host(0.0, 0.0, 1.0, 0.5, legacy=True).encode().hex() == (
        "02" + ZERO * 2 + MINUS_ONE + HALF
    )
    assert AltHoldSetpoint(0.0, 0.0, 0.0, 0.25).encode().hex() == "04" + ZERO * 3 + QUARTER
    assert HoverSetpoint(0.5, 0.0, 0.0, 1.0).encode().hex() == "0a" + HALF + ZERO * 2 + ONE
    assert HoverSetpoint.from_host(0.5, 0.0, 1.0, 1.0, legacy=True).encode().hex() == (
        "05" + HALF + ZERO + MINUS_ONE + ONE
    )
    # Position: yaw in degrees, 90.0 = 0x42B40000.
    assert PositionSetpoint(1.0, 2.0, 3.0, 90.0).encode().hex() == "07" + ONE + TWO + THREE + (
        "0000b442"
    )


def test_manual_setpoint_golden_and_thrust_mapping() -> None:
    # pitch 1.0 → wire -1.0; 0 % → thrust 10001 (11 27); rate flag 01. 16 bytes (<BfffHB).
    record = ManualSetpoint.from_host(0.0, 1.0, 0.0, 0.0, rate=True)
    assert record.encode().hex() == "0b" + ZERO + MINUS_ONE + ZERO + "1127" + "01"
    assert manual_thrust_from_percent(100.0) == 60000
    assert manual_thrust_from_percent(50.0) == 35000  # 10001 + 0.5 × 49999 = 35000.5
    with pytest.raises(EncodeError):
        manual_thrust_from_percent(101.0)


def test_notify_setpoint_stop_golden() -> None:
    assert NotifySetpointStop().encode() == b"\x00\x00\x00\x00\x00"
    assert NotifySetpointStop(100).encode() == b"\x00\x64\x00\x00\x00"
    assert to_packet(NotifySetpointStop()).encode()[0] == 0x7D  # port 7 ch 1


def test_full_state_golden() -> None:
    # x 1.0 m = 1000 mm = e8 03; y -0.5 m = -500 = 0xFE0C → 0c fe; z 0.25 m = 250 = fa 00.
    # Identity quaternion: largest index 3 (w), others zero → 3 << 30 = 0xC0000000.
    record = FullStateSetpoint.from_host(
        (1.0, -0.5, 0.25), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0)
    )
    raw = record.encode()
    assert len(raw) == 29
    assert raw.hex() == "06" + "e8030cfefa00" + "00" * 12 + "000000c0" + "00" * 6
    assert record.position == (1.0, -0.5, 0.25)
    assert record.orientation == pytest.approx((0.0, 0.0, 0.0, 1.0))
    # Rates: rad/s → mrad/s; 0.1 rad/s = 100 mrad/s (cflib would send deg/s × 1000).
    spinning = FullStateSetpoint.from_host(
        (0.0,) * 3, (0.0,) * 3, (0.0,) * 3, (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.1)
    )
    assert spinning.angular_rate_mrad_s == (0, 0, 100)
    with pytest.raises(EncodeError):
        FullStateSetpoint.from_host(
            (40.0, 0.0, 0.0), (0.0,) * 3, (0.0,) * 3, (0.0, 0.0, 0.0, 1.0), (0.0,) * 3
        ).encode()  # 40 m does not fit int16 millimetres


def test_cppm_golden() -> None:
    # 1500 µs = 0x05DC, 1000 = 0x03E8, aux 2000 = 0x07D0; header 01 = one aux channel.
    record = CppmSetpoint(1500, 1500, 1500, 1000, (2000,))
    assert record.encode().hex() == "0301dc05dc05dc05e803d007"
    with pytest.raises(EncodeError, match="aux"):
        CppmSetpoint(0, 0, 0, 0, (0,) * 11).encode()
    with pytest.raises(DecodeError, match="reserved"):
        CppmSetpoint.decode(bytes.fromhex("0311dc05dc05dc05e803d007"))


def test_dispatcher_picks_the_record_by_type() -> None:
    assert decode_generic_setpoint(b"\x00") == StopSetpoint()
    legacy = decode_generic_setpoint(bytes.fromhex("01" + ONE + MINUS_ONE + HALF + "000020c1"))
    assert legacy == VelocityWorldSetpoint(1.0, -1.0, 0.5, -10.0, legacy=True)
    with pytest.raises(DecodeError, match="type"):
        decode_generic_setpoint(b"\x0c")
    with pytest.raises(DecodeError, match="expected 17 bytes"):
        decode_generic_setpoint(b"\x07\x00")


vec3_i16 = st.tuples(i16, i16, i16)
setpoints: st.SearchStrategy[GenericSetpoint] = st.one_of(
    st.just(StopSetpoint()),
    st.builds(VelocityWorldSetpoint, f32, f32, f32, f32, st.booleans()),
    st.builds(ZDistanceSetpoint, f32, f32, f32, f32, st.booleans()),
    st.builds(AltHoldSetpoint, f32, f32, f32, f32),
    st.builds(HoverSetpoint, f32, f32, f32, f32, st.booleans()),
    st.builds(PositionSetpoint, f32, f32, f32, f32),
    st.builds(ManualSetpoint, f32, f32, f32, u16, st.booleans()),
    st.builds(FullStateSetpoint, vec3_i16, vec3_i16, vec3_i16, u32, vec3_i16),
    st.builds(CppmSetpoint, u16, u16, u16, u16, st.lists(u16, max_size=10).map(tuple)),
)


@given(setpoints)
def test_generic_setpoint_round_trip(record: GenericSetpoint) -> None:
    raw = record.encode()
    assert len(raw) <= 30
    assert decode_generic_setpoint(raw) == record
    assert type(record).decode(raw) == record


@given(st.builds(Rpyt, f32, f32, f32, u16))
def test_rpyt_round_trip(record: Rpyt) -> None:
    assert Rpyt.decode(record.encode()) == record


@given(u32)
def test_notify_stop_round_trip(remain: int) -> None:
    assert NotifySetpointStop.decode(NotifySetpointStop(remain).encode()).remain_valid_ms == remain
