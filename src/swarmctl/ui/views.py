"""Pure views: a ``SwarmSnapshot`` in, rich renderables out, no IO (design.md lesson 13).

Everything the operator sees is a function of one immutable snapshot, so every screen can be
rendered to a ``Console(file=io.StringIO())`` and compared with a golden string. Colour carries
the warnings the operator must not miss: stale mocap and lost links in red, a low battery in
yellow. The same colours are also spelled out in text (``STALE``, ``LOST``), because colour is
lost in logs and on monochrome terminals.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING

from rich import box
from rich.console import Group
from rich.panel import Panel
from rich.text import Span, Text

from swarmctl.commands import KEY_HELP
from swarmctl.model import SwarmSnapshot

if TYPE_CHECKING:
    from rich.console import RenderableType

    from swarmctl.config.schema import StationConfig
    from swarmctl.model import Alert, LoopTiming, Vec3, VehicleSnapshot

__all__ = [
    "ALERT_LIMIT",
    "NARROW_LEAVES_OUT",
    "NARROW_WIDTH",
    "READY",
    "TABLE_WIDTH",
    "SnapshotSource",
    "ViewThresholds",
    "alerts_panel",
    "format_vec",
    "key_footer",
    "state_word",
    "status_line",
    "swarm_view",
    "timing_line",
    "vehicle_table",
    "waiting_view",
]

#: Where the UI and the headless logger get "the newest snapshot": newest wins, no backlog.
#: None until the station has published its first snapshot.
SnapshotSource = Callable[[], SwarmSnapshot | None]

#: Alerts shown in the panel (newest first); older ones are counted, not shown.
ALERT_LIMIT = 5

MISSING = "-"
"""What a cell shows for a value that is not known yet."""

_LEVEL_STYLES = MappingProxyType({"error": "bold red", "warning": "yellow", "info": ""})


@dataclass(frozen=True, slots=True)
class ViewThresholds:
    """When a value turns red or yellow; the defaults are the configuration's defaults."""

    low_battery_v: float = 3.1
    """Battery below this is yellow (FlightConfig.low_battery_v)."""
    stale_mocap_ms: float = 100.0
    """Mocap older than this is red (MocapConfig.stale_after_s)."""
    poor_ack_rate: float = 0.8
    """Ack rate below this is yellow: the link still works but is losing packets."""

    @classmethod
    def from_config(cls, config: StationConfig) -> ViewThresholds:
        """The thresholds a station configuration implies."""
        return cls(
            low_battery_v=config.flight.low_battery_v,
            stale_mocap_ms=config.mocap.stale_after_s * 1000.0,
        )


def format_vec(vector: Vec3 | None) -> str:
    """A position as ``+x.xx +y.yy +z.zz`` in metres (cm resolution is what an eye needs)."""
    if vector is None:
        return MISSING
    return " ".join(f"{c:+.2f}" for c in vector)


def _number(value: float | None, spec: str) -> str:
    return MISSING if value is None else format(value, spec)


#: One table cell: its text and its rich style ("" for none).
_Cell = tuple[str, str]


def _mocap_cell(vehicle: VehicleSnapshot, thresholds: ViewThresholds) -> _Cell:
    age, rate = vehicle.mocap_age_ms, vehicle.mocap_rate_hz
    if age is None:
        return (MISSING, "red" if vehicle.link == "ready" else "")
    if age > thresholds.stale_mocap_ms:
        return (f"STALE {_age(age)}", "bold red")
    rate_text = "" if rate is None else f" {rate:.0f}Hz"
    return (f"{_age(age)}{rate_text}", "")


def _age(age_ms: float) -> str:
    return f"{age_ms:.0f}ms" if age_ms < 10_000 else f"{age_ms / 1000:.0f}s"


def _link_cell(vehicle: VehicleSnapshot, thresholds: ViewThresholds) -> _Cell:
    if vehicle.link == "lost":
        return ("LOST", "bold red")
    if vehicle.ack_rate is None:
        return (MISSING, "")
    style = "yellow" if vehicle.ack_rate < thresholds.poor_ack_rate else ""
    return (f"{vehicle.ack_rate * 100:.0f}%", style)


def _battery_cell(vehicle: VehicleSnapshot, thresholds: ViewThresholds) -> _Cell:
    if vehicle.vbat_v is None:
        return (MISSING, "")
    low = vehicle.vbat_v < thresholds.low_battery_v
    return (f"{vehicle.vbat_v:.2f}", "bold yellow" if low else "")


#: What the state column says about a grounded vehicle that a take-off would accept.
READY = "ready"


def state_word(vehicle: VehicleSnapshot) -> str:
    """The state column: ``ready`` on the ground when ``t`` would take it off, else the state.

    So a row says ``connecting`` (and the step) while it connects, ``GROUNDED`` while it is
    down but cannot take off yet (stale mocap, low battery, outside the geofence …), ``ready``
    once it can, and the flight state (``TAKEOFF``, ``HOVER`` …) in the air.
    """
    return READY if vehicle.ready else vehicle.state


def _vehicle_row(
    index: int, vehicle: VehicleSnapshot, selected: bool, thresholds: ViewThresholds
) -> tuple[_Cell, ...]:
    name_style = "bold red" if vehicle.link == "lost" else ("bold" if selected else "")
    key = (f"{'>' if selected else ' '}{index if index <= 9 else ' '}", "bold")
    name = (vehicle.name, name_style)
    if vehicle.link == "connecting":
        # The flight state says nothing yet; the link state and its progress do.
        return (key, name, ("connecting", "yellow"), (vehicle.progress, "yellow"))
    return (
        key,
        name,
        (state_word(vehicle), "bold green" if vehicle.ready else ""),
        (format_vec(vehicle.position), ""),
        (format_vec(vehicle.setpoint), ""),
        (_number(vehicle.error_m, ".3f"), ""),
        (str(vehicle.thrust_cmd), ""),
        _battery_cell(vehicle, thresholds),
        _link_cell(vehicle, thresholds),
        (_number(vehicle.latency_p95_ms, ".1f"), ""),
        _mocap_cell(vehicle, thresholds),
    )


#: (header, width, right-aligned) of the vehicle table: 99 columns with the separators. Names
#: longer than 8 and states longer than 10 are cut with an ellipsis.
_COLUMNS: tuple[tuple[str, int, bool], ...] = (
    ("#", 2, False),
    ("vehicle", 8, False),
    ("state", 10, False),
    ("position m", 17, False),
    ("setpoint m", 17, False),
    ("err m", 5, True),
    ("thrust", 6, True),
    ("V", 4, True),
    ("ack", 4, True),
    ("p95ms", 5, True),
    ("mocap", 11, False),
)
_Columns = tuple[tuple[str, int, bool], ...]
TABLE_WIDTH = sum(width for _, width, _ in _COLUMNS) + len(_COLUMNS) - 1
"""Columns of the whole table, separators included (99)."""
#: What a narrow table leaves out (``narrow=True``): the setpoint and the thrust, which the
#: position and the error stand for, so that the link and mocap columns fit 80 columns.
NARROW_LEAVES_OUT = ("setpoint m", "thrust")
_NARROW_KEPT = tuple(i for i, (name, _, _) in enumerate(_COLUMNS) if name not in NARROW_LEAVES_OUT)
_NARROW_COLUMNS: _Columns = tuple(_COLUMNS[i] for i in _NARROW_KEPT)
#: Columns of the narrow table, separators included (74).
NARROW_WIDTH = sum(width for _, width, _ in _NARROW_COLUMNS) + len(_NARROW_COLUMNS) - 1


def _fit(text: str, width: int, right: bool, last: bool) -> str:
    if len(text) > width:
        text = text[: width - 1] + "…"
    if right:
        return text.rjust(width)
    return text if last else text.ljust(width)


#: One table line: its text and its styled spans (start, end, style) within it.
_Line = tuple[str, tuple[tuple[int, int, str], ...]]


def _row_line(cells: Sequence[_Cell], columns: _Columns = _COLUMNS, style: str = "") -> _Line:
    """The cells fitted to their columns, as one string and the spans of their styles.

    Strings and spans rather than ``Text.append`` per cell: appending costs a few µs per call,
    and a 49-row table had over a thousand of them per frame.
    """
    parts: list[str] = []
    spans: list[tuple[int, int, str]] = []
    at = 0
    last = len(cells) - 1
    for position, ((_, width, right), (text, cell_style)) in enumerate(
        zip(columns, cells, strict=False)
    ):
        if position:
            parts.append(" ")
            at += 1
        fitted = _fit(text, width, right, position == last)
        if cell_style or style:
            spans.append((at, at + len(fitted), cell_style or style))
        parts.append(fitted)
        at += len(fitted)
    return "".join(parts), tuple(spans)


def _head(columns: _Columns, width: int) -> tuple[_Line, _Line]:
    """The header line and the rule under it."""
    header = _row_line([(name, "") for name, _, _ in columns], columns, style="bold")
    return header, ("─" * width, ((0, width, "dim"),))


_HEAD = _head(_COLUMNS, TABLE_WIDTH)
_NARROW_HEAD = _head(_NARROW_COLUMNS, NARROW_WIDTH)


def _join_lines(lines: Sequence[_Line]) -> Text:
    """The lines as one no-wrap ``Text``, built at once from their strings and spans."""
    spans: list[Span] = []
    at = 0
    for line, line_spans in lines:
        spans.extend(Span(at + start, at + end, style) for start, end, style in line_spans)
        at += len(line) + 1
    return Text("\n".join(line for line, _ in lines), no_wrap=True, overflow="crop", spans=spans)


def vehicle_table(
    snapshot: SwarmSnapshot,
    thresholds: ViewThresholds | None = None,
    *,
    rows: Sequence[int] | None = None,
    pinned: int | None = None,
    narrow: bool = False,
) -> Text:
    """One row per vehicle: state, position, setpoint, error, thrust, battery and link health.

    ``#`` is the number key that selects the vehicle and ``>`` marks the vehicles the keys act
    on (every row when nothing is selected). While a link is still connecting, the row shows
    the connect progress instead of numbers; ``state`` says ``ready`` (green) for a grounded
    vehicle that would take off (``state_word``). ``p95ms`` is the 95th percentile of the radio
    round trip; ``mocap`` the age of the newest pose and the pose rate.

    The columns have fixed widths and the table is one ``Text``, not a rich ``Table``: laying
    out a ``Table`` costs milliseconds per frame, and the view is drawn ten times a second in
    the same event loop as the 100 Hz control ticks.

    ``rows`` (indices into ``snapshot.vehicles``) shows only those vehicles, so a paged view
    builds only the rows on screen (``ui.pager``); ``pinned`` is shown first, above them.
    ``narrow`` leaves out ``NARROW_LEAVES_OUT`` (the paged view on an 80-column terminal).
    """
    thresholds = thresholds or ViewThresholds()
    columns = _NARROW_COLUMNS if narrow else _COLUMNS
    lines = list(_NARROW_HEAD if narrow else _HEAD)
    vehicles = snapshot.vehicles
    shown = range(len(vehicles)) if rows is None else rows
    for index in shown if pinned is None else (pinned, *shown):
        vehicle = vehicles[index]
        selected = snapshot.selected is None or snapshot.selected == vehicle.name
        cells = _vehicle_row(index + 1, vehicle, selected, thresholds)
        if narrow:
            cells = tuple(cells[i] for i in _NARROW_KEPT if i < len(cells))
        lines.append(_row_line(cells, columns))
    return _join_lines(lines)


def alerts_panel(alerts: Sequence[Alert], *, limit: int = ALERT_LIMIT, wrap: bool = True) -> Panel:
    """The newest ``limit`` alerts, newest first, coloured by level.

    ``wrap=False`` cuts a long alert at the panel's edge instead of wrapping it, so the panel
    is exactly ``limit`` + 2 lines high (the paged view counts its lines).
    """
    newest = sorted(alerts, key=lambda alert: alert.t_s, reverse=True)
    lines = Text() if wrap else Text(no_wrap=True, overflow="ellipsis")
    for alert in newest[:limit]:
        if lines:
            lines.append("\n")
        who = f"{alert.vehicle}: " if alert.vehicle else ""
        lines.append(f"{alert.t_s:8.1f}s ", style="dim")
        lines.append(f"{alert.level:<7} ", style=_LEVEL_STYLES.get(alert.level, ""))
        lines.append(f"{who}{alert.text}")
    if not newest:
        lines.append("no alerts", style="dim")
    hidden = len(newest) - limit
    title = "alerts" if hidden <= 0 else f"alerts (+{hidden} older)"
    return Panel(lines, title=title, title_align="left", box=box.ROUNDED, expand=True)


def timing_line(timing: LoopTiming) -> Text:
    """Control-loop health: tick period mean/p99, compute time, late ticks (seed Fig. 4.13)."""
    text = Text("loop ", style="bold")
    if timing.ticks == 0:
        text.append("no ticks yet", style="dim")
        return text
    text.append(f"{timing.period_mean_ms:.1f} ms mean, {timing.period_p99_ms:.1f} ms p99")
    text.append(f" | compute {timing.compute_mean_us:.0f} µs mean, ")
    text.append(f"{timing.compute_p99_us:.0f} µs p99")
    text.append(" | late ")
    text.append(str(timing.late_ticks), style="bold yellow" if timing.late_ticks else "")
    text.append(f" of {timing.ticks} ticks")
    return text


def status_line(snapshot: SwarmSnapshot) -> Text:
    """Station time, what the keys act on, follow mode, and whether the station is quitting."""
    text = Text("swarmctl", style="bold")
    text.append(f"  t={snapshot.t_s:.1f}s")
    text.append(f"  keys act on: {snapshot.selected or 'all'}")
    text.append(f"  follow: {'on' if snapshot.follow else 'off'}")
    if snapshot.quitting:
        text.append("  QUITTING: landing, then exit", style="bold yellow")
    return text


def key_footer(key_help: Sequence[tuple[str, str]] = KEY_HELP) -> Text:
    """The key map, one ``key action`` pair after the other, wrapping at the console width."""
    text = Text()
    for position, (key, action) in enumerate(key_help):
        if position:
            text.append("  ")
        text.append(key, style="bold reverse")
        text.append(f" {action}")
    return text


def swarm_view(snapshot: SwarmSnapshot, thresholds: ViewThresholds | None = None) -> Group:
    """The whole screen: status line, vehicle table, timing line, alerts, key map."""
    parts: list[RenderableType] = [
        status_line(snapshot),
        vehicle_table(snapshot, thresholds),
        timing_line(snapshot.timing),
        alerts_panel(snapshot.alerts),
        key_footer(),
    ]
    return Group(*parts)


def waiting_view() -> Group:
    """What the screen shows before the station's first snapshot."""
    return Group(Text("swarmctl  waiting for the station...", style="bold"), key_footer())
