"""A gone dongle's vehicles, stopped by another dongle: who does it, what it sends, what it says.

When a dongle is unplugged mid-flight its vehicles hear nothing more from us. In offboard mode a
Crazyflie then keeps the last attitude setpoint — thrust included — for 0.5 s, levels but keeps
the thrust until its commander watchdog stops the motors at 2 s (crtp.md §4.3): a vehicle that
was climbing keeps climbing, out of the geofence. A remaining dongle can still reach it: radio
is a shared medium, and any dongle can aim at that vehicle's channel, rate and address.

``take_over(radios, gone)`` has the *adopter* — the first dongle that still runs — send each
orphan the stop setpoints through its own owner task (``RadioScheduler.stop_adopted``, one
owner per dongle), so each stop is confirmed by that vehicle's ack; for any not confirmed, the
e-stop is broadcast on its channel — but only on a channel where no vehicle of a running dongle
listens, since the e-stop would lock those too until they are power-cycled.

The same choice of adopter serves the end-of-flight safety stop (``station.safety_stop``): a
gone dongle's vehicles get their stop setpoints, and their e-stop broadcast, from ``adopter``.
``TakeoverReport.lines`` says only what was confirmed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.radio.stopping import StopReport, format_pipe, pipe_of

if TYPE_CHECKING:
    from collections.abc import Collection, Mapping

    from swarmctl.radio.scheduler import RadioScheduler
    from swarmctl.radio.stopping import Pipe

__all__ = ["TakeoverReport", "adopter", "shared_pipes", "take_over"]


def adopter(radios: Mapping[int, RadioScheduler], gone: Collection[int] = ()) -> int | None:
    """The dongle that speaks for gone ones: the first still running, not in ``gone``."""
    for index, scheduler in radios.items():
        if scheduler.error is None and index not in gone:
            return index
    return None


def shared_pipes(radios: Mapping[int, RadioScheduler]) -> set[Pipe]:
    """The pipes a vehicle of a running dongle listens on (an e-stop there would lock it)."""
    return {
        pipe_of(link.target)
        for scheduler in radios.values()
        if scheduler.error is None
        for link in scheduler.links
    }


@dataclass(frozen=True, slots=True)
class TakeoverReport:
    """What another dongle confirmed for the vehicles of a gone one."""

    gone: int
    """The index of the dongle that went."""
    by: int | None
    """The adopter's index (None: no dongle was left)."""
    report: StopReport
    withheld: tuple[Pipe, ...] = ()
    """Pipes where an orphan did not ack but the e-stop was not sent (shared with running
    vehicles)."""

    def lines(self) -> list[str]:
        """One line per fact, for the events file and the log."""
        report, by = self.report, self.by
        lines = []
        if report.reached:
            lines.append(f"{', '.join(report.reached)}: stopped by radio {by} (acked)")
        lines.extend(f"{name}: stop not confirmed ({why})" for name, why in report.why)
        if report.pipes:
            on = ", ".join(map(format_pipe, report.pipes))
            lines.append(
                f"e-stop broadcast on {on} by radio {by}: every vehicle there stays locked "
                "until power-cycled"
            )
        if self.withheld:
            on = ", ".join(map(format_pipe, self.withheld))
            lines.append(f"e-stop NOT sent on {on}: vehicles of a running dongle listen there")
        return lines


async def take_over(
    radios: Mapping[int, RadioScheduler],
    gone: int,
    *,
    estop: bool = True,
    timeout: float | None = None,  # noqa: ASYNC109 - a bound that ends in a report
) -> TakeoverReport:
    """Stop the vehicles of dongle ``gone`` from the adopter (module docstring); never raises.

    ``estop``: broadcast the e-stop where an orphan did not ack (the end-of-flight stop leaves
    that to its own plan). ``timeout`` bounds the stop (default ``stop_timeout_s``).
    """
    orphans = {link.name: link.target for link in radios[gone].links}
    index = adopter(radios, (gone,))
    if index is None:
        names = tuple(orphans)
        return TakeoverReport(gone, None, StopReport.failed(names, 0.0, "no dongle left"))
    shared = shared_pipes(radios)
    pipes = tuple(dict.fromkeys(pipe_of(target) for target in orphans.values())) if estop else ()
    report = await radios[index].stop_adopted(
        orphans, estop_if_unreached=tuple(p for p in pipes if p not in shared), timeout=timeout
    )
    unacked = {pipe_of(orphans[name]) for name in report.unreached}
    withheld = tuple(p for p in pipes if p in shared and p in unacked)
    return TakeoverReport(gone, index, report, withheld)
