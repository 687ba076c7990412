"""Test-only harness that lets cflib's own classes talk to our codecs, with no radio or thread.

``CapturingCrazyflie`` stands in for ``cflib.crazyflie.Crazyflie``: it records every packet
cflib builds (header byte and data) and, when given a ``TinyVehicle``, answers each request
with replies encoded by *our* vehicle-role codecs, delivered synchronously to cflib's port
callbacks. That checks both directions against the incumbent implementation: cflib's request
bytes against our encoders, and our reply bytes against cflib's decoders.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import TYPE_CHECKING, Any

from cflib.crtp.crtpstack import CRTPPacket
from cflib.utils.callbacks import Caller

from swarmctl import protocol as p

if TYPE_CHECKING:
    from collections.abc import Callable


class CapturingCrazyflie:
    """The attributes of ``cflib.crazyflie.Crazyflie`` that cflib's subsystems touch."""

    def __init__(self, protocol_version: int = 12, vehicle: TinyVehicle | None = None) -> None:
        self.sent: list[tuple[int, bytes]] = []
        self.platform = SimpleNamespace(get_protocol_version=lambda: protocol_version)
        self.link = True
        self.disconnected = Caller()
        self.connection_requested = Caller()
        self._vehicle = vehicle
        self._callbacks: list[tuple[int, Callable[[CRTPPacket], None]]] = []
        self._replies: deque[bytes] = deque()
        self._delivering = False

    def add_port_callback(self, port: int, callback: Callable[[CRTPPacket], None]) -> None:
        self._callbacks.append((port, callback))

    def remove_port_callback(self, port: int, callback: Callable[[CRTPPacket], None]) -> None:
        self._callbacks.remove((port, callback))

    def send_packet(self, pk: CRTPPacket, expected_reply: Any = (), **_: Any) -> None:
        raw = bytes((pk.header,)) + bytes(pk.data)
        self.sent.append((pk.header, bytes(pk.data)))
        if self._vehicle is not None:
            self._replies.extend(self._vehicle.handle(p.CrtpPacket.decode(raw)))
            self.pump()

    def deliver(self, raw: bytes) -> None:
        """Hand one downlink packet (header + data) to cflib's callbacks."""
        self._replies.append(raw)
        self.pump()

    def pump(self) -> None:
        """Deliver queued replies one at a time (no recursion when a callback sends again)."""
        if self._delivering:
            return
        self._delivering = True
        try:
            while self._replies:
                raw = self._replies.popleft()
                packet = CRTPPacket(raw[0], raw[1:])
                for port, callback in list(self._callbacks):
                    if port == packet.port:
                        callback(packet)
        finally:
            self._delivering = False


def _reply(record: Any, port: p.Port, channel: int) -> bytes:
    # Vehicle role: firmware headers carry no link bits (crtp.md §2.1).
    return p.CrtpPacket(port, channel, record.encode(), up=False, down=False).encode()


@dataclass
class TinyVehicle:
    """Just enough of a Crazyflie, built from our vehicle-role codecs, to answer cflib."""

    log_toc: list[p.TocItem] = field(default_factory=list)
    param_toc: list[p.TocItem] = field(default_factory=list)
    param_values: dict[int, bytes] = field(default_factory=dict)
    supervisor: p.SupervisorInfo = field(default_factory=p.SupervisorInfo)
    memories: int = 0
    blocks: dict[int, p.LogBlockLayout] = field(default_factory=dict)

    def handle(self, packet: p.CrtpPacket) -> list[bytes]:
        """Replies to one uplink packet, as the firmware would send them."""
        handlers = {
            p.Port.LINK: self._link,
            p.Port.PLATFORM: self._platform,
            p.Port.LOG: self._log,
            p.Port.PARAM: self._param,
            p.Port.SUPERVISOR: self._supervisor,
            p.Port.MEMORY: self._memory,
        }
        handler = handlers.get(packet.port)
        return handler(packet.channel, packet.data) if handler else []

    def _link(self, channel: int, data: bytes) -> list[bytes]:
        if channel == p.LinkChannel.SOURCE:
            p.SourceRequest.decode(data)
            return [_reply(p.SourceReply(), p.Port.LINK, channel)]
        return []

    def _platform(self, channel: int, data: bytes) -> list[bytes]:
        if channel == p.PlatformChannel.VERSION:
            request = p.VersionRequest.decode(data)
            assert request.command is p.VersionCommand.GET_PROTOCOL_VERSION
            return [_reply(p.ProtocolVersionReply(12), p.Port.PLATFORM, channel)]
        return []

    def _toc(self, items: list[p.TocItem], data: bytes, *, log: bool) -> Any:
        if data[0] == p.TocCommand.GET_INFO_V2:
            p.TocInfoRequest.decode(data)
            crc = p.toc_crc(items)
            return p.LogTocInfo(len(items), crc) if log else p.ParamTocInfo(len(items), crc)
        ident = p.TocItemRequest.decode(data).ident
        return items[ident] if ident < len(items) else p.TocItemMissing()

    def _log(self, channel: int, data: bytes) -> list[bytes]:
        if channel == p.LogChannel.TOC:
            return [_reply(self._toc(self.log_toc, data, log=True), p.Port.LOG, channel)]
        request = p.decode_log_control_request(data)
        errno = p.Errno.OK
        block_id = 0
        if isinstance(request, p.CreateBlock):
            block_id = request.block_id
            errno = p.layout_errno(e.fetch for e in request.entries)
            if errno is p.Errno.OK:
                self.blocks[block_id] = p.LogBlockLayout.from_entries(request.entries)
        elif not isinstance(request, p.ResetLog):
            block_id = request.block_id
        command = p.LogControlCommand(data[0])
        return [_reply(p.LogControlReply(command, block_id, errno), p.Port.LOG, channel)]

    def _param(self, channel: int, data: bytes) -> list[bytes]:
        if channel == p.ParamChannel.TOC:
            return [_reply(self._toc(self.param_toc, data, log=False), p.Port.PARAM, channel)]
        if channel == p.ParamChannel.READ:
            ident = p.ParamReadRequest.decode(data).ident
            value = self.param_values.get(ident)
            if value is None:
                reply = p.ParamReadReply(ident, p.Errno.ENOENT)
            else:
                reply = p.ParamReadReply(ident, p.Errno.OK, value)
            return [_reply(reply, p.Port.PARAM, channel)]
        return []

    def _supervisor(self, channel: int, data: bytes) -> list[bytes]:
        if channel == p.SupervisorChannel.INFO:
            query = p.InfoQuery.decode(data).query
            assert query is p.SupervisorQuery.GET_STATE_BITFIELD
            return [_reply(p.StateBitfieldReply(self.supervisor), p.Port.SUPERVISOR, channel)]
        return []

    def _memory(self, channel: int, data: bytes) -> list[bytes]:
        p.MemoryCountRequest.decode(data)
        return [_reply(p.MemoryCountReply(self.memories), p.Port.MEMORY, channel)]


@dataclass
class TocCache:
    """cflib's TOC cache interface, never hitting, so every fetch goes over the "radio"."""

    inserted: dict[int, Any] = field(default_factory=dict)

    def fetch(self, crc: int) -> None:
        return None

    def insert(self, crc: int, toc: Any) -> None:
        self.inserted[crc] = toc
