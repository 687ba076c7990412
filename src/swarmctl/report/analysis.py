"""Per-vehicle analysis of a flight log: its steps, tracking error, loop and link health (pure).

``swarmctl report`` shows this; scripted flights check expectations against it. The step
figures are those of the seed's Fig. 6.3 (seed.md, "Results to reproduce"), measured per axis
on every setpoint move of at least ``min_step_m`` (take-off ramps and gotos included).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.report.metrics import (
    AXES,
    SetpointStep,
    StepResponse,
    Summary,
    find_steps,
    rms,
    step_response,
    summarize,
)

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.model import Vec3
    from swarmctl.recording.records import TickRecord

__all__ = [
    "TRACKING_STATES",
    "StepReport",
    "VehicleReport",
    "analyze_vehicle",
    "position_of",
    "setpoint_of",
    "tracking_errors",
]

#: States in which the vehicle is meant to hold or track its setpoint (``TRAJECTORY``: flying an
#: uploaded trajectory onboard, when the station's states name it; ``report.tracking``).
TRACKING_STATES = frozenset({"HOVER", "GOTO", "FOLLOW", "TRAJECTORY"})


@dataclass(frozen=True, slots=True)
class StepReport:
    """One setpoint step and the response of each axis that moved by more than the band."""

    step: SetpointStep
    axes: tuple[StepResponse, ...]

    def worst(self, metric: str) -> float | None:
        """The largest value of ``metric`` over the axes; None if any axis lacks it."""
        values: list[float | None] = [getattr(axis, metric) for axis in self.axes]
        known = [abs(v) for v in values if v is not None]
        if not known or len(known) < len(values):
            return None
        return max(known)


@dataclass(frozen=True, slots=True)
class VehicleReport:
    """What one vehicle's rows say about its flight."""

    vehicle: str
    steps: tuple[StepReport, ...]
    rms_tracking_error_m: float | None
    max_tracking_error_m: float | None
    tick_period_ms: Summary
    ack_rate: float | None
    mocap_age_ms: Summary
    states: tuple[str, ...]
    """The states it went through, consecutive repeats removed."""


def position_of(tick: TickRecord) -> Vec3 | None:
    """The measured position of a row, None while unknown."""
    if tick.x_m is None or tick.y_m is None or tick.z_m is None:
        return None
    return (tick.x_m, tick.y_m, tick.z_m)


def setpoint_of(tick: TickRecord) -> Vec3 | None:
    """The position setpoint of a row, None while there is none."""
    if tick.sp_x_m is None or tick.sp_y_m is None or tick.sp_z_m is None:
        return None
    return (tick.sp_x_m, tick.sp_y_m, tick.sp_z_m)


def tracking_errors(
    ticks: Sequence[TickRecord],
    states: frozenset[str] = TRACKING_STATES,
    start_s: float = -math.inf,
    end_s: float = math.inf,
) -> list[float]:
    """Distance from position to setpoint in the rows of ``states`` between the two times."""
    errors = []
    for tick in ticks:
        if tick.state not in states or not start_s <= tick.t_s <= end_s:
            continue
        position, setpoint = position_of(tick), setpoint_of(tick)
        if position is not None and setpoint is not None:
            errors.append(math.dist(position, setpoint))
    return errors


def _step_report(ticks: Sequence[TickRecord], step: SetpointStep, band_m: float) -> StepReport:
    times = [tick.t_s for tick in ticks]
    responses = []
    for index, axis in enumerate(AXES):
        initial, target = step.initial[index], step.target[index]
        if abs(target - initial) <= band_m:
            continue
        values = [getattr(tick, f"{axis}_m") for tick in ticks]
        responses.append(
            step_response(
                times,
                values,
                axis=axis,
                start_s=step.start_s,
                end_s=step.window_end_s,
                initial=initial,
                target=target,
                band_m=band_m,
            )
        )
    return StepReport(step, tuple(responses))


def analyze_vehicle(
    vehicle: str, ticks: Sequence[TickRecord], *, band_m: float = 0.05, min_step_m: float = 0.1
) -> VehicleReport:
    """Analyse one vehicle's rows (in time order)."""
    times = [tick.t_s for tick in ticks]
    steps = find_steps(times, [setpoint_of(tick) for tick in ticks], min_step_m)
    errors = tracking_errors(ticks)
    acked = [tick.link_acked for tick in ticks if tick.link_acked is not None]
    # Per-tick ack flags when the log has them, else the station's windowed ack rate column.
    rates = [tick.ack_rate for tick in ticks if tick.ack_rate is not None]
    states: list[str] = []
    for tick in ticks:
        if not states or states[-1] != tick.state:
            states.append(tick.state)
    return VehicleReport(
        vehicle=vehicle,
        steps=tuple(_step_report(ticks, step, band_m) for step in steps),
        rms_tracking_error_m=rms(errors),
        max_tracking_error_m=max(errors, default=None),
        tick_period_ms=summarize([tick.tick_period_ms for tick in ticks]),
        ack_rate=(
            sum(acked) / len(acked) if acked else (sum(rates) / len(rates) if rates else None)
        ),
        mocap_age_ms=summarize([tick.mocap_age_ms for tick in ticks]),
        states=tuple(states),
    )
