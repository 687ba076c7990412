"""The whole simulated lab of one configuration: dongles, Crazyflies and a VRPN server.

``open_sim_world(config, lockstep=...)`` builds what ``swarmctl fly --sim`` flies: the
``SimFleet`` (physics + firmware of every vehicle), the simulated Crazyradios as a pyusb
backend in front of it, and a real VRPN server on loopback whose poses are the fleet's true
state. The station then talks to all of it through its real driver and its real VRPN client;
nothing in the station knows it is simulated. The mocap configuration handed back points at the
server's actual port.

In wall-clock runs the dongles are driven from their worker threads while the VRPN server reads
the fleet from the event loop, so every pose read holds the backend's lock (the same lock that
serialises the simulated air).
"""

from __future__ import annotations

import dataclasses
import random
from contextlib import asynccontextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.sim.radios import SimRadios, simulated_radios
from swarmctl.sim.vrpn_replay import with_replayed_bodies
from swarmctl.sim.vrpn_reports import faults_from_config, streamed_axes
from swarmctl.sim.vrpn_server import SimVrpnServer, open_sim_vrpn_server

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable, Iterable

    from swarmctl.config.schema import MocapConfig, StationConfig
    from swarmctl.model import Vec3
    from swarmctl.sim.vrpn_reports import PoseSource

__all__ = ["SimWorld", "open_sim_world"]

Quat = tuple[float, float, float, float]


@dataclass(frozen=True, slots=True)
class SimWorld:
    """A running simulated lab."""

    radios: SimRadios
    vrpn: SimVrpnServer
    mocap: MocapConfig
    """The configuration's mocap section, pointed at the simulated server."""
    lockstep: bool
    seed: int = 0
    """``sim.seed``: everything random in this world draws from it."""

    def redial_draws(self) -> Callable[[], float]:
        """The jitter draws for the mocap client of this world (``open_vrpn(draw=...)``).

        The client shortens each redial pause by a random fraction. Its default source is
        seeded by the OS, which is right for a real lab (clients must not redial in step) but
        makes a simulated flight that restarts its VRPN server unrepeatable: the instant the
        client comes back, and so every mocap frame after it, would change from run to run.
        Seeded from ``sim.seed`` (through its own stream, not the server's noise), a lockstep
        flight replays exactly. Each call starts the sequence afresh.
        """
        return random.Random(f"mocap-redial-{self.seed}").random


@asynccontextmanager
async def open_sim_world(
    config: StationConfig,
    *,
    lockstep: bool,
    compiled: bool = True,
    extra_poses: PoseSource | None = None,
) -> AsyncIterator[SimWorld]:
    """Build and run the simulated hardware of ``config`` until the block exits.

    ``extra_poses`` adds bodies to what the VRPN server streams (a scripted hand); a body it
    names replaces the static ``sim.bodies`` entry of the same name.

    Raises:
        ConfigError: for a ``sim`` section the simulator cannot build.
    """

    def fleet_poses(now: float) -> Iterable[tuple[str, Vec3, Quat]]:
        with lock:
            return fleet.body_poses(now)

    # sim.bodies that follow a recording; their files are read before anything is built
    bodies = with_replayed_bodies(config, fleet_poses)
    radios = simulated_radios(config, lockstep=lockstep, compiled=compiled)
    fleet, lock = radios.fleet, radios.backend.lock

    def poses(now: float) -> Iterable[tuple[str, Vec3, Quat]]:
        served = bodies(now)
        if extra_poses is None:
            return served
        extra = list(extra_poses(now))
        names = {body for body, _position, _quat in extra}
        return [pose for pose in served if pose[0] not in names] + extra

    async with open_sim_vrpn_server(
        poses,
        port=config.sim.vrpn_port,
        rate_hz=config.sim.mocap_rate_hz,
        faults=faults_from_config(config.sim),
        seed=config.sim.seed,
        axes=streamed_axes(config),
        body_mode=config.mocap.body_mode,
    ) as server:
        scheme = "tcp://" if config.mocap.tcp_only else ""
        mocap = dataclasses.replace(
            config.mocap,
            host="127.0.0.1",
            port=server.port,
            server=f"{scheme}127.0.0.1:{server.port}",
        )
        yield SimWorld(
            radios=radios, vrpn=server, mocap=mocap, lockstep=lockstep, seed=config.sim.seed
        )
