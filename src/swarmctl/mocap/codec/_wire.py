"""VRPN 07.38 framing records: the cookie, the 24-byte message header and the UDP lob request.

Everything here is pure (bytes in, values out) and symmetric: each record has ``encode()`` and a
``decode()`` classmethod that raises only :class:`~swarmctl.errors.DecodeError`, with the
expected and the actual value in the message. Payload records live in ``codec_payloads``; the
stream and datagram splitters in ``codec_stream``. Section numbers refer to ``vrpn.md``.
"""

from __future__ import annotations

import enum
import struct
from dataclasses import dataclass
from typing import Final

from swarmctl.errors import DecodeError, ProtocolError

__all__ = [
    "ACCELERATION_TYPE",
    "CONNECTION_EVENT_TYPES",
    "CONTROL_SENDER",
    "COOKIE_SIZE",
    "DEFAULT_PORT",
    "DESCRIPTION_MAX_PAYLOAD",
    "HEADER_SIZE",
    "HEADER_STRUCT",
    "MAX_NAMES_PER_SIDE",
    "PING_TYPE",
    "PONG_TYPE",
    "POS_QUAT_TYPE",
    "TCP_MAX_PAYLOAD",
    "TEXT_TYPE",
    "UDP_MAX_DATAGRAM",
    "VELOCITY_TYPE",
    "VRPN_MAJOR",
    "VRPN_MINOR",
    "Cookie",
    "LobRequest",
    "Message",
    "SystemType",
    "padded_size",
    "split_timestamp",
]

#: Default VRPN port, used for both TCP and UDP (vrpn.md §1).
DEFAULT_PORT: Final = 3883
#: Version we speak; the major must match a peer's exactly, the minor may differ (vrpn.md §3).
VRPN_MAJOR: Final = 7
VRPN_MINOR: Final = 38
COOKIE_SIZE: Final = 24
HEADER_SIZE: Final = 24
#: Largest padded payload a TCP receiver accepts before dropping the connection (vrpn.md §4).
TCP_MAX_PAYLOAD: Final = 64000
#: Largest UDP datagram a VRPN sender builds (vrpn.md §4, §8).
UDP_MAX_DATAGRAM: Final = 1472
#: Largest sender/type description payload; a bigger one drops the connection (vrpn.md §4, §6).
DESCRIPTION_MAX_PAYLOAD: Final = 100
#: Most senders or types one side may define (vrpn.md §4).
MAX_NAMES_PER_SIDE: Final = 2000

#: The sender every VRPN connection pre-registers as id 0 (vrpn.md §7).
CONTROL_SENDER: Final = "VRPN Control"
#: The four connection-event types every connection pre-registers as ids 0–3 (vrpn.md §7, §10).
CONNECTION_EVENT_TYPES: Final = (
    "VRPN_Connection_Got_First_Connection",
    "VRPN_Connection_Got_Connection",
    "VRPN_Connection_Dropped_Connection",
    "VRPN_Connection_Dropped_Last_Connection",
)
#: Type names of the messages we decode (vrpn.md §9, §10).
POS_QUAT_TYPE: Final = "vrpn_Tracker Pos_Quat"
VELOCITY_TYPE: Final = "vrpn_Tracker Velocity"
ACCELERATION_TYPE: Final = "vrpn_Tracker Acceleration"
PING_TYPE: Final = "vrpn_Base ping_message"
PONG_TYPE: Final = "vrpn_Base pong_message"
TEXT_TYPE: Final = "vrpn_Base text_message"

_COOKIE_PREFIX: Final = b"vrpn: ver. "
#: The message header: length, sec, usec, sender, type, sequence — all big-endian (§4).
HEADER_STRUCT = struct.Struct(">IiiiiI")


class SystemType(enum.IntEnum):
    """Negative message types with a fixed meaning (vrpn.md §6)."""

    SENDER_DESCRIPTION = -1
    TYPE_DESCRIPTION = -2
    UDP_DESCRIPTION = -3
    LOG_DESCRIPTION = -4
    DISCONNECT = -5


def padded_size(payload_length: int) -> int:
    """Round a payload length up to the 8-byte boundary VRPN pads every payload to (vrpn.md §4)."""
    return (payload_length + 7) & ~7


def split_timestamp(now: float) -> tuple[int, int]:
    """Split Unix-epoch seconds into the (sec, usec) pair of a VRPN header (vrpn.md §4).

    Rounds to the nearest microsecond so that ``sec + usec / 1e6`` gives ``now`` back as closely
    as a double allows.
    """
    sec, usec = divmod(round(now * 1_000_000), 1_000_000)
    return int(sec), int(usec)


@dataclass(frozen=True, slots=True)
class Cookie:
    """The 24-byte magic cookie both sides write first on the TCP stream (vrpn.md §3).

    ``Cookie()`` is our own cookie: version 07.38, log mode 0 (we never ask the peer to log).
    Decoding accepts any 07.xx cookie; compare :attr:`minor` with :data:`VRPN_MINOR` (or read
    :attr:`same_minor`) to report a different minor version, as the real library does.
    """

    major: int = VRPN_MAJOR
    minor: int = VRPN_MINOR
    log_mode: int = 0

    @property
    def same_minor(self) -> bool:
        """Whether the peer runs exactly our minor version."""
        return self.minor == VRPN_MINOR

    @property
    def version(self) -> str:
        """The version as VRPN prints it, e.g. ``07.38``."""
        return f"{self.major:02d}.{self.minor:02d}"

    def encode(self) -> bytes:
        """The 24 cookie bytes: magic, two spaces, the log-mode digit, five NULs.

        Raises:
            ProtocolError: a version part is outside 0–99 or the log mode outside 0–3.
        """
        if not (0 <= self.major <= 99 and 0 <= self.minor <= 99):
            raise ProtocolError(f"cookie version: expected two 2-digit parts, got {self.version}")
        if not 0 <= self.log_mode <= 3:
            raise ProtocolError(f"cookie log mode: expected 0..3, got {self.log_mode}")
        text = f"vrpn: ver. {self.major:02d}.{self.minor:02d}  {self.log_mode}"
        return text.encode("ascii") + b"\0" * 5

    @classmethod
    def decode(cls, data: bytes) -> Cookie:
        """Check a peer's cookie the way the real library does (vrpn.md §3).

        The magic up to the last ``.`` must match (so the major version must be 07); the minor is
        any two digits; byte 18 is the log-mode digit 0–3. The spaces and the NUL tail are not
        checked, because the real receiver does not check them either.

        Raises:
            DecodeError: wrong length, wrong magic, another major version or a bad log digit.
        """
        if len(data) != COOKIE_SIZE:
            raise DecodeError(f"cookie: expected {COOKIE_SIZE} bytes, got {len(data)}")
        data = bytes(data)
        if data[: len(_COOKIE_PREFIX)] != _COOKIE_PREFIX:
            raise DecodeError(f"cookie magic: expected {_COOKIE_PREFIX!r}, got {data[:11]!r}")
        major_text, dot, minor_text = data[11:13], data[13:14], data[14:16]
        expected_major = f"{VRPN_MAJOR:02d}".encode()
        if major_text != expected_major or dot != b".":
            raise DecodeError(
                f"cookie version: expected major {expected_major.decode()}., got {data[11:16]!r}"
            )
        if not (minor_text.isdigit() and len(minor_text) == 2):
            raise DecodeError(f"cookie minor version: expected two digits, got {minor_text!r}")
        log_digit = data[18:19]
        if log_digit not in (b"0", b"1", b"2", b"3"):
            raise DecodeError(f"cookie log mode: expected digit 0..3, got {log_digit!r}")
        return cls(VRPN_MAJOR, int(minor_text), int(log_digit))


@dataclass(frozen=True, slots=True)
class Message:
    """One framed VRPN message: the 24-byte big-endian header and its unpadded payload (§4).

    ``sender_id`` and ``type_id`` are the *transmitting* side's own ids (vrpn.md §7); for system
    messages (``type_id < 0``) ``sender_id`` is a parameter instead (the defined id, or the UDP
    port). ``sequence`` is the per-endpoint, per-transport counter; receivers ignore it. On the
    wire the payload is padded to 8 bytes with undefined content, so decoding never looks at the
    padding and encoding writes zeros.
    """

    sec: int
    usec: int
    sender_id: int
    type_id: int
    sequence: int
    payload: bytes

    @property
    def length(self) -> int:
        """The header's length field: 24 plus the *unpadded* payload length."""
        return HEADER_SIZE + len(self.payload)

    @property
    def wire_size(self) -> int:
        """Bytes this message takes on the wire, padding included."""
        return HEADER_SIZE + padded_size(len(self.payload))

    @property
    def timestamp(self) -> float:
        """The header time as Unix-epoch seconds."""
        return self.sec + self.usec * 1e-6

    def encode(self) -> bytes:
        """The header, the payload and zero padding up to the next multiple of 8.

        Raises:
            ProtocolError: a header field does not fit its 32-bit slot.
        """
        try:
            header = HEADER_STRUCT.pack(
                self.length, self.sec, self.usec, self.sender_id, self.type_id, self.sequence
            )
        except struct.error as exc:
            raise ProtocolError(f"message header does not fit 32-bit fields: {self}") from exc
        return header + self.payload + bytes(padded_size(len(self.payload)) - len(self.payload))

    @classmethod
    def decode(cls, data: bytes) -> Message:
        """Decode exactly one whole message (header, payload and padding).

        Raises:
            DecodeError: too short, a length field below 24, or a size that does not match.
        """
        if len(data) < HEADER_SIZE:
            raise DecodeError(f"message: expected at least {HEADER_SIZE} bytes, got {len(data)}")
        length, sec, usec, sender_id, type_id, sequence = HEADER_STRUCT.unpack_from(data, 0)
        if length < HEADER_SIZE:
            raise DecodeError(f"message length field: expected >= {HEADER_SIZE}, got {length}")
        expected = HEADER_SIZE + padded_size(length - HEADER_SIZE)
        if len(data) != expected:
            raise DecodeError(
                f"message of length {length}: expected {expected} bytes on the "
                f"wire, got {len(data)}"
            )
        payload = bytes(data[HEADER_SIZE:length])
        return cls(sec, usec, sender_id, type_id, sequence, payload)


@dataclass(frozen=True, slots=True)
class LobRequest:
    """The UDP datagram a lob-mode client sends to ask the server to connect back (vrpn.md §2.1).

    On the wire: ASCII ``"<IPv4> <port>"`` plus one NUL. Decoding applies the server's checks:
    the port must be 1024–65535 and the host only letters, digits and dots.
    """

    host: str
    port: int

    def encode(self) -> bytes:
        """The ``host port`` text with its NUL terminator.

        Raises:
            ProtocolError: the request would not pass the server's own checks.
        """
        _check_lob_fields(self.host, self.port, ProtocolError)
        return f"{self.host} {self.port}".encode("ascii") + b"\0"

    @classmethod
    def decode(cls, data: bytes) -> LobRequest:
        """Parse and check a lob datagram the way the server does.

        Raises:
            DecodeError: missing NUL, not ``<word> <int>``, a low port or a bad host character.
        """
        data = bytes(data)
        if not data.endswith(b"\0"):
            raise DecodeError(f"lob request: expected a NUL-terminated string, got {data[-8:]!r}")
        parts = data[:-1].split(b" ")
        if len(parts) != 2 or not parts[1].isdigit():
            raise DecodeError(f"lob request: expected '<host> <port>', got {data[:-1]!r}")
        host = parts[0].decode("ascii", errors="replace")
        port = int(parts[1])
        _check_lob_fields(host, port, DecodeError)
        return cls(host, port)


def _check_lob_fields(host: str, port: int, error: type[ProtocolError]) -> None:
    """Apply the server's lob checks (vrpn.md §2.1 step 4), raising ``error`` on failure."""
    if not 1024 <= port <= 65535:
        raise error(f"lob request port: expected 1024..65535, got {port}")
    if not host or not all(ch.isascii() and (ch.isalnum() or ch == ".") for ch in host):
        raise error(f"lob request host: expected letters, digits and dots, got {host!r}")
