"""Helpers for tests that run our VRPN client and simulated server over loopback."""

from __future__ import annotations

import asyncio
import math
from typing import TYPE_CHECKING

from swarmctl.config.schema import MocapConfig
from swarmctl.mocap.frames import yaw_quaternion

if TYPE_CHECKING:
    from collections.abc import Iterable

    from swarmctl.mocap.codec import Quat
    from swarmctl.model import Vec3
    from swarmctl.sim.vrpn_server import SimVrpnServer

BODIES = ("cf1", "cf2", "cf3", "cf4")


def moving_poses(now: float) -> Iterable[tuple[str, Vec3, Quat]]:
    """Body i at (i, now, 1 + i/10), yawed i × 30°: x names the body, y is the sample time."""
    return [
        (name, (float(i), now, 1.0 + i / 10), yaw_quaternion(math.radians(30.0 * i)))
        for i, name in enumerate(BODIES)
    ]


def config_for(server: SimVrpnServer, *, tcp: bool, **overrides: object) -> MocapConfig:
    """A mocap config pointing at ``server`` in either connection style."""
    prefix = "tcp://" if tcp else ""
    return MocapConfig(
        server=prefix + server.address,
        host=server.host,
        port=server.port,
        tcp_only=tcp,
        **overrides,  # type: ignore[arg-type]
    )


async def run_for(seconds: float) -> None:
    """Let the loop (virtual or real) run for ``seconds``."""
    await asyncio.sleep(seconds)
