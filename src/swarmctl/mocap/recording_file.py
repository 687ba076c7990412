"""Recording files of the VRPN stream: the writer the client taps, and the reader (IO shell).

:class:`RecordingWriter` is what ``swarmctl mocap --record FILE`` and ``logging.record_mocap``
hand to :func:`~swarmctl.mocap.client.open_vrpn` as its ``tap``: the client calls it with
every read from the server, and it appends the records :class:`~swarmctl.mocap.stream_log.
StreamLogger` makes of it. Each read's records go to the file in **one** unbuffered write, so a
killed recorder leaves a file that ends on a record boundary, or at worst in one partial last
entry that every reader (ours and VRPN's) takes as the end. The file format is VRPN's own log
file, so ``vrpn_print_devices file:FILE`` can replay it too (docs/mocap.md).

:func:`read_recording` loads a recording (ours or one written by VRPN) into a
:class:`~swarmctl.mocap.replay.ReplayScript`.
"""

from __future__ import annotations

import asyncio
import os
import time
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, MocapError
from swarmctl.mocap.replay import parse_recording
from swarmctl.mocap.stream_log import StreamLogger

if TYPE_CHECKING:
    from pathlib import Path

    from swarmctl.mocap.replay import ReplayScript

__all__ = ["MAX_RECORDING_BYTES", "RecordingWriter", "read_recording"]

#: Largest recording we load whole (about 2 hours of 10 bodies at 100 Hz).
MAX_RECORDING_BYTES = 1 << 30


class RecordingWriter:
    """Append the server's traffic to a new VRPN log file, one whole record per write.

    The clock: reads arrive with the event loop's time, stored as Unix time (the offset is
    taken when the writer opens, so under a virtual-time loop the file carries virtual time).

    Raises:
        MocapError: the file exists already (we never overwrite one), or cannot be created.
    """

    def __init__(self, path: Path) -> None:
        self.path = path
        loop = asyncio.get_running_loop()
        self._loop_time = loop.time
        self._epoch_offset = time.time() - loop.time()
        self._logger = StreamLogger()
        self.bytes_written = 0
        self.error: str | None = None
        """Why recording stopped early (a failed write), or None."""
        try:
            self._fd: int | None = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError as exc:
            raise MocapError(f"recording {path}: the file exists; not overwriting it") from exc
        except OSError as exc:
            raise MocapError(f"recording {path}: cannot create it: {exc.strerror}") from exc
        self._write(self._logger.preamble(self._epoch_offset + loop.time()))

    @property
    def reads(self) -> int:
        """Reads recorded so far."""
        return self._logger.reads

    @property
    def messages(self) -> int:
        """VRPN messages recorded so far."""
        return self._logger.messages

    def connection_opened(self) -> None:
        """A connection to the server came up."""
        self._logger.connection_opened()

    def tcp(self, data: bytes, now: float) -> None:
        """Record one TCP read that arrived at loop time ``now``."""
        self._write(self._logger.tcp(data, now + self._epoch_offset))

    def datagram(self, data: bytes, now: float) -> None:
        """Record one UDP datagram from the server."""
        self._write(self._logger.datagram(data, now + self._epoch_offset))

    def _write(self, record: bytes) -> None:
        fd = self._fd
        if not record or fd is None:
            return
        view = memoryview(record)
        try:
            while view:
                view = view[os.write(fd, view) :]
        except OSError as exc:
            # A full disk ends the recording, never the connection or the flight; the owner
            # reports ``error`` when it closes the writer.
            self.error = f"recording {self.path}: write failed: {exc.strerror or exc}"
            self.close()
            return
        self.bytes_written += len(record)

    def close(self) -> None:
        """Close the file (everything is on disk already: each write went straight to it)."""
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def read_recording(path: Path) -> ReplayScript:
    """Load a VRPN recording for replay.

    Raises:
        MocapError: the file cannot be read, is too large, or is not a VRPN log; one line
            naming the file.
    """
    try:
        size = path.stat().st_size
        if size > MAX_RECORDING_BYTES:
            raise MocapError(f"recording {path}: {size} bytes is over the {MAX_RECORDING_BYTES}")
        data = path.read_bytes()
    except OSError as exc:
        raise MocapError(f"recording {path}: cannot read it: {exc.strerror or exc}") from exc
    try:
        return parse_recording(data)
    except DecodeError as exc:
        raise MocapError(f"recording {path}: {exc}") from exc
