"""The firmware's emergency-stop watchdog, armed and kicked while the station flies onboard.

In onboard mode a Crazyflie flies its high-level commander's plan by itself: if the station
dies or its dongle is unplugged, nothing would stop it. The firmware's e-stop watchdog is off at
boot, starts with the first keepalive and then wants one every 1000 ms, or it e-stops and locks
(crtp.md §4.4). ``keep_watchdog`` sends the first keepalive (acked: the watchdog is armed) and
then one every ``KICK_PERIOD_S``, on the supervisor port for protocol version ≥ 12 and as the
legacy localization type before. Once the keepalives stop — the station ended, the dongle is
gone — the vehicle stops by itself within the watchdog's second, and stays locked until it is
power-cycled.
"""

from __future__ import annotations

import asyncio
import logging
from typing import TYPE_CHECKING

from swarmctl.errors import SwarmctlError
from swarmctl.protocol import EmergencyStopWatchdog, LegacyEmergencyStopWatchdog, to_packet
from swarmctl.radio.link import Priority

if TYPE_CHECKING:
    from collections.abc import Callable

    from swarmctl.protocol import CrtpPacket
    from swarmctl.vehicle.connect import Vehicle

__all__ = ["KICK_PERIOD_S", "SUPERVISOR_PORT_PROTOCOL", "keep_watchdog", "watchdog_packet"]

_log = logging.getLogger("swarmctl.vehicle")

#: The firmware's watchdog wants a keepalive every 1000 ms; five a second leave room for
#: four lost in a row.
KICK_PERIOD_S = 0.2
#: The first protocol version with the supervisor port (crtp.md §4.4).
SUPERVISOR_PORT_PROTOCOL = 12


def watchdog_packet(protocol_version: int) -> CrtpPacket:
    """The keepalive the vehicle's firmware understands (crtp.md §4.4, §5)."""
    if protocol_version >= SUPERVISOR_PORT_PROTOCOL:
        return to_packet(EmergencyStopWatchdog())
    return to_packet(LegacyEmergencyStopWatchdog())


async def keep_watchdog(vehicle: Vehicle, armed: Callable[[], None] | None = None) -> None:
    """Arm the vehicle's e-stop watchdog, then kick it until cancelled.

    ``armed`` is called once the first keepalive was acked. A full queue skips one kick; the
    link's loss ends the loop quietly (the vehicle then stops by itself).

    A link lost before the first keepalive got through ends it too (the next session arms
    the watchdog again).
    """
    packet = watchdog_packet(vehicle.protocol_version)
    link = vehicle.link
    try:
        await link.send(packet, Priority.SETPOINT)
    except SwarmctlError as exc:
        _log.info("%s: e-stop watchdog not armed: %s", vehicle.name, exc)
        return
    if armed is not None:
        armed()
    while True:
        await asyncio.sleep(KICK_PERIOD_S)
        try:
            link.send_nowait(packet, Priority.SETPOINT)
        except asyncio.QueueFull:
            continue
        except SwarmctlError as exc:
            _log.info("%s: e-stop watchdog no longer kicked: %s", vehicle.name, exc)
            return
