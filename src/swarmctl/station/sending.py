"""Where the onboard mode's outputs go: frame broadcasts, broadcast commands, unicast commands.

``send_onboard`` hands each to the right dongle or link without waiting: a frame to its
scheduler's ``broadcast_frame`` (a newer frame replaces one not sent yet), a command for every
vehicle of a channel to ``broadcast_nowait``, a command for one vehicle to its link's queue
(acked, retried by the link). A dongle that is gone or a full queue drops what it cannot take:
the next frame or command follows, and a vehicle its dongle no longer reaches stops by its own
e-stop watchdog (``vehicle.watchdog``).
"""

from __future__ import annotations

import asyncio
import logging
from typing import TYPE_CHECKING

from swarmctl.core import BroadcastCommand, BroadcastFrame, SendCommands
from swarmctl.errors import SwarmctlError
from swarmctl.radio.link import LinkState, Priority
from swarmctl.vehicle.watchdog import KICK_PERIOD_S, watchdog_kicks

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

    from swarmctl.model import DataRate
    from swarmctl.radio.scheduler import RadioScheduler

    Pipe = tuple[int, int, DataRate]
    from swarmctl.station.vehicles import VehicleRuntime

__all__ = ["kick_watchdogs", "send_onboard"]

_log = logging.getLogger("swarmctl.station")


def send_onboard(
    output: BroadcastFrame | BroadcastCommand | SendCommands,
    radios: Mapping[int, RadioScheduler],
    vehicles: Sequence[VehicleRuntime],
) -> None:
    """Queue one onboard-mode output on its dongle or links (see the module docstring)."""
    try:
        if isinstance(output, BroadcastFrame):
            scheduler = radios.get(output.radio)
            if scheduler is not None and scheduler.error is None:
                scheduler.broadcast_frame(
                    output.channel, output.datarate, output.packets, stamp=output.stamp
                )
            return
        priority = Priority.EMERGENCY if output.emergency else Priority.SETPOINT
        if isinstance(output, BroadcastCommand):
            scheduler = radios.get(output.radio)
            if scheduler is not None and scheduler.error is None:
                scheduler.broadcast_nowait(
                    output.channel, output.datarate, output.packet, priority=priority
                )
            return
    except (asyncio.QueueFull, SwarmctlError) as exc:
        _log.debug("onboard broadcast dropped: %s", exc)
        return
    for index, packet in output.packets:
        link = vehicles[index].link
        if link.state is LinkState.LOST:
            continue
        try:
            link.send_nowait(packet, priority)
        except (asyncio.QueueFull, SwarmctlError) as exc:
            _log.debug("%s: command dropped: %s", link.name, exc)


async def kick_watchdogs(radios: Mapping[int, RadioScheduler], pipes: Sequence[Pipe]) -> None:
    """Kick the e-stop watchdog of every vehicle on ``pipes`` (radio, channel, rate) every
    ``KICK_PERIOD_S``, by broadcast, while the flight runs (``vehicle.watchdog``)."""
    kicks = watchdog_kicks()
    while True:
        for radio, channel, datarate in pipes:
            scheduler = radios.get(radio)
            if scheduler is None or scheduler.error is not None:
                continue
            for packet in kicks:
                try:
                    # At emergency priority: a kick held up behind a second of mocap frames
                    # and keep-alives would e-stop every vehicle on the channel.
                    scheduler.broadcast_nowait(
                        channel, datarate, packet, repeat=2, priority=Priority.EMERGENCY
                    )
                except (asyncio.QueueFull, SwarmctlError) as exc:
                    _log.debug("watchdog kick dropped: %s", exc)
        await asyncio.sleep(KICK_PERIOD_S)
