"""When a dongle cannot deliver every setpoint: which vehicle, how short, and whose fault.

Each vehicle gets its newest setpoint; when the scheduler cannot send one before the next
replaces it, the vehicle simply gets fewer (``radio.scheduler``). That has two very different
causes, and the operator's fix differs: the *dongle* is full (its transactions fill the air
time: too many vehicles on it, or retries on a noisy channel — move vehicles to another dongle
or channel), or *this process* falls behind (a loaded CPU starves the event loop: the control
ticks run late and the scheduler cannot run either — close what else runs). The station knows
both: its own late ticks (``station.timing``) and each link's air time and setpoint rates
(``radio.link_stats``). A late share of ticks wins, because then the air-time numbers, taken on
a starved loop, are no evidence against the dongle.

Pure: counters and ``now`` in, alert texts out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.radio.link_stats import LinkCounters

__all__ = [
    "CHECK_EVERY_S",
    "SaturationWatch",
    "WatchedLink",
    "airtime_fraction",
    "saturation_cause",
]

#: Seconds between two checks (the rates are counted over the links' 1 s window).
CHECK_EVERY_S = 1.0
#: Delivered below this share of the submitted setpoints is a shortfall (the scheduler's rule).
SHORTFALL = 0.9
#: More than this share of late control ticks: this process is falling behind.
LATE_SHARE = 0.05
#: A dongle on the air at least this share of the time is full.
FULL_AIRTIME = 0.9
#: Setpoints delivered before a shortfall counts (start-up is no saturation).
_WARM_UP_SETPOINTS = 100


@dataclass(frozen=True, slots=True)
class WatchedLink:
    """One vehicle's link, with the label of the dongle that serves it (``radio 0``)."""

    dongle: str
    vehicle: str
    counters: LinkCounters


def airtime_fraction(counters: LinkCounters, now: float) -> float:
    """Share of the last rate window that this link's transactions held the dongle."""
    window = counters.rate_window_s
    horizon = now - window
    recent = sum(1 for t in counters.up_times if horizon <= t <= now)
    durations = list(counters.latencies)[-recent:] if recent else []
    return min(1.0, sum(durations) / window)


def saturation_cause(airtime: float, late_ticks: int, ticks: int, window_s: float) -> str:
    """Why a dongle's vehicles get fewer setpoints than the station sends them (module doc)."""
    if ticks > 0 and late_ticks > LATE_SHARE * ticks:
        return (
            f"cause: this process, not the dongle ({late_ticks} of {ticks} control ticks late "
            f"in the last {window_s:.0f} s: CPU load?)"
        )
    if airtime >= FULL_AIRTIME:
        return f"cause: the dongle is full (on the air {airtime:.0%} of the time, ticks on time)"
    return (
        f"ticks on time, dongle on the air {airtime:.0%} of the time: lost packets being retried?"
    )


class SaturationWatch:
    """Checks every link once a second; one alert text per dongle that falls short."""

    def __init__(self, links: Sequence[WatchedLink], every_s: float = CHECK_EVERY_S) -> None:
        self.links = tuple(links)
        self.every_s = every_s
        self._checked_at: float | None = None
        self._ticks = 0
        self._late = 0
        self._superseded = [link.counters.setpoints_superseded for link in self.links]

    def check(self, now: float, ticks: int, late_ticks: int) -> list[tuple[str, str]]:
        """``(dongle, text)`` per saturated dongle, when a check is due at ``now``.

        ``ticks`` and ``late_ticks`` are the control loop's run totals; the check uses what
        changed since the previous one.
        """
        if self._checked_at is not None and now - self._checked_at < self.every_s:
            return []
        window = 0.0 if self._checked_at is None else now - self._checked_at
        new_ticks, new_late = ticks - self._ticks, late_ticks - self._late
        self._checked_at, self._ticks, self._late = now, ticks, late_ticks
        airtime: dict[str, float] = {}
        short: dict[str, tuple[float, str, float, float]] = {}
        for i, link in enumerate(self.links):
            counters = link.counters
            airtime[link.dongle] = airtime.get(link.dongle, 0.0) + airtime_fraction(counters, now)
            superseded = counters.setpoints_superseded - self._superseded[i]
            self._superseded[i] = counters.setpoints_superseded
            if window == 0.0 or superseded <= 0 or counters.setpoints_sent < _WARM_UP_SETPOINTS:
                continue
            delivered, submitted = counters.setpoint_rates(now)
            if submitted > 0 and delivered < SHORTFALL * submitted:
                share = delivered / submitted
                if link.dongle not in short or share < short[link.dongle][0]:
                    short[link.dongle] = (share, link.vehicle, delivered, submitted)
        texts = []
        for dongle, (_share, vehicle, delivered, submitted) in short.items():
            cause = saturation_cause(airtime[dongle], new_late, new_ticks, window)
            head = f"{dongle} saturated: {vehicle} gets {delivered:.0f} of {submitted:.0f}"
            texts.append((dongle, f"{head} setpoints/s; {cause}"))
        return texts
