"""Split VRPN bytes into messages (TCP stream, UDP datagrams) and frame outgoing ones (§4, §8).

* :class:`StreamDecoder` reassembles a TCP byte stream: an optional cookie first, then
  messages back to back. It is correct for any split of the input, keeps at most one
  incomplete message buffered, and refuses headers announcing more than the real library
  accepts, so a hostile or corrupt peer can neither hang it nor make it allocate without bound.
* :func:`decode_datagram` walks one UDP datagram, which always holds whole messages.
* Both also come in a *frame* flavour (:meth:`StreamDecoder.feed_frames`,
  :func:`split_datagram`) that returns plain ``(sec, usec, sender_id, type_id, sequence,
  payload)`` tuples instead of :class:`Message` records: the endpoint's hot path uses it,
  because building a frozen dataclass per message costs more than the whole header decode.
* :class:`MessageEncoder` frames messages for one transport of one endpoint, numbering them.
* :class:`DatagramPacker` batches framed messages into datagrams of at most 1472 bytes.

VRPN framing has no start byte to resynchronise on, so after a framing error a stream decoder
stays **broken**: every later :meth:`StreamDecoder.feed` raises ``DecodeError`` at once, and the
owner must drop the connection, as the real library does (vrpn.md §4, §11).
"""

from __future__ import annotations

import struct
from typing import Final

from swarmctl.errors import DecodeError, ProtocolError
from swarmctl.mocap.codec._wire import (
    COOKIE_SIZE,
    DESCRIPTION_MAX_PAYLOAD,
    HEADER_SIZE,
    HEADER_STRUCT,
    TCP_MAX_PAYLOAD,
    UDP_MAX_DATAGRAM,
    Cookie,
    Message,
    SystemType,
)

__all__ = [
    "DatagramPacker",
    "Frame",
    "MessageEncoder",
    "StreamDecoder",
    "decode_datagram",
    "split_datagram",
]

#: A decoded message as a plain tuple: (sec, usec, sender_id, type_id, sequence, payload),
#: the fields of :class:`Message` in the same order, so ``Message(*frame)`` rebuilds it.
Frame = tuple[int, int, int, int, int, bytes]

_DESCRIPTION_TYPES: Final = (SystemType.SENDER_DESCRIPTION, SystemType.TYPE_DESCRIPTION)
_ZEROS: Final = bytes(8)
_U32_MASK: Final = 0xFFFF_FFFF


def _checked_wire_size(length: int, type_id: int, max_payload: int) -> int:
    """Validate a header's length field and return the message's size on the wire (§4, §6).

    Raises:
        DecodeError: length below 24, a padded payload above ``max_payload``, or a description
            payload above 100 bytes.
    """
    payload_length = length - HEADER_SIZE
    if payload_length < 0:
        raise DecodeError(f"message length field: expected >= {HEADER_SIZE}, got {length}")
    padded = (payload_length + 7) & ~7
    if padded > max_payload:
        raise DecodeError(
            f"message payload: expected at most {max_payload} bytes, got {payload_length}"
        )
    if payload_length > DESCRIPTION_MAX_PAYLOAD and type_id in _DESCRIPTION_TYPES:
        raise DecodeError(
            f"description payload: expected at most {DESCRIPTION_MAX_PAYLOAD} bytes, "
            f"got {payload_length}"
        )
    return HEADER_SIZE + padded


class StreamDecoder:
    """Reassemble a VRPN TCP byte stream into :class:`Message` records (vrpn.md §3, §4).

    Args:
        expect_cookie: the stream starts with the peer's 24-byte cookie (true for every real
            connection; false to decode a capture that starts after the cookie).
        max_payload: largest padded payload accepted; the real library drops the connection
            above 64000 bytes.
    """

    __slots__ = ("_awaiting_cookie", "_cookie", "_error", "_max_payload", "_pending")

    def __init__(self, *, expect_cookie: bool = True, max_payload: int = TCP_MAX_PAYLOAD) -> None:
        self._awaiting_cookie = expect_cookie
        self._cookie: Cookie | None = None
        self._error: DecodeError | None = None
        self._max_payload = max_payload
        # The one incomplete item (cookie or message) carried over between feeds.
        self._pending = bytearray()

    @property
    def cookie(self) -> Cookie | None:
        """The peer's cookie once it has been received and accepted, else None."""
        return self._cookie

    @property
    def awaiting_cookie(self) -> bool:
        """Whether the decoder still waits for the peer's cookie."""
        return self._awaiting_cookie

    @property
    def broken(self) -> bool:
        """Whether an earlier framing error has ended this stream for good."""
        return self._error is not None

    @property
    def buffered(self) -> int:
        """Bytes held back because they start an incomplete cookie or message."""
        return len(self._pending)

    def feed(self, data: bytes | bytearray | memoryview) -> list[Message]:
        """Add received bytes and return every message they complete, in order.

        The cookie, when expected, is consumed and checked first; read it from :attr:`cookie`.
        Messages completed earlier in the same call are discarded if a later header is bad,
        because the connection is dead anyway.

        Raises:
            DecodeError: the cookie is not acceptable, a header is invalid, or the stream was
                already broken by an earlier error.
        """
        return [Message(*frame) for frame in self.feed_frames(data)]

    def feed_frames(self, data: bytes | bytearray | memoryview) -> list[Frame]:
        """Like :meth:`feed`, but return :data:`Frame` tuples (the fast path).

        Raises:
            DecodeError: as :meth:`feed`.
        """
        if self._error is not None:
            raise DecodeError(f"VRPN stream is broken by an earlier error: {self._error}")
        raw = data if isinstance(data, bytes) else bytes(data)
        frames: list[Frame] = []
        try:
            offset = self._complete_pending(raw, frames) if self._pending else 0
            if offset < len(raw):
                offset = self._scan(raw, offset, frames)
                self._pending += raw[offset:]
        except DecodeError as exc:
            self._error = exc
            self._pending = bytearray()
            raise
        return frames

    def _needed(self) -> int:
        """Bytes the pending item needs in total, as far as its buffered prefix tells."""
        pending = self._pending
        if self._awaiting_cookie or len(pending) < HEADER_SIZE:
            return COOKIE_SIZE if self._awaiting_cookie else HEADER_SIZE
        length, _sec, _usec, _sender, type_id, _seq = HEADER_STRUCT.unpack_from(pending, 0)
        return _checked_wire_size(length, type_id, self._max_payload)

    def _complete_pending(self, data: bytes, frames: list[Frame]) -> int:
        """Top up the pending item from ``data``; return how many bytes of ``data`` it used."""
        pending = self._pending
        offset = 0
        while True:
            needed = self._needed()
            if len(pending) >= needed:
                break
            chunk = data[offset : offset + needed - len(pending)]
            pending += chunk
            offset += len(chunk)
            if len(pending) < needed:
                return offset
        item = bytes(pending)
        pending.clear()
        if self._awaiting_cookie:
            self._accept_cookie(item)
        else:
            frames.append(_frame_of(Message.decode(item)))
        return offset

    def _accept_cookie(self, raw: bytes) -> None:
        self._cookie = Cookie.decode(raw)
        self._awaiting_cookie = False

    def _scan(self, data: bytes, offset: int, frames: list[Frame]) -> int:
        """Decode whole messages straight from ``data``; return where the unfinished tail starts.

        This is the hot path: one precompiled ``unpack_from`` per header and one slice per
        payload, without copying the input into a buffer first.
        """
        end = len(data)
        if self._awaiting_cookie:
            if end - offset < COOKIE_SIZE:
                return offset
            self._accept_cookie(data[offset : offset + COOKIE_SIZE])
            offset += COOKIE_SIZE
        unpack_from = HEADER_STRUCT.unpack_from
        append = frames.append
        max_payload = self._max_payload
        # Lengths that need no further check: any payload whose padded size fits, and for
        # descriptions only those within the 100-byte limit as well.
        user_limit = max_payload & ~7
        any_limit = min(user_limit, DESCRIPTION_MAX_PAYLOAD)
        while end - offset >= HEADER_SIZE:
            length, sec, usec, sender_id, type_id, sequence = unpack_from(data, offset)
            payload_length = length - HEADER_SIZE
            if 0 <= payload_length <= any_limit or (
                type_id >= 0 and 0 <= payload_length <= user_limit
            ):
                wire_size = HEADER_SIZE + ((payload_length + 7) & ~7)
            else:
                wire_size = _checked_wire_size(length, type_id, max_payload)
            if end - offset < wire_size:
                break
            start = offset + HEADER_SIZE
            append((sec, usec, sender_id, type_id, sequence, data[start : start + payload_length]))
            offset += wire_size
        return offset


def _frame_of(message: Message) -> Frame:
    return (
        message.sec,
        message.usec,
        message.sender_id,
        message.type_id,
        message.sequence,
        message.payload,
    )


def decode_datagram(data: bytes | bytearray | memoryview) -> list[Message]:
    """Split one UDP datagram into its messages; a datagram holds no cookie (vrpn.md §4, §8).

    A datagram is always a whole number of messages, each padded to 8 bytes; anything else is
    rejected as a whole, so a truncated or corrupt datagram never yields half its content.

    Raises:
        DecodeError: a header is invalid, or a message or header runs past the datagram's end.
    """
    return [Message(*frame) for frame in split_datagram(data)]


def split_datagram(data: bytes | bytearray | memoryview) -> list[Frame]:
    """Like :func:`decode_datagram`, but return :data:`Frame` tuples (the fast path).

    Raises:
        DecodeError: as :func:`decode_datagram`.
    """
    raw = data if isinstance(data, bytes) else bytes(data)
    frames: list[Frame] = []
    offset = 0
    end = len(raw)
    unpack_from = HEADER_STRUCT.unpack_from
    while offset < end:
        if end - offset < HEADER_SIZE:
            raise DecodeError(
                f"datagram: expected a {HEADER_SIZE}-byte header at offset {offset}, "
                f"got {end - offset} bytes"
            )
        length, sec, usec, sender_id, type_id, sequence = unpack_from(raw, offset)
        wire_size = _checked_wire_size(length, type_id, end)
        if offset + wire_size > end:
            raise DecodeError(
                f"datagram: expected {wire_size} bytes for the message at offset {offset}, "
                f"got {end - offset}"
            )
        start = offset + HEADER_SIZE
        payload = raw[start : start + length - HEADER_SIZE]
        frames.append((sec, usec, sender_id, type_id, sequence, payload))
        offset += wire_size
    return frames


class MessageEncoder:
    """Frame outgoing messages for one transport of one endpoint, numbering them from 0 (§4).

    VRPN keeps one sequence counter per endpoint and transport (TCP and UDP each start at 0);
    receivers ignore it, but we number like the real library so captures compare equal.
    """

    __slots__ = ("next_sequence",)

    def __init__(self, first_sequence: int = 0) -> None:
        self.next_sequence = first_sequence & _U32_MASK

    def encode(self, sec: int, usec: int, sender_id: int, type_id: int, payload: bytes) -> bytes:
        """Frame one message with the next sequence number and zero padding.

        Raises:
            ProtocolError: a header field does not fit its 32-bit slot (the counter is then not
                advanced).
        """
        sequence = self.next_sequence
        try:
            header = HEADER_STRUCT.pack(
                HEADER_SIZE + len(payload), sec, usec, sender_id, type_id, sequence
            )
        except struct.error as exc:
            raise ProtocolError(
                f"message header does not fit 32-bit fields: sec={sec} usec={usec} "
                f"sender={sender_id} type={type_id}"
            ) from exc
        self.next_sequence = (sequence + 1) & _U32_MASK
        return header + payload + _ZEROS[: -len(payload) & 7]


class DatagramPacker:
    """Batch framed messages into UDP datagrams no bigger than ``max_datagram`` (vrpn.md §8).

    Messages are appended back to back; a message that would overflow the current datagram
    starts a new one, so messages never straddle datagrams.
    """

    __slots__ = ("_current", "_done", "max_datagram")

    def __init__(self, max_datagram: int = UDP_MAX_DATAGRAM) -> None:
        self.max_datagram = max_datagram
        self._current = bytearray()
        self._done: list[bytes] = []

    def fits(self, message_size: int) -> bool:
        """Whether a framed message of this size can travel by UDP at all."""
        return message_size <= self.max_datagram

    def add(self, framed: bytes) -> None:
        """Append one framed message.

        Raises:
            ProtocolError: the message is bigger than a whole datagram (send it by TCP).
        """
        if not self.fits(len(framed)):
            raise ProtocolError(
                f"UDP message: expected at most {self.max_datagram} bytes, got {len(framed)}"
            )
        if len(self._current) + len(framed) > self.max_datagram:
            self._done.append(bytes(self._current))
            self._current = bytearray()
        self._current += framed

    def drain(self) -> list[bytes]:
        """Return the finished datagrams (closing the current one) and start afresh."""
        if self._current:
            self._done.append(bytes(self._current))
            self._current = bytearray()
        done, self._done = self._done, []
        return done
