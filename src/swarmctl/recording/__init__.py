"""The flight recorder: flat frozen records and the CSV sink that consumes them.

``records`` defines what a row is (the header *is* the dataclass fields); ``csv_sink`` writes
rows to ``flight-YYYYmmdd-HHMMSS.csv`` plus ``.events.csv`` (docs/csv-format.md). This package
and ``report/`` are the only importers of ``csv`` (design.md lesson 2). The sink's names are
exported lazily: the pure swarm core imports ``records`` through this package without pulling
in the sink's asyncio.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.lazy import lazy_exports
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

if TYPE_CHECKING:
    from swarmctl.recording.csv_sink import (
        DEFAULT_FLUSH_PERIOD_S,
        CsvSink,
        SinkStatistics,
        flight_file_stem,
        run_sink,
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

__getattr__ = lazy_exports(
    __name__,
    dict.fromkeys(
        ("DEFAULT_FLUSH_PERIOD_S", "CsvSink", "SinkStatistics", "flight_file_stem", "run_sink"),
        "swarmctl.recording.csv_sink",
    ),
)
