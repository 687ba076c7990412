"""Flat, frozen records of the flight log: one row per vehicle per control tick, plus events.

The CSV header *is* ``dataclasses.fields(TickRecord)`` (design.md lesson 14), so the column list
lives in exactly one place; the seed logged one row per callback with unit-bearing headers
(seed.md §4.3.3) and so do we. Every field carries a :class:`Column` in its metadata (unit,
resolution, meaning); ``docs/csv-format.md`` documents the same columns, and a test keeps the
two in step.

Floats are written with a fixed resolution per unit rather than a fixed number of significant
digits, because a flight log mixes small and large magnitudes (a 1234.5 s timestamp must keep
its microseconds). Every float cell has exactly its column's decimals (``0.500000``, not
``0.5``): trailing zeros are kept because stripping them cell by cell cost more than the rest
of the row (``tools/bench/bench_station.py``). Missing values are empty cells, and NaN/inf are
written as ``nan``/``inf``/``-inf`` (read back by both ``float()`` and pandas).
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass, field, fields
from operator import attrgetter
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, TypeVar

from swarmctl.errors import DecodeError
from swarmctl.recording.cells import (
    Column,
    ColumnKind,
    RowsCells,
    cells_formatter,
    format_float,
    lines_formatter,
)

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.model import Alert

__all__ = [
    "EVENT_COLUMNS",
    "TICK_COLUMNS",
    "Column",
    "EventKind",
    "EventRecord",
    "Record",
    "TickRecord",
    "TickRows",
    "format_float",
]


def _column(
    kind: ColumnKind,
    unit: str,
    meaning: str,
    *,
    decimals: int = 0,
    default: object = None,
    required: bool = False,
    nullable: bool | None = None,
) -> Any:
    """A dataclass field whose metadata holds its :class:`Column` description.

    ``required`` fields have no default; ``nullable`` (by default: the default is None) fields
    are written as an empty cell when None.
    """
    if nullable is None:
        nullable = not required and default is None
    metadata = {"column": Column(kind, unit, meaning, decimals, optional=nullable)}
    if required:
        return field(metadata=metadata)
    return field(default=default, metadata=metadata)


def _metres(meaning: str) -> Any:
    return _column("float", "m", meaning, decimals=6)


def _degrees(meaning: str) -> Any:
    return _column("float", "deg", meaning, decimals=3)


class EventKind(enum.StrEnum):
    """What an event row is about; the value is what the events file says."""

    STATE = "state"
    """A flight-state change, text ``OLD -> NEW``."""
    LINK = "link"
    """A link change (connecting, ready, lost) or connect progress."""
    ALERT = "alert"
    """An operator alert, text ``<level>: <message>``."""
    KEY = "key"
    """A key the operator pressed, text the key name and the command it gave."""
    COMMAND = "command"
    """A command from a script or gesture, or one the station applied."""
    NOTE = "note"
    """Anything else worth a line on the timeline (flight start, configuration used …)."""


@dataclass(frozen=True, slots=True)
class TickRecord:
    """One vehicle at one control tick: measurement, setpoint, command, PID terms, link health.

    Field order is the CSV column order and is a stable format users script against: new
    columns are only ever appended (see docs/csv-format.md).
    """

    t_s: float = _column(
        "float",
        "s",
        "station time of the tick (monotonic, shared with events)",
        decimals=6,
        required=True,
    )
    vehicle: str = _column("text", "", "vehicle name from the configuration", required=True)
    state: str = _column("text", "", "flight state (GROUNDED, TAKEOFF, HOVER …)", required=True)
    x_m: float | None = _metres("measured x position (mocap, world frame)")
    y_m: float | None = _metres("measured y position (mocap, world frame)")
    z_m: float | None = _metres("measured z position (mocap, world frame, up)")
    yaw_deg: float | None = _degrees("measured yaw (mocap, world frame, CCW from +x)")
    sp_x_m: float | None = _metres("setpoint x")
    sp_y_m: float | None = _metres("setpoint y")
    sp_z_m: float | None = _metres("setpoint z")
    sp_yaw_deg: float | None = _degrees("setpoint yaw")
    roll_cmd_deg: float = _column("float", "deg", "roll command sent", decimals=3, default=0.0)
    pitch_cmd_deg: float = _column("float", "deg", "pitch command sent", decimals=3, default=0.0)
    yawrate_cmd_dps: float = _column(
        "float", "deg/s", "yaw-rate command sent", decimals=3, default=0.0
    )
    thrust_cmd: int = _column("int", "counts", "thrust command sent (0-65535)", default=0)
    vbat_V: float | None = _column(  # noqa: N815 - the published column name carries the unit V
        "float", "V", "battery voltage reported by the vehicle", decimals=3
    )
    ack_rate: float | None = _column(
        "float", "1", "fraction of recent packets acknowledged (0-1)", decimals=4
    )
    latency_ms: float | None = _column(
        "float", "ms", "radio round trip of this tick's setpoint (send to ack)", decimals=3
    )
    mocap_age_ms: float | None = _column(
        "float", "ms", "age of the pose the controller used", decimals=3
    )
    x_p_deg: float | None = _column("float", "deg", "x loop P term (tilt)", decimals=4)
    x_i_deg: float | None = _column("float", "deg", "x loop I term (tilt)", decimals=4)
    x_d_deg: float | None = _column("float", "deg", "x loop D term (tilt)", decimals=4)
    y_p_deg: float | None = _column("float", "deg", "y loop P term (tilt)", decimals=4)
    y_i_deg: float | None = _column("float", "deg", "y loop I term (tilt)", decimals=4)
    y_d_deg: float | None = _column("float", "deg", "y loop D term (tilt)", decimals=4)
    z_p_counts: float | None = _column("float", "counts", "z loop P term (thrust)", decimals=1)
    z_i_counts: float | None = _column("float", "counts", "z loop I term (thrust)", decimals=1)
    z_d_counts: float | None = _column("float", "counts", "z loop D term (thrust)", decimals=1)
    yaw_p_dps: float | None = _column("float", "deg/s", "yaw loop P term (rate)", decimals=3)
    yaw_i_dps: float | None = _column("float", "deg/s", "yaw loop I term (rate)", decimals=3)
    yaw_d_dps: float | None = _column("float", "deg/s", "yaw loop D term (rate)", decimals=3)
    cf_roll_deg: float | None = _degrees("roll the vehicle reports (onboard estimate)")
    cf_pitch_deg: float | None = _degrees("pitch the vehicle reports (onboard estimate)")
    cf_yaw_deg: float | None = _degrees("yaw the vehicle reports (onboard estimate)")
    yaw_offset_deg: float | None = _degrees("mocap yaw minus vehicle yaw from the yaw sync")
    tick_period_ms: float | None = _column(
        "float", "ms", "time since the previous tick started", decimals=3
    )
    compute_us: float | None = _column(
        "float", "µs", "time spent computing this vehicle's control step", decimals=1
    )
    link_acked: bool | None = _column("bool", "0/1", "1 when this tick's setpoint was acked")
    link_retries: int | None = _column(
        "int", "count", "retransmissions the radio needed for this tick's setpoint"
    )
    mocap_seq: int | None = _column("int", "count", "sequence number of the pose used")
    mocap_skipped: int | None = _column(
        "int", "count", "poses dropped since the last tick because a newer one came"
    )
    est_x_m: float | None = _metres("x the vehicle estimates itself at (stateEstimate.x)")
    est_y_m: float | None = _metres("y the vehicle estimates itself at (stateEstimate.y)")
    est_z_m: float | None = _metres("z the vehicle estimates itself at (stateEstimate.z)")
    ctrl_x_m: float | None = _metres("x its own controller aims at (ctrltarget.x)")
    ctrl_y_m: float | None = _metres("y its own controller aims at (ctrltarget.y)")
    ctrl_z_m: float | None = _metres("z its own controller aims at (ctrltarget.z)")

    def to_row(self) -> tuple[str, ...]:
        """The CSV cells of this record, in :data:`TICK_COLUMNS` order."""
        return _to_row(self)

    def to_text(self) -> str:
        """The CSV line of this record, as ``csv.writer`` writes :meth:`to_row` (CRLF ended)."""
        return _TICK_LINES((_tick_values(self),))

    @classmethod
    def from_row(cls, row: Mapping[str, str]) -> TickRecord:
        """Parse a ``csv.DictReader`` row back into a record.

        Raises:
            DecodeError: when a column is missing or a cell does not parse.
        """
        return _from_row(cls, row)


@dataclass(frozen=True, slots=True)
class EventRecord:
    """Something that happened at one instant, on the same timeline as the tick rows."""

    t_s: float = _column("float", "s", "station time of the event", decimals=6, required=True)
    vehicle: str | None = _column(
        "text",
        "",
        "vehicle it concerns; empty for the whole station",
        required=True,
        nullable=True,
    )
    # _column returns a dataclasses.field, not a shared default value.
    kind: EventKind = _column(  # noqa: RUF009
        "kind", "", "state, link, alert, key, command or note", required=True
    )
    text: str = _column("text", "", "what happened, in words", required=True)

    @classmethod
    def from_alert(cls, alert: Alert) -> EventRecord:
        """The event row for an operator alert (``kind=alert``, text ``<level>: <text>``)."""
        return cls(alert.t_s, alert.vehicle, EventKind.ALERT, f"{alert.level}: {alert.text}")

    def to_row(self) -> tuple[str, ...]:
        """The CSV cells of this record, in :data:`EVENT_COLUMNS` order."""
        return _to_row(self)

    @classmethod
    def from_row(cls, row: Mapping[str, str]) -> EventRecord:
        """Parse a ``csv.DictReader`` row back into a record.

        Raises:
            DecodeError: when a column is missing or a cell does not parse.
        """
        return _from_row(cls, row)


@dataclass(frozen=True, slots=True, eq=False)
class TickRows:
    """The tick rows of every vehicle at one control tick: cell values in ``TICK_COLUMNS`` order.

    The station sends one of these per tick rather than one :class:`TickRecord` per vehicle:
    building a 41-field frozen dataclass cost about 6 µs per vehicle per tick — as much as
    formatting its row — only for the sink to read every field back out
    (``tools/bench/bench_station.py``). The rows are written exactly as the equivalent
    records would be; :meth:`records` gives those records.

    Raises:
        ValueError: when a row does not have one value per tick column.
    """

    rows: tuple[tuple[Any, ...], ...]

    def __post_init__(self) -> None:
        width = len(TICK_COLUMNS)
        for row in self.rows:
            if len(row) != width:
                raise ValueError(f"a tick row has {width} values, got {len(row)}")

    def records(self) -> tuple[TickRecord, ...]:
        """The rows as typed records (for tests and tools; the sink does not need them)."""
        return tuple(TickRecord(*row) for row in self.rows)

    def to_rows(self) -> list[tuple[str, ...]]:
        """The CSV cells of every row, as ``TickRecord.to_row`` writes them."""
        return _TICK_CELLS(self.rows)

    def to_text(self) -> str:
        """The CSV lines of every row, as ``csv.writer`` writes :meth:`to_rows`: what the
        recorder buffers."""
        return _TICK_LINES(self.rows)


Record = TickRecord | TickRows | EventRecord

#: The tick file's header, exactly ``dataclasses.fields(TickRecord)``.
TICK_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(TickRecord))
#: The events file's header.
EVENT_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(EventRecord))


def _specs(cls: type[TickRecord | EventRecord]) -> tuple[tuple[str, Column], ...]:
    return tuple((f.name, f.metadata["column"]) for f in fields(cls))


#: Field names and column specs per record class, computed once at import.
_COLUMNS: Mapping[type, tuple[tuple[str, Column], ...]] = MappingProxyType(
    {TickRecord: _specs(TickRecord), EventRecord: _specs(EventRecord)}
)


def _row_formatter(cls: type[TickRecord | EventRecord], cells: RowsCells) -> RecordCells:
    """The row function of ``cls``: one attrgetter for every field, then its cells."""
    values_of = attrgetter(*(name for name, _ in _COLUMNS[cls]))
    return lambda record: cells((values_of(record),))[0]


def _to_row(record: object) -> tuple[str, ...]:
    return _ROW_FORMATTERS[type(record)](record)


RecordCells = Callable[[object], tuple[str, ...]]
_TICK_CELLS = cells_formatter(_COLUMNS[TickRecord])
_TICK_LINES = lines_formatter(_COLUMNS[TickRecord])
_tick_values = attrgetter(*TICK_COLUMNS)
_ROW_FORMATTERS: Mapping[type, RecordCells] = MappingProxyType(
    {
        TickRecord: _row_formatter(TickRecord, _TICK_CELLS),
        EventRecord: _row_formatter(EventRecord, cells_formatter(_COLUMNS[EventRecord])),
    }
)


def _parse_cell(text: str, name: str, column: Column) -> object:
    if text == "":
        if column.optional:
            return None
        if column.kind == "text":
            return ""
        raise DecodeError(f"column {name}: expected a value, got an empty cell")
    try:
        if column.kind == "float":
            return float(text)
        if column.kind == "int":
            return int(text)
        if column.kind == "bool":
            return {"1": True, "0": False}[text]
        if column.kind == "kind":
            return EventKind(text)
    except (ValueError, KeyError) as exc:
        raise DecodeError(f"column {name}: expected a {column.kind}, got {text!r}") from exc
    return text


_R = TypeVar("_R", TickRecord, EventRecord)


#: Columns appended after logs were already written without them: read as empty when absent.
_LATER_COLUMNS = frozenset(("est_x_m", "est_y_m", "est_z_m", "ctrl_x_m", "ctrl_y_m", "ctrl_z_m"))


def _from_row(cls: type[_R], row: Mapping[str, str]) -> _R:
    values: dict[str, Any] = {}
    for name, column in _COLUMNS[cls]:
        if name in _LATER_COLUMNS and name not in row:
            values[name] = None  # a log from before the column was added
            continue
        if name not in row or row[name] is None:
            raise DecodeError(f"expected column {name!r}, got columns {sorted(row)}")
        values[name] = _parse_cell(row[name], name, column)
    return cls(**values)
