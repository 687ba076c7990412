"""Where each vehicle's radio traffic goes in onboard mode: dongle, channel, rate, packed id.

Pure: read once from the configuration by ``core.onboard``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from swarmctl.config.schema import StationConfig
    from swarmctl.model import DataRate

__all__ = ["Route", "routes"]


@dataclass(frozen=True, slots=True)
class Route:
    """Where one vehicle's radio traffic goes: its dongle, channel and rate, and the id its
    firmware reads packed poses by (the lowest byte of its address, crtp.md §5)."""

    radio: int
    channel: int
    datarate: DataRate
    item_id: int


def routes(config: StationConfig) -> tuple[Route, ...]:
    """Each configured vehicle's ``Route``, in configuration order."""
    found = []
    for vehicle in config.vehicles:
        uri = vehicle.uri
        radio = next(
            (r.index for r in config.radios if uri.dongle in (r.index, r.serial)), uri.dongle
        )
        assert isinstance(radio, int), f"{vehicle.name}: no radio for {uri}"
        found.append(Route(radio, uri.channel, uri.datarate, uri.address & 0xFF))
    return tuple(found)
