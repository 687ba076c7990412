"""``SchedulerStatistics``: what one dongle's scheduler reports about itself.

A record of its own, so that the readers of these counters (the station's saturation alerts,
the UI, the benches) depend on the numbers and not on the scheduler that produces them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.radio.base import RadioStatistics
    from swarmctl.radio.link.stats import LinkStatistics

__all__ = ["SchedulerStatistics"]


@dataclass(frozen=True, slots=True)
class SchedulerStatistics:
    """One dongle's scheduler: its radio counters and every vehicle's link statistics."""

    radio: RadioStatistics
    vehicles: Mapping[str, LinkStatistics]
    busy_fraction: float
    """Share of the running time spent in transactions (1.0 = the dongle is saturated)."""
    broadcasts: int
    error: str | None
    frames_broadcast: int = 0
    """Mocap frames (``broadcast_frame``) whose every packet went to the dongle."""
    frames_dropped: int = 0
    """Frames discarded unsent or partly sent: a newer one came first, or a transfer failed."""
    frame_age_p50_s: float | None = None
    """Median age of the pose on the wire: now − stamp as a frame's last packet went out."""
    frame_age_p99_s: float | None = None
    """99th percentile of the same, over the newest ``radio.frames.AGE_SAMPLE_SIZE`` frames."""
    frame_age_max_s: float | None = None
    """Largest age since the scheduler started."""
