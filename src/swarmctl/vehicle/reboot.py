"""Restarting a Crazyflie over the radio, and knowing when its firmware answers again.

A supervisor that has locked (an emergency stop, an expired e-stop watchdog, a tumble) stays
locked until the STM32 restarts: a power cycle, or the nRF's reset commands over the radio
(crtp.md §2.3) — reset-init ``F3 FE FF``, then reset into the firmware ``F3 FE F0 01``, the
order cflib uses. ``reboot_to_firmware`` sends both, each acked by the vehicle: once the second
is acked the nRF restarts both chips. ``doctor --fix`` reboots locked vehicles with it, and the
station the vehicles of an onboard flight it confirmed landed (``station.rebooting``).

The restarted nRF has safelink off and forgets the old link's counters, so a link opened
before the reboot cannot be trusted to reach it: ``wait_answering`` is meant for a link of a
scheduler opened afterwards, and returns once the safelink handshake is done *and* an echo
request got its reply (the STM32 runs its firmware again, not just the nRF).
"""

from __future__ import annotations

import asyncio
from typing import TYPE_CHECKING

from swarmctl.errors import SwarmctlError
from swarmctl.protocol import CrtpPacket, LinkChannel, Port
from swarmctl.radio.streams import reply_to

if TYPE_CHECKING:
    from swarmctl.radio.link import VehicleLink

__all__ = ["REBOOT_PAYLOADS", "reboot_to_firmware", "wait_answering"]

#: Reset-init, then reset into the firmware, on the link port's null channel (crtp.md §2.3).
REBOOT_PAYLOADS = (b"\xfe\xff", b"\xfe\xf0\x01")
#: One echo request's wait for its reply before the next try.
_ECHO_TIMEOUT_S = 0.3


async def reboot_to_firmware(link: VehicleLink) -> None:
    """Send the two reset commands, each acked (see the module docstring).

    Raises:
        LinkLost: the vehicle stopped acking before the second command got through.
    """
    for data in REBOOT_PAYLOADS:
        await link.send(CrtpPacket(Port.LINK, LinkChannel.NULL, data))


async def wait_answering(link: VehicleLink, timeout_s: float) -> bool:
    """True once ``link`` is READY and an echo request was answered within ``timeout_s``.

    A vehicle still booting neither acks the handshake nor echoes: the echo is retried until
    the time is up. Never raises a ``SwarmctlError``: a scheduler that ended counts as no
    answer.
    """
    payload = b"\xd0reboot"
    try:
        async with asyncio.timeout(timeout_s):
            while True:
                await link.wait_ready()
                try:
                    await link.request(
                        CrtpPacket(Port.LINK, LinkChannel.ECHO, payload),
                        reply_to(Port.LINK, LinkChannel.ECHO, payload),
                        timeout=_ECHO_TIMEOUT_S,
                        retries=0,
                    )
                except SwarmctlError:  # no reply yet, or the link lost meanwhile
                    await asyncio.sleep(_ECHO_TIMEOUT_S)
                    continue
                return True
    except (TimeoutError, SwarmctlError):
        return False
