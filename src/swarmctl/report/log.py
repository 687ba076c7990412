"""Read a flight log back: the tick CSV and its events CSV (docs/csv-format.md).

The report and the scripted-flight checks work on typed records, not on CSV text; this module
is the one place that parses the files (``csv`` is allowed only in ``recording`` and
``report``, tests/test_architecture.py).

A log is read as far as it is sound, and what is wrong with it becomes a warning
(:attr:`FlightLog.warnings`) rather than a refusal or a silently wrong figure:

* a last line cut short (SIGKILL, a full disk: no line end) is skipped;
* a ``nan``/``inf`` cell in a measured column reads as missing (an empty cell), so it can never
  become an ``inf`` overshoot; one warning per column names the first row;
* rows that go back in time (per vehicle) are put in time order, with a warning naming the
  first such row, so no step response is measured over a reversed clock; a row whose ``t_s``
  is not finite is skipped.

A file that is not a flight log at all (binary, not UTF-8, wrong header) is one ``ConfigError``.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import stat
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

from swarmctl.errors import ConfigError, DecodeError
from swarmctl.recording.records import EVENT_COLUMNS, TICK_COLUMNS, EventRecord, TickRecord

if TYPE_CHECKING:
    from collections.abc import Callable, Iterator
    from typing import TextIO

_R = TypeVar("_R", TickRecord, EventRecord)

__all__ = ["FlightLog", "event_path_for", "is_event_path", "load_flight_log"]

_EVENTS_SUFFIX = ".events.csv"
#: Bytes looked at to tell a binary file from a CSV one.
_SNIFF_BYTES = 4096
#: Measured columns whose non-finite cells read as missing (the optional float columns).
_NULLABLE_FLOATS = tuple(
    f.name
    for f in dataclasses.fields(TickRecord)
    if f.metadata["column"].kind == "float" and f.metadata["column"].optional
)
_FLOATS = tuple(
    f.name for f in dataclasses.fields(TickRecord) if f.metadata["column"].kind == "float"
)


@dataclass(frozen=True, slots=True)
class FlightLog:
    """Every sound row of one flight, in time order, and what was wrong with the rest."""

    ticks: tuple[TickRecord, ...]
    events: tuple[EventRecord, ...]
    path: str
    warnings: tuple[str, ...] = ()
    """One line per problem found while reading (``<file>:<row>: …``)."""

    @property
    def vehicles(self) -> tuple[str, ...]:
        """Vehicle names in the order they first appear."""
        return tuple(dict.fromkeys(tick.vehicle for tick in self.ticks))

    def ticks_of(self, vehicle: str) -> list[TickRecord]:
        """The tick rows of one vehicle, in time order."""
        return [tick for tick in self.ticks if tick.vehicle == vehicle]


def event_path_for(tick_path: Path) -> Path:
    """``flight-….csv`` → ``flight-….events.csv`` (the naming rule of docs/csv-format.md)."""
    return tick_path.with_name(tick_path.stem + _EVENTS_SUFFIX)


def is_event_path(path: str | Path) -> bool:
    """True for an events file (``….events.csv``), which a shell glob ``flight-*.csv`` matches."""
    return Path(path).name.endswith(_EVENTS_SUFFIX)


def load_flight_log(path: str | Path) -> FlightLog:
    """Load a tick CSV and, when it exists, the events CSV next to it.

    Raises:
        ConfigError: when a file cannot be read or is not a flight log (binary, not UTF-8, not
            the header of docs/csv-format.md, a malformed row before the last line).
    """
    tick_path = Path(path)
    warnings: list[str] = []
    read_ticks = _read(tick_path, TickRecord.from_row, TICK_COLUMNS, warnings)
    ticks = _checked_ticks(tick_path, read_ticks, warnings)
    events_file = event_path_for(tick_path)
    events: list[EventRecord] = []
    if events_file.exists():
        read = _read(events_file, EventRecord.from_row, EVENT_COLUMNS, warnings)
        events = _in_time_order(events_file, read, lambda _e: "", warnings)
    return FlightLog(tuple(ticks), tuple(events), str(tick_path), tuple(warnings))


def _read(
    path: Path,
    parse: Callable[[dict[str, str]], _R],
    columns: tuple[str, ...],
    warnings: list[str],
) -> list[tuple[int, _R]]:
    """The rows of one file with their row numbers (the header is row 1)."""
    rows: list[tuple[int, _R]] = []
    try:
        _check_regular(path)
        with path.open(newline="", encoding="utf-8") as handle:
            torn: list[int] = []
            reader = csv.DictReader(_whole_lines(handle, torn))
            _check_header(path, reader.fieldnames, columns)
            for row in reader:
                number = reader.line_num
                try:
                    rows.append((number, parse(row)))
                except DecodeError as exc:
                    raise ConfigError(f"{path}:{number}: {exc}") from exc
            if torn:
                warnings.append(
                    f"{path}:{torn[0]}: the last line is cut short (no line end, the flight was "
                    "killed or the disk filled): skipped it, read every complete row"
                )
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{path}: not a flight log: not UTF-8 text ({exc.reason})") from exc
    except csv.Error as exc:
        raise ConfigError(f"{path}: not a flight log: {exc}") from exc
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read the flight log: {exc.strerror}") from exc
    return rows


def _check_regular(path: Path) -> None:
    """Refuse a directory, fifo or device, and a binary file, before parsing anything."""
    mode = path.stat().st_mode
    if not stat.S_ISREG(mode):
        raise ConfigError(f"{path}: not a flight log: not a regular file")
    with path.open("rb") as raw:
        head = raw.read(_SNIFF_BYTES)
    if b"\0" in head:
        raise ConfigError(f"{path}: not a flight log: a binary file (NUL bytes)")


def _check_header(path: Path, found: object, columns: tuple[str, ...]) -> None:
    names = list(found) if isinstance(found, list | tuple) else []
    missing = [name for name in columns if name not in names]
    if missing:
        shown = ", ".join(missing[:4]) + (" …" if len(missing) > 4 else "")
        what = "empty file" if not names else f"the header lacks {shown}"
        raise ConfigError(f"{path}: not a flight log: {what} (see docs/csv-format.md)")


def _whole_lines(handle: TextIO, torn: list[int]) -> Iterator[str]:
    """The lines of ``handle`` that end with a line end; the number of a torn last one."""
    for number, line in enumerate(handle, start=1):
        if line.endswith("\n"):
            yield line
        else:
            torn.append(number)


def _checked_ticks(
    path: Path, rows: list[tuple[int, TickRecord]], warnings: list[str]
) -> list[TickRecord]:
    """Non-finite cells read as missing, rows put in time order (see the module docstring)."""
    bad: dict[str, list[int]] = {}
    clean: list[tuple[int, TickRecord]] = []
    for number, tick in rows:
        broken = [name for name in _FLOATS if not _finite(getattr(tick, name))]
        for name in broken:
            bad.setdefault(name, []).append(number)
        if "t_s" in broken:
            continue
        nulled: dict[str, Any] = {name: None for name in broken if name in _NULLABLE_FLOATS}
        clean.append((number, dataclasses.replace(tick, **nulled) if nulled else tick))
    for name, numbers in bad.items():
        more = f" (and {len(numbers) - 1} more rows)" if len(numbers) > 1 else ""
        action = "skipped the row" if name == "t_s" else "read as missing"
        if name not in _NULLABLE_FLOATS and name != "t_s":
            action = "kept as is (a command sent, not a measurement)"
        warnings.append(
            f"{path}:{numbers[0]}: column {name} is not a finite number{more}; {action}"
        )
    return _in_time_order(path, clean, lambda tick: tick.vehicle, warnings)


def _finite(value: object) -> bool:
    return not isinstance(value, float) or math.isfinite(value)


def _in_time_order(
    path: Path,
    rows: list[tuple[int, _R]],
    key: Callable[[_R], str],
    warnings: list[str],
) -> list[_R]:
    """The records sorted by ``t_s`` (stable); a warning when they were not (per ``key``)."""
    last: dict[str, float] = {}
    backwards: list[tuple[int, _R, float]] = []
    for number, record in rows:
        group = key(record)
        if group in last and record.t_s < last[group]:
            backwards.append((number, record, last[group]))
        last[group] = max(record.t_s, last.get(group, record.t_s))
    if not backwards:
        return [record for _, record in rows]
    number, record, before = backwards[0]
    who = f"{key(record)}'s " if key(record) else ""
    more = f" ({len(backwards)} rows out of order)" if len(backwards) > 1 else ""
    warnings.append(
        f"{path}:{number}: {who}t_s {record.t_s:g} goes back in time (after {before:g}){more}; "
        "sorted the rows by t_s"
    )
    return [record for _, record in sorted(rows, key=lambda item: item[1].t_s)]
