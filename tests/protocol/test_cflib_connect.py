"""Cross-check against cflib 0.1.34 in both directions: its connect-time request builders and
its reply decoders against our vehicle-role codecs (crtp.md §7-§9 connect order).

A ``TinyVehicle`` answers with bytes from our encoders; cflib's PlatformService, Log, Param,
Supervisor and Memory classes must then reach the state our records describe, and every request
they send must equal the bytes of our corresponding request record.
"""

from __future__ import annotations

import struct

from cflib.crazyflie.log import Log, LogConfig
from cflib.crazyflie.mem import Memory
from cflib.crazyflie.param import Param, _ParamUpdater
from cflib.crazyflie.platformservice import PlatformService
from cflib.crazyflie.supervisor import Supervisor
from cflib.crtp.crtpstack import CRTPPacket
from hypothesis import given, settings
from hypothesis import strategies as st

from swarmctl import protocol as p
from tests.protocol.cflib_peer import CapturingCrazyflie, TinyVehicle, TocCache
from tests.protocol.strategies import f16, f32

LOG_TOC = [
    p.TocItem(0, p.LogType.FLOAT, "stabilizer", "roll"),
    p.TocItem(1, p.LogType.FLOAT, "stabilizer", "pitch"),
    p.TocItem(2, p.LogType.UINT16, "pm", "vbatMV"),
    p.TocItem(3, p.LogType.INT8, "pm", "state"),
    p.TocItem(4, p.LogType.FP16, "test", "half"),
    p.TocItem(5, p.LogType.UINT32, "test", "big"),
]
PARAM_TOC = [
    p.TocItem(0, p.ParamTypeByte(p.ParamType.FLOAT).to_byte(), "pid_rate", "roll_kp"),
    p.TocItem(1, p.ParamTypeByte(p.ParamType.U8, core=True).to_byte(), "stabilizer", "estimator"),
    p.TocItem(
        2, p.ParamTypeByte(p.ParamType.U16, read_only=True).to_byte(), "posCtlPid", "thrustBase"
    ),
    p.TocItem(3, p.ParamTypeByte(p.ParamType.FP16).to_byte(), "test", "half"),
    p.TocItem(4, p.ParamTypeByte(p.ParamType.I64).to_byte(), "test", "wide"),
]
PARAM_TYPES = [
    p.ParamType.FLOAT,
    p.ParamType.U8,
    p.ParamType.U16,
    p.ParamType.FP16,
    p.ParamType.I64,
]
LOG_CTYPES = {
    p.LogType.UINT8: "uint8_t",
    p.LogType.UINT16: "uint16_t",
    p.LogType.UINT32: "uint32_t",
    p.LogType.INT8: "int8_t",
    p.LogType.INT16: "int16_t",
    p.LogType.INT32: "int32_t",
    p.LogType.FLOAT: "float",
    p.LogType.FP16: "FP16",
}
CFLIB_CTYPES = {
    p.ParamType.FLOAT: "float",
    p.ParamType.U8: "uint8_t",
    p.ParamType.U16: "uint16_t",
    p.ParamType.FP16: "FP16",
    p.ParamType.I64: "int64_t",
}


def _route(record: p.RoutedRecord) -> tuple[int, bytes]:
    packet = p.to_packet(record)
    return packet.header, packet.data


def test_platform_discovery_reaches_protocol_version_12() -> None:
    cf = CapturingCrazyflie(vehicle=TinyVehicle())
    platform = PlatformService(cf)
    done: list[bool] = []
    platform.fetch_platform_informations(lambda: done.append(True))
    assert done == [True]
    assert platform.get_protocol_version() == 12
    # cflib asked the source channel first (header 0xFD), then the version channel.
    assert cf.sent == [
        _route(p.SourceRequest()),
        _route(p.VersionRequest(p.VersionCommand.GET_PROTOCOL_VERSION)),
    ]


def _log_with_toc(cf: CapturingCrazyflie) -> Log:
    log = Log(cf)
    cf.log = log  # type: ignore[attr-defined]  # LogConfig reaches the Log through cf.log
    done: list[bool] = []
    log.refresh_toc(lambda: done.append(True), TocCache())
    assert done == [True]
    return log


def test_log_toc_download_matches_our_records() -> None:
    cf = CapturingCrazyflie(vehicle=TinyVehicle(log_toc=LOG_TOC))
    log = _log_with_toc(cf)
    for item in LOG_TOC:
        element = log.toc.get_element_by_complete_name(item.complete_name)
        assert element.ident == item.ident
        log_type = p.LogType(item.type_byte)
        assert element.ctype == LOG_CTYPES[log_type]
        assert struct.calcsize(element.pytype) == log_type.size
    log_toc = (p.Port.LOG, p.LogChannel.TOC)
    expected = [
        _route(p.ResetLog()),
        (p.CrtpPacket(*log_toc, p.TocInfoRequest().encode()).header, p.TocInfoRequest().encode()),
    ]
    expected += [
        (p.CrtpPacket(*log_toc).header, p.TocItemRequest(n).encode()) for n in range(len(LOG_TOC))
    ]
    assert cf.sent == expected


@settings(max_examples=25, deadline=None)
@given(f32, f32, st.integers(0, 0xFFFF), st.integers(-128, 127), f16, st.integers(0, 2**24 - 1))
def test_log_block_create_start_and_data(
    roll: float, pitch: float, vbat: int, state: int, half: float, timestamp: int
) -> None:
    vehicle = TinyVehicle(log_toc=LOG_TOC)
    cf = CapturingCrazyflie(vehicle=vehicle)
    log = _log_with_toc(cf)
    config = LogConfig("attitude", 100)
    names = ["stabilizer.roll", "stabilizer.pitch", "pm.vbatMV", "pm.state", "test.half"]
    for name in names:
        config.add_variable(name)
    log.add_config(config)
    received: list[tuple[int, dict[str, float]]] = []
    config.data_received_cb.add_callback(lambda ts, data, _conf: received.append((ts, data)))
    cf.sent.clear()
    config.start()
    types = [p.LogType(LOG_TOC[n].type_byte) for n in range(5)]
    entries = tuple(p.LogBlockEntry.of(n, t) for n, t in enumerate(types))
    # cflib sent CREATE_BLOCK_V2, our vehicle said OK, cflib started it at 100 ms = 10 units.
    assert cf.sent == [
        _route(p.CreateBlock(config.id, entries)),
        _route(p.StartBlock(config.id, 10)),
    ]
    assert config.started
    layout = vehicle.blocks[config.id]
    assert layout == p.LogBlockLayout(tuple(types))
    values = [roll, pitch, vbat, state, half]
    cf.deliver(
        p.CrtpPacket(
            p.Port.LOG,
            p.LogChannel.DATA,
            layout.data_packet(config.id, timestamp, values).encode(),
            up=False,
            down=False,
        ).encode()
    )
    assert received == [(timestamp, dict(zip(names, values, strict=True)))]


def test_log_block_limit_and_e2big_reply() -> None:
    toc = [p.TocItem(n, p.LogType.FLOAT, "g", f"v{n}") for n in range(7)]
    vehicle = TinyVehicle(log_toc=toc)
    cf = CapturingCrazyflie(vehicle=vehicle)
    log = _log_with_toc(cf)
    fits = LogConfig("fits", 100)
    for n in range(6):
        fits.add_variable(f"g.v{n}")
    fits.add_variable("g.v6", "uint16_t")  # 6 floats + u16 = 26 bytes: exactly the limit
    log.add_config(fits)
    fits.start()
    assert fits.started
    assert vehicle.blocks[fits.id].size == 26
    # cflib refuses 28 bytes itself, so our E2BIG reply is delivered directly: cflib's errno
    # table must read it as "Block too large".
    other = LogConfig("other", 100)
    other.add_variable("g.v0")
    log.add_config(other)
    errors: list[str] = []
    other.error_cb.add_callback(lambda _conf, message: errors.append(message))
    reply = p.LogControlReply(p.LogControlCommand.CREATE_BLOCK_V2, other.id, p.Errno.E2BIG)
    cf.deliver(p.CrtpPacket(p.Port.LOG, 1, reply.encode(), up=False, down=False).encode())
    assert errors == ["Block too large"]
    assert p.layout_errno([p.LogType.FLOAT] * 7) is p.Errno.E2BIG


def _param_with_toc(cf: CapturingCrazyflie) -> Param:
    param = Param(cf)
    done: list[bool] = []
    param.refresh_toc(lambda: done.append(True), TocCache())
    assert done == [True]
    return param


def test_param_toc_download_decodes_types_and_access() -> None:
    cf = CapturingCrazyflie(vehicle=TinyVehicle(param_toc=PARAM_TOC))
    param = _param_with_toc(cf)
    for item, param_type in zip(PARAM_TOC, PARAM_TYPES, strict=True):
        element = param.toc.get_element_by_complete_name(item.complete_name)
        assert element.ident == item.ident
        assert element.ctype == CFLIB_CTYPES[param_type]
        assert element.pytype == param_type.layout.format
        read_only = p.ParamTypeByte.from_byte(item.type_byte).read_only
        assert element.get_readable_access() == ("RO" if read_only else "RW")
    param_toc = p.CrtpPacket(p.Port.PARAM, p.ParamChannel.TOC).header
    assert cf.sent[0] == (param_toc, p.TocInfoRequest().encode())
    assert cf.sent[1:] == [(param_toc, p.TocItemRequest(n).encode()) for n in range(5)]


@settings(max_examples=25, deadline=None)
@given(f32, st.integers(0, 255), st.integers(0, 0xFFFF), f16, st.integers(-(2**63), 2**63 - 1))
def test_param_read_replies_decode_in_cflib(
    kp: float, estimator: int, thrust: int, half: float, wide: int
) -> None:
    values = [kp, estimator, thrust, half, wide]
    vehicle = TinyVehicle(param_toc=PARAM_TOC)
    cf = CapturingCrazyflie(vehicle=vehicle)
    param = _param_with_toc(cf)
    updater = _ParamUpdater(cf, True, param._param_updated)  # never started: no thread
    for item, param_type, value in zip(PARAM_TOC, PARAM_TYPES, values, strict=True):
        reply = p.ParamReadReply.of(item.ident, param_type, value)
        packet = p.CrtpPacket(
            p.Port.PARAM, p.ParamChannel.READ, reply.encode(), up=False, down=False
        )
        raw = packet.encode()
        updater._lock_pattern = bytearray(raw[1:3])
        updater._new_packet_cb(CRTPPacket(raw[0], raw[1:]))
        assert param.values[item.group][item.name] == str(value)
    cf.remove_port_callback(p.Port.PARAM, updater._new_packet_cb)


def test_param_requests_match_our_records() -> None:
    cf = CapturingCrazyflie(vehicle=TinyVehicle(param_toc=PARAM_TOC))
    param = _param_with_toc(cf)
    param.param_updater = _ParamUpdater(cf, True, param._param_updated)  # never started
    param._initialized.set()
    param.set_value("pid_rate.roll_kp", 250.5)
    write = param.param_updater.request_queue.get_nowait()
    assert (write.header, bytes(write.data)) == _route(p.ParamWrite.of(0, p.ParamType.FLOAT, 250.5))
    param.request_param_update("stabilizer.estimator")
    read = param.param_updater.request_queue.get_nowait()
    assert (read.header, bytes(read.data)) == _route(p.ParamReadRequest(1))
    param.set_value_raw("stabilizer.estimator", p.ParamType.U8, 2)
    assert cf.sent[-1] == _route(p.SetByNameRequest.of("stabilizer.estimator", p.ParamType.U8, 2))
    cf.remove_port_callback(p.Port.PARAM, param.param_updater._new_packet_cb)


def test_supervisor_bitfield_reply_decodes_in_cflib() -> None:
    info = p.SupervisorInfo(can_be_armed=True, can_fly=True, is_flying=True, hl_traj_finished=True)
    cf = CapturingCrazyflie(vehicle=TinyVehicle(supervisor=info))
    supervisor = Supervisor(cf)
    assert supervisor.read_bitfield() == info.bitfield
    assert supervisor.is_flying
    assert supervisor.can_fly
    assert not supervisor.is_locked
    assert supervisor.read_state_list() == [
        "Can be armed",
        "Can fly",
        "Is flying",
        "Finished HL trajectory",
    ]
    assert cf.sent[0] == _route(p.InfoQuery(p.SupervisorQuery.GET_STATE_BITFIELD))


def test_memory_count_zero_finishes_discovery() -> None:
    cf = CapturingCrazyflie(vehicle=TinyVehicle(memories=0))
    done: list[bool] = []
    Memory(cf).refresh(lambda: done.append(True))
    assert done == [True]
    assert cf.sent == [_route(p.MemoryCountRequest())]
