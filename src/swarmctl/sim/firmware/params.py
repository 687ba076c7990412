"""The simulated firmware's parameter subsystem, port 2: TOC, read, write, misc (crtp.md §8).

:class:`ParamStore` holds the values as raw little-endian bytes (as the firmware's RAM does)
plus an in-memory "EEPROM" of persistently stored values, which survives reboots.
:class:`ParamService` answers the four channels the way param_logic.c does:

- TOC ``03`` → count + CRC, ``02 u16 id`` → the item or the lone ``02``; the first ``03``
  switches read/write to 16-bit ids ("V2"), before that they use the old 8-bit form;
- read → ``id, 00, value`` (unknown id: ``id, ENOENT``);
- write → the request echoed (unknown id: ``id, ENOENT``; **read-only: no reply at all**);
- misc: set by name (ENOENT / EINVAL / EACCES), persistent store / get-state / clear,
  extended type and default value, in the V2 forms with a status byte and the V1 forms.

Which writes change the vehicle's behaviour is the firmware's business (``sim.firmware``):
:meth:`ParamService.handle` reports the ids it changed. Pure.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError
from swarmctl.protocol import (
    CrtpPacket,
    Errno,
    ParamChannel,
    ParamMiscCommand,
    ParamMiscReply,
    ParamReadReply,
    ParamTocInfo,
    ParamValue,
    Port,
    SetByNameReply,
    TocCommand,
    TocItem,
    TocItemMissing,
    TocItemRequest,
    toc_crc,
)
from swarmctl.sim.firmware.param_table import EXTENDED_PERSISTENT
from swarmctl.sim.firmware.stats import IgnoreReason, Outcome

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.sim.firmware.param_table import ParamSpec

__all__ = ["ParamOutcome", "ParamService", "ParamStore"]

# V1 forms (8-bit ids), still answered by param_logic.c until a client sends GET_INFO_V2.
_V1_GET_ITEM, _V1_GET_INFO = 0x00, 0x01
_V1_INFO = struct.Struct("<BBI")
_V1_ERROR_MARK = 0xFF
_MISC_V1_EXTENDED_TYPE, _MISC_V1_DEFAULT = 0x02, 0x06
_ID = struct.Struct("<H")
_ID_COMMAND = struct.Struct("<BH")
_PERSISTENT_NOT_STORED, _PERSISTENT_STORED = 0, 1

#: Decoded parameter values kept (a few hundred parameters, most never change).
_TYPED_CACHE_SIZE = 1024


class ParamStore:
    """Current values and persistently stored values of one vehicle's parameters."""

    def __init__(self, specs: Sequence[ParamSpec]) -> None:
        self.specs = tuple(specs)
        self._ids = {spec.complete_name: ident for ident, spec in enumerate(self.specs)}
        self.toc_items = tuple(
            TocItem(ident, spec.type_byte, spec.group, spec.name)
            for ident, spec in enumerate(self.specs)
        )
        self.crc = toc_crc(self.toc_items)
        self._defaults = tuple(spec.param_type.pack(spec.default) for spec in self.specs)
        self._stored: dict[int, bytes] = {}
        self._values = list(self._defaults)
        self._typed: dict[tuple[int, bytes], ParamValue] = {}

    def boot(self) -> None:
        """Power-on values: the stored value where there is one, else the default."""
        self._values = [self._stored.get(i, default) for i, default in enumerate(self._defaults)]

    def ident(self, complete_name: str) -> int | None:
        """The TOC id of ``group.name``, or None."""
        return self._ids.get(complete_name)

    def spec(self, ident: int) -> ParamSpec | None:
        """The entry with this id, or None when out of range."""
        return self.specs[ident] if 0 <= ident < len(self.specs) else None

    def raw(self, ident: int) -> bytes:
        """The current value's bytes."""
        return self._values[ident]

    def default_raw(self, ident: int) -> bytes:
        """The firmware default's bytes."""
        return self._defaults[ident]

    def stored_raw(self, ident: int) -> bytes | None:
        """The persistently stored bytes, or None."""
        return self._stored.get(ident)

    def value(self, ident: int) -> ParamValue:
        """The current value, typed."""
        # The commander reads its mode switches for every setpoint packet: decode each
        # distinct (id, bytes) once. Keyed by the bytes themselves, so a write needs no purge.
        raw = self._values[ident]
        key = (ident, raw)
        typed = self._typed.get(key)
        if typed is None:
            if len(self._typed) >= _TYPED_CACHE_SIZE:
                self._typed.clear()
            typed = self._typed[key] = self.specs[ident].param_type.unpack(raw)
        return typed

    def get(self, complete_name: str) -> ParamValue:
        """The current value of ``group.name``.

        Raises:
            KeyError: for a name the TOC does not have.
        """
        return self.value(self._ids[complete_name])

    def set_raw(self, ident: int, raw: bytes) -> bool:
        """Copy a value's bytes in (extra bytes ignored); True when the value changed."""
        size = self.specs[ident].param_type.size
        new = bytes(raw[:size])
        changed = new != self._values[ident]
        self._values[ident] = new
        return changed

    def set(self, complete_name: str, value: ParamValue) -> None:
        """Set from inside the firmware (e.g. ``kalman.resetEstimation`` falls back to 0).

        Raises:
            KeyError: for a name the TOC does not have.
            EncodeError: when the value does not fit the type.
        """
        ident = self._ids[complete_name]
        self._values[ident] = self.specs[ident].param_type.pack(value)

    def store(self, ident: int) -> None:
        """Write the current value to the simulated EEPROM."""
        self._stored[ident] = self._values[ident]

    def clear(self, ident: int) -> None:
        """Forget a stored value."""
        self._stored.pop(ident, None)


@dataclass(frozen=True, slots=True)
class ParamOutcome:
    """A param service outcome plus the ids whose value a host write changed."""

    outcome: Outcome
    changed: tuple[int, ...] = ()


def _reply(channel: int, data: bytes) -> CrtpPacket:
    return CrtpPacket(Port.PARAM, channel, data, up=False, down=False)


class ParamService:
    """Port 2 of one simulated firmware (see the module docstring)."""

    def __init__(self, store: ParamStore) -> None:
        self.store = store
        self._v2 = False

    def reset(self) -> None:
        """Boot: values from EEPROM or defaults, and 8-bit ids until a V2 TOC request."""
        self.store.boot()
        self._v2 = False

    def handle(self, channel: int, data: bytes) -> ParamOutcome:
        """Answer one packet on ``channel``.

        Raises:
            DecodeError: for a payload a codec rejects (the caller counts it as malformed).
        """
        if channel == ParamChannel.TOC:
            return ParamOutcome(self._toc(data))
        if channel == ParamChannel.READ:
            return ParamOutcome(self._read(data))
        if channel == ParamChannel.WRITE:
            return self._write(data)
        return self._misc(data)

    # ------------------------------------------------------------------------- TOC

    def _toc(self, data: bytes) -> Outcome:
        if not data:
            return Outcome.ignore(IgnoreReason.MALFORMED)
        items, command = self.store.toc_items, data[0]
        if command == TocCommand.GET_INFO_V2 and len(data) == 1:
            self._v2 = True
            info = ParamTocInfo(len(items), self.store.crc).encode()
            return Outcome.of(_reply(ParamChannel.TOC, info))
        if command == TocCommand.GET_ITEM_V2:
            ident = TocItemRequest.decode(data).ident
            item = items[ident].encode() if ident < len(items) else TocItemMissing().encode()
            return Outcome.of(_reply(ParamChannel.TOC, item))
        if command == _V1_GET_INFO and len(data) == 1:
            info = _V1_INFO.pack(_V1_GET_INFO, min(len(items), 255), self.store.crc)
            return Outcome.of(_reply(ParamChannel.TOC, info))
        if command == _V1_GET_ITEM and len(data) == 2:
            ident = data[1]
            if ident >= len(items):
                return Outcome.of(_reply(ParamChannel.TOC, bytes((_V1_GET_ITEM,))))
            v2 = items[ident].encode()  # 02 u16 id type names → 00 u8 id type names
            return Outcome.of(_reply(ParamChannel.TOC, bytes((_V1_GET_ITEM, ident)) + v2[3:]))
        return Outcome.ignore(IgnoreReason.UNKNOWN_COMMAND)

    # -------------------------------------------------------------- read / write

    def _id_and_rest(self, data: bytes) -> tuple[int, bytes, bytes]:
        """(id, value bytes, the id as it came) in the current V1/V2 form."""
        if self._v2:
            if len(data) < 2:
                raise DecodeError(f"param V2 request: expected a u16 id, got {len(data)} bytes")
            (ident,) = _ID.unpack(data[:2])
            return ident, data[2:], data[:2]
        if not data:
            raise DecodeError("param V1 request: expected a u8 id, got 0 bytes")
        return data[0], data[1:], data[:1]

    def _missing(self, channel: int, raw_id: bytes) -> CrtpPacket:
        if self._v2:
            return _reply(channel, raw_id + bytes((Errno.ENOENT,)))
        return _reply(channel, bytes((_V1_ERROR_MARK,)) + raw_id + bytes((Errno.ENOENT,)))

    def _read(self, data: bytes) -> Outcome:
        ident, rest, raw_id = self._id_and_rest(data)
        if rest:
            return Outcome.ignore(IgnoreReason.MALFORMED)
        if self.store.spec(ident) is None:
            return Outcome.of(self._missing(ParamChannel.READ, raw_id))
        value = self.store.raw(ident)
        if self._v2:
            return Outcome.answer(ParamReadReply(ident, Errno.OK, value))
        return Outcome.of(_reply(ParamChannel.READ, raw_id + value))

    def _write(self, data: bytes) -> ParamOutcome:
        ident, value, raw_id = self._id_and_rest(data)
        spec = self.store.spec(ident)
        if spec is None:
            return ParamOutcome(Outcome.of(self._missing(ParamChannel.WRITE, raw_id)))
        if spec.read_only:
            return ParamOutcome(Outcome.ignore(IgnoreReason.READ_ONLY))
        if len(value) < spec.param_type.size:
            return ParamOutcome(Outcome.ignore(IgnoreReason.MALFORMED))
        self.store.set_raw(ident, value)
        return ParamOutcome(Outcome.of(_reply(ParamChannel.WRITE, bytes(data))), (ident,))

    # ----------------------------------------------------------------------- misc

    def _misc(self, data: bytes) -> ParamOutcome:
        if not data:
            return ParamOutcome(Outcome.ignore(IgnoreReason.MALFORMED))
        if data[0] == ParamMiscCommand.SET_BY_NAME:
            return self._set_by_name(data)
        if len(data) != _ID_COMMAND.size:
            known = data[0] in {int(c) for c in ParamMiscCommand}
            reason = IgnoreReason.MALFORMED if known else IgnoreReason.UNKNOWN_COMMAND
            return ParamOutcome(Outcome.ignore(reason))
        command, ident = _ID_COMMAND.unpack(data)
        spec = self.store.spec(ident)
        if command in (_MISC_V1_EXTENDED_TYPE, _MISC_V1_DEFAULT):
            return ParamOutcome(self._misc_v1(command, ident, spec, data))
        try:
            misc = ParamMiscCommand(command)
        except ValueError:
            return ParamOutcome(Outcome.ignore(IgnoreReason.UNKNOWN_COMMAND))
        if misc is ParamMiscCommand.VALUE_UPDATED:
            return ParamOutcome(Outcome.ignore(IgnoreReason.UNKNOWN_COMMAND))
        if spec is None:
            return ParamOutcome(Outcome.answer(ParamMiscReply(misc, ident, Errno.ENOENT)))
        return ParamOutcome(Outcome.answer(self._misc_v2(misc, ident, spec)))

    def _misc_v2(self, misc: ParamMiscCommand, ident: int, spec: ParamSpec) -> ParamMiscReply:
        store = self.store
        if misc is ParamMiscCommand.PERSISTENT_STORE:
            store.store(ident)
            return ParamMiscReply(misc, ident, Errno.OK)
        if misc is ParamMiscCommand.PERSISTENT_CLEAR:
            store.clear(ident)
            return ParamMiscReply(misc, ident, Errno.OK)
        if misc is ParamMiscCommand.PERSISTENT_GET_STATE:
            stored = store.stored_raw(ident)
            if stored is None:
                return ParamMiscReply(misc, ident, _PERSISTENT_NOT_STORED, store.default_raw(ident))
            value = store.default_raw(ident) + stored
            return ParamMiscReply(misc, ident, _PERSISTENT_STORED, value)
        if misc is ParamMiscCommand.GET_EXTENDED_TYPE_V2:
            if not spec.persistent:
                return ParamMiscReply(misc, ident, Errno.ENOENT)
            return ParamMiscReply(misc, ident, Errno.OK, bytes((EXTENDED_PERSISTENT,)))
        return ParamMiscReply(misc, ident, Errno.OK, store.default_raw(ident))

    def _misc_v1(self, command: int, ident: int, spec: ParamSpec | None, data: bytes) -> Outcome:
        """The status-less V1 forms: ``02 id ext`` and ``06 id default`` (ENOENT ambiguous)."""
        head = bytes(data[:3])
        if spec is None or (command == _MISC_V1_EXTENDED_TYPE and not spec.persistent):
            return Outcome.of(_reply(ParamChannel.MISC, head + bytes((Errno.ENOENT,))))
        if command == _MISC_V1_EXTENDED_TYPE:
            return Outcome.of(_reply(ParamChannel.MISC, head + bytes((EXTENDED_PERSISTENT,))))
        return Outcome.of(_reply(ParamChannel.MISC, head + self.store.default_raw(ident)))

    def _set_by_name(self, data: bytes) -> ParamOutcome:
        """``00 group\\0 name\\0 type value`` → ``00 group\\0 name\\0 errno`` (crtp.md §8)."""
        body = bytes(data[1:])
        first = body.find(b"\0")
        second = body.find(b"\0", first + 1) if first >= 0 else -1
        if second < 0 or second + 1 >= len(body):
            return ParamOutcome(Outcome.ignore(IgnoreReason.MALFORMED))
        group = body[:first].decode("latin-1")
        name = body[first + 1 : second].decode("latin-1")
        type_code, value = body[second + 1], body[second + 2 :]
        ident = self.store.ident(f"{group}.{name}")
        spec = None if ident is None else self.store.spec(ident)
        changed: tuple[int, ...] = ()
        if ident is None or spec is None:
            errno = Errno.ENOENT
        elif type_code != spec.param_type:
            errno = Errno.EINVAL
        elif spec.read_only:
            errno = Errno.EACCES
        elif len(value) < spec.param_type.size:
            return ParamOutcome(Outcome.ignore(IgnoreReason.MALFORMED))
        else:
            self.store.set_raw(ident, value)
            errno, changed = Errno.OK, (ident,)
        return ParamOutcome(Outcome.answer(SetByNameReply(group, name, errno)), changed)
