"""Which vehicles the station reboots after an onboard flight, and what to say about it. Pure.

An onboard flight arms every vehicle's e-stop watchdog (``vehicle.watchdog``): once the station
stops kicking it, the firmware locks 1 s later, landed or not, and the next flight's take-offs
are refused until the vehicle restarts. With ``flight.reboot_after_onboard`` the station
restarts, over the radio, each vehicle the safety stop *confirmed* landed with its motors
stopped — and only those:

- its flight machine has it GROUNDED (EMERGENCY means its motors were cut in flight: it stays
  locked for someone to look at it),
- it acked the stop setpoints,
- no e-stop broadcast went out on its channel (that locks it for a reason), and
- its newest telemetry did not already show the supervisor locked or refusing to arm (an
  e-stop, a tumble: locked for a reason too).

Every other vehicle is named with why it was left alone, and that it stays locked.
``reboot_lines`` claims only what was confirmed: a reboot counts as done once the vehicle
answered again on a fresh link (``vehicle.reboot.wait_answering``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.flight.states import FlightState
from swarmctl.protocol import SupervisorFlag

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.station.stop_plan import SafetyStopReport, VehicleAtStop

__all__ = ["RebootOutcome", "RebootPlan", "plan_reboot", "reboot_lines"]


@dataclass(frozen=True, slots=True)
class RebootPlan:
    """The vehicles to reboot, and (vehicle, why not) for each of the others."""

    reboot: tuple[str, ...]
    kept: tuple[tuple[str, str], ...]


def _why_not(
    vehicle: VehicleAtStop, report: SafetyStopReport, supervisor_info: int | None
) -> str | None:
    if vehicle.name in report.plan.latched:
        return "e-stop broadcast on its channel"
    if vehicle.state is FlightState.EMERGENCY:
        return "its motors were stopped in flight (EMERGENCY)"
    if vehicle.state is not FlightState.GROUNDED:
        where = "never controlled" if vehicle.state is None else f"in {vehicle.state.name}"
        return f"not confirmed landed ({where})"
    if vehicle.name not in report.acked:
        return "not confirmed landed (stop not acked)"
    if supervisor_info is not None and supervisor_info & SupervisorFlag.IS_LOCKED:
        return "its supervisor was already locked (emergency stop)"
    if supervisor_info is not None and not supervisor_info & SupervisorFlag.CAN_FLY:
        return "its supervisor did not let the motors run (tumbled or e-stopped)"
    return None


def plan_reboot(
    vehicles: Sequence[VehicleAtStop],
    report: SafetyStopReport,
    supervisor_info: Sequence[int | None],
    *,
    enabled: bool = True,
) -> RebootPlan:
    """The reboot decision (module docstring), from the stop's report and each vehicle's
    newest ``supervisor.info`` (None: not logged or no telemetry), in configuration order;
    none is rebooted unless ``enabled`` (``flight.reboot_after_onboard``)."""
    reboot: list[str] = []
    kept: list[tuple[str, str]] = []
    for vehicle, info in zip(vehicles, supervisor_info, strict=True):
        why = _why_not(vehicle, report, info)
        if why is None and not enabled:
            why = "flight.reboot_after_onboard is false"
        if why is None:
            reboot.append(vehicle.name)
        else:
            kept.append((vehicle.name, why))
    return RebootPlan(tuple(reboot), tuple(kept))


@dataclass(frozen=True, slots=True)
class RebootOutcome:
    """What the reboot step confirmed."""

    plan: RebootPlan
    answered: tuple[tuple[str, float], ...] = ()
    """(vehicle, seconds from its reboot command's ack to its echo on a fresh link)."""
    failed: tuple[tuple[str, str], ...] = ()
    """(vehicle, why the reboot is not confirmed)."""
    skipped: str | None = None
    """Why no vehicle was rebooted at all (the step was interrupted), if so."""

    @property
    def ready(self) -> tuple[str, ...]:
        """The vehicles rebooted and answering again: ready for the next flight."""
        return tuple(name for name, _ in self.answered)


def reboot_lines(outcome: RebootOutcome) -> list[str]:
    """One line per fact, for the events file and stderr."""
    lines = []
    if outcome.skipped is not None:
        names = ", ".join(outcome.plan.reboot)
        lines.append(f"{names}: not rebooted ({outcome.skipped}): stay locked: power-cycle them")
    if outcome.answered:
        times = [seconds for _, seconds in outcome.answered]
        lines.append(
            f"{', '.join(outcome.ready)}: rebooted, ready for the next flight "
            f"(answering again {min(times):.2f}–{max(times):.2f} s after the reboot)"
        )
    lines.extend(
        f"{name}: reboot not confirmed ({why}): power-cycle it" for name, why in outcome.failed
    )
    lines.extend(
        f"{name}: not rebooted ({why}): stays locked: power-cycle it"
        for name, why in outcome.plan.kept
    )
    return lines
