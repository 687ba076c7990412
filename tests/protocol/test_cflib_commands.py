"""Cross-check against cflib 0.1.34: its packet builders must produce exactly our bytes.

cflib's Commander, Localization, Supervisor, HighLevelCommander and PlatformService are driven
with a capturing fake ``cf`` (tests/protocol/cflib_peer.py); each captured (header, data) pair
is compared with the packet our records build for the same values. cflib is a test-only peer;
none of its code is used by swarmctl.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import pytest
from cflib.crazyflie.commander import Commander
from cflib.crazyflie.high_level_commander import HighLevelCommander
from cflib.crazyflie.localization import Localization
from cflib.crazyflie.platformservice import PlatformService
from cflib.crazyflie.supervisor import Supervisor
from cflib.utils.encoding import compress_quaternion as cflib_compress_quaternion
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl import protocol as p
from tests.protocol.cflib_peer import CapturingCrazyflie
from tests.protocol.strategies import f32, u16

if TYPE_CHECKING:
    from swarmctl.model import Vec3

small_f32 = st.floats(-1e6, 1e6, width=32, allow_nan=False)


def _packet(record: p.RoutedRecord) -> tuple[int, bytes]:
    packet = p.to_packet(record)  # host default: link bits 0x0C, as cflib sets them
    return packet.header, packet.data


def _last(cf: CapturingCrazyflie) -> tuple[int, bytes]:
    return cf.sent[-1]


@settings(max_examples=50)
@given(f32, f32, f32, u16)
def test_rpyt_matches_send_setpoint(roll: float, pitch: float, yawrate: float, thrust: int) -> None:
    cf = CapturingCrazyflie()
    Commander(cf).send_setpoint(roll, pitch, yawrate, thrust)
    assert _last(cf) == _packet(p.Rpyt.from_host(roll, pitch, yawrate, thrust))


@settings(max_examples=50)
@given(f32, f32, f32, f32)
def test_float_setpoints_match(a: float, b: float, c: float, d: float) -> None:
    cf = CapturingCrazyflie(protocol_version=12)
    commander = Commander(cf)
    commander.send_velocity_world_setpoint(a, b, c, d)
    assert _last(cf) == _packet(p.VelocityWorldSetpoint.from_host(a, b, c, d))
    commander.send_zdistance_setpoint(a, b, c, d)
    assert _last(cf) == _packet(p.ZDistanceSetpoint.from_host(a, b, c, d))
    commander.send_hover_setpoint(a, b, c, d)
    assert _last(cf) == _packet(p.HoverSetpoint.from_host(a, b, c, d))
    commander.send_position_setpoint(a, b, c, d)
    assert _last(cf) == _packet(p.PositionSetpoint(a, b, c, d))


def test_legacy_setpoints_match_for_old_firmware() -> None:
    cf = CapturingCrazyflie(protocol_version=8)
    commander = Commander(cf)
    with pytest.warns(DeprecationWarning, match="legacy"):
        commander.send_velocity_world_setpoint(1.0, -1.0, 0.5, 10.0)
    assert _last(cf) == _packet(
        p.VelocityWorldSetpoint.from_host(1.0, -1.0, 0.5, 10.0, legacy=True)
    )
    with pytest.warns(DeprecationWarning, match="legacy"):
        commander.send_zdistance_setpoint(1.0, 2.0, 3.0, 0.4)
    assert _last(cf) == _packet(p.ZDistanceSetpoint.from_host(1.0, 2.0, 3.0, 0.4, legacy=True))
    with pytest.warns(DeprecationWarning, match="legacy"):
        commander.send_hover_setpoint(0.1, 0.2, -30.0, 0.4)
    assert _last(cf) == _packet(p.HoverSetpoint.from_host(0.1, 0.2, -30.0, 0.4, legacy=True))


def test_stop_notify_and_manual_match() -> None:
    cf = CapturingCrazyflie()
    commander = Commander(cf)
    commander.send_stop_setpoint()
    assert _last(cf) == _packet(p.StopSetpoint())
    commander.send_notify_setpoint_stop(250)
    assert _last(cf) == _packet(p.NotifySetpointStop(250))
    for percent in (0.0, 12.5, 33.3, 50.0, 99.9, 100.0):
        commander.send_setpoint_manual(5.0, -7.5, 20.0, percent, True)
        assert _last(cf) == _packet(p.ManualSetpoint.from_host(5.0, -7.5, 20.0, percent, True))


eighths = st.integers(-200, 200).map(lambda k: k / 8)  # exact in binary: v × 1000 is an integer
vectors = st.tuples(eighths, eighths, eighths)
ROTATIONS = [
    (0.0, 0.0, 0.0, 1.0),
    (0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)),
    (0.5, 0.5, 0.5, 0.5),
    (1.0, 0.0, 0.0, 0.0),
    (0.0, -0.6, 0.0, 0.8),
]


@settings(max_examples=30)
@given(vectors, vectors, vectors, st.sampled_from(ROTATIONS), vectors)
def test_full_state_matches(
    position: Vec3, velocity: Vec3, acceleration: Vec3, q: p.Quaternion, rates: Vec3
) -> None:
    cf = CapturingCrazyflie()
    # cflib calls the rates deg/s but sends value × 1000 where the firmware reads mrad/s, so the
    # same numbers match our rad/s argument (crtp.md §4.2, "full-state bug").
    Commander(cf).send_full_state_setpoint(position, velocity, acceleration, q, *rates)
    ours = p.FullStateSetpoint.from_host(position, velocity, acceleration, q, rates)
    assert _last(cf) == _packet(ours)


unit = st.floats(-1.0, 1.0, allow_nan=False)


@settings(max_examples=200)
@given(st.tuples(unit, unit, unit, unit).filter(lambda q: sum(c * c for c in q) > 1e-3))
def test_quaternion_compression_matches_cflib(q: p.Quaternion) -> None:
    ours, theirs = p.compress_quaternion(q), int(cflib_compress_quaternion(list(q)))
    # cflib normalises with numpy, so a component sitting exactly on a rounding boundary may
    # land one step away; the index bits, sign bits and every magnitude within 1 must agree.
    assert ours >> 30 == theirs >> 30
    for shift in (0, 10, 20):
        a, b = (ours >> shift) & 0x3FF, (theirs >> shift) & 0x3FF
        assert a >> 9 == b >> 9 or (a & 0x1FF) == (b & 0x1FF) == 0
        assert abs((a & 0x1FF) - (b & 0x1FF)) <= 1


def test_quaternion_compression_exact_on_representative_rotations() -> None:
    for q in ROTATIONS:
        assert p.compress_quaternion(q) == int(cflib_compress_quaternion(list(q)))


@settings(max_examples=50)
@given(small_f32, small_f32, small_f32, small_f32, small_f32, small_f32, small_f32)
def test_localization_matches(
    x: float, y: float, z: float, qx: float, qy: float, qz: float, qw: float
) -> None:
    cf = CapturingCrazyflie()
    localization = Localization(cf)
    localization.send_extpos([x, y, z])
    assert _last(cf) == _packet(p.ExternalPosition(x, y, z))
    localization.send_extpose([x, y, z], [qx, qy, qz, qw])
    assert _last(cf) == _packet(p.ExternalPose(x, y, z, qx, qy, qz, qw))


def test_emergency_stop_paths_match() -> None:
    modern = CapturingCrazyflie(protocol_version=12)
    modern.supervisor = Supervisor(modern)  # type: ignore[attr-defined]
    with pytest.warns(DeprecationWarning, match="deprecated"):
        Localization(modern).send_emergency_stop()
    assert _last(modern) == _packet(p.EmergencyStopRequest())
    with pytest.warns(DeprecationWarning, match="deprecated"):
        Localization(modern).send_emergency_stop_watchdog()
    assert _last(modern) == _packet(p.EmergencyStopWatchdog())
    legacy = CapturingCrazyflie(protocol_version=11)
    with pytest.warns(DeprecationWarning, match="deprecated"):
        Localization(legacy).send_emergency_stop()
    assert _last(legacy) == _packet(p.LegacyEmergencyStop())
    with pytest.warns(DeprecationWarning, match="deprecated"):
        Localization(legacy).send_emergency_stop_watchdog()
    assert _last(legacy) == _packet(p.LegacyEmergencyStopWatchdog())


def test_supervisor_commands_match() -> None:
    cf = CapturingCrazyflie(protocol_version=12)
    supervisor = Supervisor(cf)
    supervisor.send_arming_request(True)
    assert _last(cf) == _packet(p.ArmRequest(True))
    supervisor.send_arming_request(False)
    assert _last(cf) == _packet(p.ArmRequest(False))
    supervisor.send_crash_recovery_request()
    assert _last(cf) == _packet(p.RecoverRequest())
    supervisor.send_emergency_stop()
    assert _last(cf) == _packet(p.EmergencyStopRequest())
    supervisor.send_emergency_stop_watchdog()
    assert _last(cf) == _packet(p.EmergencyStopWatchdog())


def test_legacy_supervisor_falls_back_to_the_platform_port() -> None:
    cf = CapturingCrazyflie(protocol_version=11)
    with pytest.warns(UserWarning, match="protocol version 12"):
        Supervisor(cf).send_arming_request(True)
    assert _last(cf) == _packet(p.PlatformMessage(p.PlatformCommand.REQUEST_ARMING, b"\x01"))
    with pytest.warns(UserWarning, match="protocol version 12"):
        Supervisor(cf).send_crash_recovery_request()
    assert _last(cf) == _packet(p.PlatformMessage(p.PlatformCommand.REQUEST_CRASH_RECOVERY))


def test_platform_commands_match() -> None:
    cf = CapturingCrazyflie()
    platform = PlatformService(cf)
    platform.send_user_notification(True)
    assert _last(cf) == _packet(p.PlatformMessage(p.PlatformCommand.USER_NOTIFICATION, b"\x01"))
    platform.set_continous_wave(False)
    assert _last(cf) == _packet(p.PlatformMessage(p.PlatformCommand.SET_CONT_WAVE, b"\x00"))


def test_high_level_commands_match() -> None:
    cf = CapturingCrazyflie(protocol_version=12)
    hl = HighLevelCommander(cf)
    hl.takeoff(0.5, 2.0)
    assert _last(cf) == _packet(p.HlTakeoff(0.5, 2.0))
    hl.takeoff(0.75, 2.5, group_mask=3, yaw=None)
    assert _last(cf) == _packet(p.HlTakeoff(0.75, 2.5, use_current_yaw=True, group_mask=3))
    hl.land(0.0, 3.0, yaw=1.5)
    assert _last(cf) == _packet(p.HlLand(0.0, 3.0, yaw=1.5))
    hl.stop(group_mask=2)
    assert _last(cf) == _packet(p.HlStop(2))
    hl.go_to(1.0, -2.0, 0.75, 0.25, 4.0, relative=True, linear=True, group_mask=1)
    ours = p.HlGoTo(1.0, -2.0, 0.75, 0.25, 4.0, relative=True, linear=True, group_mask=1)
    assert _last(cf) == _packet(ours)
    hl.spiral(1.5, 0.5, 0.75, 0.25, 3.0, sideways=True, clockwise=True)
    assert _last(cf) == _packet(p.HlSpiral(1.5, 0.5, 0.75, 0.25, 3.0, True, True))
    hl.start_trajectory(7, 1.5, relative_position=True, relative_yaw=True, reversed=True)
    assert _last(cf) == _packet(p.HlStartTrajectory(7, 1.5, True, True, True))
    hl.define_trajectory(7, 0x100, 12, type=1)
    assert _last(cf) == _packet(p.HlDefineTrajectory(7, 0x100, 12, 1))
