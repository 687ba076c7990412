"""Link quality of one vehicle: counters, windows and the frozen ``LinkStatistics`` snapshot.

The scheduler records every transaction here (cheap appends on the hot path); percentiles and
rates are computed only when someone asks for ``snapshot(now)`` (design.md lesson 10: a
``statistics()`` call returns a frozen dataclass). Rates are counted over the last
``rate_window_s`` seconds of the scheduler's clock; the ack rate and the latencies over the last
``window`` transactions. cflib's "link quality" is the mean of ``(10 − retries) × 10`` over 100
acks (crtp.md §7); ours separates the two things it mixes: the share of transactions acked and
the retries spent.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

__all__ = ["LinkCounters", "LinkStatistics"]


@dataclass(frozen=True, slots=True)
class LinkStatistics:
    """One vehicle's link, as the UI and the tests read it."""

    state: str
    """``connecting``, ``ready`` or ``lost``."""
    transactions: int
    """Radio transactions to this vehicle (each one OUT + IN, polls included)."""
    acks: int
    ack_rate: float | None
    """Share of the last ``window`` transactions that were acked; None before the first."""
    radio_retries: int
    """Automatic retransmissions the dongle used in acked transactions (ARC, crtp.md §1.4)."""
    resends: int
    """Packets sent again by us after a transaction failed (same safelink bits)."""
    consecutive_failures: int
    latency_p50_ms: float | None
    """Median duration of one transaction (OUT to IN, drain included)."""
    latency_p95_ms: float | None
    request_p95_ms: float | None
    """95th percentile of ``request()`` round trips (send to matching reply)."""
    up_pps: float
    """Uplink packets per second (every transmission) over the rate window."""
    down_pps: float
    """Downlink CRTP packets accepted per second over the rate window."""
    setpoint_rate_hz: float
    """Setpoints actually delivered per second: the achieved control rate."""
    setpoint_submit_hz: float
    """Setpoints handed to ``set_setpoint`` per second; above ``setpoint_rate_hz`` = degraded."""
    setpoints_sent: int
    setpoints_superseded: int
    """Setpoints replaced by a newer one before they went out (never a backlog)."""
    rejected_replies: int
    """Ack payloads discarded by the safelink check: repeats and stale or misdelivered replies."""
    request_timeouts: int
    downlink_dropped: int
    """Unsolicited packets dropped because nobody read the receive queue."""
    undecodable: int
    reconnects: int
    lost_reason: str | None


def _percentiles_ms(values: deque[float], *fractions: float) -> tuple[float | None, ...]:
    """Each ``fraction``'s percentile of ``values`` in ms, from one sort of the window."""
    if not values:
        return (None,) * len(fractions)
    ordered = sorted(values)
    last = len(ordered) - 1
    return tuple(ordered[min(last, round(fraction * last))] * 1000.0 for fraction in fractions)


def _rate(times: deque[float], now: float, window_s: float) -> float:
    horizon = now - window_s
    while times and times[0] < horizon:
        times.popleft()
    return len(times) / window_s


class LinkCounters:
    """Mutable counters of one vehicle link; only its scheduler writes them."""

    __slots__ = (
        "acks",
        "consecutive_failures",
        "down_times",
        "downlink_dropped",
        "latencies",
        "outcomes",
        "radio_retries",
        "rate_window_s",
        "reconnects",
        "rejected_replies",
        "request_latencies",
        "request_timeouts",
        "resends",
        "setpoint_submit_times",
        "setpoint_times",
        "setpoints_sent",
        "setpoints_superseded",
        "transactions",
        "undecodable",
        "up_times",
    )

    def __init__(self, window: int = 500, rate_window_s: float = 1.0) -> None:
        """Keep ``window`` transactions for the ack rate/latency and ``rate_window_s`` for rates."""
        self.rate_window_s = rate_window_s
        self.outcomes: deque[bool] = deque(maxlen=window)
        self.latencies: deque[float] = deque(maxlen=window)
        self.request_latencies: deque[float] = deque(maxlen=window)
        self.up_times: deque[float] = deque()
        self.down_times: deque[float] = deque()
        self.setpoint_times: deque[float] = deque()
        self.setpoint_submit_times: deque[float] = deque()
        self.transactions = self.acks = self.radio_retries = self.resends = 0
        self.consecutive_failures = self.reconnects = self.rejected_replies = 0
        self.request_timeouts = self.downlink_dropped = self.undecodable = 0
        self.setpoints_sent = self.setpoints_superseded = 0

    def _trim(self, times: deque[float], now: float) -> None:
        # Bound memory between snapshots: drop entries older than the window as we go.
        if len(times) > 64 and times[0] < now - self.rate_window_s:
            horizon = now - self.rate_window_s
            while times and times[0] < horizon:
                times.popleft()

    def transaction(self, now: float, duration_s: float, acked: bool, retries: int) -> None:
        """Record one radio transaction that ended at ``now``."""
        self.transactions += 1
        self.outcomes.append(acked)
        self.latencies.append(duration_s)
        self.up_times.append(now)
        self._trim(self.up_times, now)
        if acked:
            self.acks += 1
            self.radio_retries += retries
            self.consecutive_failures = 0
        else:
            self.consecutive_failures += 1

    def downlink(self, now: float) -> None:
        """Record one accepted downlink CRTP packet."""
        self.down_times.append(now)
        self._trim(self.down_times, now)

    def setpoint_sent(self, now: float) -> None:
        """Record one setpoint delivered (acked)."""
        self.setpoints_sent += 1
        self.setpoint_times.append(now)
        self._trim(self.setpoint_times, now)

    def setpoint_submitted(self, now: float, superseded: bool) -> None:
        """Record one ``set_setpoint`` call; ``superseded`` when it replaced an unsent one."""
        if superseded:
            self.setpoints_superseded += 1
        self.setpoint_submit_times.append(now)
        self._trim(self.setpoint_submit_times, now)

    def setpoint_rates(self, now: float) -> tuple[float, float]:
        """(delivered, submitted) setpoints per second at ``now``, as ``snapshot`` has them.

        The scheduler's saturation check reads these after every setpoint; a whole snapshot
        (three sorted latency windows) for that would cost more than the transaction itself.
        """
        window = self.rate_window_s
        sent = _rate(self.setpoint_times, now, window)
        return sent, _rate(self.setpoint_submit_times, now, window)

    def ack_rate(self) -> float | None:
        """Share of the window's transactions that were acknowledged (None before the first)."""
        outcomes = self.outcomes
        return sum(outcomes) / len(outcomes) if outcomes else None

    def latency_p95_ms(self) -> float | None:
        """95th percentile of the window's transaction durations, ms (as ``snapshot`` has it).

        The station shows only this and ``ack_rate`` ~10 times a second, so it reads them
        without building a whole snapshot (three sorts and four rates per vehicle).
        """
        return _percentiles_ms(self.latencies, 0.95)[0]

    def snapshot(self, now: float, state: str, lost_reason: str | None) -> LinkStatistics:
        """The frozen statistics at ``now``."""
        window = self.rate_window_s
        p50, p95 = _percentiles_ms(self.latencies, 0.50, 0.95)
        (request_p95,) = _percentiles_ms(self.request_latencies, 0.95)
        return LinkStatistics(
            state=state,
            transactions=self.transactions,
            acks=self.acks,
            ack_rate=self.ack_rate(),
            radio_retries=self.radio_retries,
            resends=self.resends,
            consecutive_failures=self.consecutive_failures,
            latency_p50_ms=p50,
            latency_p95_ms=p95,
            request_p95_ms=request_p95,
            up_pps=_rate(self.up_times, now, window),
            down_pps=_rate(self.down_times, now, window),
            setpoint_rate_hz=_rate(self.setpoint_times, now, window),
            setpoint_submit_hz=_rate(self.setpoint_submit_times, now, window),
            setpoints_sent=self.setpoints_sent,
            setpoints_superseded=self.setpoints_superseded,
            rejected_replies=self.rejected_replies,
            request_timeouts=self.request_timeouts,
            downlink_dropped=self.downlink_dropped,
            undecodable=self.undecodable,
            reconnects=self.reconnects,
            lost_reason=lost_reason,
        )
