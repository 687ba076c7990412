"""The CSV sink: header first, periodic flushes on the injected clock, files named by start time,
and the queue consumer that loses nothing when it stops."""

from __future__ import annotations

import asyncio
import csv
import dataclasses
import io
from datetime import datetime
from typing import TYPE_CHECKING

import pytest

from swarmctl.errors import ConfigError
from swarmctl.recording import (
    EVENT_COLUMNS,
    TICK_COLUMNS,
    CsvSink,
    EventKind,
    EventRecord,
    Record,
    TickRecord,
    TickRows,
    run_sink,
)
from swarmctl.runtime import run_lockstep

if TYPE_CHECKING:
    from pathlib import Path

START = datetime(2026, 5, 9, 14, 30, 5)


def tick(t_s: float, vehicle: str = "cf1", **extra: object) -> TickRecord:
    return TickRecord(t_s=t_s, vehicle=vehicle, state="HOVER", **extra)  # type: ignore[arg-type]


def rows(stream: io.StringIO) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(stream.getvalue())))


def test_header_is_written_and_flushed_at_once() -> None:
    ticks, events = io.StringIO(), io.StringIO()
    CsvSink(ticks, events)
    assert ticks.getvalue() == ",".join(TICK_COLUMNS) + "\r\n"
    assert events.getvalue() == ",".join(EVENT_COLUMNS) + "\r\n"


def test_rows_wait_for_the_flush_period_then_read_back() -> None:
    ticks, events = io.StringIO(), io.StringIO()
    sink = CsvSink(ticks, events, flush_period_s=0.5)
    sink.write(tick(0.0, x_m=0.25))
    assert sink.flush_if_due(10.0)  # the first due check flushes at once
    sink.write(tick(0.01, x_m=0.5))
    sink.write(EventRecord(0.01, "cf1", EventKind.STATE, "TAKEOFF -> HOVER"))
    assert not sink.flush_if_due(10.4)
    assert [r["x_m"] for r in rows(ticks)] == ["0.250000"]
    assert rows(events) == []
    assert sink.next_flush_deadline() == pytest.approx(10.5)
    assert sink.flush_if_due(10.5)
    assert [r["x_m"] for r in rows(ticks)] == ["0.250000", "0.500000"]
    assert rows(events) == [
        {"t_s": "0.010000", "vehicle": "cf1", "kind": "state", "text": "TAKEOFF -> HOVER"}
    ]
    assert sink.next_flush_deadline() is None


def test_close_flushes_and_leaves_injected_streams_open() -> None:
    ticks, events = io.StringIO(), io.StringIO()
    with CsvSink(ticks, events) as sink:
        sink.write(tick(1.0))
    assert sink.closed
    assert len(rows(ticks)) == 1
    assert not ticks.closed


def test_text_with_commas_quotes_and_newlines_is_rfc4180() -> None:
    ticks, events = io.StringIO(), io.StringIO()
    nasty = 'said "hi", then\nleft'
    with CsvSink(ticks, events) as sink:
        sink.write(EventRecord(2.0, "cf,1", EventKind.NOTE, nasty))
    assert events.getvalue().endswith('2.000000,"cf,1",note,"said ""hi"", then\nleft"\r\n')
    (row,) = rows(events)
    assert EventRecord.from_row(row) == EventRecord(2.0, "cf,1", EventKind.NOTE, nasty)


def test_a_full_row_reads_back_through_dictreader() -> None:
    ticks, events = io.StringIO(), io.StringIO()
    record = tick(
        3.5, x_m=-0.475, y_m=0.34, z_m=0.75, vbat_V=3.9, link_acked=True, thrust_cmd=40000
    )
    with CsvSink(ticks, events) as sink:
        sink.write(record)
    (row,) = rows(ticks)
    assert list(row) == list(TICK_COLUMNS)
    assert TickRecord.from_row(row) == record


def test_tick_rows_of_one_tick_become_one_line_per_vehicle() -> None:
    ticks, events = io.StringIO(), io.StringIO()
    records = (tick(0.5, "cf1", x_m=0.25), tick(0.5, "cf2", z_m=1.0, link_retries=3))
    with CsvSink(ticks, events) as sink:
        sink.write(TickRows(tuple(dataclasses.astuple(r) for r in records)))
        assert sink.statistics().buffered_rows == 2
    assert tuple(TickRecord.from_row(row) for row in rows(ticks)) == records


def test_many_rows_flush_without_waiting_for_the_clock() -> None:
    ticks, events = io.StringIO(), io.StringIO()
    sink = CsvSink(ticks, events)
    for i in range(5000):
        sink.write(tick(i * 0.01))
    assert len(rows(ticks)) >= 4000
    assert sink.statistics().buffered_rows < 1000


class FailingStream(io.StringIO):
    def write(self, text: str) -> int:
        raise OSError(28, "No space left on device")


def test_a_write_error_stops_recording_but_does_not_raise() -> None:
    events = io.StringIO()
    sink = CsvSink(FailingStream(), events)
    error = sink.statistics().error
    assert error is not None
    assert "No space left on device" in error
    sink.write(tick(1.0))
    sink.flush_if_due(5.0)
    sink.close()
    stats = sink.statistics()
    assert stats.dropped_rows >= 1
    assert stats.tick_rows == 0


def test_writes_after_close_are_counted_as_dropped() -> None:
    sink = CsvSink(io.StringIO(), io.StringIO())
    sink.write(tick(0.0))
    sink.close()
    sink.write(tick(0.1))
    stats = sink.statistics()
    assert (stats.tick_rows, stats.dropped_rows, stats.buffered_rows) == (1, 1, 0)


def test_create_names_files_by_start_time(tmp_path: Path) -> None:
    sink = CsvSink.create(tmp_path / "logs", START)
    assert sink.tick_path == tmp_path / "logs" / "flight-20260509-143005.csv"
    assert sink.event_path == tmp_path / "logs" / "flight-20260509-143005.events.csv"
    sink.write(tick(0.5, x_m=1.0))
    sink.write(EventRecord(0.5, None, EventKind.NOTE, "flight start"))
    sink.close()
    with sink.tick_path.open(newline="", encoding="utf-8") as f:
        (row,) = list(csv.DictReader(f))
    assert row["x_m"] == "1.000000"
    with sink.event_path.open(newline="", encoding="utf-8") as f:
        (event,) = list(csv.DictReader(f))
    assert event == {"t_s": "0.500000", "vehicle": "", "kind": "note", "text": "flight start"}


def test_header_reaches_the_disk_before_any_flush(tmp_path: Path) -> None:
    sink = CsvSink.create(tmp_path, START)
    assert sink.tick_path is not None
    assert sink.tick_path.read_text(encoding="utf-8").startswith("t_s,vehicle,state,")
    sink.close()


def test_two_flights_in_one_second_do_not_collide(tmp_path: Path) -> None:
    first = CsvSink.create(tmp_path, START)
    second = CsvSink.create(tmp_path, START)
    (tmp_path / "flight-20260509-143005-3.events.csv").write_text("stray", encoding="utf-8")
    third = CsvSink.create(tmp_path, START)
    for sink in (first, second, third):
        sink.close()
    assert second.tick_path == tmp_path / "flight-20260509-143005-2.csv"
    assert third.tick_path == tmp_path / "flight-20260509-143005-4.csv"
    assert not (tmp_path / "flight-20260509-143005-3.csv").exists()


def test_unusable_directory_is_a_config_error(tmp_path: Path) -> None:
    blocker = tmp_path / "not-a-dir"
    blocker.write_text("", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"logging\.directory"):
        CsvSink.create(blocker / "logs", START)


def test_run_sink_flushes_within_the_period_while_idle() -> None:
    ticks, events = io.StringIO(), io.StringIO()
    seen: list[tuple[float, int]] = []

    async def main() -> None:
        loop = asyncio.get_running_loop()
        queue: asyncio.Queue[Record | None] = asyncio.Queue()
        sink = CsvSink(ticks, events, flush_period_s=0.5)
        consumer = asyncio.ensure_future(run_sink(sink, queue, loop.time))
        for t in (0.0, 0.1, 0.2):
            queue.put_nowait(tick(t))
            await asyncio.sleep(0.1)
        seen.append((loop.time(), len(rows(ticks))))
        await asyncio.sleep(0.35)  # past the deadline of the rows at 0.1 and 0.2
        seen.append((loop.time(), len(rows(ticks))))
        queue.put_nowait(None)
        await consumer
        assert sink.closed

    run_lockstep(main())
    (t_early, early), (t_late, late) = seen
    assert t_early == pytest.approx(0.3)
    assert early == 1  # the first row flushed at once, the others wait for the period
    assert t_late == pytest.approx(0.65)
    assert late == 3


def test_run_sink_stops_on_the_sentinel_and_marks_tasks_done() -> None:
    ticks, events = io.StringIO(), io.StringIO()

    async def main() -> None:
        loop = asyncio.get_running_loop()
        queue: asyncio.Queue[Record | None] = asyncio.Queue()
        sink = CsvSink(ticks, events)
        for i in range(50):
            queue.put_nowait(tick(i * 0.01))
        queue.put_nowait(EventRecord(0.5, "cf1", EventKind.KEY, "t: take off"))
        queue.put_nowait(None)
        await run_sink(sink, queue, loop.time)
        await asyncio.wait_for(queue.join(), 1.0)

    run_lockstep(main())
    assert len(rows(ticks)) == 50
    assert rows(events)[0]["kind"] == "key"


def test_cancelling_run_sink_writes_what_was_queued_and_closes(tmp_path: Path) -> None:
    sink = CsvSink.create(tmp_path, START)

    async def main() -> None:
        loop = asyncio.get_running_loop()
        queue: asyncio.Queue[Record | None] = asyncio.Queue()
        consumer = asyncio.ensure_future(run_sink(sink, queue, loop.time))
        await asyncio.sleep(0.01)  # let it start and block on the empty queue
        for i in range(10):
            queue.put_nowait(tick(i * 0.01, vehicle=f"cf{i % 3}"))
        consumer.cancel()
        with pytest.raises(asyncio.CancelledError):
            await consumer

    run_lockstep(main())
    assert sink.closed
    assert sink.tick_path is not None
    with sink.tick_path.open(newline="", encoding="utf-8") as f:
        assert len(list(csv.DictReader(f))) == 10
