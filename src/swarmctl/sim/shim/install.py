"""Point a ``sim exec`` child's pyusb lookups at the simulated dongles.

Normally the world (dongles, Crazyflies, VRPN server) runs in the ``sim exec`` process and
serves its backend on a Unix socket (``swarmctl.sim.remote``): the child only connects to it,
so every program the command starts sees the same vehicles. Given no socket, ``install``
builds the world inside this process instead (``sim.remote.host``), as a program that
imports the shim by itself would want.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from swarmctl.config.schema import StationConfig

__all__ = ["InstalledSimulation", "announcement", "install"]


@dataclass(frozen=True, slots=True)
class InstalledSimulation:
    """What ``install`` set up in this process."""

    config: StationConfig
    backend: object
    """The pyusb backend handed to the program: remote, or the in-process ``SimUsbBackend``."""
    vrpn_address: str | None
    """``host:port`` of the simulated VRPN server, or None without one (or when remote)."""


def announcement(config: StationConfig, vrpn_address: str | None) -> str:
    """The one line saying what is simulated."""
    radios = ", ".join(f"{r.index} ({config.sim.model_of(r.index)})" for r in config.radios)
    vehicles = ", ".join(f"{v.name} {v.uri}" for v in config.vehicles)
    mocap = f"; VRPN server on {vrpn_address}" if vrpn_address else ""
    return f"swarmctl sim exec: simulated Crazyradio {radios}; Crazyflies {vehicles}{mocap}\n"


def _substitute(backend: object) -> None:
    """Make the pyusb backend lookups of other programs return the simulated backend."""
    import libusb_package
    import usb.backend.libusb1

    def simulated_backend(*_args: object, **_kwargs: object) -> object:
        return backend

    libusb_package.get_libusb1_backend = simulated_backend  # type: ignore[assignment]  # the point
    usb.backend.libusb1.get_backend = simulated_backend


def install(
    config_path: str,
    *,
    vrpn: bool = True,
    announce: bool = True,
    socket_path: str | None = None,
) -> InstalledSimulation:
    """Load the configuration, reach or build its simulated hardware, substitute the lookups.

    ``socket_path`` names the world's backend socket (``sim exec`` sets it); without one the
    world is built here, with ``vrpn`` deciding about the VRPN server. ``announce`` writes one
    line to stderr saying what is simulated (``sim exec`` says it once itself).

    Raises:
        ConfigError: the configuration is missing or invalid.
        MocapError: the VRPN port is taken.
        SwarmctlError: the simulation did not start or cannot be reached.
    """
    from swarmctl.config import load

    config = load(config_path)
    address: str | None = None
    backend: object
    if socket_path is not None:
        from swarmctl.sim.remote.client import RemoteUsbBackend

        backend = RemoteUsbBackend(Path(socket_path))
    else:
        from swarmctl.sim.remote.host import host_world

        world = host_world(config, vrpn=vrpn)
        config, backend, address = world.config, world.backend, world.vrpn_address
    _substitute(backend)
    if announce:
        sys.stderr.write(announcement(config, address))
    return InstalledSimulation(config, backend, address)
