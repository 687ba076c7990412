"""Trajectory tracking: how far each vehicle and the formation were from the setpoint (pure).

In onboard mode each vehicle flies an uploaded trajectory itself and the log's ``sp_*`` columns
are what its planner commanded (``swarmctl.flight.hl_planner``). The figure that judges such a
flight is the distance from the mocap position (``x_m``, ``y_m``, ``z_m``) to that setpoint
while the trajectory runs: per vehicle, and for the formation as all vehicles' samples pooled
(its p95 says how far off a vehicle typically was at the worst 5 % of moments; its max is the
single worst distance of any vehicle).

The trajectory window comes from the events file (docs/csv-format.md): an event whose text
starts with ``trajectory started`` opens it for its vehicle (every vehicle when the vehicle
cell is empty) and one starting with ``trajectory finished`` closes it; a window left open
ends with the vehicle's last row. A log without such events but with rows in the
``TRAJECTORY`` state uses those rows. A log with neither has no trajectory tracking figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.report.analysis import position_of, setpoint_of
from swarmctl.report.metrics import percentile, rms

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.recording.records import EventRecord, TickRecord
    from swarmctl.report.log import FlightLog

__all__ = [
    "TRAJECTORY_FINISHED",
    "TRAJECTORY_STARTED",
    "TRAJECTORY_STATE",
    "FormationTracking",
    "TrackingFigures",
    "formation_tracking",
    "trajectory_windows",
]

#: Event text (prefix) that marks the start of a trajectory run; a name or details may follow.
TRAJECTORY_STARTED = "trajectory started"
#: Event text (prefix) that marks its end.
TRAJECTORY_FINISHED = "trajectory finished"
#: The flight state of a vehicle flying a trajectory, when the log's state column has one.
TRAJECTORY_STATE = "TRAJECTORY"

Window = tuple[float, float]


@dataclass(frozen=True, slots=True)
class TrackingFigures:
    """Position-to-setpoint distance over the samples of one vehicle (or all of them)."""

    name: str
    samples: int
    rms_m: float | None
    p95_m: float | None
    max_m: float | None

    @classmethod
    def of(cls, name: str, errors: Sequence[float]) -> TrackingFigures:
        """The figures of ``errors`` (metres)."""
        return cls(
            name, len(errors), rms(errors), percentile(errors, 0.95), max(errors, default=None)
        )


@dataclass(frozen=True, slots=True)
class FormationTracking:
    """Tracking during trajectory flight: each vehicle, then the formation (pooled)."""

    vehicles: tuple[TrackingFigures, ...]
    formation: TrackingFigures
    source: str
    """Where the window came from: ``events`` or ``states``."""


def trajectory_windows(
    events: Sequence[EventRecord], vehicles: Sequence[str], last_t: dict[str, float]
) -> dict[str, list[Window]]:
    """The (start, end) times each vehicle flew a trajectory, from the events (module doc)."""
    windows: dict[str, list[Window]] = {vehicle: [] for vehicle in vehicles}
    open_at: dict[str, float] = {}
    for event in sorted(events, key=lambda e: e.t_s):
        text = event.text.strip()
        concerned = [event.vehicle] if event.vehicle else list(vehicles)
        if text.startswith(TRAJECTORY_STARTED):
            for vehicle in concerned:
                if vehicle in open_at:  # a restart ends the run before it
                    windows.setdefault(vehicle, []).append((open_at[vehicle], event.t_s))
                open_at[vehicle] = event.t_s
        elif text.startswith(TRAJECTORY_FINISHED):
            for vehicle in concerned:
                if vehicle in open_at:
                    windows.setdefault(vehicle, []).append((open_at.pop(vehicle), event.t_s))
    for vehicle, start in open_at.items():
        windows.setdefault(vehicle, []).append((start, last_t.get(vehicle, math.inf)))
    return windows


def _error(tick: TickRecord) -> float | None:
    position, setpoint = position_of(tick), setpoint_of(tick)
    if position is None or setpoint is None:
        return None
    return math.dist(position, setpoint)


def formation_tracking(log: FlightLog) -> FormationTracking | None:
    """Tracking figures during trajectory flight; None when the log shows no trajectory."""
    vehicles = log.vehicles
    ticks = {vehicle: log.ticks_of(vehicle) for vehicle in vehicles}
    last_t = {vehicle: rows[-1].t_s for vehicle, rows in ticks.items() if rows}
    windows = trajectory_windows(log.events, vehicles, last_t)
    source = "events"
    if not any(windows.values()):
        if not any(tick.state == TRAJECTORY_STATE for tick in log.ticks):
            return None
        source = "states"
    per_vehicle: list[TrackingFigures] = []
    pooled: list[float] = []
    for vehicle in vehicles:
        spans = windows.get(vehicle, [])
        errors = []
        for tick in ticks[vehicle]:
            if source == "events":
                inside = any(start <= tick.t_s <= end for start, end in spans)
            else:
                inside = tick.state == TRAJECTORY_STATE
            error = _error(tick) if inside else None
            if error is not None:
                errors.append(error)
        per_vehicle.append(TrackingFigures.of(vehicle, errors))
        pooled += errors
    return FormationTracking(tuple(per_vehicle), TrackingFigures.of("formation", pooled), source)
