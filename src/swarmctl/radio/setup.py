"""From a configuration to running schedulers: every dongle opened, one scheduler each.

``open_schedulers(config)`` opens each configured radio through the backend registry
(``radio.base.open_radio``) and runs a ``RadioScheduler`` for the vehicles whose URIs name it.
A dongle that fails to open fails the whole call (a station cannot fly half its vehicles
without saying so); a dongle unplugged later only ends its own scheduler.

``simulated_radios(config, lockstep=...)`` builds the simulated hardware in place of USB: the
``SimFleet`` of the configuration (its air carries the simulated Crazyflies), the simulated
dongles as a pyusb backend, and the matching clock and executor — wall clock with a worker thread
per dongle for ``--sim`` runs, or the virtual-time loop's ``LoopClock`` with inline calls for
lockstep runs (``swarmctl.radio.executors``). The simulator modules are imported only here, and
only when called.
"""

from __future__ import annotations

import asyncio
from contextlib import AsyncExitStack, asynccontextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.radio.base import RadioTarget, open_radio
from swarmctl.radio.executors import InlineExecutor, LoopClock
from swarmctl.radio.scheduler import RadioScheduler, open_scheduler

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable, Mapping

    from swarmctl.config.schema import StationConfig
    from swarmctl.radio.link_config import LinkConfig
    from swarmctl.sim.air import Air
    from swarmctl.sim.clock import SimClock
    from swarmctl.sim.fleet import SimFleet
    from swarmctl.sim.usb.backend import SimUsbBackend

__all__ = ["SimRadios", "open_schedulers", "simulated_radios", "vehicle_targets"]


def vehicle_targets(config: StationConfig, radio_index: int) -> dict[str, RadioTarget]:
    """Name → target of the vehicles served by radio ``radio_index``, in config order."""
    return {v.name: RadioTarget.from_uri(v.uri) for v in config.vehicles_on(radio_index)}


@asynccontextmanager
async def open_schedulers(
    config: StationConfig,
    *,
    backend: object | None = None,
    executor: InlineExecutor | None = None,
    link_config: LinkConfig | None = None,
    clock: Callable[[], float] | None = None,
) -> AsyncIterator[Mapping[int, RadioScheduler]]:
    """Open every radio of ``config`` and run one scheduler each; radio index → scheduler.

    ``executor`` None gives each dongle its own worker thread; an ``InlineExecutor`` is shared
    by all (it holds no state).

    Raises:
        RadioError: when a dongle cannot be opened.
    """
    async with AsyncExitStack() as stack:
        schedulers: dict[int, RadioScheduler] = {}
        for radio_config in config.radios:
            radio = await stack.enter_async_context(
                open_radio(radio_config, backend=backend, executor=executor)
            )
            targets = vehicle_targets(config, radio_config.index)
            schedulers[radio_config.index] = await stack.enter_async_context(
                open_scheduler(radio, targets, clock=clock, config=link_config)
            )
        yield schedulers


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
