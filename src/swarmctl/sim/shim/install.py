"""Build the simulated hardware inside a ``sim exec`` child and point pyusb lookups at it.

Wall clock throughout: the child's program waits in real time, so the simulated dongles
sleep for as long as their transfers take (``sim.clock.WallClock``), exactly as hardware does.
With VRPN, the world (``sim.world.open_sim_world``: fleet, dongles and the VRPN server) lives
on an event loop in a daemon thread of the child; the program's own threads reach the dongles
through pyusb, and the backend's lock serialises them with the server's pose reads. Without
VRPN there is no loop and no thread at all.
"""

from __future__ import annotations

import asyncio
import dataclasses
import sys
import threading
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.errors import SwarmctlError

if TYPE_CHECKING:
    from swarmctl.config.schema import StationConfig
    from swarmctl.sim.usb.backend import SimUsbBackend

__all__ = ["InstalledSimulation", "install"]

#: How long the world may take to come up (the numba kernel may compile on first use).
_START_TIMEOUT_S = 120.0


@dataclass(frozen=True, slots=True)
class InstalledSimulation:
    """What ``install`` set up in this process."""

    config: StationConfig
    backend: SimUsbBackend
    vrpn_address: str | None
    """``host:port`` of the simulated VRPN server, or None without one."""


def _start_world(config: StationConfig) -> tuple[SimUsbBackend, str]:
    """Run ``open_sim_world`` on a loop in a daemon thread; return its backend and VRPN address."""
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


def _substitute(backend: SimUsbBackend) -> None:
    """Make the pyusb backend lookups of other programs return the simulated backend."""
    import libusb_package
    import usb.backend.libusb1

    def simulated_backend(*_args: object, **_kwargs: object) -> SimUsbBackend:
        return backend

    libusb_package.get_libusb1_backend = simulated_backend  # type: ignore[assignment]  # the point
    usb.backend.libusb1.get_backend = simulated_backend


def install(config_path: str, *, vrpn: bool = True, announce: bool = True) -> InstalledSimulation:
    """Load the configuration, build its simulated hardware, substitute the backend lookups.

    With ``vrpn`` the simulated VRPN server listens on ``sim.vrpn_port``, else on the port of
    ``mocap.server`` — where the program expects the lab's server. ``announce`` writes one line
    to stderr saying what is simulated.

    Raises:
        ConfigError: the configuration is missing or invalid.
        MocapError: the VRPN port is taken.
        SwarmctlError: the simulation did not start.
    """
    from swarmctl.config import load

    config = load(config_path)
    address: str | None = None
    if vrpn:
        port = config.sim.vrpn_port or config.mocap.port
        config = dataclasses.replace(config, sim=dataclasses.replace(config.sim, vrpn_port=port))
        backend, address = _start_world(config)
    else:
        from swarmctl.sim.clock import WallClock
        from swarmctl.sim.radios import simulated_radios

        backend = simulated_radios(config, lockstep=False, clock=WallClock()).backend
    _substitute(backend)
    if announce:
        radios = ", ".join(f"{r.index} ({config.sim.model_of(r.index)})" for r in config.radios)
        vehicles = ", ".join(f"{v.name} {v.uri}" for v in config.vehicles)
        mocap = f"; VRPN server on {address}" if address else ""
        sys.stderr.write(
            f"swarmctl sim exec: simulated Crazyradio {radios}; Crazyflies {vehicles}{mocap}\n"
        )
    return InstalledSimulation(config, backend, address)
