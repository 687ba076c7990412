"""Cross-check against cflib 0.1.34: its own TOC, param and log code against a SimCrazyflie.

``CflibOverSim`` stands in for ``cflib.crazyflie.Crazyflie`` (the attributes cflib's subsystems
touch): every packet cflib builds goes, safelink-stamped, into the simulated firmware's
``on_unicast``; the link then polls with ``FF`` and hands each downlink packet to cflib's port
callbacks, one at a time, until the vehicle has been quiet for a few polls. No radio, no thread:
cflib's helper threads are never started, their queued requests are sent by hand.
"""

from __future__ import annotations

import itertools
import struct
from collections import deque
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

from cflib.crazyflie.log import Log, LogConfig
from cflib.crazyflie.param import ParamTocElement, _ExtendedTypeFetcher, _ParamUpdater
from cflib.crazyflie.toc import Toc, TocFetcher
from cflib.crtp.crtpstack import CRTPPacket
from cflib.utils.callbacks import Caller

from swarmctl import protocol as p
from tests.protocol.cflib_peer import TocCache
from tests.sim._firmware_host import HostLink, make_vehicle

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.sim.firmware.crazyflie import SimCrazyflie

QUIET_POLLS = 8


class CflibOverSim:
    """Just enough of ``cflib.crazyflie.Crazyflie`` for its subsystems, over a SimCrazyflie."""

    def __init__(self, vehicle: SimCrazyflie) -> None:
        self.host = HostLink(vehicle)
        self.platform = SimpleNamespace(get_protocol_version=lambda: p.CRTP_PROTOCOL_VERSION)
        self.link = True
        self.disconnected = Caller()
        self.connection_requested = Caller()
        self.sent: list[bytes] = []
        self._callbacks: list[tuple[int, Callable[[CRTPPacket], None]]] = []
        self._outbox: deque[bytes] = deque()
        self._pumping = False

    def add_port_callback(self, port: int, callback: Callable[[CRTPPacket], None]) -> None:
        self._callbacks.append((port, callback))

    def remove_port_callback(self, port: int, callback: Callable[[CRTPPacket], None]) -> None:
        self._callbacks.remove((port, callback))

    def send_packet(self, pk: CRTPPacket, expected_reply: Any = (), **_: Any) -> None:
        raw = bytes((pk.header,)) + bytes(pk.data)
        self.sent.append(raw)
        self._outbox.append(raw)
        self.pump()

    def pump(self, polls: int | None = None) -> None:
        """Talk to the vehicle: ``polls`` exchanges, or until it has nothing more to say.

        Streamed log data does not count as "something to say", so a running block does not
        keep a request/reply exchange going forever. Never recursive.
        """
        if self._pumping:
            return
        self._pumping = True
        try:
            quiet = done = 0
            while (done < polls) if polls is not None else (quiet < QUIET_POLLS):
                assert done < 5000, "the vehicle never went quiet"
                raw = self._outbox.popleft() if self._outbox else p.NULL_PACKET
                self.host.exchange(raw)
                done += 1
                replied = False
                while self.host.inbox:
                    reply = self.host.inbox.popleft()
                    replied |= not (reply.port is p.Port.LOG and reply.channel == 2)
                    packet = CRTPPacket(reply.header, reply.data)
                    for port, callback in list(self._callbacks):
                        if port == packet.port:
                            callback(packet)
                busy = replied or raw != p.NULL_PACKET or bool(self._outbox)
                quiet = 0 if busy else quiet + 1
        finally:
            self._pumping = False


def test_cflib_log_toc_download_reads_our_toc() -> None:
    _, vehicle = make_vehicle()
    cf = CflibOverSim(vehicle)
    log = Log(cf)
    done: list[bool] = []
    log.refresh_toc(lambda: done.append(True), TocCache())
    assert done == [True]
    assert cf.sent[0] == p.to_packet(p.ResetLog()).encode()
    for item in vehicle.log.toc_items:
        element = log.toc.get_element_by_complete_name(item.complete_name)
        assert element.ident == item.ident
        assert struct.calcsize(element.pytype) == p.LogType(item.type_byte).size


def _param_toc(cf: CflibOverSim) -> Toc:
    toc = Toc()
    done: list[bool] = []
    fetcher = TocFetcher(
        cf, ParamTocElement, p.Port.PARAM, toc, lambda: done.append(True), TocCache()
    )
    fetcher.start()
    assert done == [True]
    return toc


def test_cflib_param_toc_extended_types_and_reads() -> None:
    _, vehicle = make_vehicle()
    cf = CflibOverSim(vehicle)
    toc = _param_toc(cf)
    for item in vehicle.params.toc_items:
        element = toc.get_element_by_complete_name(item.complete_name)
        assert element.ident == item.ident
        read_only = p.ParamTypeByte.from_byte(item.type_byte).read_only
        assert element.get_readable_access() == ("RO" if read_only else "RW")
    # cflib asks every extended param for its extended type (misc 0x07 at protocol ≥ 11); run
    # its fetcher's queue by hand instead of its thread.
    extended = [e for group in toc.toc.values() for e in group.values() if e.is_extended()]
    assert extended
    fetcher = _ExtendedTypeFetcher(cf, toc)
    finished: list[bool] = []
    fetcher.set_callback(lambda: finished.append(True))
    fetcher.request_extended_types(extended)
    while not finished:
        request = fetcher.request_queue.get_nowait()
        fetcher._req_param = struct.unpack("<H", request.data[1:3])[0]
        cf.send_packet(request)
    assert all(e.is_persistent() for e in extended)
    assert toc.get_element_by_complete_name("pid_rate.roll_kp").is_persistent()
    # Reads decoded by cflib's updater (never started: we deliver its packets ourselves).
    values: dict[str, str] = {}
    updater = _ParamUpdater(cf, True, lambda pk: values.setdefault(*_decode(toc, pk)))
    for name in ("pid_rate.roll_kp", "posCtlPid.thrustBase", "sim.i64", "sim.half"):
        element = toc.get_element_by_complete_name(name)
        request = CRTPPacket()
        request.set_header(p.Port.PARAM, p.ParamChannel.READ)
        request.data = struct.pack("<H", element.ident)
        updater._lock_pattern = bytearray(request.data[:2])
        cf.send_packet(request)
    cf.remove_port_callback(p.Port.PARAM, updater._new_packet_cb)
    assert values == {
        "pid_rate.roll_kp": "250.0",
        "posCtlPid.thrustBase": "36000",
        "sim.i64": str(-(2**40)),
        "sim.half": "0.5",
    }


def _decode(toc: Toc, pk: CRTPPacket) -> tuple[str, str]:
    (ident,) = struct.unpack("<H", pk.data[:2])
    element = toc.get_element_by_id(ident)
    (value,) = struct.unpack(element.pytype, pk.data[2:])  # cflib dropped the status byte
    return f"{element.group}.{element.name}", str(value)


def test_cflib_log_config_streams_data_from_the_sim() -> None:
    _, vehicle = make_vehicle()
    cf = CflibOverSim(vehicle)
    log = Log(cf)
    cf.log = log  # type: ignore[attr-defined]  # LogConfig reaches the Log through cf.log
    log.refresh_toc(lambda: None, TocCache())
    config = LogConfig("state", 20)
    for name in ("stabilizer.roll", "pm.vbatMV", "supervisor.info", "radio.numRxUc"):
        config.add_variable(name)
    log.add_config(config)
    received: list[tuple[int, dict[str, float]]] = []
    config.data_received_cb.add_callback(lambda ts, data, _conf: received.append((ts, data)))
    config.start()
    cf.pump(polls=200)  # 0.5 s at 400 packets per second
    assert config.started
    assert len(received) >= 20
    stamps = [ts for ts, _ in received]
    assert {b - a for a, b in itertools.pairwise(stamps)} == {20}
    _, last = received[-1]
    assert last["pm.vbatMV"] == round(float(vehicle.swarm.vbat[0]) * 1000.0)
    assert int(last["supervisor.info"]) & 0x8  # can fly
    assert last["radio.numRxUc"] > 50
