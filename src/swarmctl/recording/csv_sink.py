"""The flight recorder: tick and event records in, two plain RFC 4180 CSV files out.

``CsvSink`` only ever sees records (design.md lesson 14, after python-can's log writers): it
knows nothing about radios or vehicles. Rows are formatted as they arrive and kept in memory,
then written and flushed to the operating system at least every ``flush_period_s`` of the
injected clock and on ``close()``. A crash or SIGKILL of the station therefore loses at most
that period of data; the OS still owns what was flushed.

A write error (disk full, USB stick pulled) must not bring down a flight in progress. Each flush
writes whole lines with one ``write`` per file, and the files from :meth:`CsvSink.create` are
:class:`~swarmctl.recording.line_file.LineFile` streams that undo a partial write, so a file
never ends in half a row. After the first error the sink stops writing: tick rows are counted
as dropped, events (state changes, alerts, the safety stop) are kept in memory for
:meth:`CsvSink.exit_report`, which the CLI prints on stderr at exit. ``on_error`` tells the
station, which raises an alert.

A flight that recorded nothing (a failed start: mocap port closed, Ctrl-C while connecting)
leaves no header-only files: :meth:`CsvSink.close` removes the tick file when it has no rows,
and the events file too when it has none; events of a failed start (the safety stop) stay.
"""

from __future__ import annotations

import asyncio
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

from swarmctl.errors import ConfigError
from swarmctl.recording.cells import csv_text
from swarmctl.recording.line_file import open_line_pair
from swarmctl.recording.records import (
    EVENT_COLUMNS,
    TICK_COLUMNS,
    EventRecord,
    Record,
    TickRows,
)

if TYPE_CHECKING:
    import os
    from collections.abc import Callable
    from datetime import datetime
    from types import TracebackType

__all__ = [
    "DEFAULT_FLUSH_PERIOD_S",
    "CsvSink",
    "SinkStatistics",
    "TextStream",
    "flight_file_stem",
    "run_sink",
]

_log = logging.getLogger(__name__)

#: Longest time a row may sit in memory before it reaches the OS.
DEFAULT_FLUSH_PERIOD_S = 0.5
#: Rows buffered before a flush regardless of the clock (bounds memory if the clock stalls).
_MAX_BUFFERED_ROWS = 4096
#: Same-second flights get ``-2``, ``-3`` … suffixes; give up (as a config problem) after this.
_MAX_NAME_ATTEMPTS = 1000
#: Events kept in memory after a write error; later ones are counted as dropped.
_MAX_KEPT_EVENTS = 10_000


class TextStream(Protocol):
    """What the sink writes to: an open text file, ``io.StringIO``, a ``LineFile``."""

    def write(self, text: str, /) -> int: ...

    def flush(self) -> None: ...

    def close(self) -> None: ...


@dataclass(frozen=True, slots=True)
class SinkStatistics:
    """What the recorder has done so far (trio-style ``statistics()``)."""

    tick_rows: int
    """Tick rows handed to the OS."""
    event_rows: int
    """Event rows handed to the OS."""
    buffered_rows: int
    """Rows formatted but not yet flushed."""
    flushes: int
    dropped_rows: int
    """Rows lost to a write error or written after ``close()``."""
    error: str | None
    """The first write error, or None while all is well."""
    kept_events: int = 0
    """Events kept in memory since the write error (printed by ``exit_report``)."""


def flight_file_stem(started_at: datetime) -> str:
    """The base name of a flight's files: ``flight-YYYYmmdd-HHMMSS`` from its start time."""
    return started_at.strftime("flight-%Y%m%d-%H%M%S")


class CsvSink:
    """Writes tick rows to one CSV stream and event rows to a sibling stream.

    Build it over two open text streams (tests use ``io.StringIO``), or with
    :meth:`create` for a new pair of files named by the flight's start time.
    """

    def __init__(
        self,
        ticks: TextStream,
        events: TextStream,
        *,
        flush_period_s: float = DEFAULT_FLUSH_PERIOD_S,
        owns_streams: bool = False,
        tick_path: Path | None = None,
        event_path: Path | None = None,
    ) -> None:
        """Write both headers and flush them at once, so even an empty flight leaves files.

        ``owns_streams``: close the streams on :meth:`close` (files from :meth:`create` are
        owned; injected streams are only flushed).
        """
        self._streams = (ticks, events)
        self._flush_period_s = flush_period_s
        self._owns_streams = owns_streams
        self.tick_path = tick_path
        """Path of the tick file, or None for injected streams."""
        self.event_path = event_path
        """Path of the events file, or None for injected streams."""
        # Tick rows are kept as their CSV text (``TickRows.to_text``), formatted once and
        # written with one ``write``; events are few and are formatted at flush time.
        self._tick_text: list[str] = [csv_text((TICK_COLUMNS,))]
        self._tick_buffered = 1
        self._event_rows: list[tuple[str, ...]] = [EVENT_COLUMNS]
        self._next_flush_s: float | None = None
        self._written = [0, 0]
        self._flushes = 0
        self._dropped = 0
        self._error: str | None = None
        self._kept_events: list[tuple[str, ...]] = []
        self._removed: list[Path] = []
        self._closed = False
        self.on_error: Callable[[str], None] | None = None
        """Called once with the error text when a write fails (the station's alert)."""
        self.flush()
        self._written = [0, 0]  # headers are not rows

    @classmethod
    def create(
        cls,
        directory: str | os.PathLike[str],
        started_at: datetime,
        *,
        flush_period_s: float = DEFAULT_FLUSH_PERIOD_S,
    ) -> CsvSink:
        """Create ``<directory>/flight-YYYYmmdd-HHMMSS.csv`` and its ``.events.csv`` sibling.

        ``started_at`` is the wall-clock start of the flight, passed in by the CLI (the only
        layer that reads the real clock for names). A flight that starts in the same second as
        an existing one gets a ``-2``, ``-3`` … suffix; files are opened in exclusive mode so two
        stations can never share one.

        Raises:
            ConfigError: when the directory (``logging.directory``) cannot be created or
                written.
        """
        folder = Path(directory)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(f"logging.directory: cannot create {folder}: {exc}") from exc
        stem = flight_file_stem(started_at)
        for attempt in range(1, _MAX_NAME_ATTEMPTS + 1):
            name = stem if attempt == 1 else f"{stem}-{attempt}"
            tick_path, event_path = folder / f"{name}.csv", folder / f"{name}.events.csv"
            opened = open_line_pair(tick_path, event_path)
            if opened is not None:
                ticks, events = opened
                return cls(
                    ticks,
                    events,
                    flush_period_s=flush_period_s,
                    owns_streams=True,
                    tick_path=tick_path,
                    event_path=event_path,
                )
        raise ConfigError(
            f"logging.directory: {folder} already holds {_MAX_NAME_ATTEMPTS} flights named {stem}"
        )

    def write(self, record: Record) -> None:
        """Buffer one record; it reaches the file at the next due flush."""
        if self._closed:
            self._dropped += 1
            return
        if self._error is not None:
            if isinstance(record, EventRecord):
                self._keep([record.to_row()])
            else:
                self._dropped += len(record.rows) if isinstance(record, TickRows) else 1
            return
        if isinstance(record, TickRows):
            self._tick_text.append(record.to_text())
            self._tick_buffered += len(record.rows)
        elif isinstance(record, EventRecord):
            self._event_rows.append(record.to_row())
        else:
            self._tick_text.append(record.to_text())
            self._tick_buffered += 1
        if self._tick_buffered + len(self._event_rows) >= _MAX_BUFFERED_ROWS:
            self.flush()

    def next_flush_deadline(self) -> float | None:
        """When the buffered rows must be flushed, or None when nothing is buffered.

        ``-inf`` means "now": nothing has been flushed on the clock yet.
        """
        if not (self._tick_buffered or self._event_rows):
            return None
        return float("-inf") if self._next_flush_s is None else self._next_flush_s

    def flush_if_due(self, now: float) -> bool:
        """Flush when the flush period has run out at ``now``; True when it flushed."""
        deadline = self.next_flush_deadline()
        if deadline is None or now < deadline:
            return False
        self.flush()
        self._next_flush_s = now + self._flush_period_s
        return True

    def flush(self) -> None:
        """Write every buffered row and flush both streams to the OS now."""
        text, tick_rows, event_rows = self._tick_text, self._tick_buffered, self._event_rows
        self._tick_text, self._tick_buffered, self._event_rows = [], 0, []
        if self._error is not None:
            self._dropped += tick_rows
            self._keep(event_rows)
            return
        try:
            if text:
                self._streams[0].write("".join(text))
                self._streams[0].flush()
            self._written[0] += tick_rows
            tick_rows = 0
            if event_rows:
                self._streams[1].write(csv_text(event_rows))
                self._streams[1].flush()
            self._written[1] += len(event_rows)
        except OSError as exc:
            self._fail(exc, tick_rows, event_rows)
            return
        self._flushes += 1

    def _fail(self, exc: OSError, tick_rows: int, event_rows: list[tuple[str, ...]]) -> None:
        """Stop writing after a write error; keep the unwritten events, tell the station."""
        reason = exc.strerror or str(exc) or type(exc).__name__
        self._error = f"flight log write failed: {reason}"
        self._dropped += tick_rows
        self._keep([row for row in event_rows if row != EVENT_COLUMNS])
        _log.warning("%s; recording stops, the flight goes on", self._error)
        if self.on_error is not None:
            self.on_error(self._error)

    def _keep(self, rows: list[tuple[str, ...]]) -> None:
        room = max(0, _MAX_KEPT_EVENTS - len(self._kept_events))
        self._kept_events.extend(rows[:room])
        self._dropped += len(rows) - min(room, len(rows))

    def close(self) -> None:
        """Flush what is buffered and close owned files; later writes are dropped."""
        if self._closed:
            return
        self.flush()
        self._closed = True
        if self._owns_streams:
            for stream in self._streams:
                try:
                    stream.close()
                except OSError as exc:
                    self._error = self._error or f"flight log close failed: {exc}"
            self._remove_if_empty()

    def _remove_if_empty(self) -> None:
        """Remove the tick file of a flight without tick rows, and the events file if empty."""
        if self._error is not None or self._written[0] or self.tick_path is None:
            return
        doomed = [self.tick_path]
        if not self._written[1] and self.event_path is not None:
            doomed.append(self.event_path)
        for path in doomed:
            try:
                path.unlink()
            except OSError:
                continue
            self._removed.append(path)

    def exit_report(self) -> str:
        """What the operator must read at exit: the files removed, or the write error and the
        events that never reached the file (as CSV rows with a header); "" when all is well.
        """
        lines = []
        if self._removed:
            names = " and ".join(str(path) for path in self._removed)
            kept = "" if self.event_path in self._removed else f"; events kept in {self.event_path}"
            lines.append(f"flight log: no tick rows recorded, removed {names}{kept}\n")
        if self._error is not None:
            where = f" ({self.tick_path})" if self.tick_path is not None else ""
            lines.append(
                f"{self._error}{where}; {self._dropped} rows lost; "
                f"{len(self._kept_events)} events that are not in the file follow:\n"
            )
            lines.append(csv_text([EVENT_COLUMNS, *self._kept_events]))
        return "".join(lines)

    @property
    def closed(self) -> bool:
        """True once :meth:`close` has run."""
        return self._closed

    def statistics(self) -> SinkStatistics:
        """Rows written, buffered and dropped so far, and the first write error."""
        return SinkStatistics(
            tick_rows=self._written[0],
            event_rows=self._written[1],
            buffered_rows=self._tick_buffered + len(self._event_rows),
            flushes=self._flushes,
            dropped_rows=self._dropped,
            error=self._error,
            kept_events=len(self._kept_events),
        )

    def __enter__(self) -> CsvSink:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        traceback: TracebackType | None,
    ) -> None:
        self.close()


async def run_sink(
    sink: CsvSink,
    queue: asyncio.Queue[Record | None],
    clock: Callable[[], float],
) -> None:
    """Drain ``queue`` into ``sink`` until a ``None`` sentinel or cancellation, then close it.

    Flushes whenever the sink's period has run out, also while the queue is idle, so a row
    never waits longer than ``flush_period_s``. ``clock`` must run with the event loop's time
    (``loop.time`` or the station clock): idle waits are loop timers. On cancellation the
    records already queued are still written before the files close, so stopping the station
    loses nothing; the ``CancelledError`` then propagates.

    The idle flush is one loop timer per flush period, armed when rows are waiting, not a
    timeout on every wait: the queue runs empty after every control tick, and
    ``asyncio.wait_for`` costs a task and a timer each time (Python 3.11).
    """
    loop = asyncio.get_running_loop()
    timer: asyncio.TimerHandle | None = None

    def flush_when_due() -> None:
        nonlocal timer
        timer = None
        sink.flush_if_due(clock())
        arm()

    def arm() -> None:
        nonlocal timer
        deadline = sink.next_flush_deadline()
        if timer is None and deadline is not None:
            timer = loop.call_later(max(0.0, deadline - clock()), flush_when_due)

    try:
        while True:
            try:
                item = queue.get_nowait()
            except asyncio.QueueEmpty:
                sink.flush_if_due(clock())
                arm()
                item = await queue.get()
            queue.task_done()
            if item is None:
                return
            sink.write(item)
            sink.flush_if_due(clock())
    finally:
        if timer is not None:
            timer.cancel()
        _drain_into(sink, queue)
        sink.close()


def _drain_into(sink: CsvSink, queue: asyncio.Queue[Record | None]) -> None:
    """Write every record still queued (stopping at a sentinel), without waiting."""
    while True:
        try:
            item = queue.get_nowait()
        except asyncio.QueueEmpty:
            return
        queue.task_done()
        if item is None:
            return
        sink.write(item)
