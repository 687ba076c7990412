"""Control-loop timing statistics (the seed's Fig 4.13, measured live and logged).

Pure: the runtime passes the tick start time, the deadline it was aiming for and the time the
tick's work finished. A fixed-size ring of recent samples keeps the statistics cheap and
current; totals (ticks, late ticks) cover the whole run.
"""

from __future__ import annotations

import math

import numpy as np

from swarmctl.model import LoopTiming

__all__ = ["LoopTimer"]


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
        periods = self._periods[:n] * 1e3
        computes = self._computes[:n] * 1e6
        return LoopTiming(
            ticks=self._count,
            period_mean_ms=float(periods.mean()),
            period_p99_ms=float(np.percentile(periods, 99)),
            compute_mean_us=float(computes.mean()),
            compute_p99_us=float(np.percentile(computes, 99)),
            late_ticks=self._late,
        )
