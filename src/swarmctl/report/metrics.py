"""Step-response and flight-quality metrics over logged samples (pure arithmetic).

The seed judged its controller by the step response of Fig. 6.3 (seed.md, "Results to
reproduce"): rise time 1–2 s, settling time 5–10 s. These functions compute the same figures
from a flight log's samples, plus what the seed's Fig. 5.1 shows by eye (tracking error) and
what the log adds (tick period, ack rate, mocap age; docs/csv-format.md). Times are arguments
(``t_s`` of the rows); nothing here reads a clock or a file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.model import Vec3

__all__ = [
    "AXES",
    "SetpointStep",
    "StepResponse",
    "Summary",
    "find_steps",
    "percentile",
    "rms",
    "step_response",
    "summarize",
]

AXES = ("x", "y", "z")
#: A setpoint that moved more than this over the last ``MOVING_WINDOW`` ticks is moving
#: (0.03 m/s at 100 Hz: slower than any goto, take-off ramp or hand motion worth judging).
MOVING_M = 0.003
MOVING_WINDOW = 10
#: Within this of a move's first (last) setpoint, the setpoint is still at its start (end).
_STILL_M = 0.001
#: Seconds over which the steady-state error is averaged, at the end of a step's window.
STEADY_WINDOW_S = 1.0


@dataclass(frozen=True, slots=True)
class SetpointStep:
    """One move of the setpoint: it left ``initial`` at ``start_s`` and reached ``target``.

    ``end_s`` is when the setpoint stopped moving (a take-off ramp or a speed-limited goto takes
    time; a pure step has ``end_s == start_s``); ``window_end_s`` is when the next move began or
    the samples ended, the end of the window the response is judged in.
    """

    start_s: float
    end_s: float
    window_end_s: float
    initial: Vec3
    target: Vec3

    @property
    def size_m(self) -> float:
        """Straight-line length of the move."""
        return math.dist(self.initial, self.target)


@dataclass(frozen=True, slots=True)
class StepResponse:
    """How one axis answered one setpoint step (times from the step's start)."""

    axis: str
    initial: float
    target: float
    rise_time_s: float | None
    """10 % → 90 % of the step; None when it never reached 90 %."""
    settling_time_s: float | None
    """Until the value stays within the band of the target; None when it never settles."""
    overshoot_m: float
    """Largest excursion past the target, in the step's direction (0 when none)."""
    steady_state_error_m: float | None
    """Mean of target − value over the last second of the window."""

    @property
    def overshoot_pct(self) -> float:
        """Overshoot as a percentage of the step size."""
        size = abs(self.target - self.initial)
        return 100.0 * self.overshoot_m / size if size > 0 else 0.0


def find_steps(
    times: Sequence[float], setpoints: Sequence[Vec3 | None], min_size_m: float = 0.05
) -> list[SetpointStep]:
    """The setpoint moves of one vehicle, each at least ``min_size_m`` long.

    A tick is *moving* when the setpoint is more than ``MOVING_M`` away from where it was
    ``MOVING_WINDOW`` ticks earlier: a follow setpoint carries the leader's mocap noise
    (~0.2 mm a tick), which must not count as motion. A tick without a setpoint (grounded,
    stopped) is never moving. Each move starts at its last still tick and ends at its first.
    """
    n = len(times)
    moving = [False] * n
    for i in range(MOVING_WINDOW, n):
        now, before = setpoints[i], setpoints[i - MOVING_WINDOW]
        moving[i] = now is not None and before is not None and math.dist(now, before) > MOVING_M
    runs: list[tuple[int, int]] = []
    i = 0
    while i < n:
        if not moving[i]:
            i += 1
            continue
        j = i
        while j + 1 < n and moving[j + 1]:
            j += 1
        runs.append(
            (_refine(setpoints, i - MOVING_WINDOW, i), _refine(setpoints, j, j - MOVING_WINDOW))
        )
        i = j + 1
    steps: list[SetpointStep] = []
    for number, (first, last) in enumerate(runs):
        initial, target = setpoints[first], setpoints[last]
        if initial is None or target is None or math.dist(initial, target) < min_size_m:
            continue
        window_end = last
        following = runs[number + 1][0] if number + 1 < len(runs) else n
        while window_end + 1 < following and setpoints[window_end + 1] is not None:
            window_end += 1
        steps.append(SetpointStep(times[first], times[last], times[window_end], initial, target))
    return steps


def _refine(setpoints: Sequence[Vec3 | None], anchor: int, toward: int) -> int:
    """From ``anchor`` toward ``toward``, the last index still within 1 mm of the anchor."""
    reference = setpoints[anchor]
    step = 1 if toward > anchor else -1
    best = anchor
    for k in range(anchor + step, toward + step, step):
        point = setpoints[k]
        if reference is None or point is None or math.dist(point, reference) > _STILL_M:
            break
        best = k
    return best


def step_response(
    times: Sequence[float],
    values: Sequence[float | None],
    *,
    axis: str,
    start_s: float,
    end_s: float,
    initial: float,
    target: float,
    band_m: float,
) -> StepResponse:
    """Rise time, settling time, overshoot and steady-state error of one axis in one window.

    ``band_m`` is the settling band around the target (the seed's plots read as 5 cm).
    """
    samples = [
        (t - start_s, v)
        for t, v in zip(times, values, strict=True)
        if v is not None and start_s <= t <= end_s
    ]
    step = target - initial
    direction = 1.0 if step >= 0 else -1.0
    rise = None
    if samples and step != 0:
        t10 = next((t for t, v in samples if (v - initial) / step >= 0.1), None)
        t90 = next((t for t, v in samples if (v - initial) / step >= 0.9), None)
        if t10 is not None and t90 is not None:
            rise = t90 - t10
    settling: float | None = None
    if samples:
        outside = [i for i, (_t, v) in enumerate(samples) if abs(v - target) > band_m]
        if not outside:
            settling = 0.0
        elif outside[-1] + 1 < len(samples):
            settling = samples[outside[-1] + 1][0]
    overshoot = max((max(0.0, (v - target) * direction) for _t, v in samples), default=0.0)
    steady = None
    if samples:
        last_t = samples[-1][0]
        tail = [target - v for t, v in samples if t >= last_t - STEADY_WINDOW_S]
        steady = sum(tail) / len(tail)
    return StepResponse(axis, initial, target, rise, settling, overshoot, steady)


def rms(values: Sequence[float]) -> float | None:
    """Root mean square (None for no values)."""
    if not values:
        return None
    return math.sqrt(sum(v * v for v in values) / len(values))


def percentile(values: Sequence[float], fraction: float) -> float | None:
    """The nearest-rank percentile (``fraction`` 0..1) of ``values``; None for no values."""
    if not values:
        return None
    ordered = sorted(values)
    rank = min(len(ordered) - 1, max(0, math.ceil(fraction * len(ordered)) - 1))
    return ordered[rank]


@dataclass(frozen=True, slots=True)
class Summary:
    """Mean, 99th percentile and maximum of a series (all None when it is empty)."""

    mean: float | None
    p99: float | None
    max: float | None

    @classmethod
    def of(cls, values: Sequence[float]) -> Summary:
        """Summarise ``values``."""
        if not values:
            return cls(None, None, None)
        return cls(sum(values) / len(values), percentile(values, 0.99), max(values))


def summarize(values: Sequence[float | None]) -> Summary:
    """Summary of the values that are known (empty cells skipped)."""
    return Summary.of([v for v in values if v is not None and math.isfinite(v)])
