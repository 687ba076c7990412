"""The simulated firmware's log subsystem, port 5: TOC, block control, periodic data (§7).

The TOC lists the variables the real firmware has under the same names and types (the data
module ``toc_logs``; the deprecated ``sys`` group of older builds is a build option, and a
fitted deck adds its own variables). Block control follows log.c, including its quirks:

- create: EEXIST for an id in use, ENOMEM past 16 blocks; then each entry is appended in turn:
  E2BIG when it would take the values past 26 bytes, ENOMEM past 128 variables in all, ENOENT
  for an unknown variable — and the entries before the failing one **stay** in the block;
- start (period in 10 ms units) and start V2 (ms): ENOENT for an unknown block, period 0 sends
  one sample at once; stop, delete (ENOENT), reset (delete all); anything else ENOEXEC;
- a data packet is ``[block][u24 ms since boot][values]``; each value is read in the variable's
  own type and sent in the entry's fetch type, converted as log.c does (float → int truncates,
  int → float widens, FP16 saturates to ±inf, integers keep their low bytes).

Timing lives with the caller: :meth:`LogService.next_due_ms` says when the next block fires and
:meth:`LogService.fire` builds the packets due then. Pure.
"""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.protocol import (
    LOG_MAX_BLOCKS,
    LOG_MAX_OPS,
    LOG_MAX_VALUES,
    AppendBlock,
    CreateBlock,
    CrtpPacket,
    DeleteBlock,
    Errno,
    LogChannel,
    LogControlCommand,
    LogControlReply,
    LogData,
    LogTocInfo,
    LogType,
    Port,
    ResetLog,
    StopBlock,
    TocCommand,
    TocItem,
    TocItemMissing,
    TocItemRequest,
    decode_log_control_request,
    toc_crc,
)
from swarmctl.sim.firmware.stats import IgnoreReason, Outcome
from swarmctl.sim.firmware.toc_logs import LOG_ROWS

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.sim.firmware.param_table import FirmwareBuild

__all__ = ["LogService", "LogVariable", "convert_log_value", "log_variables"]

_FLOAT = struct.Struct("<f")
_HALF = struct.Struct("<e")
_HALF_MAX = 65504.0
_INT32_MIN, _INT32_MAX = -(2**31), 2**31 - 1
_UNSIGNED = frozenset({LogType.UINT8, LogType.UINT16, LogType.UINT32})


@dataclass(frozen=True, slots=True)
class LogVariable:
    """One log TOC entry."""

    group: str
    name: str
    log_type: LogType

    @property
    def complete_name(self) -> str:
        """``group.name``."""
        return f"{self.group}.{self.name}"


_TYPES = {
    "u8": LogType.UINT8,
    "i8": LogType.INT8,
    "u16": LogType.UINT16,
    "i16": LogType.INT16,
    "u32": LogType.UINT32,
    "i32": LogType.INT32,
    "f": LogType.FLOAT,
}
#: Log variables a fitted deck adds (flowdeck_v1v2.c ``motion``, ``range.zrange``).
DECK_LOG_ROWS = {
    "bcFlow2": "motion.deltaX i16\nmotion.deltaY i16\nmotion.squal u8\nrange.zrange u16"
}
_DEPRECATED_SYS = frozenset({"sys.canfly", "sys.isFlying", "sys.isTumbled"})


def _rows(text: str) -> list[tuple[str, str, LogType]]:
    rows = []
    for line in text.splitlines():
        if line.strip():
            name, kind = line.split()
            group, _, item = name.partition(".")
            rows.append((group, item, _TYPES[kind]))
    return rows


def log_variables(build: FirmwareBuild) -> tuple[LogVariable, ...]:
    """The log TOC in id order (``toc_logs.LOG_ROWS``, then the fitted decks' variables)."""
    table = [
        row
        for row in _rows(LOG_ROWS)
        if build.deprecated_sys_log or f"{row[0]}.{row[1]}" not in _DEPRECATED_SYS
    ]
    for deck in build.decks:
        table += _rows(DECK_LOG_ROWS.get(deck, ""))
    return tuple(LogVariable(group, name, kind) for group, name, kind in table)


def _float32(value: float) -> float:
    if math.isnan(value):
        return value
    try:
        result: float = _FLOAT.unpack(_FLOAT.pack(value))[0]
    except OverflowError:
        return math.copysign(math.inf, value)
    return result


def convert_log_value(value: float, storage: LogType, fetch: LogType) -> bytes:
    """``value`` held as ``storage`` and sent as ``fetch``, converted as log.c does (§7)."""
    if storage is LogType.FLOAT:
        as_float = _float32(value)
        as_int = 0 if math.isnan(as_float) else int(max(min(as_float, _INT32_MAX), _INT32_MIN))
    else:
        bits = 8 * storage.size
        whole = 0 if not math.isfinite(value) else int(value)
        as_int = whole & ((1 << bits) - 1)
        if storage not in _UNSIGNED and as_int >= 1 << (bits - 1):
            as_int -= 1 << bits
        as_float = float(as_int)
    if fetch is LogType.FLOAT:
        return _FLOAT.pack(as_float)
    if fetch is LogType.FP16:
        if not math.isnan(as_float) and abs(as_float) > _HALF_MAX:
            as_float = math.copysign(math.inf, as_float)
        return _HALF.pack(as_float)
    size = fetch.size
    return (as_int & ((1 << (8 * size)) - 1)).to_bytes(size, "little")


@dataclass(slots=True)
class _Entry:
    var_id: int
    fetch: LogType


@dataclass(slots=True)
class _Block:
    ident: int
    entries: list[_Entry]
    period_ms: int | None = None
    next_due_ms: int | None = None

    def size(self) -> int:
        return sum(entry.fetch.size for entry in self.entries)


def _control_reply(command: int, block: int, errno: int) -> CrtpPacket:
    data = bytes((command, block, errno))
    return CrtpPacket(Port.LOG, LogChannel.CONTROL, data, up=False, down=False)


class LogService:
    """Port 5 of one simulated firmware (see the module docstring)."""

    def __init__(self, build: FirmwareBuild) -> None:
        self.variables = log_variables(build)
        self.toc_items = tuple(
            TocItem(ident, int(var.log_type), var.group, var.name)
            for ident, var in enumerate(self.variables)
        )
        self.crc = toc_crc(self.toc_items)
        self._blocks: dict[int, _Block] = {}

    @property
    def block_ids(self) -> tuple[int, ...]:
        """Ids of the blocks that exist, in creation order."""
        return tuple(self._blocks)

    def ops_in_use(self) -> int:
        """Variables held by all blocks (the firmware has 128)."""
        return sum(len(block.entries) for block in self._blocks.values())

    def reset(self) -> None:
        """Delete every block (RESET, a reboot, or the 1 s radio-activity rule)."""
        self._blocks.clear()

    # ----------------------------------------------------------------- requests

    def handle(self, channel: int, data: bytes, now_ms: int) -> tuple[Outcome, list[int]]:
        """Answer one packet; also return blocks to sample right now (period 0 starts).

        Raises:
            DecodeError: for a malformed TOC or control payload (counted by the caller).
        """
        if channel == LogChannel.TOC:
            return self._toc(data), []
        if channel != LogChannel.CONTROL:
            return Outcome.ignore(IgnoreReason.UNKNOWN_CHANNEL), []
        if not data:
            return Outcome.ignore(IgnoreReason.MALFORMED), []
        if data[0] not in {int(c) for c in LogControlCommand}:
            block = data[1] if len(data) > 1 else 0
            return Outcome.of(_control_reply(data[0], block, Errno.ENOEXEC)), []
        request = decode_log_control_request(data)
        once: list[int] = []
        if isinstance(request, ResetLog):
            self.reset()
            return Outcome.answer(LogControlReply(LogControlCommand.RESET, 0, Errno.OK)), once
        if isinstance(request, CreateBlock):
            errno = self._create(request.block_id, request)
        elif isinstance(request, AppendBlock):
            errno = self._append(request.block_id, request)
        elif isinstance(request, DeleteBlock):
            deleted = self._blocks.pop(request.block_id, None)
            errno = Errno.OK if deleted is not None else Errno.ENOENT
        elif isinstance(request, StopBlock):
            errno = self._stop(request.block_id)
        else:  # StartBlock (10 ms units) or StartBlockV2 (ms): both expose ``period_ms``
            period = request.period_ms
            errno = self._start(request.block_id, period, now_ms)
            if errno is Errno.OK and period == 0:
                once.append(request.block_id)
        reply = LogControlReply(LogControlCommand(data[0]), request.block_id, errno)
        return Outcome.answer(reply), once

    def _toc(self, data: bytes) -> Outcome:
        if data[:1] == bytes((TocCommand.GET_INFO_V2,)) and len(data) == 1:
            info = LogTocInfo(len(self.toc_items), self.crc, LOG_MAX_BLOCKS, LOG_MAX_OPS)
            return Outcome.of(CrtpPacket(Port.LOG, LogChannel.TOC, info.encode(), False, False))
        if data[:1] != bytes((TocCommand.GET_ITEM_V2,)):
            return Outcome.ignore(IgnoreReason.UNKNOWN_COMMAND)  # V1 TOC commands are gone
        ident = TocItemRequest.decode(data).ident
        items = self.toc_items
        raw = items[ident].encode() if ident < len(items) else TocItemMissing().encode()
        return Outcome.of(CrtpPacket(Port.LOG, LogChannel.TOC, raw, up=False, down=False))

    def _create(self, ident: int, request: CreateBlock) -> Errno:
        if ident in self._blocks:
            return Errno.EEXIST
        if len(self._blocks) >= LOG_MAX_BLOCKS:
            return Errno.ENOMEM
        self._blocks[ident] = _Block(ident, [])
        return self._append(ident, request)

    def _append(self, ident: int, request: CreateBlock | AppendBlock) -> Errno:
        block = self._blocks.get(ident)
        if block is None:
            return Errno.ENOENT
        for entry in request.entries:
            if block.size() + entry.fetch.size > LOG_MAX_VALUES:
                return Errno.E2BIG
            if self.ops_in_use() >= LOG_MAX_OPS:
                return Errno.ENOMEM
            if entry.var_id >= len(self.variables):
                return Errno.ENOENT
            block.entries.append(_Entry(entry.var_id, entry.fetch))
        return Errno.OK

    def _start(self, ident: int, period_ms: int, now_ms: int) -> Errno:
        block = self._blocks.get(ident)
        if block is None:
            return Errno.ENOENT
        if period_ms > 0:
            block.period_ms = period_ms
            block.next_due_ms = now_ms + period_ms
        return Errno.OK

    def _stop(self, ident: int) -> Errno:
        block = self._blocks.get(ident)
        if block is None:
            return Errno.ENOENT
        block.period_ms = block.next_due_ms = None
        return Errno.OK

    # ------------------------------------------------------------------- timing

    def next_due_ms(self) -> int | None:
        """Milliseconds since boot at which the next running block fires, or None."""
        earliest: int | None = None  # asked for every radio packet: no intermediate list
        for block in self._blocks.values():
            due = block.next_due_ms
            if due is not None and (earliest is None or due < earliest):
                earliest = due
        return earliest

    def due(self, now_ms: int) -> list[int]:
        """Blocks due at or before ``now_ms``; each moves on by its period."""
        fired = []
        for block in self._blocks.values():
            if block.next_due_ms is None or block.period_ms is None:
                continue
            if block.next_due_ms <= now_ms:
                fired.append(block.ident)
                while block.next_due_ms <= now_ms:
                    block.next_due_ms += block.period_ms
        return fired

    def sample(self, ident: int, now_ms: int, read: Callable[[str], float]) -> CrtpPacket:
        """The data packet of block ``ident`` at ``now_ms``; ``read`` gives a variable's value.

        Raises:
            KeyError: for a block that does not exist.
        """
        values = b"".join(
            convert_log_value(
                read(self.variables[entry.var_id].complete_name),
                self.variables[entry.var_id].log_type,
                entry.fetch,
            )
            for entry in self._blocks[ident].entries
        )
        record = LogData(ident, now_ms % (1 << 24), values)
        return CrtpPacket(Port.LOG, LogChannel.DATA, record.encode(), up=False, down=False)
