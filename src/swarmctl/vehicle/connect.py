"""The connect sequence over a ``VehicleLink``: identify, TOCs (cached by CRC), ready to fly.

What a Crazyflie needs to be flown and watched, in the order cflib asks (crtp.md §8 "connect
order", §9) minus what we do not need up front:

1. the radio link is READY — the scheduler did the safelink handshake (crtp.md §2.5);
2. link source (port 15 ch 1): the peer must say "Bitcraze Crazyflie";
3. protocol version (port 13 ch 1 ``00``): TOC/log/param V2 need ≥ 4 (crtp.md §9);
4. log RESET, so no block left over from an earlier session fires into ours (crtp.md §7);
5. log and param TOC info (count + CRC), then every item not in the ``TocCache``, a few
   requests in flight at a time (each reply comes back two packets later, crtp.md §2.4);
6. READY. Param *values* are not downloaded (cflib reads all of them: hundreds of
   transactions); ``Vehicle.read_param``/``write_param`` fetch or set one when asked.

``VehicleConnection.progress`` is a short text the UI shows (``TOC 40/112``); ``connect_all``
connects the vehicles of a dongle concurrently, so their TOC traffic interleaves on the air.
"""

from __future__ import annotations

import asyncio
import enum
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, EncodeError, ProtocolError
from swarmctl.protocol import (
    CrtpPacket,
    LinkChannel,
    LogChannel,
    LogControlCommand,
    LogControlReply,
    LogTocInfo,
    ParamChannel,
    ParamReadReply,
    ParamReadRequest,
    ParamTocInfo,
    ParamTypeByte,
    ParamWrite,
    PlatformChannel,
    Port,
    ProtocolVersionReply,
    ResetLog,
    SourceReply,
    TocInfoRequest,
    TocItem,
    TocItemRequest,
    VersionCommand,
    VersionRequest,
    to_packet,
)
from swarmctl.radio.streams import reply_to
from swarmctl.vehicle.toc_cache import Toc, TocCache

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping

    from swarmctl.protocol import ParamValue
    from swarmctl.radio.link import VehicleLink

__all__ = ["MIN_PROTOCOL_VERSION", "ConnectStage", "Vehicle", "VehicleConnection", "connect_all"]

#: Protocol version from which the TOC, log and param V2 commands exist (crtp.md §9).
MIN_PROTOCOL_VERSION = 4


class ConnectStage(enum.Enum):
    """Where a connection stands."""

    RADIO = "radio"
    IDENTIFY = "identify"
    TOC = "TOC"
    READY = "ready"
    FAILED = "failed"


class Vehicle:
    """A connected Crazyflie: its link, protocol version and TOCs, and param access."""

    def __init__(
        self, link: VehicleLink, protocol_version: int, log_toc: Toc, param_toc: Toc
    ) -> None:
        """Wrap a link whose connect sequence has completed (``VehicleConnection`` builds it)."""
        self.link = link
        self.name = link.name
        self.protocol_version = protocol_version
        self.log_toc = log_toc
        self.param_toc = param_toc

    def _param(self, complete_name: str) -> tuple[TocItem, ParamTypeByte]:
        item = self.param_toc.find(complete_name)
        return item, ParamTypeByte.from_byte(item.type_byte)

    async def read_param(self, complete_name: str) -> ParamValue:
        """Read one parameter's current value (port 2 ch 1, crtp.md §8).

        Raises:
            EncodeError: for a name the vehicle does not have.
            ProtocolError: when the vehicle answers with an error status.
            RadioTimeout, LinkLost: from the link.
        """
        item, kind = self._param(complete_name)
        ident = item.ident.to_bytes(2, "little")
        request = to_packet(ParamReadRequest(item.ident))
        reply = await self.link.request(request, reply_to(Port.PARAM, ParamChannel.READ, ident))
        try:
            return ParamReadReply.decode(reply.data).typed_value(kind.param_type)
        except DecodeError as exc:
            raise ProtocolError(f"{self.name}: reading {complete_name}: {exc}") from exc

    async def write_param(self, complete_name: str, value: ParamValue) -> None:
        """Set one parameter and wait for the vehicle's echo (port 2 ch 2, crtp.md §8).

        Raises:
            EncodeError: for an unknown name, a read-only param (the firmware would not even
                answer) or a value that does not fit its type.
            ProtocolError: when the echo differs from what was written.
            RadioTimeout, LinkLost: from the link.
        """
        item, kind = self._param(complete_name)
        if kind.read_only:
            raise EncodeError(f"param {complete_name!r} is read-only")
        write = ParamWrite.of(item.ident, kind.param_type, value)
        ident = item.ident.to_bytes(2, "little")
        match = reply_to(Port.PARAM, ParamChannel.WRITE, ident)
        reply = await self.link.request(to_packet(write), match)
        if reply.data[2:] != write.value:
            raise ProtocolError(
                f"{self.name}: writing {complete_name}: expected the echo {write.value.hex()}, "
                f"got {reply.data[2:].hex()}"
            )


class VehicleConnection:
    """One vehicle's connect sequence, with a progress value the UI can show.

    Args:
        link: the vehicle's link (its scheduler must be running).
        cache: where TOCs are cached by CRC (``TocCache(None)`` = nowhere).
        window: TOC item requests in flight at once.
        timeout: seconds to wait for each reply before resending (cflib uses 0.2).
        retries: resends per request before ``RadioTimeout``.
    """

    def __init__(
        self,
        link: VehicleLink,
        cache: TocCache | None = None,
        *,
        window: int = 4,
        timeout: float = 0.2,
        retries: int = 10,
    ) -> None:
        self.link = link
        self.cache = cache or TocCache(None)
        self.window = window
        self.timeout = timeout
        self.retries = retries
        self.stage = ConnectStage.RADIO
        self.error: BaseException | None = None
        self.toc_done = 0
        self.toc_total: int | None = None
        self.vehicle: Vehicle | None = None
        self._finished = asyncio.Event()

    @property
    def progress(self) -> str:
        """``radio``, ``identify``, ``TOC 40/112``, ``ready`` or ``failed: <why>``."""
        if self.stage is ConnectStage.TOC and self.toc_total is not None:
            return f"TOC {self.toc_done}/{self.toc_total}"
        if self.stage is ConnectStage.FAILED:
            return f"failed: {self.error}"
        stage: str = self.stage.value
        return stage

    @property
    def ready(self) -> bool:
        """True once the vehicle is ready to fly."""
        return self.stage is ConnectStage.READY

    async def _ask(self, packet: CrtpPacket, port: Port, channel: int, prefix: bytes) -> bytes:
        match = reply_to(port, channel, prefix)
        reply = await self.link.request(packet, match, timeout=self.timeout, retries=self.retries)
        return reply.data

    async def connect(self) -> Vehicle:
        """Run the sequence (module docstring) and return the ready vehicle.

        Raises:
            ProtocolError: the peer is not a Crazyflie, too old, or answers nonsense.
            RadioTimeout, LinkLost, RadioUnplugged: from the link.
        """
        try:
            vehicle = await self._connect()
        except BaseException as exc:
            self.stage, self.error = ConnectStage.FAILED, exc
            self._finished.set()
            raise
        self.vehicle, self.stage = vehicle, ConnectStage.READY
        self._finished.set()
        return vehicle

    async def wait_ready(self) -> Vehicle:
        """Wait until ``connect`` (run elsewhere) has finished; return the vehicle.

        Raises:
            BaseException: whatever made ``connect`` fail.
        """
        await self._finished.wait()
        if self.vehicle is None:
            assert self.error is not None
            raise self.error
        return self.vehicle

    async def _connect(self) -> Vehicle:
        link = self.link
        await link.wait_ready()
        self.stage = ConnectStage.IDENTIFY
        source_request = CrtpPacket(Port.LINK, LinkChannel.SOURCE, b"\x00")
        version_request = to_packet(VersionRequest(VersionCommand.GET_PROTOCOL_VERSION))
        version_prefix = bytes((VersionCommand.GET_PROTOCOL_VERSION,))
        try:
            answer = await self._ask(source_request, Port.LINK, LinkChannel.SOURCE, b"")
            source = SourceReply.decode(answer)
            if not source.is_crazyflie:
                raise ProtocolError(f"{link.name}: the peer says {source.text!r}, not a Crazyflie")
            answer = await self._ask(
                version_request, Port.PLATFORM, PlatformChannel.VERSION, version_prefix
            )
            version = ProtocolVersionReply.decode(answer).version
        except DecodeError as exc:
            raise ProtocolError(f"{link.name}: not a Crazyflie answer: {exc}") from exc
        if version < MIN_PROTOCOL_VERSION:
            raise ProtocolError(
                f"{link.name}: protocol version {version}; TOC V2 needs {MIN_PROTOCOL_VERSION}+"
            )
        reset = bytes((LogControlCommand.RESET,))
        LogControlReply.decode(
            await self._ask(to_packet(ResetLog()), Port.LOG, LogChannel.CONTROL, reset)
        )
        self.stage = ConnectStage.TOC
        log_toc, param_toc = await self._tocs()
        return Vehicle(link, version, log_toc, param_toc)

    async def _tocs(self) -> tuple[Toc, Toc]:
        info_request = TocInfoRequest().encode()
        try:
            log_info = LogTocInfo.decode(
                await self._ask(CrtpPacket(Port.LOG, LogChannel.TOC, info_request),
                                Port.LOG, LogChannel.TOC, info_request)
            )  # fmt: skip
            param_info = ParamTocInfo.decode(
                await self._ask(CrtpPacket(Port.PARAM, ParamChannel.TOC, info_request),
                                Port.PARAM, ParamChannel.TOC, info_request)
            )  # fmt: skip
        except DecodeError as exc:
            raise ProtocolError(f"{self.link.name}: bad TOC info: {exc}") from exc
        wanted = (("log", Port.LOG, log_info), ("param", Port.PARAM, param_info))
        cached = {kind: self.cache.load(kind, info.crc, info.count) for kind, _, info in wanted}
        self.toc_total = sum(info.count for kind, _, info in wanted if cached[kind] is None)
        tocs: list[Toc] = []
        for kind, port, info in wanted:
            toc = cached[kind]
            if toc is None:
                toc = await self._shared_fetch(kind, port, info.crc, info.count)
            tocs.append(toc)
        return tocs[0], tocs[1]

    async def _shared_fetch(self, kind: str, port: Port, crc: int, count: int) -> Toc:
        """Fetch a TOC, or wait for the download another vehicle already runs of the same one
        (``TocCache.fetching``); fetch it after all when that one fails."""
        fetching = self.cache.fetching
        running = fetching.get((kind, crc))
        if running is not None:
            shared = await asyncio.shield(running)
            if shared is not None and len(shared.items) == count:
                self.toc_done += count
                return shared
        future: asyncio.Future[Toc | None] = asyncio.get_running_loop().create_future()
        fetching[(kind, crc)] = future
        toc = None
        try:
            toc = Toc(kind, crc, await self._fetch(port, count))
            self.cache.store(toc)
        finally:
            future.set_result(toc)
            if fetching.get((kind, crc)) is future:
                del fetching[(kind, crc)]
        return toc

    async def _fetch(self, port: Port, count: int) -> tuple[TocItem, ...]:
        """Fetch items 0..count-1 with ``window`` requests in flight."""
        items: dict[int, TocItem] = {}
        pending = iter(range(count))

        async def worker() -> None:
            for ident in pending:
                key = TocItemRequest(ident).encode()
                data = await self._ask(CrtpPacket(port, 0, key), port, 0, key)
                try:
                    item = TocItem.decode(data)
                except DecodeError as exc:
                    raise ProtocolError(f"{self.link.name}: TOC item {ident}: {exc}") from exc
                items[ident] = item
                self.toc_done += 1

        async with asyncio.TaskGroup() as group:
            for _ in range(max(1, min(self.window, count))):
                group.create_task(worker())
        return tuple(items[ident] for ident in range(count))


async def connect_all(
    links: Iterable[VehicleLink],
    cache: TocCache | None = None,
    *,
    window: int = 4,
    timeout: float = 0.2,  # noqa: ASYNC109 - per request, followed by a resend
    retries: int = 10,
) -> Mapping[str, Vehicle]:
    """Connect several vehicles concurrently; name → ready vehicle.

    Raises:
        ExceptionGroup: with each failed connection's error (the others are cancelled).
    """
    connections = [
        VehicleConnection(link, cache, window=window, timeout=timeout, retries=retries)
        for link in links
    ]
    async with asyncio.TaskGroup() as group:
        tasks = [group.create_task(connection.connect()) for connection in connections]
    return {task.result().name: task.result() for task in tasks}
