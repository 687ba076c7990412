"""Full TOC downloads from a SimCrazyflie through our own host-role codecs, safelink on.

The host does what cflib's connect does (crtp.md §8 connect order): link source, protocol
version, log reset + log TOC, memory count, param TOC, then reads every parameter; each reply
is decoded with the protocol core. CRCs must be stable across vehicles and reboots and must
change when the firmware build changes the TOC.
"""

from __future__ import annotations

import pytest

from swarmctl import protocol as p
from swarmctl.sim.firmware.param_table import FirmwareBuild
from swarmctl.sim.firmware.stats import IgnoreReason
from tests.sim._firmware_host import PARAMS, HostLink, make_vehicle, packet


def _download(link: HostLink, port: p.Port, *, log: bool) -> tuple[int, list[p.TocItem]]:
    info_raw = link.request(
        packet(port, 0, p.TocInfoRequest().encode()), port=port, channel=0, prefix=b"\x03"
    ).data
    info = p.LogTocInfo.decode(info_raw) if log else p.ParamTocInfo.decode(info_raw)
    items = []
    for ident in range(info.count):
        raw = link.request(
            packet(port, 0, p.TocItemRequest(ident).encode()),
            port=port,
            channel=0,
            prefix=b"\x02" + ident.to_bytes(2, "little"),
        ).data
        item = p.decode_toc_item_reply(raw)
        assert isinstance(item, p.TocItem)
        items.append(item)
    beyond = link.request(
        packet(port, 0, p.TocItemRequest(info.count).encode()), port=port, channel=0
    ).data
    assert isinstance(p.decode_toc_item_reply(beyond), p.TocItemMissing)
    if log:
        assert isinstance(info, p.LogTocInfo)
        assert (info.max_blocks, info.max_ops) == (16, 128)
    assert info.crc == p.toc_crc(items)
    return info.crc, items


def test_connect_sequence_and_full_toc_download_with_safelink() -> None:
    _, vehicle = make_vehicle()
    link = HostLink(vehicle)
    source = link.request(p.SourceRequest(), port=p.Port.LINK, channel=1)
    assert p.SourceReply.decode(source.data).is_crazyflie
    version = link.request(
        p.VersionRequest(p.VersionCommand.GET_PROTOCOL_VERSION),
        port=p.Port.PLATFORM,
        channel=p.PlatformChannel.VERSION,
    )
    assert p.decode_version_reply(version.data) == p.ProtocolVersionReply(12)
    reset = link.request(p.ResetLog(), port=p.Port.LOG, channel=1)
    assert p.LogControlReply.decode(reset.data).errno == p.Errno.OK
    log_crc, log_items = _download(link, p.Port.LOG, log=True)
    memories = link.request(p.MemoryCountRequest(), port=p.Port.MEMORY, channel=0)
    assert p.MemoryCountReply.decode(memories.data).count == 4  # LED, trajectory, tester, decks
    param_crc, param_items = _download(link, p.Port.PARAM, log=False)
    assert log_crc != param_crc
    assert link.console, "the boot banner arrives once the radio is up"
    assert b"".join(link.console).startswith(b"SYS: ")

    log_names = {item.complete_name: p.LogType(item.type_byte) for item in log_items}
    for name in ("stateEstimate.x", "stateEstimate.vz", "stabilizer.thrust", "gyro.z", "acc.x"):
        assert log_names[name] is p.LogType.FLOAT
    assert log_names["pm.vbatMV"] is p.LogType.UINT16
    assert log_names["pm.state"] is p.LogType.INT8
    assert log_names["supervisor.info"] is p.LogType.UINT16
    assert log_names["radio.numRxUc"] is p.LogType.UINT16
    assert {f"motor.m{n}" for n in range(1, 5)} <= set(log_names)
    assert {"locSrv.x", "locSrv.qw", "radio.rssi", "radio.isConnected"} <= set(log_names)
    assert all(len(i.group) + len(i.name) + 2 <= 26 for i in log_items)

    params = {i.complete_name: p.ParamTypeByte.from_byte(i.type_byte) for i in param_items}
    for axis in ("roll", "pitch", "yaw"):
        for term in ("kp", "ki", "kd", "kff"):
            for group in ("pid_rate", "pid_attitude"):
                kind = params[f"{group}.{axis}_{term}"]
                assert kind.param_type is p.ParamType.FLOAT
                assert kind.extended  # persistent, as on a CF2.1
    assert params["posCtlPid.thrustBase"].param_type is p.ParamType.U16
    assert params["stabilizer.stop"].core
    for name in (
        "velCtlPid.vzKi",
        "stabilizer.estimator",
        "stabilizer.controller",
        "commander.enHighLevel",
        "flightmode.stabModeYaw",
        "supervisor.tmblChckEn",
        "locSrv.extPosStdDev",
        "crtpsrv.echoDelay",
        "kalman.resetEstimation",
        "pm.lowVoltage",
        "hlCommander.groupmask",
    ):
        assert name in params
    read_only = {name for name, kind in params.items() if kind.read_only}
    assert "system.selftestPassed" in read_only
    assert {kind.param_type for kind in params.values()} == set(p.ParamType)

    # Read every parameter, as cflib does after the TOC: each equals its firmware default.
    for item in param_items:
        code = params[item.complete_name].param_type
        reply = link.request(
            p.ParamReadRequest(item.ident),
            port=p.Port.PARAM,
            channel=1,
            prefix=item.ident.to_bytes(2, "little"),
        )
        value = p.ParamReadReply.decode(reply.data).typed_value(code)
        assert value == pytest.approx(vehicle.parameter(item.complete_name), rel=1e-6)
    assert vehicle.parameter("pid_rate.roll_kp") == PARAMS.rate_rp_kp
    assert vehicle.parameter("posCtlPid.thrustBase") == round(PARAMS.thrust_base)
    assert vehicle.statistics().tx_overflows == 0


def test_crc_is_stable_across_vehicles_and_reboots_and_changes_with_the_build() -> None:
    _, first = make_vehicle()
    _, second = make_vehicle()
    assert (first.params.crc, first.log.crc) == (second.params.crc, second.log.crc)
    before = (first.params.crc, first.log.crc)
    first.reboot(1.0)
    assert (first.params.crc, first.log.crc) == before

    _, no_hl = make_vehicle(build=FirmwareBuild(high_level_commander=False))
    assert no_hl.params.crc != first.params.crc
    assert no_hl.log.crc == first.log.crc
    assert all(not i.complete_name.startswith("hlCommander.") for i in no_hl.params.toc_items)
    _, modern = make_vehicle(build=FirmwareBuild(deprecated_sys_log=False))
    assert modern.log.crc != first.log.crc
    assert len(modern.log.toc_items) == len(first.log.toc_items) - 3


def test_the_crc_the_vehicle_reports_over_the_air_follows_its_build() -> None:
    crcs = []
    for build in (FirmwareBuild(), FirmwareBuild(high_level_commander=False)):
        _, vehicle = make_vehicle(build=build)
        link = HostLink(vehicle)
        raw = link.request(
            packet(p.Port.PARAM, 0, p.TocInfoRequest().encode()), port=p.Port.PARAM, channel=0
        ).data
        info = p.ParamTocInfo.decode(raw)
        assert info.count == len(vehicle.params.toc_items)
        crcs.append(info.crc)
    assert crcs[0] != crcs[1]


def test_every_log_variable_can_be_logged() -> None:
    _, vehicle = make_vehicle()
    link = HostLink(vehicle)
    link.settle()
    items = vehicle.log.toc_items
    chunks = [items[start : start + 6] for start in range(0, len(items), 6)]
    sampled = 0
    for first in range(0, len(chunks), p.LOG_MAX_BLOCKS):  # 16 blocks at a time
        batch = chunks[first : first + p.LOG_MAX_BLOCKS]
        for block, chunk in enumerate(batch):
            entries = tuple(
                p.LogBlockEntry(i.ident, p.LogType(i.type_byte), p.LogType.FLOAT) for i in chunk
            )
            reply = link.request(p.CreateBlock(block, entries), port=p.Port.LOG, channel=1)
            assert reply.data[2] == 0
            link.send(p.StartBlock(block, 0))
        link.poll(40)
        logged = [r for r in link.inbox if r.port is p.Port.LOG and r.channel == 2]
        data = [p.LogData.decode(r.data) for r in logged]
        assert sorted(d.block_id for d in data) == list(range(len(batch)))
        sampled += sum(len(chunk) for chunk in batch)
        link.inbox.clear()
        assert link.request(p.ResetLog(), port=p.Port.LOG, channel=1).data[2] == 0
    assert sampled == len(items)
    assert set(vehicle.statistics().ignored) == {IgnoreReason.NULL_PACKET}  # the pings
