"""The flight recorder: flat frozen records and the CSV sink that consumes them.

``records`` defines what a row is (the header *is* the dataclass fields); ``csv_sink`` writes
rows to ``flight-YYYYmmdd-HHMMSS.csv`` plus ``.events.csv`` (docs/csv-format.md). This package
and ``report/`` are the only importers of ``csv`` (design.md lesson 2).
"""

from swarmctl.recording.csv_sink import (
    DEFAULT_FLUSH_PERIOD_S,
    CsvSink,
    SinkStatistics,
    flight_file_stem,
    run_sink,
)
from swarmctl.recording.records import (
    EVENT_COLUMNS,
    TICK_COLUMNS,
    Column,
    EventKind,
    EventRecord,
    Record,
    TickRecord,
    TickRows,
    format_float,
)

__all__ = [
    "DEFAULT_FLUSH_PERIOD_S",
    "EVENT_COLUMNS",
    "TICK_COLUMNS",
    "Column",
    "CsvSink",
    "EventKind",
    "EventRecord",
    "Record",
    "SinkStatistics",
    "TickRecord",
    "TickRows",
    "flight_file_stem",
    "format_float",
    "run_sink",
]
