"""Param port 2 of the simulated firmware: every type, the firmware's replies and errnos, and
writes that change the vehicle's behaviour (crtp.md §8)."""

from __future__ import annotations

import struct

import numpy as np
import pytest

from swarmctl import protocol as p
from swarmctl.sim.firmware.stats import IgnoreReason
from tests.sim._firmware_host import HOVER, HostLink, make_vehicle, packet

VALUES = {
    p.ParamType.I8: -100,
    p.ParamType.U8: 200,
    p.ParamType.I16: -30000,
    p.ParamType.U16: 60000,
    p.ParamType.I32: -(2**31),
    p.ParamType.U32: 2**32 - 1,
    p.ParamType.I64: -(2**63),
    p.ParamType.U64: 2**64 - 1,
    p.ParamType.FP16: -0.375,
    p.ParamType.FLOAT: 3.5,
    p.ParamType.DOUBLE: 1e300,
}


def _connected() -> tuple[HostLink, dict[str, int]]:
    _, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.request(packet(p.Port.PARAM, 0, b"\x03"), port=p.Port.PARAM, channel=0)  # V2 ids
    link.settle()
    return link, {item.complete_name: item.ident for item in vehicle.params.toc_items}


def _read(link: HostLink, ident: int) -> p.ParamReadReply:
    prefix = ident.to_bytes(2, "little")
    reply = link.request(p.ParamReadRequest(ident), port=p.Port.PARAM, channel=1, prefix=prefix)
    return p.ParamReadReply.decode(reply.data)


def test_write_and_read_back_every_type() -> None:
    link, ids = _connected()
    names = {
        p.ParamType.I8: "sim.i8",
        p.ParamType.U8: "sim.u8",
        p.ParamType.I16: "sim.i16",
        p.ParamType.U16: "sim.u16",
        p.ParamType.I32: "sim.i32",
        p.ParamType.U32: "sim.u32",
        p.ParamType.I64: "sim.i64",
        p.ParamType.U64: "sim.u64",
        p.ParamType.FP16: "sim.half",
        p.ParamType.FLOAT: "sim.float",
        p.ParamType.DOUBLE: "sim.double",
    }
    for kind, value in VALUES.items():
        ident = ids[names[kind]]
        write = p.ParamWrite.of(ident, kind, value)
        echo = link.request(write, port=p.Port.PARAM, channel=2, prefix=write.encode()[:2])
        assert echo.data == write.encode()  # the firmware echoes the write
        assert _read(link, ident).typed_value(kind) == value
        assert link.vehicle.parameter(names[kind]) == value


def test_read_only_write_gets_no_reply_and_unknown_ids_get_enoent() -> None:
    link, ids = _connected()
    ident = ids["system.selftestPassed"]
    link.send(p.ParamWrite.of(ident, p.ParamType.U8, 0))
    assert link.nothing_on(p.Port.PARAM, 2)
    assert link.vehicle.parameter("system.selftestPassed") == 1
    assert link.vehicle.statistics().ignored_for(IgnoreReason.READ_ONLY) == 1
    missing = len(ids) + 5
    raw_id = missing.to_bytes(2, "little")
    reply = link.request(p.ParamReadRequest(missing), port=p.Port.PARAM, channel=1)
    assert reply.data == raw_id + bytes((p.Errno.ENOENT,))
    write = p.ParamWrite(missing, b"\x01")
    reply = link.request(write, port=p.Port.PARAM, channel=2)
    assert reply.data == raw_id + bytes((p.Errno.ENOENT,))


def test_before_a_v2_toc_request_reads_use_8_bit_ids() -> None:
    _, vehicle = make_vehicle()
    link = HostLink(vehicle)
    ident = vehicle.params.ident("sim.u16")
    assert ident is not None
    assert ident < 256
    reply = link.request(packet(p.Port.PARAM, 1, bytes((ident,))), port=p.Port.PARAM, channel=1)
    assert reply.data == bytes((ident,)) + struct.pack("<H", 1600)
    reply = link.request(packet(p.Port.PARAM, 1, bytes((250,))), port=p.Port.PARAM, channel=1)
    assert reply.data == bytes((0xFF, 250, p.Errno.ENOENT))
    info = link.request(packet(p.Port.PARAM, 0, b"\x01"), port=p.Port.PARAM, channel=0)
    count, crc = struct.unpack("<BI", info.data[1:])
    assert (count, crc) == (len(vehicle.params.toc_items), vehicle.params.crc)


def test_set_by_name_and_its_errnos() -> None:
    link, _ = _connected()

    def set_by_name(name: str, kind: p.ParamType, value: float) -> int:
        request = p.SetByNameRequest.of(name, kind, value)
        reply = link.request(request, port=p.Port.PARAM, channel=3, prefix=b"\x00")
        answer = p.SetByNameReply.decode(reply.data)
        assert f"{answer.group}.{answer.name}" == name
        return answer.errno

    assert set_by_name("pid_rate.yaw_kp", p.ParamType.FLOAT, 100.0) == p.Errno.OK
    assert link.vehicle.parameter("pid_rate.yaw_kp") == 100.0
    assert set_by_name("pid_rate.nope", p.ParamType.FLOAT, 1.0) == p.Errno.ENOENT
    assert set_by_name("pid_rate.yaw_kp", p.ParamType.U8, 1) == p.Errno.EINVAL
    assert set_by_name("system.selftestPassed", p.ParamType.I8, 0) == p.Errno.EACCES
    assert link.vehicle.parameter("system.selftestPassed") == 1


def test_persistence_extended_type_and_default_survive_a_reboot() -> None:
    link, ids = _connected()
    ident = ids["pid_rate.roll_kp"]

    def misc(command: p.ParamMiscCommand, target: int) -> p.ParamMiscReply:
        request = p.ParamMiscRequest(command, target)
        prefix = request.encode()
        reply = link.request(request, port=p.Port.PARAM, channel=3, prefix=prefix)
        return p.ParamMiscReply.decode(reply.data)

    extended = misc(p.ParamMiscCommand.GET_EXTENDED_TYPE_V2, ident)
    assert (extended.status, extended.value) == (0, b"\x01")  # persistent
    plain = misc(p.ParamMiscCommand.GET_EXTENDED_TYPE_V2, ids["sim.u8"])
    assert plain.status == p.Errno.ENOENT
    default = misc(p.ParamMiscCommand.GET_DEFAULT_VALUE_V2, ident)
    assert p.ParamType.FLOAT.unpack(default.value) == 250.0
    link.request(p.ParamWrite.of(ident, p.ParamType.FLOAT, 300.0), port=p.Port.PARAM, channel=2)
    assert misc(p.ParamMiscCommand.PERSISTENT_GET_STATE, ident).status == 0
    assert misc(p.ParamMiscCommand.PERSISTENT_STORE, ident).status == 0
    state = misc(p.ParamMiscCommand.PERSISTENT_GET_STATE, ident)
    assert state.status == 1
    assert struct.unpack("<ff", state.value) == (250.0, 300.0)
    link.request(p.ParamWrite.of(ident, p.ParamType.FLOAT, 123.0), port=p.Port.PARAM, channel=2)
    link.send(p.CrtpPacket(p.Port.LINK, 3, b"\xfe\xf0\x01"))  # F3 FE F0 01: reboot
    assert link.vehicle.parameter("pid_rate.roll_kp") == 300.0  # the stored value, not 123
    assert link.vehicle.parameter("sim.u8") == 8
    assert link.vehicle.statistics().reboots == 1
    link.connect()  # the nRF rebooted too: safelink starts over
    missing = misc(p.ParamMiscCommand.PERSISTENT_STORE, len(ids))
    assert missing.status == p.Errno.ENOENT


def test_stabilizer_stop_e_stops_and_echo_delay_delays_the_echo() -> None:
    link, ids = _connected()
    swarm = link.vehicle.swarm
    link.request(
        p.ParamWrite.of(ids["crtpsrv.echoDelay"], p.ParamType.U16, 100),
        port=p.Port.PARAM,
        channel=2,
    )
    sent_at = link.t
    echo = link.request(p.LinkEcho(b"ping"), port=p.Port.LINK, channel=0)
    assert echo.data == b"ping"
    assert link.t - sent_at >= 0.1
    assert not swarm.locked[0]
    link.request(
        p.ParamWrite.of(ids["stabilizer.stop"], p.ParamType.U8, 1), port=p.Port.PARAM, channel=2
    )
    link.poll(20)
    assert swarm.locked[0]


def _hover_and_step(link: HostLink, roll_deg: float) -> float:
    """Fly a roll step at hover thrust for 0.2 s; return the peak roll rate (deg/s)."""
    swarm = link.vehicle.swarm
    swarm.set_pose(0, (0.0, 0.0, 1.0))
    swarm.spawn_hovering(0)
    peak = 0.0
    end = link.t + 0.2
    while link.t < end:
        link.send(p.Rpyt(roll_deg, 0.0, 0.0, HOVER))
        peak = max(peak, abs(float(swarm.gyro_dps[0][0])))
    return peak


def test_a_gain_write_changes_the_onboard_response() -> None:
    link, ids = _connected()
    link.send(p.Rpyt(0.0, 0.0, 0.0, 0))  # release the thrust lock
    default_peak = _hover_and_step(link, 10.0)
    for name in ("pid_attitude.roll_kp",):
        write = p.ParamWrite.of(ids[name], p.ParamType.FLOAT, 2.0)
        link.request(write, port=p.Port.PARAM, channel=2)
    assert link.vehicle.swarm.vehicle_params(0).att_rp_kp == 2.0
    softer_peak = _hover_and_step(link, 10.0)
    assert softer_peak < 0.6 * default_peak  # a third of the attitude gain: a slower roll
    link.send(p.CrtpPacket(p.Port.LINK, 3, b"\xfe\xf0\x01"))  # reboot: RAM gains are gone
    assert link.vehicle.swarm.vehicle_params(0).att_rp_kp == 6.0


def test_a_negative_gain_is_stored_but_refused_by_the_model() -> None:
    link, ids = _connected()
    write = p.ParamWrite.of(ids["pid_rate.roll_kp"], p.ParamType.FLOAT, -5.0)
    link.request(write, port=p.Port.PARAM, channel=2)
    assert link.vehicle.parameter("pid_rate.roll_kp") == -5.0
    assert link.vehicle.swarm.vehicle_params(0).rate_rp_kp == 250.0
    assert link.vehicle.statistics().ignored_for(IgnoreReason.UNSUPPORTED) == 1


def test_kalman_reset_estimation_forgets_the_position_estimate() -> None:
    link, ids = _connected()
    swarm = link.vehicle.swarm
    for _ in range(5):
        link.send(p.ExternalPosition(0.5, -0.25, 0.0))
    assert swarm.position_estimate[0] == pytest.approx((0.5, -0.25, 0.0), abs=1e-3)
    write = p.ParamWrite.of(ids["kalman.resetEstimation"], p.ParamType.U8, 1)
    link.request(write, port=p.Port.PARAM, channel=2)
    link.poll(2)
    assert swarm.position_estimate[0] == pytest.approx((0.0, 0.0, 0.0))


@pytest.mark.parametrize("name", ["kalman.resetEstimation", "supervisor.infdmp"])
def test_one_shot_flags_fall_back_to_zero(name: str) -> None:
    link, ids = _connected()
    link.request(p.ParamWrite.of(ids[name], p.ParamType.U8, 1), port=p.Port.PARAM, channel=2)
    assert link.vehicle.parameter(name) == 0
    if name == "supervisor.infdmp":
        link.poll(10)
        assert b"State: " in b"".join(link.console)


def test_malformed_param_packets_are_ignored_quietly() -> None:
    link, ids = _connected()
    before = link.vehicle.statistics().ignored_for(IgnoreReason.MALFORMED)
    gain = ids["pid_rate.roll_kp"].to_bytes(2, "little")  # a writable float
    for channel, data in ((1, gain[:1]), (1, gain + b"\x00"), (2, gain), (3, b"\x00ab")):
        link.send(packet(p.Port.PARAM, channel, data))
    link.poll(10)
    assert not link.inbox
    assert link.vehicle.statistics().ignored_for(IgnoreReason.MALFORMED) == before + 4
    assert np.all(link.vehicle.swarm.motor_pwm == 0.0)
    assert ids  # the TOC was there all along
