"""VRPN's own log-file format ("stream file"), sans-IO: what ``file:`` connections replay.

A VRPN connection with logging on writes, and a ``file:`` connection reads back, this layout
(checked against ``vrpn_Log::saveLogSoFar`` and ``vrpn_File_Connection::read_cookie`` /
``read_entry`` in vrpn_Connection.C and vrpn_FileConnection.C):

* the 24-byte cookie, exactly as on the wire (vrpn.md §3); a reader accepts any major version
  from 04 up to its own;
* then entries back to back, each a 24-byte header of six big-endian 32-bit words — message
  **type**, **sender**, **seconds**, **microseconds**, **payload length**, and a word that is
  always 0 (it once held a pointer) — followed by the payload, **unpadded**.

The ids are those of the side that sent the message, so a log of incoming traffic also holds
that side's sender (−1) and type (−2) descriptions, with the same payloads as on the wire; a
reader resolves ids through them, and a later description of an id replaces the earlier one
(after a reconnect the peer describes everything again, vrpn.md §11).

**Receive times.** VRPN logs only the header time the sender stamped. Our recorder adds one
user message per read, from sender :data:`RECORDER_SENDER` with type :data:`RECEIVED_TYPE`,
both with id :data:`RECORDER_ID` (the last id a side may use, so a peer's own ids never reach
it): its payload (:class:`ReceiveMark`) is the receive time, the connection number and the
transport. Its header time is that of the first message of the read, so VRPN's own replay,
which paces by header time, is not disturbed, and VRPN's tools simply skip a type they have
no handler for. The file thus stays a plain VRPN log.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import Final

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.mocap.codec._payloads import NamePayload
from swarmctl.mocap.codec._wire import (
    COOKIE_SIZE,
    DESCRIPTION_MAX_PAYLOAD,
    MAX_NAMES_PER_SIDE,
    Cookie,
    SystemType,
)

__all__ = [
    "LOG_ENTRY_HEADER_SIZE",
    "LOG_MAX_PAYLOAD",
    "RECEIVED_TYPE",
    "RECORDER_ID",
    "RECORDER_SENDER",
    "LogDecoder",
    "LogEntry",
    "ReceiveMark",
    "Transport",
    "log_preamble",
]

#: type, sender, sec, usec, payload length, unused (always 0) — all big-endian.
_ENTRY_STRUCT: Final = struct.Struct(">iiiiii")
LOG_ENTRY_HEADER_SIZE: Final = _ENTRY_STRUCT.size
#: Largest payload we accept in a log entry; VRPN's own messages stay below 64000 bytes.
LOG_MAX_PAYLOAD: Final = 1 << 20
RECORDER_SENDER: Final = "swarmctl recorder"
RECEIVED_TYPE: Final = "swarmctl received"
#: Sender and type id of the receive marks: the last id of each table (vrpn.md §4).
RECORDER_ID: Final = MAX_NAMES_PER_SIDE - 1
_MARK_STRUCT: Final = struct.Struct(">dII")


class Transport(enum.IntEnum):
    """Which socket a read came from."""

    TCP = 0
    UDP = 1


@dataclass(frozen=True, slots=True)
class LogEntry:
    """One log-file entry: the sender's ids, the header time and the unpadded payload."""

    type_id: int
    sender_id: int
    sec: int
    usec: int
    payload: bytes

    @property
    def timestamp(self) -> float:
        """The header time as Unix-epoch seconds."""
        return self.sec + self.usec * 1e-6

    @property
    def size(self) -> int:
        """Bytes this entry takes in the file."""
        return LOG_ENTRY_HEADER_SIZE + len(self.payload)

    def encode(self) -> bytes:
        """The six header words and the payload (no padding, unlike on the wire).

        Raises:
            ProtocolError: a field does not fit its 32-bit word, or the payload is too large.
        """
        if len(self.payload) > LOG_MAX_PAYLOAD:
            raise ProtocolError(
                f"log entry payload: expected at most {LOG_MAX_PAYLOAD} bytes, "
                f"got {len(self.payload)}"
            )
        try:
            header = _ENTRY_STRUCT.pack(
                self.type_id, self.sender_id, self.sec, self.usec, len(self.payload), 0
            )
        except struct.error as exc:
            raise ProtocolError(f"log entry does not fit 32-bit fields: {self}") from exc
        return header + self.payload

    @classmethod
    def decode(cls, data: bytes) -> LogEntry:
        """Decode exactly one whole entry.

        Raises:
            DecodeError: too short, a bad length word, or bytes left over.
        """
        if len(data) < LOG_ENTRY_HEADER_SIZE:
            raise DecodeError(
                f"log entry: expected at least {LOG_ENTRY_HEADER_SIZE} bytes, got {len(data)}"
            )
        type_id, sender_id, sec, usec, length, _unused = _ENTRY_STRUCT.unpack_from(data, 0)
        _check_length(length, type_id)
        if len(data) != LOG_ENTRY_HEADER_SIZE + length:
            raise DecodeError(
                f"log entry with payload length {length}: expected "
                f"{LOG_ENTRY_HEADER_SIZE + length} bytes, got {len(data)}"
            )
        return cls(type_id, sender_id, sec, usec, bytes(data[LOG_ENTRY_HEADER_SIZE:]))


def _check_length(length: int, type_id: int) -> None:
    """Refuse payload lengths no VRPN writer produces (so a corrupt file cannot make us
    allocate without bound).

    Raises:
        DecodeError: a negative or too large length, or a description above 100 bytes.
    """
    if not 0 <= length <= LOG_MAX_PAYLOAD:
        raise DecodeError(f"log entry payload length: expected 0..{LOG_MAX_PAYLOAD}, got {length}")
    if type_id in (SystemType.SENDER_DESCRIPTION, SystemType.TYPE_DESCRIPTION) and (
        length > DESCRIPTION_MAX_PAYLOAD
    ):
        raise DecodeError(
            f"log description payload: expected at most {DESCRIPTION_MAX_PAYLOAD} bytes, "
            f"got {length}"
        )


@dataclass(frozen=True, slots=True)
class ReceiveMark:
    """Payload of a receive mark: when a read arrived, on which connection and socket.

    ``received_at`` is Unix-epoch seconds on the recording machine's clock; ``connection``
    counts connections from 1 (a reconnect starts the next one).
    """

    received_at: float
    connection: int
    transport: Transport

    def encode(self) -> bytes:
        """f64 receive time, u32 connection, u32 transport (16 bytes, big-endian).

        Raises:
            ProtocolError: the connection number does not fit 32 bits.
        """
        try:
            return _MARK_STRUCT.pack(self.received_at, self.connection, self.transport)
        except struct.error as exc:
            raise ProtocolError(f"receive mark does not fit its fields: {self}") from exc

    @classmethod
    def decode(cls, payload: bytes) -> ReceiveMark:
        """Parse a mark's payload.

        Raises:
            DecodeError: not 16 bytes, or an unknown transport.
        """
        if len(payload) != _MARK_STRUCT.size:
            raise DecodeError(
                f"receive mark: expected {_MARK_STRUCT.size} bytes, got {len(payload)}"
            )
        received_at, connection, transport = _MARK_STRUCT.unpack(payload)
        try:
            kind = Transport(transport)
        except ValueError as exc:
            raise DecodeError(f"receive mark transport: expected 0 or 1, got {transport}") from exc
        return cls(received_at, connection, kind)

    def entry(self, sec: int, usec: int) -> LogEntry:
        """This mark as a log entry with header time ``sec``/``usec``."""
        return LogEntry(RECORDER_ID, RECORDER_ID, sec, usec, self.encode())


def log_preamble(sec: int, usec: int) -> bytes:
    """The start of one of our recordings: the cookie, then the recorder's two descriptions.

    The cookie is our own (07.38, log mode 0: whoever replays the file is not asked to log).
    """
    sender = LogEntry(
        SystemType.SENDER_DESCRIPTION, RECORDER_ID, sec, usec, NamePayload(RECORDER_SENDER).encode()
    )
    kind = LogEntry(
        SystemType.TYPE_DESCRIPTION, RECORDER_ID, sec, usec, NamePayload(RECEIVED_TYPE).encode()
    )
    return Cookie().encode() + sender.encode() + kind.encode()


class LogDecoder:
    """Split a log file's bytes into its cookie and entries, for any split of the input.

    Feed it the file in chunks of any size; each :meth:`feed` returns the entries those bytes
    complete. At the end, :attr:`buffered` says how many bytes of an unfinished entry were
    left: a recording cut short (the recorder was killed mid-write) ends in a partial entry,
    which VRPN's own reader also treats as the end of the file.
    """

    __slots__ = ("_cookie", "_error", "_pending")

    def __init__(self) -> None:
        self._cookie: Cookie | None = None
        self._error: DecodeError | None = None
        self._pending = bytearray()

    @property
    def cookie(self) -> Cookie | None:
        """The file's cookie once read."""
        return self._cookie

    @property
    def buffered(self) -> int:
        """Bytes of an incomplete cookie or entry held back."""
        return len(self._pending)

    def feed(self, data: bytes | bytearray | memoryview) -> list[LogEntry]:
        """Add bytes; return the entries they complete, in file order.

        Raises:
            DecodeError: a bad cookie or entry header; the decoder stays broken after it,
                since the format has no marker to resynchronise on.
        """
        if self._error is not None:
            raise DecodeError(f"VRPN log is broken by an earlier error: {self._error}")
        pending = self._pending
        pending += data
        entries: list[LogEntry] = []
        offset = 0
        try:
            if self._cookie is None:
                if len(pending) < COOKIE_SIZE:
                    return entries
                self._cookie = _file_cookie(bytes(pending[:COOKIE_SIZE]))
                offset = COOKIE_SIZE
            unpack_from = _ENTRY_STRUCT.unpack_from
            end = len(pending)
            while end - offset >= LOG_ENTRY_HEADER_SIZE:
                type_id, sender_id, sec, usec, length, _unused = unpack_from(pending, offset)
                _check_length(length, type_id)
                start = offset + LOG_ENTRY_HEADER_SIZE
                if end - start < length:
                    break
                payload = bytes(pending[start : start + length])
                entries.append(LogEntry(type_id, sender_id, sec, usec, payload))
                offset = start + length
        except DecodeError as exc:
            self._error = exc
            self._pending = bytearray()
            raise
        del pending[:offset]
        return entries


def _file_cookie(raw: bytes) -> Cookie:
    """Check a log file's cookie: the network cookie's rules, any major from 04 to ours.

    Raises:
        DecodeError: not a VRPN cookie, or a major version a VRPN reader would refuse.
    """
    if raw[:11] != b"vrpn: ver. " or raw[13:14] != b".":
        raise DecodeError(f"VRPN log cookie: expected 'vrpn: ver. NN.NN', got {raw[:16]!r}")
    major_text, minor_text = raw[11:13], raw[14:16]
    if not (major_text.isdigit() and minor_text.isdigit()):
        raise DecodeError(f"VRPN log cookie version: expected digits, got {raw[11:16]!r}")
    major = int(major_text)
    if not 4 <= major <= Cookie().major:
        raise DecodeError(f"VRPN log cookie: expected major version 04..07, got {major:02d}")
    log_digit = raw[18:19]
    log_mode = int(log_digit) if log_digit in (b"0", b"1", b"2", b"3") else 0
    return Cookie(major, int(minor_text), log_mode)
