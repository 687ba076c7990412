"""The firmware's emergency-stop watchdog, armed and kicked while the station flies onboard.

In onboard mode a Crazyflie flies its high-level commander's plan by itself: if the station
dies or its dongle is unplugged, nothing would stop it. The firmware's e-stop watchdog is off at
boot, starts with the first keepalive and then wants one every 1000 ms, or it e-stops and locks
(crtp.md §4.4). ``arm_watchdog`` sends each vehicle its first keepalive (acked: the watchdog is
armed), on the supervisor port for protocol version ≥ 12 and as the legacy localization type
before; the station then kicks every channel's vehicles with a broadcast of both forms every
``KICK_PERIOD_S`` (``watchdog_kicks``). Once the keepalives stop — the station ended, the dongle is
gone — the vehicle stops by itself within the watchdog's second, and stays locked until it is
power-cycled.
"""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

from swarmctl.errors import SwarmctlError
from swarmctl.protocol import EmergencyStopWatchdog, LegacyEmergencyStopWatchdog, to_packet
from swarmctl.radio.link import Priority

if TYPE_CHECKING:
    from swarmctl.protocol import CrtpPacket
    from swarmctl.vehicle.connect import Vehicle

__all__ = [
    "KICK_PERIOD_S",
    "SUPERVISOR_PORT_PROTOCOL",
    "arm_watchdog",
    "watchdog_kicks",
    "watchdog_packet",
]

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


async def arm_watchdog(vehicle: Vehicle) -> bool:
    """Arm the vehicle's e-stop watchdog with one acked keepalive; True once it was acked.

    The kicks that follow go out as broadcasts, one per channel for every vehicle on it
    (``watchdog_kicks``): 49 vehicles kicked one by one would take a third of a PA dongle's
    unicast time. A link lost before the ack returns False (the next session arms again).
    """
    try:
        await vehicle.link.send(watchdog_packet(vehicle.protocol_version), Priority.SETPOINT)
    except SwarmctlError as exc:
        _log.info("%s: e-stop watchdog not armed: %s", vehicle.name, exc)
        return False
    return True


def watchdog_kicks() -> tuple[CrtpPacket, CrtpPacket]:
    """One kick for every firmware on a channel: the supervisor's and the legacy form."""
    return (to_packet(EmergencyStopWatchdog()), to_packet(LegacyEmergencyStopWatchdog()))
