"""The simulated radio hardware of one configuration, built in place of USB.

``simulated_radios(config, lockstep=...)`` builds the ``SimFleet`` of the configuration (its air
carries the simulated Crazyflies), the simulated dongles as a pyusb backend, and the matching
clock and executor — wall clock with a worker thread per dongle for ``--sim`` runs, or the
virtual-time loop's ``LoopClock`` with inline calls for lockstep runs
(``swarmctl.radio.executors``). The station hands the backend and executor to
``radio.setup.open_schedulers`` like any other pyusb backend: the radio layer never names the
simulator.
"""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.radio.executors import InlineExecutor, LoopClock

if TYPE_CHECKING:
    from swarmctl.config.schema import StationConfig
    from swarmctl.sim.air import Air
    from swarmctl.sim.clock import SimClock
    from swarmctl.sim.fleet import SimFleet
    from swarmctl.sim.usb.backend import SimUsbBackend

__all__ = ["SimRadios", "simulated_radios"]


@dataclass(frozen=True, slots=True)
class SimRadios:
    """The simulated radio hardware of one configuration."""

    fleet: SimFleet
    backend: SimUsbBackend
    clock: SimClock
    executor: InlineExecutor | None
    """None: a worker thread per dongle (wall clock); else inline calls (lockstep)."""


def simulated_radios(
    config: StationConfig,
    *,
    lockstep: bool,
    air: Air | None = None,
    compiled: bool = True,
    clock: SimClock | None = None,
) -> SimRadios:
    """Simulated dongles and vehicles for ``config`` (see the module docstring).

    ``air`` replaces the fleet's air (tests put taps on it); ``compiled`` selects the numba
    physics kernel. It must be called from the running loop: the simulated hardware reads the
    loop's time (virtual in lockstep runs, real otherwise) so that it shares one time base with
    the VRPN server and with the times in ``sim.faults``. ``clock`` replaces that clock in a
    non-lockstep run (a ``ManualClock`` makes every transfer instant, as ``scan --sim`` wants).

    Raises:
        ConfigError: for a ``sim`` section the simulator cannot build.
    """
    from swarmctl.sim.clock import WallClock
    from swarmctl.sim.fleet import SimFleet
    from swarmctl.sim.usb.backend import sim_backend_from_config

    fleet = SimFleet.from_config(config, compiled=compiled)
    fleet.swarm.load_kernel()  # not inside the first packet that reaches a vehicle
    executor: InlineExecutor | None
    if lockstep:
        loop_clock = LoopClock(asyncio.get_running_loop().time)
        clock, executor = loop_clock, InlineExecutor(loop_clock.now)
    elif clock is not None:
        executor = None
    else:
        loop_time = asyncio.get_running_loop().time
        clock, executor = WallClock(monotonic=loop_time, epoch=0.0), None
    backend = sim_backend_from_config(config, air or fleet.air, clock)
    return SimRadios(fleet, backend, clock, executor)
