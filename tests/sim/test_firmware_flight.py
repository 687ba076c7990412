"""Flying the simulated firmware through real packets: thrust lock, watchdog, reboot, e-stop,
localization, generic setpoints, supervisor and high-level commander (crtp.md §4-§6)."""

from __future__ import annotations

import numpy as np
import pytest

from swarmctl import protocol as p
from swarmctl.sim.air import RadioPipe
from swarmctl.sim.firmware.crazyflie import SimCrazyflie
from swarmctl.sim.firmware.stats import IgnoreReason
from swarmctl.sim.firmware.timeline import FirmwareTimeline
from swarmctl.sim.supervisor import FLYING, LOCKED, WARNING_LEVEL_OUT
from tests.sim._firmware_host import HOVER, PIPE, HostLink, make_vehicle, packet

REBOOT = p.CrtpPacket(p.Port.LINK, 3, b"\xfe\xf0\x01")  # F3 FE F0 01 (crtp.md §2.3)
CLIMB = round(1.25 * HOVER)


def _fly(link: HostLink, thrust: int, seconds: float) -> None:
    end = link.t + seconds
    while link.t < end:
        link.send(p.Rpyt(0.0, 0.0, 0.0, thrust))


def _height(link: HostLink) -> float:
    return float(link.vehicle.swarm.position[0][2])


def test_thrust_lock_holds_until_a_zero_thrust_packet_then_hover_thrust_lifts_off() -> None:
    _, vehicle = make_vehicle()
    link = HostLink(vehicle)
    _fly(link, CLIMB, 0.5)
    assert vehicle.thrust_locked
    assert _height(link) == 0.0
    assert np.all(vehicle.swarm.motor_pwm[0] == 0.0)
    link.send(p.Rpyt(0.0, 0.0, 0.0, 0))
    assert link.vehicle.thrust_locked is False
    _fly(link, CLIMB, 0.6)
    assert _height(link) > 0.1
    assert int(vehicle.swarm.supervisor_state[0]) == FLYING


def test_rpyt_wire_rules_low_thrust_cut_and_cap() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.send(p.Rpyt(0.0, 0.0, 0.0, 0))
    link.send(p.Rpyt(0.0, 0.0, 0.0, 999))
    link.poll(3)
    assert float(swarm.thrust_cmd[0]) == 0.0
    link.send(p.Rpyt(0.0, 0.0, 0.0, 65000))
    link.poll(3)
    assert float(swarm.thrust_cmd[0]) == 60000.0


def test_watchdog_levels_out_after_500_ms_locks_after_2_s_and_a_reboot_recovers() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.send(p.Rpyt(0.0, 0.0, 0.0, 0))
    _fly(link, CLIMB, 0.4)
    link.send(p.Rpyt(5.0, 0.0, 0.0, HOVER))  # last setpoint: a 5° roll at hover thrust
    last = link.t
    link.poll_until(last + 0.45)
    assert int(swarm.supervisor_state[0]) == FLYING
    link.poll_until(last + 0.6)
    assert int(swarm.supervisor_state[0]) == WARNING_LEVEL_OUT
    assert float(swarm.thrust_cmd[0]) == HOVER  # thrust kept while levelling out
    link.poll_until(last + 1.9)
    assert int(swarm.supervisor_state[0]) == WARNING_LEVEL_OUT
    link.poll_until(last + 2.1)
    assert int(swarm.supervisor_state[0]) == LOCKED
    assert np.all(swarm.motor_pwm[0] == 0.0)
    # Locked until reboot: fresh setpoints change nothing while it drops to the floor.
    _fly(link, CLIMB, 2.0)
    assert bool(swarm.locked[0])
    assert _height(link) == 0.0
    link.send(REBOOT)
    link.connect()
    assert not swarm.locked[0]
    assert vehicle.thrust_locked  # a rebooted firmware locks the thrust again
    link.settle(5)
    height = _height(link)
    link.send(p.Rpyt(0.0, 0.0, 0.0, 0))
    _fly(link, CLIMB, 0.5)
    assert int(swarm.supervisor_state[0]) == FLYING
    assert _height(link) > height


def test_emergency_stop_through_the_supervisor_port() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.send(p.Rpyt(0.0, 0.0, 0.0, 0))
    _fly(link, CLIMB, 0.3)
    link.send(p.EmergencyStopRequest())
    assert link.nothing_on(p.Port.SUPERVISOR, 1)  # no reply
    assert bool(swarm.locked[0])
    info = link.request(
        p.InfoQuery(p.SupervisorQuery.GET_STATE_BITFIELD), port=p.Port.SUPERVISOR, channel=0
    )
    assert p.StateBitfieldReply.decode(info.data).info.is_locked
    flag = link.request(p.InfoQuery(p.SupervisorQuery.IS_LOCKED), port=p.Port.SUPERVISOR, channel=0)
    assert p.InfoFlagReply.decode(flag.data) == p.InfoFlagReply(p.SupervisorQuery.IS_LOCKED, True)


def test_emergency_stop_watchdog_once_armed_needs_keepalives() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.send(p.EmergencyStopWatchdog())
    start = link.t
    while link.t < start + 2.0:
        link.send(p.EmergencyStopWatchdog())
        link.poll(20)
    assert not swarm.locked[0]
    link.poll_until(link.t + 1.2)
    assert bool(swarm.locked[0])


def _pair() -> tuple[SimCrazyflie, SimCrazyflie]:
    swarm, first = make_vehicle(n=2)
    other = RadioPipe(PIPE.channel, PIPE.datarate, 0xE7E7E7E70B)
    second = SimCrazyflie(swarm, 1, other, timeline=first.timeline)
    return first, second


def test_broadcast_emergency_stop_reaches_every_vehicle_and_is_never_acked() -> None:
    first, second = _pair()
    for vehicle in (first, second):
        HostLink(vehicle, safelink=False)
    e_stop = p.to_packet(p.LegacyEmergencyStop()).encode()
    first.on_broadcast(e_stop, 0.5)
    second.on_broadcast(e_stop, 0.5)
    assert bool(first.swarm.locked[0])
    assert bool(first.swarm.locked[1])
    assert first.statistics().broadcast_packets == 1


def test_packed_external_positions_are_picked_by_address_low_byte() -> None:
    first, second = _pair()
    items = [
        p.PackedPositionItem.from_host(0x07, (1.0, 2.0, 0.5)),
        p.PackedPositionItem.from_host(0x0B, (-1.0, 0.25, 0.75)),
        p.PackedPositionItem.from_host(0x42, (9.0, 9.0, 9.0)),
    ]
    (packed,) = p.pack_external_positions(items)
    raw = p.to_packet(packed).encode()
    for k in range(1, 6):
        first.on_broadcast(raw, k * 0.01)
        second.on_broadcast(raw, k * 0.01)
    first.timeline.advance(0.1)
    estimate = first.swarm.position_estimate
    assert estimate[0] == pytest.approx((1.0, 2.0, 0.5), abs=0.02)
    assert estimate[1] == pytest.approx((-1.0, 0.25, 0.75), abs=0.02)
    assert first.swarm.log_value(0, "stateEstimate.x") == pytest.approx(1.0, abs=0.02)
    assert first.statistics().broadcast_packets == 5
    assert first.statistics().unicast_packets == 0


def test_position_setpoint_with_extpos_flies_there_and_the_hl_lands() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)

    def mocap_and(setpoint: p.RoutedRecord | None, seconds: float) -> None:
        end = link.t + seconds
        while link.t < end:
            link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
            if setpoint is not None:
                link.send(setpoint)
            else:
                link.poll()

    mocap_and(p.PositionSetpoint(0.2, -0.1, 0.6, 0.0), 4.0)
    assert swarm.position[0] == pytest.approx((0.2, -0.1, 0.6), abs=0.08)
    # Hand over to the high-level commander and land.
    link.send(p.NotifySetpointStop())
    reply = link.request(p.HlLand(0.0, 2.0), port=p.Port.HIGH_LEVEL, channel=0)
    assert p.HighLevelReply.decode(reply.data).errno == p.Errno.OK
    mocap_and(None, 3.0)
    assert float(swarm.position[0][2]) < 0.05
    assert np.all(swarm.motor_pwm[0] == 0.0)  # a finished landing stops the planner


def test_high_level_takeoff_and_go_to() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    reply = link.request(
        p.HlTakeoff(0.5, 2.0, use_current_yaw=True), port=p.Port.HIGH_LEVEL, channel=0
    )
    assert p.HighLevelReply.decode(reply.data) == p.HighLevelReply(0x07, 0, 0, 0)
    end = link.t + 3.0
    while link.t < end:
        link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
    assert float(swarm.position[0][2]) == pytest.approx(0.5, abs=0.08)
    bits = p.SupervisorInfo.from_bitfield(int(vehicle.swarm.log_value(0, "supervisor.info")))
    assert bits.is_flying
    info = link.request(
        p.InfoQuery(p.SupervisorQuery.GET_STATE_BITFIELD), port=p.Port.SUPERVISOR, channel=0
    )
    assert p.StateBitfieldReply.decode(info.data).info.hl_control_active
    link.request(p.HlGoTo(0.3, 0.0, 0.5, 0.0, 2.0), port=p.Port.HIGH_LEVEL, channel=0)
    end = link.t + 3.0
    while link.t < end:
        link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
    assert swarm.position[0] == pytest.approx((0.3, 0.0, 0.5), abs=0.08)
    unknown = link.request(
        packet(p.Port.HIGH_LEVEL, 0, b"\x01\x00"), port=p.Port.HIGH_LEVEL, channel=0
    )
    assert unknown.data == b"\x01\x00\x00" + bytes((p.Errno.ENOEXEC,))
    spiral = p.HlSpiral(1.0, 0.5, 0.5, 0.0, 2.0)
    reply = link.request(spiral, port=p.Port.HIGH_LEVEL, channel=0)
    assert p.HighLevelReply.decode(reply.data).errno == p.Errno.ENOEXEC


def test_hl_commands_are_refused_with_ebusy_while_locked_and_respect_the_group_mask() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    write = p.SetByNameRequest.of("hlCommander.groupmask", p.ParamType.U8, 0b0010)
    link.request(write, port=p.Port.PARAM, channel=3)
    other_group = link.request(
        p.HlTakeoff(0.5, 1.0, group_mask=0b0100), port=p.Port.HIGH_LEVEL, channel=0
    )
    assert p.HighLevelReply.decode(other_group.data).errno == p.Errno.OK
    link.poll(100)
    assert float(swarm.thrust_cmd[0]) == 0.0  # not our group: ignored
    link.send(p.EmergencyStopRequest())
    busy = link.request(p.HlTakeoff(0.5, 1.0), port=p.Port.HIGH_LEVEL, channel=0)
    assert p.HighLevelReply.decode(busy.data).errno == p.Errno.EBUSY


def test_supervisor_arm_and_recover_replies() -> None:
    _, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.poll(30)  # the CF2 arms itself once its checks pass
    arm = link.request(p.ArmRequest(True), port=p.Port.SUPERVISOR, channel=1)
    assert p.ArmReply.decode(arm.data) == p.ArmReply(success=True, armed=True)
    recover = link.request(p.RecoverRequest(), port=p.Port.SUPERVISOR, channel=1)
    assert p.RecoverReply.decode(recover.data) == p.RecoverReply(success=True, recovered=True)
    legacy = link.request(packet(p.Port.PLATFORM, 0, b"\x02"), port=p.Port.PLATFORM, channel=0)
    assert legacy.data == b"\x02\x01\x01"
    disarm = link.request(p.ArmRequest(False), port=p.Port.SUPERVISOR, channel=1)
    assert p.ArmReply.decode(disarm.data) == p.ArmReply(success=True, armed=False)


def test_generic_setpoints_map_onto_the_onboard_modes() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.send(p.VelocityWorldSetpoint(0.0, 0.0, 0.3, 0.0))
    link.poll(200)
    assert float(swarm.position[0][2]) > 0.05  # the onboard velocity loop climbs
    link.send(p.StopSetpoint())
    link.poll(5)
    assert np.all(swarm.motor_pwm[0] == 0.0)
    link.send(p.ManualSetpoint(0.0, 0.0, 0.0, 30000))
    link.poll(5)
    assert float(swarm.thrust_cmd[0]) == 30000.0  # manual: thrust raw, no thrust lock
    before = vehicle.statistics().ignored
    link.send(p.ZDistanceSetpoint(0.0, 0.0, 0.0, 0.5))
    after = vehicle.statistics().ignored
    assert sum(after.values()) == sum(before.values()) + 1


def test_vehicles_of_one_swarm_share_its_timeline() -> None:
    swarm, first = make_vehicle(n=2)
    timeline = first.timeline
    assert isinstance(timeline, FirmwareTimeline)
    second = SimCrazyflie(swarm, 1, PIPE, timeline=timeline)
    second.on_unicast(b"\xff", 0.3)
    assert swarm.t == pytest.approx(0.3)
    assert first.timeline is second.timeline


def test_posset_flight_mode_turns_rpyt_into_a_position_setpoint() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.request(
        p.SetByNameRequest.of("flightmode.posSet", p.ParamType.U8, 1), port=p.Port.PARAM, channel=3
    )
    end = link.t + 3.0
    while link.t < end:  # x = −pitch, y = roll, z = thrust / 1000 (crtp_commander_rpyt.c)
        link.send(p.ExternalPosition(*(float(v) for v in swarm.position[0])))
        link.send(p.Rpyt(0.1, -0.2, 0.0, 500))
    assert swarm.position[0] == pytest.approx((0.2, 0.1, 0.5), abs=0.08)


def test_cppm_emulation_is_a_self_levelling_attitude_setpoint() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.send(p.CppmSetpoint(1500, 1500, 1500, 1500))
    link.poll(5)
    assert float(swarm.thrust_cmd[0]) == pytest.approx(0.5 * 65535.0)
    link.send(p.CppmSetpoint(1500, 1500, 1500, 1500, aux=(1000,)))  # aux 0 low: rate mode
    link.poll(5)
    assert vehicle.statistics().ignored_for(IgnoreReason.UNSUPPORTED) == 1


def test_a_streamed_setpoint_takes_over_from_the_planner_until_notify_stop() -> None:
    swarm, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.request(p.HlTakeoff(0.4, 1.0), port=p.Port.HIGH_LEVEL, channel=0)
    link.poll(40)
    assert float(swarm.thrust_cmd[0]) > 0.0
    link.send(p.Rpyt(0.0, 0.0, 0.0, 0))
    link.send(p.Rpyt(0.0, 0.0, 0.0, 20000))
    link.poll(40)
    assert float(swarm.thrust_cmd[0]) == 20000.0  # the planner stopped, RPYT rules
    link.send(p.NotifySetpointStop())
    link.poll(5)
    assert float(swarm.thrust_cmd[0]) == 0.0  # a stopped planner wants the motors off
