"""Which vehicles need which stop when a flight ends, and what to say about it. Pure.

Every exit sends every vehicle stop setpoints. The emergency-stop broadcast is different: a real
Crazyflie that hears it locks until it is power-cycled (the supervisor's Locked state, "reboot
required"), so it goes out only on the pipes of vehicles that are *not confirmed landed with
their motors stopped*. Confirmed means both:

- the station's flight machine has it on the floor with zero setpoints (GROUNDED) or has cut
  its motors (EMERGENCY), and
- it acked one of the stop setpoints just sent (the motors are off, and it heard us).

A vehicle that never left the ground during this flight needs no e-stop even when it does not
answer (it was never given thrust): a switched-off vehicle in the configuration must not lock
every other one on its channel at each quit. Everything else — airborne, landing, in failsafe,
or not answering after it flew — gets the broadcast on its channel/rate.

``stop_lines`` turns the outcome into the lines that go to the events file and stderr; they
claim only what was confirmed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.flight.states import FlightState
from swarmctl.radio.stopping import format_pipe

if TYPE_CHECKING:
    from collections.abc import Collection, Mapping, Sequence

    from swarmctl.radio.stopping import Pipe, StopReport

__all__ = [
    "EstopPlan",
    "SafetyStopReport",
    "VehicleAtStop",
    "estop_reason",
    "merge_unreached",
    "plan_estop",
    "stop_lines",
]

#: Flight states in which the station has the motors off.
MOTORS_OFF = frozenset({FlightState.GROUNDED, FlightState.EMERGENCY})


@dataclass(frozen=True, slots=True)
class VehicleAtStop:
    """What the station knows of one vehicle when the flight ends."""

    name: str
    state: FlightState | None
    """Its flight machine's state (None: the control loop never ticked)."""
    flew: bool
    """It left GROUNDED at some point in this flight."""
    pipe: Pipe
    """The channel/rate it listens on (what a broadcast reaches)."""


def estop_reason(vehicle: VehicleAtStop, acked: bool) -> str | None:
    """Why ``vehicle`` needs the e-stop broadcast; None when the stop setpoints suffice."""
    state = vehicle.state
    if state is None or state in MOTORS_OFF:
        if acked or not vehicle.flew:
            return None
        return f"{state.name if state else 'after flying'}, stop not acked"
    return f"in {state.name}" if acked else f"in {state.name}, stop not acked"


@dataclass(frozen=True, slots=True)
class EstopPlan:
    """Where the e-stop broadcast must go, and why."""

    reasons: tuple[tuple[str, str], ...]
    """(vehicle, why) for every vehicle that needs it."""
    pipes: tuple[Pipe, ...]
    """Their pipes, in configuration order."""
    members: tuple[tuple[str, Pipe], ...] = ()
    """(vehicle, pipe) of every configured vehicle."""

    @property
    def needed(self) -> bool:
        """Whether any broadcast must go out."""
        return bool(self.pipes)

    @property
    def latched(self) -> tuple[str, ...]:
        """Every vehicle on the pipes of the plan: all of them lock until power-cycled."""
        return self.on(self.pipes)

    def on(self, pipes: Collection[Pipe]) -> tuple[str, ...]:
        """The vehicles listening on ``pipes`` (what a broadcast there reaches)."""
        return tuple(name for name, pipe in self.members if pipe in pipes)

    def why(self, pipes: Collection[Pipe]) -> str:
        """The reasons of the vehicles on ``pipes`` that need the broadcast."""
        names = set(self.on(pipes))
        return "; ".join(f"{name} {text}" for name, text in self.reasons if name in names)


def plan_estop(vehicles: Sequence[VehicleAtStop], acked: Collection[str]) -> EstopPlan:
    """The e-stop decision (module docstring) after the stop setpoints were sent."""
    reasons = []
    for vehicle in vehicles:
        why = estop_reason(vehicle, vehicle.name in acked)
        if why is not None:
            reasons.append((vehicle.name, why))
    needing = {name for name, _ in reasons}
    pipes = tuple(dict.fromkeys(v.pipe for v in vehicles if v.name in needing))
    return EstopPlan(tuple(reasons), pipes, tuple((v.name, v.pipe) for v in vehicles))


@dataclass(frozen=True, slots=True)
class SafetyStopReport:
    """The outcome of the safety stop: only what was confirmed."""

    vehicles: tuple[str, ...]
    acked: tuple[str, ...]
    """Vehicles that acked their stop setpoints."""
    unreached: tuple[tuple[str, str], ...]
    """(vehicle, why) for the others."""
    plan: EstopPlan
    broadcast_pipes: tuple[Pipe, ...]
    """Pipes the e-stop broadcast went out on (confirmed sent by the dongle)."""
    errors: tuple[str, ...]
    duration_s: float
    complete: bool
    """False when the stop's own time limit ended it before every step had finished."""
    interruptions: int = 0
    """Cancellations (signals, a failing task) that arrived during the stop and were held off."""
    dongles: tuple[StopReport, ...] = ()
    """Each dongle's report of the stop setpoints."""
    watchdog_armed: bool = False
    """The vehicles' e-stop watchdog was armed (onboard mode): confirmed landed, they still
    lock once it is no longer kicked, unless rebooted."""

    @property
    def confirmed(self) -> bool:
        """Every vehicle acked its stop, and every e-stop broadcast asked for went out."""
        return (
            self.complete
            and not self.unreached
            and set(self.plan.pipes) <= set(self.broadcast_pipes)
        )


def _names(names: Sequence[str]) -> str:
    return ", ".join(names) or "none"


def stop_lines(report: SafetyStopReport) -> list[str]:
    """What the stop achieved, one line per fact, for the events file and stderr."""
    lines = [
        f"stop setpoints acked by {_names(report.acked)} "
        f"({len(report.acked)} of {len(report.vehicles)}) in {report.duration_s:.3f} s"
    ]
    lines.extend(f"NOT confirmed: {name}: {why}" for name, why in report.unreached)
    plan = report.plan
    if not plan.needed:
        after = (
            "their armed e-stop watchdog locks them once the station stops kicking it, "
            "unless they are rebooted"
            if report.watchdog_armed
            else "the next flight needs no power cycle"
        )
        lines.append(
            "no e-stop broadcast: every vehicle is confirmed landed with its motors stopped "
            f"({after})"
        )
    else:
        sent = [p for p in plan.pipes if p in report.broadcast_pipes]
        missing = [p for p in plan.pipes if p not in report.broadcast_pipes]
        if sent:
            lines.append(
                f"e-stop broadcast on {', '.join(map(format_pipe, sent))} ({plan.why(sent)}): "
                f"{_names(plan.on(sent))} stay locked until power-cycled"
            )
        if missing:
            lines.append(
                f"e-stop broadcast NOT sent on {', '.join(map(format_pipe, missing))} "
                f"({plan.why(missing)})"
            )
    lines.extend(f"error: {error}" for error in report.errors)
    if not report.complete:
        lines.append(f"gave up after {report.duration_s:.2f} s: the stop's time limit")
    if report.interruptions:
        lines.append(f"held off {report.interruptions} cancellation(s) until the stop finished")
    return lines


def merge_unreached(
    vehicles: Sequence[str], acked: Collection[str], reasons: Mapping[str, str]
) -> tuple[tuple[str, str], ...]:
    """(vehicle, why) for every vehicle not in ``acked``, in configuration order."""
    return tuple(
        (name, reasons.get(name, "no report from its dongle"))
        for name in vehicles
        if name not in acked
    )
