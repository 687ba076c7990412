"""The safety path of a dongle: stop setpoints to every vehicle, then an e-stop broadcast.

``send_stop`` is what ``RadioScheduler.stop_all`` runs on the dongle's owner loop. It bypasses
every queue: each vehicle gets the generic stop setpoint (type 0, crtp.md §4.2) and an all-zero
RPYT setpoint (crtp.md §4.1) ``repeats`` times each — the seed sends zero setpoints at once on
quit or trouble, because a Crazyflie otherwise holds its last command for up to 2 s (seed.md
§4.3.1) — then the supervisor and the legacy emergency stop go to the broadcast address of every
channel/rate in use (crtp.md §1.7, §4.4; they latch until the vehicle reboots). A vehicle that
does not answer costs its ARC retries and nothing more; only an unplug stops the sequence.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import DecodeError, RadioError, RadioUnplugged
from swarmctl.protocol import (
    EmergencyStopRequest,
    LegacyEmergencyStop,
    Rpyt,
    StopSetpoint,
    to_packet,
)
from swarmctl.radio.base import RadioTarget

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from swarmctl.radio.base import Ack, RadioLink
    from swarmctl.radio.link import VehicleLink

__all__ = ["StopReport", "send_stop"]

_log = logging.getLogger("swarmctl.radio")


@dataclass(frozen=True, slots=True)
class StopReport:
    """What ``stop_all`` achieved."""

    reached: tuple[str, ...]
    """Vehicles that acked at least one stop packet."""
    unreached: tuple[str, ...]
    broadcast: bool
    """True when the e-stop broadcasts went out."""
    duration_s: float
    errors: tuple[str, ...]

    @classmethod
    def failed(cls, names: Sequence[str], duration_s: float, error: str) -> StopReport:
        """Nothing was reached."""
        return cls((), tuple(names), False, duration_s, (error,))


_STOP_PACKETS = (
    to_packet(StopSetpoint()).encode(),
    to_packet(Rpyt(0.0, 0.0, 0.0, 0)).encode(),
)
_ESTOP_PACKETS = (
    to_packet(EmergencyStopRequest()).encode(),
    to_packet(LegacyEmergencyStop()).encode(),
)


async def _stop_vehicle(
    radio: RadioLink,
    link: VehicleLink,
    repeats: int,
    clock: Callable[[], float],
    errors: list[str],
) -> bool:
    engine, acked = link.engine, False
    for _ in range(repeats):
        for raw in _STOP_PACKETS:
            for wire in engine.emergency_wires(raw):
                start = clock()
                ack: Ack | None
                try:
                    ack = await radio.send(link.target, wire)
                except RadioUnplugged:
                    raise
                except (RadioError, DecodeError) as exc:
                    errors.append(f"{link.name}: {exc}")
                    ack = None
                end = clock()
                acked |= engine.settle_emergency(ack, end, end - start)
    return acked


async def _estop_broadcast(
    radio: RadioLink, links: Sequence[VehicleLink], repeats: int, errors: list[str]
) -> bool:
    pipes = dict.fromkeys((link.target.channel, link.target.datarate) for link in links)
    sent = True
    for channel, datarate in pipes:
        target = RadioTarget.broadcast(channel, datarate)
        for raw in _ESTOP_PACKETS:
            try:
                await radio.send_no_ack(target, raw, repeat=repeats)
            except RadioUnplugged:
                raise
            except RadioError as exc:
                errors.append(f"broadcast on channel {channel}: {exc}")
                sent = False
    return sent


async def send_stop(
    radio: RadioLink,
    links: Sequence[VehicleLink],
    *,
    repeats: int,
    estop_broadcast: bool,
    clock: Callable[[], float],
) -> StopReport:
    """Run the stop sequence (module docstring); an unplug ends it early, in the report.

    Never raises a ``RadioError``: failures are logged and listed in ``errors``.
    """
    started = clock()
    reached: list[str] = []
    errors: list[str] = []
    sent = False
    try:
        for link in links:
            acked = await _stop_vehicle(radio, link, repeats, clock, errors)
            if acked:
                reached.append(link.name)
        if estop_broadcast:
            sent = await _estop_broadcast(radio, links, repeats, errors)
    except RadioUnplugged as exc:
        errors.append(str(exc))
    unreached = tuple(link.name for link in links if link.name not in reached)
    if unreached:
        _log.error("stop_all: no ack from %s", ", ".join(unreached))
    return StopReport(tuple(reached), unreached, sent, clock() - started, tuple(errors))
