"""Read a flight log back: the tick CSV and its events CSV (docs/csv-format.md).

The report and the scripted-flight checks work on typed records, not on CSV text; this module
is the one place that parses the files (``csv`` is allowed only in ``recording`` and
``report``, tests/test_architecture.py).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from swarmctl.errors import ConfigError, DecodeError
from swarmctl.recording.records import EventRecord, TickRecord

if TYPE_CHECKING:
    from collections.abc import Callable

_R = TypeVar("_R", TickRecord, EventRecord)

__all__ = ["FlightLog", "event_path_for", "load_flight_log"]


@dataclass(frozen=True, slots=True)
class FlightLog:
    """Every row of one flight, in file order."""

    ticks: tuple[TickRecord, ...]
    events: tuple[EventRecord, ...]
    path: str

    @property
    def vehicles(self) -> tuple[str, ...]:
        """Vehicle names in the order they first appear."""
        return tuple(dict.fromkeys(tick.vehicle for tick in self.ticks))

    def ticks_of(self, vehicle: str) -> list[TickRecord]:
        """The tick rows of one vehicle, in time order."""
        return [tick for tick in self.ticks if tick.vehicle == vehicle]


def event_path_for(tick_path: Path) -> Path:
    """``flight-….csv`` → ``flight-….events.csv`` (the naming rule of docs/csv-format.md)."""
    return tick_path.with_name(tick_path.stem + ".events.csv")


def load_flight_log(path: str | Path) -> FlightLog:
    """Load a tick CSV and, when it exists, the events CSV next to it.

    Raises:
        ConfigError: when the file cannot be read or a row does not parse (with the row number).
    """
    tick_path = Path(path)
    ticks = _read(tick_path, TickRecord.from_row)
    events_file = event_path_for(tick_path)
    events = _read(events_file, EventRecord.from_row) if events_file.exists() else []
    return FlightLog(tuple(ticks), tuple(events), str(tick_path))


def _read(path: Path, parse: Callable[[dict[str, str]], _R]) -> list[_R]:
    rows: list[_R] = []
    try:
        with path.open(newline="", encoding="utf-8") as handle:
            for number, row in enumerate(csv.DictReader(handle), start=2):
                try:
                    rows.append(parse(row))
                except DecodeError as exc:
                    raise ConfigError(f"{path}:{number}: {exc}") from exc
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the flight log: {exc.strerror}") from exc
    return rows
