"""When a dongle cannot deliver every setpoint: which vehicle, how short, and whose fault.

Each vehicle gets its newest setpoint; when the scheduler cannot send one before the next
replaces it, the vehicle simply gets fewer (``radio.scheduler``). That has different causes,
and the operator's fix differs:

- *this process* falls behind: a loaded CPU starves the event loop, the control ticks run late
  and the scheduler cannot run either (free the CPU);
- the *dongle is full by design*: its vehicles need more air time than it has (the budget of
  ``radio.budget`` says so too: move a vehicle to another dongle);
- the dongle is full although the budget says it should not be: its transactions take longer
  than they should, because the link retries (a noisy channel) or because this machine is slow
  to serve the USB transfers (CPU load again, below the point where ticks run late).

The station knows all of it: its own late ticks (``station.timing``), each link's air time,
retries and setpoint rates (``radio.link.stats``) and the budget. A dongle over its budget is
full whatever else happens; otherwise late ticks win, because air times measured on a starved
loop are no evidence against the dongle.

Start-up is no saturation: while a vehicle connects, its link carries the TOC download and the
parameter and log-block requests (each a request and the polls that fetch its answer) besides
the idle setpoints the station already streams, so some of those setpoints are superseded by
design. A link is only judged in a check where its acked transactions other than setpoints
stay below ``REQUEST_TRAFFIC`` of its delivered setpoints; in flight they are almost none
(log data rides on the setpoints' acks). Without that, every cold start of a large swarm (no
TOC cache yet) warned for the seconds its TOCs took, and a warm start did not.

Pure: counters and ``now`` in, alert texts out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from swarmctl.radio.budget import DongleBudget
    from swarmctl.radio.link.stats import LinkCounters

__all__ = [
    "CHECK_EVERY_S",
    "REQUEST_TRAFFIC",
    "SaturationWatch",
    "WatchedLink",
    "airtime_fraction",
    "saturation_cause",
    "watch_dongles",
]

#: Seconds between two checks (the rates are counted over the links' 1 s window).
CHECK_EVERY_S = 1.0
#: Delivered below this share of the submitted setpoints is a shortfall (the scheduler's rule).
SHORTFALL = 0.9
#: More than this share of late control ticks: this process is falling behind.
LATE_SHARE = 0.05
#: A dongle on the air at least this share of the time is full.
FULL_AIRTIME = 0.9
#: Automatic retransmissions per acked packet from which the link, not the host, is slow.
RETRYING = 0.5
#: Setpoints delivered before a shortfall counts (start-up is no saturation).
_WARM_UP_SETPOINTS = 100
#: Acked non-setpoint transactions per delivered setpoint from which a link is still busy with
#: requests (connecting), not saturated (module docstring).
REQUEST_TRAFFIC = 0.25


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


def saturation_cause(
    airtime: float,
    late_ticks: int,
    ticks: int,
    window_s: float,
    *,
    budget: float | None = None,
    retries_per_packet: float = 0.0,
) -> str:
    """Why a dongle's vehicles get fewer setpoints than the station sends them (module doc).

    ``airtime`` is the measured share of the window the dongle was busy, ``budget`` the share
    ``radio.budget`` expects its vehicles to need, ``retries_per_packet`` the radio's
    automatic retransmissions per acked transaction in the window.
    """
    late = ticks > 0 and late_ticks > LATE_SHARE * ticks
    late_text = f"{late_ticks} of {ticks} control ticks late in the last {window_s:.0f} s"
    if budget is not None and budget >= 1.0:
        # Over budget by design: no amount of CPU makes the dongle carry it.
        also = f"; {late_text} too" if late else ""
        return (
            f"cause: the dongle is full (its vehicles need {budget:.0%} of its time by the "
            f"budget, on the air {airtime:.0%}{also})"
        )
    if late:
        return f"cause: this process, not the dongle ({late_text}: CPU load?)"
    if airtime < FULL_AIRTIME:
        return (
            f"ticks on time, dongle on the air {airtime:.0%} of the time: "
            "lost packets being retried?"
        )
    if budget is None or budget >= FULL_AIRTIME:
        need = "" if budget is None else f"; its vehicles need {budget:.0%} by the budget"
        return f"cause: the dongle is full (on the air {airtime:.0%} of the time{need})"
    slower = f"on the air {airtime:.0%} of the time, {budget:.0%} by the budget"
    if retries_per_packet >= RETRYING:
        return (
            f"cause: the radio link retries ({retries_per_packet:.1f} per packet; {slower}): "
            "a noisy channel?"
        )
    return f"cause: this machine serves the dongle slowly ({slower}): CPU load?"


class SaturationWatch:
    """Checks every link once a second; one alert text per dongle that falls short.

    ``budgets`` maps a dongle's label to the share of its time its vehicles should need
    (``DongleBudget.utilisation``); a dongle without one is judged on its air time alone.
    """

    def __init__(
        self,
        links: Sequence[WatchedLink],
        every_s: float = CHECK_EVERY_S,
        budgets: Mapping[str, float] | None = None,
    ) -> None:
        self.links = tuple(links)
        self.every_s = every_s
        self.budgets = dict(budgets or {})
        self._checked_at: float | None = None
        self._ticks = 0
        self._late = 0
        self._totals = [_totals(link.counters) for link in self.links]

    def due(self, now: float) -> bool:
        """Whether :meth:`check` would look at the links at ``now`` (cheap)."""
        return self._checked_at is None or now - self._checked_at >= self.every_s

    def check(self, now: float, ticks: int, late_ticks: int) -> list[tuple[str, str]]:
        """``(dongle, text)`` per saturated dongle, when a check is due at ``now``.

        ``ticks`` and ``late_ticks`` are the control loop's run totals; the check uses what
        changed since the previous one.
        """
        if not self.due(now):
            return []
        window = 0.0 if self._checked_at is None else now - self._checked_at
        new_ticks, new_late = ticks - self._ticks, late_ticks - self._late
        self._checked_at, self._ticks, self._late = now, ticks, late_ticks
        airtime: dict[str, float] = {}
        retries: dict[str, list[int]] = {}
        short: dict[str, tuple[float, str, float, float]] = {}
        for i, link in enumerate(self.links):
            counters, dongle = link.counters, link.dongle
            airtime[dongle] = airtime.get(dongle, 0.0) + airtime_fraction(counters, now)
            totals = _totals(counters)
            superseded, acks, retried, sent = (
                a - b for a, b in zip(totals, self._totals[i], strict=True)
            )
            self._totals[i] = totals
            counts = retries.setdefault(dongle, [0, 0])
            counts[0] += acks
            counts[1] += retried
            if window == 0.0 or superseded <= 0 or counters.setpoints_sent < _WARM_UP_SETPOINTS:
                continue
            if acks - sent > REQUEST_TRAFFIC * sent:
                continue  # still connecting: requests, not the setpoint stream, fill the link
            delivered, submitted = counters.setpoint_rates(now)
            if submitted > 0 and delivered < SHORTFALL * submitted:
                share = delivered / submitted
                if dongle not in short or share < short[dongle][0]:
                    short[dongle] = (share, link.vehicle, delivered, submitted)
        texts = []
        for dongle, (_share, vehicle, delivered, submitted) in short.items():
            acks, retried = retries[dongle]
            cause = saturation_cause(
                airtime[dongle],
                new_late,
                new_ticks,
                window,
                budget=self.budgets.get(dongle),
                retries_per_packet=retried / acks if acks else 0.0,
            )
            head = f"{dongle} saturated: {vehicle} gets {delivered:.0f} of {submitted:.0f}"
            texts.append((dongle, f"{head} setpoints/s; {cause}"))
        return texts


def _totals(counters: LinkCounters) -> tuple[int, int, int, int]:
    """The run totals a check takes differences of: superseded setpoints, acks, retries and
    delivered setpoints."""
    c = counters
    return c.setpoints_superseded, c.acks, c.radio_retries, c.setpoints_sent


def watch_dongles(
    budgets: Sequence[DongleBudget], counters: Mapping[str, LinkCounters]
) -> SaturationWatch:
    """A watch over every vehicle of every budgeted dongle (``radio N``, as the logs say)."""
    links = [
        WatchedLink(f"radio {budget.radio_index}", name, counters[name])
        for budget in budgets
        for name in budget.vehicles
        if name in counters
    ]
    shares = {f"radio {budget.radio_index}": budget.utilisation for budget in budgets}
    return SaturationWatch(links, budgets=shares)
