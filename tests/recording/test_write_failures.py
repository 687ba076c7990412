"""A failing disk never tears a row, never stops the flight, and never loses the events.

The sink is built over injected raw files that fail the way disks do: a short write followed by
``ENOSPC``, or ``EIO`` at once. The end-to-end version (a real file-size limit) is in
tests/cli/test_fly_disk.py.
"""

from __future__ import annotations

import errno
import io
from datetime import datetime
from typing import TYPE_CHECKING

import pytest

from swarmctl.recording import CsvSink, EventKind, EventRecord, TickRecord
from swarmctl.recording.line_file import LineFile
from swarmctl.report import load_flight_log

if TYPE_CHECKING:
    from pathlib import Path

START = datetime(2026, 5, 9, 14, 30, 5)


class SmallDisk(io.BytesIO):
    """A raw file with room for ``capacity`` bytes: a short write, then ``ENOSPC``."""

    def __init__(self, capacity: int, code: int = errno.ENOSPC) -> None:
        super().__init__()
        self.capacity = capacity
        self.code = code
        self.failures = 0

    def write(self, data: object) -> int:
        view = memoryview(data)  # type: ignore[arg-type]
        room = self.capacity - self.tell()
        if room <= 0:
            self.failures += 1
            raise OSError(self.code, "No space left on device")
        return super().write(view[:room])


def tick(t_s: float) -> TickRecord:
    return TickRecord(t_s=t_s, vehicle="cf1", state="HOVER", x_m=0.1, y_m=0.2, z_m=0.5)


def event(t_s: float, text: str) -> EventRecord:
    return EventRecord(t_s=t_s, vehicle="cf1", kind=EventKind.STATE, text=text)


def test_a_short_write_is_undone_so_the_file_ends_on_a_line() -> None:
    disk = SmallDisk(capacity=25)
    lines = LineFile(disk)
    lines.write("first line\r\n")
    with pytest.raises(OSError, match="No space"):
        lines.write("second line is too long\r\n")
    assert disk.getvalue() == b"first line\r\n"
    assert lines.size == len(b"first line\r\n")


def test_a_failed_truncate_leaves_the_error_to_the_reader() -> None:
    class Stuck(SmallDisk):
        def truncate(self, size: int | None = None) -> int:
            raise OSError(errno.EIO, "Input/output error")

    disk = Stuck(capacity=5)
    with pytest.raises(OSError, match="No space"):
        LineFile(disk).write("a row that does not fit\r\n")
    assert disk.getvalue() == b"a row"  # torn: report/log.py warns about it


def test_disk_full_mid_flight_keeps_whole_rows_and_the_events() -> None:
    ticks, events = SmallDisk(capacity=2000), SmallDisk(capacity=10_000)
    sink = CsvSink(LineFile(ticks), LineFile(events))
    errors: list[str] = []
    sink.on_error = errors.append
    sink.write(event(0.0, "GROUNDED"))
    for i in range(40):
        sink.write(tick(i * 0.01))
        sink.flush()
    sink.write(event(0.5, "HOVER -> LANDING"))
    sink.write(event(0.6, "safety stop: stop setpoints + e-stop to all"))
    sink.close()

    stats = sink.statistics()
    assert errors == ["flight log write failed: No space left on device"]
    assert stats.error == errors[0]
    assert ticks.failures == 1, "after the first failure the sink stops writing"
    text = ticks.getvalue().decode()
    assert text.endswith("\r\n")
    assert stats.tick_rows == text.count("\r\n") - 1  # the header is not a row
    assert stats.dropped_rows == 40 - stats.tick_rows
    assert b"GROUNDED" in events.getvalue()
    assert stats.kept_events == 2
    report = sink.exit_report()
    assert report.startswith("flight log write failed: No space left on device; ")
    assert "2 events that are not in the file follow:" in report
    assert "t_s,vehicle,kind,text\r\n" in report
    assert "0.500000,cf1,state,HOVER -> LANDING" in report
    assert "safety stop: stop setpoints + e-stop to all" in report
    assert "GROUNDED\r\n" not in report.split("follow:")[1], "written events are not repeated"


def test_an_io_error_in_the_events_file_keeps_that_flush_s_events() -> None:
    ticks, events = SmallDisk(capacity=10**6), SmallDisk(capacity=30, code=errno.EIO)
    sink = CsvSink(LineFile(ticks), LineFile(events))
    sink.write(tick(0.0))
    sink.write(event(0.0, "TAKEOFF"))
    sink.flush()
    sink.write(tick(0.01))
    sink.close()
    stats = sink.statistics()
    assert stats.error is not None
    assert stats.tick_rows == 1
    assert stats.kept_events == 1
    assert events.getvalue() == b"t_s,vehicle,kind,text\r\n"
    assert "0.000000,cf1,state,TAKEOFF" in sink.exit_report()


def test_a_healthy_flight_has_nothing_to_report(tmp_path: Path) -> None:
    sink = CsvSink.create(tmp_path, START)
    sink.write(tick(0.0))
    sink.close()
    assert sink.exit_report() == ""
    assert sink.tick_path is not None
    assert sink.tick_path.exists()


def test_a_failed_start_leaves_no_header_only_pair(tmp_path: Path) -> None:
    sink = CsvSink.create(tmp_path, START)
    sink.close()
    assert list(tmp_path.iterdir()) == []
    assert sink.exit_report() == (
        f"flight log: no tick rows recorded, removed {sink.tick_path} and {sink.event_path}\n"
    )


def test_a_failed_start_with_events_keeps_only_the_events_file(tmp_path: Path) -> None:
    sink = CsvSink.create(tmp_path, START)
    sink.write(event(0.1, "safety stop: stop setpoints + e-stop to all"))
    sink.close()
    assert [p.name for p in tmp_path.iterdir()] == ["flight-20260509-143005.events.csv"]
    assert sink.exit_report() == (
        f"flight log: no tick rows recorded, removed {sink.tick_path}; "
        f"events kept in {sink.event_path}\n"
    )


def test_rows_written_before_a_real_failure_read_back(tmp_path: Path) -> None:
    sink = CsvSink.create(tmp_path, START)
    for i in range(10):
        sink.write(tick(i * 0.01))
    sink.close()
    assert sink.tick_path is not None
    log = load_flight_log(sink.tick_path)
    assert len(log.ticks) == 10
    assert log.warnings == ()
