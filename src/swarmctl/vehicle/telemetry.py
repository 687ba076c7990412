"""Vehicle telemetry: one log block, decoded into a frozen latest-values record.

The block (crtp.md §7) holds the variables the station shows and records — attitude, battery,
supervisor state, thrust — within the firmware's 26-byte limit. Floats whose precision allows it
travel as FP16 (the firmware converts on the fly: storage type in the high nibble, fetch type in
the low one): attitude to about 0.1° and the battery to 2 mV in 2 bytes instead of 4. Each data
packet ``[block][u24 ms][values]`` becomes a ``TelemetrySample`` stamped with the vehicle's own
clock, unwrapped across the 24-bit roll-over every 2^24 ms ≈ 4.66 h, and with the host time it
arrived at.

``open_telemetry(vehicle)`` runs :meth:`Telemetry.run` as a service (it creates and starts the
block, then consumes the data) and stops and deletes the block on exit; ``latest`` never
blocks, ``wait_first_sample()`` does.
"""

from __future__ import annotations

import asyncio
import logging
from contextlib import asynccontextmanager
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, ProtocolError, RadioError, SwarmctlError
from swarmctl.protocol import (
    LOG_TIMESTAMP_MODULO,
    DeleteBlock,
    Errno,
    LogBlockEntry,
    LogBlockLayout,
    LogChannel,
    LogControlCommand,
    LogControlReply,
    LogData,
    LogType,
    Port,
    StartBlock,
    StartBlockV2,
    StopBlock,
    block_packets,
    to_packet,
)
from swarmctl.radio.streams import reply_to
from swarmctl.runtime.service import STATUS_IGNORED, run_service

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable, Mapping, Sequence

    from swarmctl.protocol import LogValue, RoutedRecord
    from swarmctl.runtime.service import ServiceStatus
    from swarmctl.vehicle.connect import Vehicle

_log = logging.getLogger("swarmctl.vehicle")

__all__ = [
    "DEFAULT_VARIABLES",
    "ONBOARD_VARIABLES",
    "Telemetry",
    "TelemetrySample",
    "TimestampUnwrapper",
    "open_telemetry",
]

#: (``group.name``, fetch type or None = as stored): 14 of the 26 bytes.
DEFAULT_VARIABLES: tuple[tuple[str, LogType | None], ...] = (
    ("stabilizer.roll", LogType.FP16),
    ("stabilizer.pitch", LogType.FP16),
    ("stabilizer.yaw", LogType.FP16),
    ("pm.vbat", LogType.FP16),
    ("supervisor.info", None),
    ("stabilizer.thrust", LogType.FLOAT),
)

#: Onboard mode adds the vehicle's own position estimate and its controller's target, as FP16
#: (≈1 mm at 1-2 m, ≈2 mm at 2-4 m): all 26 bytes of the block.
ONBOARD_VARIABLES: tuple[tuple[str, LogType | None], ...] = (
    *DEFAULT_VARIABLES,
    *((f"stateEstimate.{axis}", LogType.FP16) for axis in "xyz"),
    *((f"ctrltarget.{axis}", LogType.FP16) for axis in "xyz"),
)


@dataclass(frozen=True, slots=True)
class TelemetrySample:
    """The latest values of one vehicle's telemetry block."""

    vehicle_time_ms: int
    """Milliseconds since the vehicle booted, unwrapped past the 24-bit roll-over."""
    received_at: float
    """Host clock when the packet arrived."""
    values: Mapping[str, LogValue]
    """Every variable of the block by ``group.name``."""

    def _get(self, name: str) -> float | None:
        value = self.values.get(name)
        return None if value is None else float(value)

    @property
    def roll_deg(self) -> float | None:
        """``stabilizer.roll``."""
        return self._get("stabilizer.roll")

    @property
    def pitch_deg(self) -> float | None:
        """``stabilizer.pitch`` (the firmware's legacy sign, crtp.md §4.1)."""
        return self._get("stabilizer.pitch")

    @property
    def yaw_deg(self) -> float | None:
        """``stabilizer.yaw``."""
        return self._get("stabilizer.yaw")

    @property
    def vbat_v(self) -> float | None:
        """``pm.vbat``."""
        return self._get("pm.vbat")

    @property
    def thrust(self) -> float | None:
        """``stabilizer.thrust``."""
        return self._get("stabilizer.thrust")

    def _vector(self, group: str) -> tuple[float, float, float] | None:
        values = [self._get(f"{group}.{axis}") for axis in "xyz"]
        x, y, z = values
        if x is None or y is None or z is None:
            return None
        return (x, y, z)

    @property
    def estimate(self) -> tuple[float, float, float] | None:
        """``stateEstimate.x/y/z``: where the vehicle thinks it is (None: not logged)."""
        return self._vector("stateEstimate")

    @property
    def target(self) -> tuple[float, float, float] | None:
        """``ctrltarget.x/y/z``: where its own controller aims (None: not logged)."""
        return self._vector("ctrltarget")

    @property
    def supervisor_info(self) -> int | None:
        """``supervisor.info``, the bitfield of crtp.md §4.4."""
        value = self.values.get("supervisor.info")
        return None if value is None else int(value)


class TimestampUnwrapper:
    """Turns the u24 millisecond stamps into a monotonic count (crtp.md §7)."""

    def __init__(self) -> None:
        self._last: int | None = None
        self._total = 0

    def __call__(self, stamp: int) -> int:
        """The unwrapped time of ``stamp`` (each step forward is taken modulo 2^24)."""
        if self._last is None:
            self._total = stamp
        else:
            self._total += (stamp - self._last) % LOG_TIMESTAMP_MODULO
        self._last = stamp
        return self._total


class Telemetry:
    """One telemetry log block of one vehicle (see the module docstring).

    Raises:
        EncodeError: from the constructor for an unknown variable or a block over 26 bytes.
    """

    def __init__(
        self,
        vehicle: Vehicle,
        variables: Sequence[tuple[str, LogType | None]] = DEFAULT_VARIABLES,
        *,
        period_ms: int = 100,
        block_id: int = 1,
        clock: Callable[[], float] | None = None,
    ) -> None:
        self.vehicle = vehicle
        self.period_ms = period_ms
        self.block_id = block_id
        self._clock = clock or asyncio.get_running_loop().time
        entries = []
        for name, fetch in variables:
            stored = LogType(vehicle.log_toc.find(name).type_byte & 0x0F)
            item = vehicle.log_toc.find(name)
            entries.append(LogBlockEntry(item.ident, stored, fetch or stored))
        self.names = tuple(name for name, _ in variables)
        self.entries = tuple(entries)
        self.layout = LogBlockLayout.from_entries(entries)
        self.latest: TelemetrySample | None = None
        self.samples = 0
        self.rejected = 0
        self.error: SwarmctlError | None = None
        self._unwrap = TimestampUnwrapper()
        self._first = asyncio.Event()

    async def _control(self, record: RoutedRecord, command: LogControlCommand) -> int:
        packet = to_packet(record)
        prefix = bytes((command, self.block_id))
        reply = await self.vehicle.link.request(
            packet, reply_to(Port.LOG, LogChannel.CONTROL, prefix)
        )
        try:
            return LogControlReply.decode(reply.data).errno
        except DecodeError as exc:
            raise ProtocolError(f"{self.vehicle.name}: log control reply: {exc}") from exc

    async def start(self) -> None:
        """Create the block (replacing one with the same id) and start it.

        Raises:
            ProtocolError: when the vehicle refuses (the message names the errno).
            RadioTimeout, LinkLost: from the link.
        """
        for attempt in range(2):
            errno = Errno.OK
            for packet in block_packets(self.block_id, self.entries):
                command = LogControlCommand(packet.encode()[0])
                errno = Errno(await self._control(packet, command))
                if errno is not Errno.OK:
                    break
            if errno is Errno.EEXIST and attempt == 0:  # a block of ours from another session
                await self._control(DeleteBlock(self.block_id), LogControlCommand.DELETE_BLOCK)
                continue
            if errno is not Errno.OK:
                raise ProtocolError(
                    f"{self.vehicle.name}: creating log block {self.block_id}: {errno.name}"
                )
            break
        # cflib's command 03 (10 ms units) where it fits, else 08 in milliseconds (crtp.md §7).
        start: RoutedRecord = StartBlockV2(self.block_id, self.period_ms)
        command = LogControlCommand.START_BLOCK_V2
        if self.period_ms % 10 == 0 and self.period_ms // 10 <= 0xFF:
            start = StartBlock(self.block_id, self.period_ms // 10)
            command = LogControlCommand.START_BLOCK
        errno = Errno(await self._control(start, command))
        if errno is not Errno.OK:
            raise ProtocolError(f"{self.vehicle.name}: starting log block: {errno.name}")

    async def stop(self) -> None:
        """Stop and delete the block.

        Raises:
            RadioTimeout, LinkLost: from the link.
        """
        await self._control(StopBlock(self.block_id), LogControlCommand.STOP_BLOCK)
        await self._control(DeleteBlock(self.block_id), LogControlCommand.DELETE_BLOCK)

    def decode(self, data: bytes) -> TelemetrySample | None:
        """Turn one log data payload into a sample (None: another block, or malformed)."""
        try:
            record = LogData.decode(data)
            if record.block_id != self.block_id:
                return None
            values = self.layout.decode_values(record.values)
        except DecodeError:
            self.rejected += 1
            return None
        sample = TelemetrySample(
            self._unwrap(record.timestamp_ms),
            self._clock(),
            MappingProxyType(dict(zip(self.names, values, strict=True))),
        )
        self.latest = sample
        self.samples += 1
        self._first.set()
        return sample

    async def run(self, status: ServiceStatus = STATUS_IGNORED) -> None:
        """Start the block, say ``status.started()``, then consume its data until cancelled.

        The data stream is subscribed before the block starts, so no early packet is missed. A
        closed link (its scheduler ended) ends the loop quietly; ``error`` says why.

        Raises:
            EncodeError, ProtocolError, RadioTimeout, LinkLost: from :meth:`start`.
        """
        with self.vehicle.link.subscribe(Port.LOG, LogChannel.DATA) as stream:
            await self.start()
            status.started()
            try:
                async for packet in stream:
                    self.decode(packet.data)
            except SwarmctlError as exc:
                self.error = exc

    async def wait_first_sample(self) -> TelemetrySample:
        """Wait until a sample has arrived and return the latest."""
        await self._first.wait()
        assert self.latest is not None
        return self.latest


@asynccontextmanager
async def open_telemetry(
    vehicle: Vehicle,
    variables: Sequence[tuple[str, LogType | None]] = DEFAULT_VARIABLES,
    *,
    period_ms: int = 100,
    block_id: int = 1,
) -> AsyncIterator[Telemetry]:
    """``async with open_telemetry(vehicle) as telemetry``: block running, data decoded.

    On exit the block is stopped and deleted when the link is still up (best effort: a failure
    there is logged, not raised). An exception from the body propagates unchanged.

    Raises:
        EncodeError: for an unknown variable or a block over 26 bytes.
        ProtocolError: when the vehicle refuses the block.
    """
    telemetry = Telemetry(vehicle, variables, period_ms=period_ms, block_id=block_id)
    async with run_service(telemetry.run, name=f"{vehicle.name} telemetry"):
        yield telemetry
    if vehicle.link.ready:
        try:
            await telemetry.stop()
        except RadioError as exc:
            _log.warning("%s: could not stop the telemetry block: %s", vehicle.name, exc)
