"""Judge a scripted flight: each expectation of the script against the flight's log (pure).

The checks read only the typed rows of the tick and events files (docs/csv-format.md), so a
flight can be judged again later from its log. Script times are converted to station time with
``origin`` (the station time at which script time 0 was, see scripts/runner.py).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.recording.records import EventKind
from swarmctl.report.analysis import TRACKING_STATES, analyze_vehicle, tracking_errors

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from swarmctl.recording.records import EventRecord, TickRecord
    from swarmctl.report.log import FlightLog
    from swarmctl.scripts.schema import Expectation

__all__ = ["ExpectationResult", "check_expectation", "check_expectations"]

#: A step counts as "the step after t" when it starts no earlier than this before t (the
#: command goes through the station's queue before the setpoint moves).
_STEP_SLACK_S = 0.05
#: ``on_floor``: a vehicle whose mocap z is at most this is on the floor (landed or fallen).
FLOOR_M = 0.1
_STEP_METRICS = {
    "rise_time_below": ("rise_time_s", "s"),
    "settling_time_below": ("settling_time_s", "s"),
    "overshoot_below": ("overshoot_m", "m"),
}


@dataclass(frozen=True, slots=True)
class ExpectationResult:
    """The verdict on one expectation, with what was measured (in words, with units)."""

    expectation: Expectation
    passed: bool
    measured: str

    @property
    def description(self) -> str:
        """What was expected, in words."""
        return self.expectation.describe()


def _per_vehicle(
    names: Sequence[str], measure: Callable[[str], tuple[bool, str]]
) -> tuple[bool, str]:
    verdicts = [(name, *measure(name)) for name in names]
    if not verdicts:
        return False, "no vehicles in the log"
    passed = all(ok for _name, ok, _text in verdicts)
    return passed, "; ".join(f"{name} {text}" for name, _ok, text in verdicts)


def _step_metric(
    expectation: Expectation, ticks: list[TickRecord], origin: float
) -> tuple[bool, str]:
    metric, unit = _STEP_METRICS[expectation.kind]
    report = analyze_vehicle("", ticks, band_m=expectation.band_m)
    start = origin + expectation.after - _STEP_SLACK_S
    step = next((s for s in report.steps if s.step.start_s >= start), None)
    if step is None:
        return False, f"no setpoint step after {expectation.after:g} s"
    value = step.worst(metric)
    if value is None:
        return False, f"{metric} not reached"
    return value < float(expectation.value), f"{value:.3f} {unit}"


def _states_after(events: Sequence[EventRecord], vehicle: str) -> list[tuple[float, str]]:
    """(time, new state) of every state change event of ``vehicle``."""
    changes = []
    for event in events:
        if event.kind is EventKind.STATE and event.vehicle == vehicle and " -> " in event.text:
            new = event.text.split(" -> ", 1)[1].split(" ", 1)[0]
            changes.append((event.t_s, new))
    return changes


_ACKED = "safety stop: stop setpoints acked by "
#: The note of logs written before the safety stop said what it confirmed: ``stopped a, b in …``.
_OLD_ACKED = "stopped "


def _stop_reached(events: Sequence[EventRecord]) -> set[str]:
    """Vehicles that acked the safety stop, from its ``safety stop: stop setpoints acked by a,
    b (2 of 4) in … s`` note (``station.stop_plan.stop_lines``), or the older ``stopped a, b in
    … s`` one."""
    reached: set[str] = set()
    for event in events:
        if event.kind is not EventKind.NOTE:
            continue
        text = event.text
        if text.startswith(_ACKED) and " (" in text:
            names = text[len(_ACKED) : text.index(" (")]
        elif text.startswith(_OLD_ACKED) and " in " in text:
            names = text[len(_OLD_ACKED) : text.index(" in ")]
        else:
            continue
        reached.update(name for name in names.split(", ") if name != "none")
    return reached


_TAKEN_OVER = ": stopped by radio "


def _stops_confirmed(events: Sequence[EventRecord], name: str) -> list[tuple[float, str]]:
    """(time, by whom) of every stop ``name`` acked: another dongle's after an unplug (``radio
    1 gone: cf3, cf4: stopped by radio 0 (acked)``, ``radio.takeover``) or the safety stop's."""
    confirmed = []
    for event in events:
        if event.kind is not EventKind.NOTE:
            continue
        text = event.text
        if _TAKEN_OVER in text and text.endswith(" (acked)"):
            names = text[: text.index(_TAKEN_OVER)].rsplit(": ", 1)[-1].split(", ")
            by = "radio " + text[text.index(_TAKEN_OVER) + len(_TAKEN_OVER) :].split(" ")[0]
            if name in names:
                confirmed.append((event.t_s, by))
        elif name in _stop_reached([event]):
            confirmed.append((event.t_s, "the safety stop"))
    return confirmed


def _on_floor(
    rows: Sequence[TickRecord], start: float, end: float, origin: float
) -> tuple[bool, str]:
    """Airborne at ``start``, and on the floor (mocap) at every row from ``end`` on."""
    tracked = []  # fresh poses only: a hidden body's last pose is repeated in its rows
    seen = None
    for row in rows:
        if row.z_m is not None and row.mocap_seq != seen:
            tracked.append((row.t_s, row.z_m))
            seen = row.mocap_seq
    before = [z for t, z in tracked if t <= start]
    if not before or before[-1] <= FLOOR_M:
        return False, "not airborne at the window's start"
    airborne = [t for t, z in tracked if t >= start and z > FLOOR_M]
    last_up = airborne[-1] if airborne else start
    after = [z for t, z in tracked if t >= end]
    if not after:
        return False, "no pose after the window"
    down = all(z <= FLOOR_M for z in after)
    text = f"last above {FLOOR_M:g} m at {last_up - origin:.2f} s"
    return down, text if down else f"{text} (too late)"


def check_expectation(
    expectation: Expectation, log: FlightLog, origin: float = 0.0
) -> ExpectationResult:
    """Check one expectation against ``log``."""
    names = expectation.vehicles or log.vehicles
    ticks = {name: log.ticks_of(name) for name in names}
    kind, value = expectation.kind, expectation.value
    start, end = (-math.inf, math.inf)
    if expectation.window is not None:
        start, end = origin + expectation.window[0], origin + expectation.window[1]

    def measure(name: str) -> tuple[bool, str]:
        rows = ticks[name]
        if not rows:
            return False, "has no rows"
        if kind in _STEP_METRICS:
            return _step_metric(expectation, rows, origin)
        if kind == "max_tracking_error_below":
            errors = tracking_errors(rows, TRACKING_STATES, start, end)
            if not errors:
                return False, "never tracked a setpoint in the window"
            worst = max(errors)
            return worst < float(value), f"{worst:.3f} m"
        if kind == "tracking_error_p95_below":
            errors = sorted(tracking_errors(rows, TRACKING_STATES, start, end))
            if not errors:
                return False, "never tracked a setpoint in the window"
            p95 = errors[min(len(errors) - 1, math.ceil(0.95 * len(errors)) - 1)]
            return p95 < float(value), f"p95 {p95:.3f} m (max {errors[-1]:.3f} m)"
        if kind == "on_floor":
            return _on_floor(rows, start, end, origin)
        if kind in ("all_landed", "final_state"):
            wanted = "GROUNDED" if kind == "all_landed" else str(value)
            return rows[-1].state == wanted, rows[-1].state
        if kind == "no_crash":
            crashed = [r.t_s for r in rows if r.state == "EMERGENCY"]
            return not crashed, "ok" if not crashed else f"EMERGENCY at {crashed[0] - origin:.2f} s"
        if kind == "state_change":
            times = [t for t, new in _states_after(log.events, name) if new == value]
            inside = [t for t in times if start <= t <= end]
            if inside:
                return True, f"{value} at {inside[0] - origin:.2f} s"
            seen = f"{value} at {times[0] - origin:.2f} s" if times else f"never {value}"
            return False, seen
        if kind == "no_stale_data":
            ages = [r.mocap_age_ms for r in rows if r.state in TRACKING_STATES and r.mocap_age_ms]
            worst_age = max(ages, default=0.0)
            # Stale means older than the threshold (the failsafe fires at "> 100 ms").
            return worst_age <= float(value), f"max {worst_age:.1f} ms"
        if kind == "stop_confirmed":
            stops = _stops_confirmed(log.events, name)
            acked = [(t, by) for t, by in stops if start <= t <= end]
            if acked:
                return True, f"acked {acked[0][1]}'s stop at {acked[0][0] - origin:.2f} s"
            seen = f"first at {stops[0][0] - origin:.2f} s" if stops else "never"
            return False, f"no acked stop in the window ({seen})"
        reached = name in _stop_reached(log.events)
        motors_off = rows[-1].thrust_cmd == 0
        text = f"{'reached' if reached else 'NOT reached'}, last thrust {rows[-1].thrust_cmd}"
        return reached and motors_off, text

    passed, measured = _per_vehicle(list(names), measure)
    return ExpectationResult(expectation, passed, measured)


def check_expectations(
    expectations: Sequence[Expectation], log: FlightLog, origin: float = 0.0
) -> list[ExpectationResult]:
    """Check every expectation, in the script's order."""
    return [check_expectation(expectation, log, origin) for expectation in expectations]
