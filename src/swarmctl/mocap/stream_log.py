"""Turn the raw bytes a VRPN client receives into VRPN log-file records, sans-IO.

:class:`StreamLogger` is the pure half of ``swarmctl mocap --record`` and of
``logging.record_mocap``: the client hands it every TCP read and UDP datagram from the server
with its receive time, and it returns the bytes to append to the recording — one receive mark
and the read's messages as log entries (``mocap.codec._logfile``), or nothing for a read that
completes no message. The file writer (``mocap.recording_file``) writes each return value with
one write, so the file only ever grows by whole records.

It frames the stream on its own (a second :class:`StreamDecoder` beside the session's), so a
recording holds what the server sent whatever the session makes of it: descriptions, every
user message, unknown types included. A stream that turns corrupt stops being recorded until
the next connection, as the client drops it too.
"""

from __future__ import annotations

from swarmctl.errors import DecodeError
from swarmctl.mocap.codec import StreamDecoder, split_datagram, split_timestamp
from swarmctl.mocap.codec._logfile import LogEntry, ReceiveMark, Transport, log_preamble

__all__ = ["StreamLogger"]


class StreamLogger:
    """The records of one recording, built from the server's raw traffic.

    Call :meth:`preamble` once for the file's start, :meth:`connection_opened` whenever a
    connection to the server comes up (its stream starts with the server's cookie), then
    :meth:`tcp` and :meth:`datagram` for each read. ``received_at`` is Unix-epoch seconds.
    """

    def __init__(self) -> None:
        self.connection = 0
        self.reads = 0
        self.messages = 0
        self.skipped_reads = 0
        """Reads that could not be framed (a corrupt stream or datagram), left out."""
        self._stream: StreamDecoder | None = None

    def preamble(self, now: float) -> bytes:
        """The cookie and the recorder's descriptions (``now``: Unix seconds)."""
        return log_preamble(*split_timestamp(now))

    def connection_opened(self) -> None:
        """A new connection: its stream starts with a cookie, and ids start afresh."""
        self.connection += 1
        self._stream = StreamDecoder(expect_cookie=True)

    def tcp(self, data: bytes, received_at: float) -> bytes:
        """Records for one TCP read (b"" when it completes no message)."""
        stream = self._stream
        if stream is None or stream.broken:
            return b""
        try:
            frames = stream.feed_frames(data)
        except DecodeError:
            self.skipped_reads += 1
            return b""
        return self._records(frames, received_at, Transport.TCP)

    def datagram(self, data: bytes, received_at: float) -> bytes:
        """Records for one UDP datagram from the server."""
        try:
            frames = split_datagram(data)
        except DecodeError:
            self.skipped_reads += 1
            return b""
        return self._records(frames, received_at, Transport.UDP)

    def _records(
        self,
        frames: list[tuple[int, int, int, int, int, bytes]],
        received_at: float,
        transport: Transport,
    ) -> bytes:
        if not frames:
            return b""
        self.reads += 1
        self.messages += len(frames)
        first_sec, first_usec = frames[0][0], frames[0][1]
        mark = ReceiveMark(received_at, self.connection, transport)
        parts = [mark.entry(first_sec, first_usec).encode()]
        for sec, usec, sender_id, type_id, _sequence, payload in frames:
            parts.append(LogEntry(type_id, sender_id, sec, usec, payload).encode())
        return b"".join(parts)
