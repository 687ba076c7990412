"""``--headless`` mode: the same snapshots as the terminal UI, written as plain log lines.

For CI, ssh sessions and ``tee``: no terminal control at all. One line per flight-state
change, link change, readiness change, new alert and selection/follow/quit change, plus a
one-line status of every vehicle every few seconds of station time (every second while a vehicle
is still connecting, so the connect progress shows). The formatting is pure
(:class:`HeadlessLog` turns snapshots into lines, time taken from the snapshots);
:func:`run_headless` is the small task that polls the newest snapshot and writes the lines to a
text stream.
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.ui.views import MISSING, ViewThresholds, format_vec, state_word

if TYPE_CHECKING:
    from typing import TextIO

    from swarmctl.model import Alert, LoopTiming, SwarmSnapshot, VehicleSnapshot
    from swarmctl.ui.views import SnapshotSource

__all__ = [
    "CONNECTING_STATUS_EVERY_S",
    "DEFAULT_STATUS_EVERY_S",
    "HeadlessLog",
    "format_alert",
    "format_status",
    "format_vehicle_status",
    "run_headless",
]

#: Station seconds between two status lines.
DEFAULT_STATUS_EVERY_S = 5.0
#: ... while a vehicle is still connecting: its progress (``TOC 40/152``) every second.
CONNECTING_STATUS_EVERY_S = 1.0


def _stamp(t_s: float) -> str:
    return f"[{t_s:9.3f}]"


def format_alert(alert: Alert) -> str:
    """``[   12.345] WARNING cf2: battery low`` for one alert."""
    who = f"{alert.vehicle}: " if alert.vehicle else ""
    return f"{_stamp(alert.t_s)} {alert.level.upper()} {who}{alert.text}"


def format_vehicle_status(vehicle: VehicleSnapshot, thresholds: ViewThresholds) -> str:
    """One vehicle in a status line: state, position, error, battery, link, mocap age."""
    if vehicle.link == "connecting":
        return f"{vehicle.name} connecting {vehicle.progress}".rstrip()
    parts = [vehicle.name, state_word(vehicle)]
    if vehicle.link == "lost":
        parts.append("LINK-LOST")
    parts.append(f"pos={format_vec(vehicle.position).replace(' ', ',')}")
    if vehicle.error_m is not None:
        parts.append(f"err={vehicle.error_m:.3f}m")
    if vehicle.vbat_v is not None:
        low = " LOW" if vehicle.vbat_v < thresholds.low_battery_v else ""
        parts.append(f"bat={vehicle.vbat_v:.2f}V{low}")
    if vehicle.ack_rate is not None and vehicle.link != "lost":
        parts.append(f"ack={vehicle.ack_rate * 100:.0f}%")
    if vehicle.mocap_age_ms is None:
        parts.append(f"mocap={MISSING}")
    else:
        stale = " STALE" if vehicle.mocap_age_ms > thresholds.stale_mocap_ms else ""
        parts.append(f"mocap={vehicle.mocap_age_ms:.0f}ms{stale}")
    return " ".join(parts)


def _format_timing(timing: LoopTiming) -> str:
    return (
        f"loop={timing.period_mean_ms:.1f}/{timing.period_p99_ms:.1f}ms "
        f"compute={timing.compute_mean_us:.0f}us late={timing.late_ticks}"
    )


def format_status(
    snapshot: SwarmSnapshot, thresholds: ViewThresholds | None = None, *, label: str = "status"
) -> str:
    """The periodic one-line status: every vehicle, then the control-loop timing."""
    thresholds = thresholds or ViewThresholds()
    vehicles = " | ".join(format_vehicle_status(v, thresholds) for v in snapshot.vehicles)
    timing = _format_timing(snapshot.timing)
    return f"{_stamp(snapshot.t_s)} {label} {vehicles or 'no vehicles'} | {timing}"


def _vehicle_changes(
    t_s: float, before: VehicleSnapshot | None, after: VehicleSnapshot
) -> list[str]:
    lines = []
    if before is None or before.link != after.link:
        was = "" if before is None else f"{before.link} -> "
        lines.append(f"{_stamp(t_s)} {after.name} link {was}{after.link}")
    if before is None or before.state != after.state:
        was = "" if before is None else f"{before.state} -> "
        lines.append(f"{_stamp(t_s)} {after.name} state {was}{after.state}")
    if after.ready and not (before is not None and before.ready):
        lines.append(f"{_stamp(t_s)} {after.name} ready to take off")
    elif before is not None and before.ready and not after.ready and before.state == after.state:
        why = f": {after.progress}" if after.progress else ""
        lines.append(f"{_stamp(t_s)} {after.name} not ready{why}")
    return lines


def _station_changes(before: SwarmSnapshot | None, after: SwarmSnapshot) -> list[str]:
    stamp = _stamp(after.t_s)
    lines = []
    if (before.selected if before else None) != after.selected:
        lines.append(f"{stamp} keys act on {after.selected or 'all vehicles'}")
    if (before.follow if before else False) != after.follow:
        lines.append(f"{stamp} follow {'on' if after.follow else 'off'}")
    if after.quitting and not (before and before.quitting):
        lines.append(f"{stamp} quitting: landing, then exit")
    return lines


class HeadlessLog:
    """Turns a sequence of snapshots into log lines; pure, time comes from the snapshots."""

    def __init__(
        self,
        *,
        status_every_s: float = DEFAULT_STATUS_EVERY_S,
        thresholds: ViewThresholds | None = None,
    ) -> None:
        self._status_every_s = status_every_s
        self._thresholds = thresholds or ViewThresholds()
        self._previous: SwarmSnapshot | None = None
        self._next_status_s: float | None = None

    def update(self, snapshot: SwarmSnapshot) -> list[str]:
        """The lines ``snapshot`` adds to the log: changes since the previous one, new alerts,
        and a status line when one is due (the first snapshot always gets one)."""
        previous = self._previous
        before = {v.name: v for v in previous.vehicles} if previous else {}
        lines = _station_changes(previous, snapshot)
        for vehicle in snapshot.vehicles:
            lines.extend(_vehicle_changes(snapshot.t_s, before.get(vehicle.name), vehicle))
        seen = set(previous.alerts) if previous else set()
        fresh = sorted((a for a in snapshot.alerts if a not in seen), key=lambda a: a.t_s)
        lines.extend(format_alert(alert) for alert in fresh)
        if self._next_status_s is None or snapshot.t_s >= self._next_status_s:
            lines.append(format_status(snapshot, self._thresholds))
            every = self._status_every_s
            if any(vehicle.link == "connecting" for vehicle in snapshot.vehicles):
                every = min(every, CONNECTING_STATUS_EVERY_S)
            self._next_status_s = snapshot.t_s + every
        self._previous = snapshot
        return lines


async def run_headless(
    snapshots: SnapshotSource,
    stream: TextIO,
    *,
    done: asyncio.Event | None = None,
    poll_hz: float = 10.0,
    status_every_s: float = DEFAULT_STATUS_EVERY_S,
    thresholds: ViewThresholds | None = None,
) -> None:
    """Write log lines for the newest snapshot ``poll_hz`` times a second until ``done``.

    Snapshots published between two polls are skipped (a change that reverts within 0.1 s may
    not be seen; alerts are kept in the snapshots' recent-alerts window, so they are). After
    ``done`` is set, the newest snapshot is logged and a ``final`` status line closes the log,
    so the last state is on record. Without ``done`` it runs until cancelled.
    """
    log = HeadlessLog(status_every_s=status_every_s, thresholds=thresholds)
    last: SwarmSnapshot | None = None
    period = 1.0 / poll_hz
    finished = done or asyncio.Event()
    while True:
        stopping = finished.is_set()
        snapshot = snapshots()
        lines = []
        if snapshot is not None and snapshot is not last:
            lines = log.update(snapshot)
            last = snapshot
        if stopping and last is not None:
            lines.append(format_status(last, thresholds, label="final"))
        if lines:
            stream.write("\n".join(lines) + "\n")
            stream.flush()
        if stopping:
            return
        try:
            await asyncio.wait_for(finished.wait(), period)
        except TimeoutError:
            continue
