"""The safety path of a dongle: stop setpoints to its vehicles, and e-stop broadcasts.

``send_stop`` is what ``RadioScheduler.stop_all`` and ``RadioScheduler.broadcast_estop`` run
on the dongle's owner loop. It bypasses every queue: each vehicle gets the generic stop setpoint
(type 0, crtp.md §4.2) and an all-zero RPYT setpoint (crtp.md §4.1) ``repeats`` times each — a
Crazyflie otherwise holds its last command for up to 2 s (seed.md §4.3.1) — then, on the
channel/rate pipes asked for, the supervisor and the legacy emergency stop go to the broadcast
address (crtp.md §1.7, §4.4). The e-stop latches a Crazyflie in its Locked state until it is
power-cycled, so it is sent only where needed: on the pipes asked for (at the end of a flight
``swarmctl.station.stop_plan`` decides where), and on those of ``estop_if_unreached`` where a
vehicle just stopped did not ack (a gone dongle's vehicles, ``swarmctl.radio.takeover``).

A vehicle that does not answer costs its ARC retries and nothing more; only an unplug stops the
sequence. The report names only what was confirmed: a vehicle is ``reached`` when one of its
stop packets was acked; every other one is listed with the reason.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, TypeAlias

from swarmctl.errors import DecodeError, RadioError, RadioUnplugged
from swarmctl.protocol import (
    EmergencyStopRequest,
    LegacyEmergencyStop,
    Rpyt,
    StopSetpoint,
    to_packet,
)
from swarmctl.radio.base import RadioTarget
from swarmctl.radio.link.config import LinkState

if TYPE_CHECKING:
    from collections.abc import Callable, Collection, Sequence

    from swarmctl.model import DataRate
    from swarmctl.radio.base import Ack, RadioLink
    from swarmctl.radio.link import VehicleLink

__all__ = ["Pipe", "StopProgress", "StopReport", "format_pipe", "pipe_of", "send_stop"]

_log = logging.getLogger("swarmctl.radio")

#: A channel and data rate: what a broadcast reaches (every Crazyflie listening there).
Pipe: TypeAlias = "tuple[int, DataRate]"


def pipe_of(target: RadioTarget) -> Pipe:
    """The channel/rate pipe a vehicle's target is on."""
    return (target.channel, target.datarate)


def format_pipe(pipe: Pipe) -> str:
    """``80/2M``: a pipe as a radio URI writes it."""
    return f"{pipe[0]}/{pipe[1].label}"


@dataclass(frozen=True, slots=True)
class StopReport:
    """What one dongle's stop achieved (only what was confirmed)."""

    reached: tuple[str, ...]
    """Vehicles that acked at least one stop packet."""
    unreached: tuple[str, ...]
    broadcast: bool
    """True when every e-stop broadcast asked for went out (False when none was asked)."""
    duration_s: float
    errors: tuple[str, ...]
    why: tuple[tuple[str, str], ...] = ()
    """(vehicle, reason) for every unreached vehicle."""
    pipes: tuple[Pipe, ...] = ()
    """The pipes the e-stop broadcasts went out on."""

    @classmethod
    def failed(cls, names: Sequence[str], duration_s: float, error: str) -> StopReport:
        """Nothing was reached."""
        return cls((), tuple(names), False, duration_s, (error,), tuple((n, error) for n in names))

    def reason(self, name: str) -> str | None:
        """Why ``name`` was not reached (None when it was, or is not on this dongle)."""
        return dict(self.why).get(name)


@dataclass(slots=True)
class StopProgress:
    """What a stop sequence has confirmed so far: a bound that expires mid-way still reports
    every ack that came back before it."""

    names: tuple[str, ...]
    started: float
    reached: list[str] = field(default_factory=list)
    why: dict[str, str] = field(default_factory=dict)
    errors: list[str] = field(default_factory=list)
    pipes: list[Pipe] = field(default_factory=list)
    broadcast_failed: bool = False

    def report(self, now: float, pending: str | None = None) -> StopReport:
        """The report so far; ``pending`` is the reason for vehicles not tried yet."""
        unreached = tuple(n for n in self.names if n not in self.reached)
        why = {n: self.why.get(n) or pending or "no ack" for n in unreached}
        errors = tuple(self.errors) + ((pending,) if pending else ())
        sent = bool(self.pipes) and not self.broadcast_failed and pending is None
        return StopReport(
            tuple(self.reached), unreached, sent, now - self.started, errors,
            tuple(why.items()), tuple(self.pipes),
        )  # fmt: skip


_STOP_PACKETS = (
    to_packet(StopSetpoint()).encode(),
    to_packet(Rpyt(0.0, 0.0, 0.0, 0)).encode(),
)
_ESTOP_PACKETS = (
    to_packet(EmergencyStopRequest()).encode(),
    to_packet(LegacyEmergencyStop()).encode(),
)


async def _stop_vehicle(
    radio: RadioLink, link: VehicleLink, repeats: int, clock: Callable[[], float], brief: bool
) -> str | None:
    """Send the stop setpoints; None once acked, else why not.

    ``brief``: no more rounds once one was acked whole (each of its packets) — for a dongle
    that stops another dongle's vehicles while its own fly on.
    """
    engine, acked, last_error, sent = link.engine, False, None, 0
    for _ in range(repeats):
        whole = True
        for raw in _STOP_PACKETS:
            heard = False
            for wire in engine.emergency_wires(raw):
                start = clock()
                ack: Ack | None
                try:
                    ack = await radio.send(link.target, wire)
                except RadioUnplugged:
                    raise
                except (RadioError, DecodeError) as exc:
                    last_error = str(exc)
                    ack = None
                sent += 1
                end = clock()
                heard |= engine.settle_emergency(ack, end, end - start)
            acked |= heard
            whole &= heard
        if brief and whole:
            break
    if acked:
        return None
    why = f"no ack to {sent} stop packets"
    if last_error is not None:
        why += f" (last error: {last_error})"
    if link.state is LinkState.LOST:
        why += f"; link lost: {link.lost_reason or 'no acks'}"
    return why


async def send_stop(
    radio: RadioLink,
    links: Sequence[VehicleLink],
    *,
    repeats: int,
    pipes: Collection[Pipe],
    clock: Callable[[], float],
    progress: StopProgress | None = None,
    estop_if_unreached: Collection[Pipe] = (),
    brief: bool = False,
) -> StopReport:
    """Stop setpoints to ``links``, then the e-stop broadcasts on ``pipes`` (module docstring),
    and on each pipe of ``estop_if_unreached`` where one of ``links`` did not ack. ``brief``:
    a vehicle gets no more rounds of stop setpoints once one round was acked whole.

    ``progress`` collects the confirmations as they come (the caller reads it if it gives up
    waiting). An unplug ends the sequence early, in the report. Never raises a ``RadioError``.
    """
    done = progress or StopProgress(tuple(link.name for link in links), clock())
    try:
        for link in links:
            why = await _stop_vehicle(radio, link, repeats, clock, brief)
            if why is None:
                done.reached.append(link.name)
            else:
                done.why[link.name] = why
        unreached = {pipe_of(link.target) for link in links if link.name in done.why}
        pipes = [*pipes, *(pipe for pipe in estop_if_unreached if pipe in unreached)]
        for channel, datarate in dict.fromkeys(pipes):
            target = RadioTarget.broadcast(channel, datarate)
            try:
                for raw in _ESTOP_PACKETS:
                    await radio.send_no_ack(target, raw, repeat=repeats)
            except RadioUnplugged:
                raise
            except RadioError as exc:
                done.errors.append(f"e-stop broadcast on {channel}/{datarate.label}: {exc}")
                done.broadcast_failed = True
            else:
                done.pipes.append((channel, datarate))
    except RadioUnplugged as exc:
        done.errors.append(str(exc))
        done.broadcast_failed = done.broadcast_failed or bool(pipes)
        for link in links:
            if link.name not in done.reached:
                done.why.setdefault(link.name, str(exc))
    report = done.report(clock())
    if report.unreached:
        _log.error("stop: no ack from %s", ", ".join(report.unreached))
    return report
