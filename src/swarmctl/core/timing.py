"""When the control loop ticks, and how well it keeps time (the seed's Fig 4.13, live and logged).

The tick follows the mocap: a frame ticks the loop once the previous tick is at least
``MIN_TICK_SPACING`` control periods old (``tick_due``), and without frames the fallback ticks
it ``FALLBACK_PERIODS`` after the previous tick (``fallback_at``), so a silent mocap cannot
stall the loop or the failsafes that watch it. Both are functions of times only.

``LoopTimer`` is given the tick start time, the deadline it was aiming for and the time the
tick's work finished. A fixed-size ring of recent samples keeps the statistics cheap and
current; totals (ticks, late ticks) cover the whole run.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from swarmctl.model import LoopTiming

__all__ = [
    "FALLBACK_PERIODS",
    "MIN_TICK_SPACING",
    "LoopTimer",
    "fallback_at",
    "percentile_rows",
    "tick_due",
]

#: A mocap frame triggers a tick only this many control periods after the previous one. Half a
#: period still keeps a 240 Hz mocap from ticking at 240 Hz, and lets the frame that follows a
#: late one (network or mocap-PC jitter: 3 ms late, the next one on time) tick at once; at 0.8
#: that frame was skipped and its pose used 8 ms old by the fallback tick.
MIN_TICK_SPACING = 0.5
#: Without frames, the fallback ticks this many control periods after the previous tick.
FALLBACK_PERIODS = 1.5


def tick_due(now: float, last: float, period: float) -> bool:
    """True when a frame arriving at ``now`` should tick (the previous tick was at ``last``).

    A frame much sooner than the control period (a 240 Hz mocap, or the first frame after
    start-up) is skipped rather than waited out: waiting would lock the tick into a phase
    several milliseconds behind every later frame.
    """
    return now - last >= MIN_TICK_SPACING * period


def fallback_at(last: float, period: float) -> float:
    """When the fallback ticks if no frame does first (the previous tick was at ``last``)."""
    return last + FALLBACK_PERIODS * period


class LoopTimer:
    """Records tick periods and compute times over a sliding window."""

    def __init__(self, period_s: float, window: int = 1000) -> None:
        if period_s <= 0 or window < 2:
            raise ValueError("period_s must be positive and window at least 2")
        self.period_s = period_s
        self._periods = np.zeros(window)
        self._computes = np.zeros(window)
        self._count = 0
        self._late = 0
        self._last_start: float | None = None

    def record(self, started: float, deadline: float, finished: float) -> float:
        """Record one tick; return the period since the previous tick (nan for the first)."""
        period = math.nan
        if self._last_start is not None:
            period = started - self._last_start
            slot = (self._count - 1) % len(self._periods)
            self._periods[slot] = period
            self._computes[slot] = finished - started
        self._last_start = started
        self._count += 1
        if started - deadline > 0.5 * self.period_s:
            self._late += 1
        return period

    def snapshot(self) -> LoopTiming:
        """Statistics over the window (periods and compute times) and run totals."""
        n = min(self._count - 1, len(self._periods))
        if n <= 0:
            return LoopTiming(ticks=self._count, late_ticks=self._late)
        # Both windows at once, scaled to ms and µs: the snapshot is built ~10 times a second.
        samples = np.stack((self._periods[:n], self._computes[:n])) * _SCALE
        means = samples.mean(axis=1).tolist()
        p99s = percentile_rows(samples, 99.0)
        return LoopTiming(
            ticks=self._count,
            period_mean_ms=means[0],
            period_p99_ms=p99s[0],
            compute_mean_us=means[1],
            compute_p99_us=p99s[1],
            late_ticks=self._late,
        )


#: ms per s for the periods, µs per s for the compute times.
_SCALE = np.array([[1e3], [1e6]])


def percentile_rows(samples: npt.NDArray[np.float64], q: float) -> list[float]:
    """``np.percentile(samples, q, axis=1)`` (its default, linear method), as plain floats.

    A partial sort around the two neighbouring ranks instead of ``np.percentile``, whose
    general machinery cost ~50 µs a call here — most of a snapshot.
    """
    n = samples.shape[1]
    index = q / 100.0 * (n - 1)
    below = int(index)
    above = min(below + 1, n - 1)
    part = np.partition(samples, (below, above), axis=1)
    low, high = part[:, below], part[:, above]
    t = index - below
    # numpy's _lerp: from the nearer end, so that t = 1 gives exactly ``high``.
    diff = high - low
    values = low + diff * t if t < 0.5 else high - diff * (1.0 - t)
    return [float(v) for v in values]
