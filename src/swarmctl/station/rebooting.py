"""The step after an onboard flight's safety stop: reboot the vehicles confirmed landed.

Two halves, because a rebooted nRF forgets the flight's links (``vehicle.reboot``):

1. ``send_reboots``, while the flight's schedulers are still open: the reset commands to each
   vehicle of the ``RebootPlan`` at once, each vehicle bounded by ``SEND_TIMEOUT_S``;
2. ``confirm_reboots``, once they are closed: the radios of the rebooted vehicles opened
   again through the station's backends (only those: a dongle unplugged during the flight
   does not stand in the way), and each rebooted vehicle given ``ANSWER_TIMEOUT_S`` to answer
   (handshake and echo) on its fresh link.

Neither raises a ``SwarmctlError``: what was not confirmed is reported as such.
"""

from __future__ import annotations

import asyncio
import dataclasses
import logging
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from swarmctl.errors import SwarmctlError
from swarmctl.station.reboot_plan import RebootOutcome, RebootPlan
from swarmctl.vehicle.reboot import reboot_to_firmware, wait_answering

if TYPE_CHECKING:
    from collections.abc import Collection, Mapping

    from swarmctl.config.schema import StationConfig
    from swarmctl.radio.link import VehicleLink
    from swarmctl.station.backends import Backends

__all__ = [
    "ANSWER_TIMEOUT_S",
    "SEND_TIMEOUT_S",
    "PendingReboots",
    "confirm_reboots",
    "rebooted_part",
    "send_reboots",
]

_log = logging.getLogger("swarmctl.station")

#: The two acked reset commands of one vehicle (a few ms each on a healthy link).
SEND_TIMEOUT_S = 1.0
#: A Crazyflie boots in about a second; a busy host and a crowded channel get the rest.
ANSWER_TIMEOUT_S = 5.0


@dataclass(slots=True)
class PendingReboots:
    """The reboot commands sent, waiting to be confirmed by an answer."""

    plan: RebootPlan
    sent_at: dict[str, float] = field(default_factory=dict)
    """Vehicle → loop time its reset into the firmware was acked."""
    failed: list[tuple[str, str]] = field(default_factory=list)


async def _send_one(link: VehicleLink, pending: PendingReboots) -> None:
    loop = asyncio.get_running_loop()
    try:
        async with asyncio.timeout(SEND_TIMEOUT_S):
            await reboot_to_firmware(link)
    except TimeoutError:
        pending.failed.append((link.name, f"the reset not acked within {SEND_TIMEOUT_S:g} s"))
    except SwarmctlError as exc:
        pending.failed.append((link.name, f"the reset not acked: {exc}"))
    else:
        pending.sent_at[link.name] = loop.time()


async def send_reboots(plan: RebootPlan, links: Mapping[str, VehicleLink]) -> PendingReboots:
    """Step 1 (module docstring): the reset commands to every vehicle of ``plan`` at once."""
    pending = PendingReboots(plan)
    async with asyncio.TaskGroup() as group:
        for name in plan.reboot:
            group.create_task(_send_one(links[name], pending))
    return pending


def rebooted_part(config: StationConfig, names: Collection[str]) -> StationConfig:
    """``config`` cut down to the vehicles ``names`` and the radios they are on."""
    vehicles = tuple(v for v in config.vehicles if v.name in names)
    dongles = {v.uri.dongle for v in vehicles}
    radios = tuple(r for r in config.radios if r.index in dongles or r.serial in dongles)
    return dataclasses.replace(config, radios=radios, vehicles=vehicles)


async def confirm_reboots(
    pending: PendingReboots, config: StationConfig, backends: Backends
) -> RebootOutcome:
    """Step 2 (module docstring): open the radios of the rebooted vehicles again (all of
    ``config``'s when ``backends`` cannot open a part) and wait for each of them."""
    loop = asyncio.get_running_loop()
    failed = list(pending.failed)
    answered: list[tuple[str, float]] = []
    if pending.sent_at:
        part = rebooted_part(config, pending.sent_at)
        opener = backends.open_radios_for
        try:
            async with opener(part) if opener is not None else backends.open_radios() as radios:
                links = {link.name: link for s in radios.values() for link in s.links}

                async def one(name: str) -> None:
                    if await wait_answering(links[name], ANSWER_TIMEOUT_S):
                        answered.append((name, loop.time() - pending.sent_at[name]))
                    else:
                        failed.append((name, f"no answer within {ANSWER_TIMEOUT_S:g} s"))

                async with asyncio.TaskGroup() as group:
                    for name in pending.sent_at:
                        group.create_task(one(name))
        except* SwarmctlError as group:
            _log.warning("reboot: radios not opened again: %s", group.exceptions[0])
            done = {name for name, _ in answered} | {name for name, _ in failed}
            failed.extend(
                (name, f"radios not opened again: {group.exceptions[0]}")
                for name in pending.sent_at
                if name not in done
            )
    order = {name: i for i, name in enumerate(pending.plan.reboot)}
    return RebootOutcome(
        pending.plan,
        answered=tuple(sorted(answered, key=lambda item: order[item[0]])),
        failed=tuple(sorted(failed, key=lambda item: order[item[0]])),
    )
