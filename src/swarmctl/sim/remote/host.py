"""Run the simulated world of a configuration on a daemon thread of this process.

``host_world(config, vrpn=...)`` builds what ``sim exec`` serves: with VRPN, the whole
``sim.world.open_sim_world`` (fleet, dongles and the VRPN server) on an event loop in a daemon
thread, whose backend's lock serialises the dongles' threads with the server's pose reads;
without, just the simulated dongles and vehicles (no loop, no thread). The hardware runs on the
wall clock: programs wait in real time, so the dongles sleep as long as their transfers take.
"""

from __future__ import annotations

import asyncio
import dataclasses
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import SwarmctlError

if TYPE_CHECKING:
    from swarmctl.config.schema import StationConfig
    from swarmctl.sim.usb.backend import SimUsbBackend

__all__ = ["HostedWorld", "host_world"]

#: How long the world may take to come up (the numba kernel may compile on first use).
_START_TIMEOUT_S = 120.0


@dataclass(frozen=True, slots=True)
class HostedWorld:
    """A running world: its configuration, backend and VRPN address."""

    config: StationConfig
    """The configuration as served (``sim.vrpn_port`` resolved)."""
    backend: SimUsbBackend
    vrpn_address: str | None
    """``host:port`` of the simulated VRPN server, or None without one."""


def host_world(config: StationConfig, *, vrpn: bool, vrpn_port: int | None = None) -> HostedWorld:
    """Build and start the world of ``config`` (see the module docstring).

    With ``vrpn`` the simulated VRPN server listens on ``vrpn_port`` (0: any free port); None
    means ``sim.vrpn_port``, else the port of ``mocap.server`` — where programs expect the
    lab's server.

    Raises:
        ConfigError: for a ``sim`` section the simulator cannot build.
        MocapError: the VRPN port is taken.
        SwarmctlError: the world did not start.
    """
    if not vrpn:
        from swarmctl.sim.clock import WallClock
        from swarmctl.sim.radios import simulated_radios

        backend = simulated_radios(config, lockstep=False, clock=WallClock()).backend
        return HostedWorld(config, backend, None)
    port = vrpn_port if vrpn_port is not None else (config.sim.vrpn_port or config.mocap.port)
    config = dataclasses.replace(config, sim=dataclasses.replace(config.sim, vrpn_port=port))
    backend, address = _start(config)
    return HostedWorld(config, backend, address)


def _start(config: StationConfig) -> tuple[SimUsbBackend, str]:
    from swarmctl.runtime import run_realtime
    from swarmctl.sim.world import SimWorld, open_sim_world

    ready = threading.Event()
    started: list[SimWorld] = []
    failed: list[BaseException] = []

    async def serve() -> None:
        async with open_sim_world(config, lockstep=False) as world:
            started.append(world)
            ready.set()
            await asyncio.Event().wait()  # until the process exits (the thread is a daemon)

    def main() -> None:
        try:
            run_realtime(serve())
        except BaseException as exc:  # noqa: BLE001 - handed to the starting thread below
            failed.append(exc)
            ready.set()

    threading.Thread(target=main, name="swarmctl-sim", daemon=True).start()
    if not ready.wait(_START_TIMEOUT_S):
        raise SwarmctlError(f"the simulation did not start within {_START_TIMEOUT_S:.0f} s")
    if failed:
        raise failed[0]
    world = started[0]
    return world.radios.backend, f"{world.mocap.host}:{world.mocap.port}"
