"""From a configuration to running schedulers: every dongle opened, one scheduler each.

``open_schedulers(config)`` opens each configured radio through the backend registry
(``radio.base.open_radio``) and runs a ``RadioScheduler`` for the vehicles whose URIs name it.
A dongle that fails to open fails the whole call (a station cannot fly half its vehicles
without saying so); a dongle unplugged later only ends its own scheduler. Any pyusb backend
may be injected (``backend``); this layer does not know which hardware stands behind it.
"""

from __future__ import annotations

from contextlib import AsyncExitStack, asynccontextmanager
from typing import TYPE_CHECKING

from swarmctl.radio.base import RadioTarget, open_radio
from swarmctl.radio.link.config import ONBOARD_KEEPALIVE_S, LinkConfig
from swarmctl.radio.scheduler import RadioScheduler, open_scheduler

if TYPE_CHECKING:
    from collections.abc import AsyncIterator, Callable, Mapping

    from swarmctl.config.schema import StationConfig
    from swarmctl.radio.executors import InlineExecutor

__all__ = ["open_schedulers", "vehicle_targets"]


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
    if link_config is None and config.onboard:
        # No setpoint stream to keep alive: polls only for telemetry (ONBOARD_KEEPALIVE_S).
        link_config = LinkConfig.from_flight(config.flight, keepalive_s=ONBOARD_KEEPALIVE_S)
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
