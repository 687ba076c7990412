"""Vehicles over the radio link: the connect sequence, TOC cache, telemetry.

``VehicleConnection(link, TocCache(dir)).connect()`` (or ``connect_all``) takes a
``swarmctl.radio.VehicleLink`` from identification to "ready to fly" (TOCs fetched or read from
the cache); ``Vehicle.read_param``/``write_param`` touch one parameter when asked;
``open_telemetry(vehicle)`` runs one log block and keeps the latest ``TelemetrySample``.
"""

from swarmctl.vehicle.connect import (
    MIN_PROTOCOL_VERSION,
    ConnectStage,
    Vehicle,
    VehicleConnection,
    connect_all,
)
from swarmctl.vehicle.telemetry import (
    DEFAULT_VARIABLES,
    Telemetry,
    TelemetrySample,
    TimestampUnwrapper,
    open_telemetry,
)
from swarmctl.vehicle.toc_cache import CACHE_FORMAT, Toc, TocCache

__all__ = [
    "CACHE_FORMAT",
    "DEFAULT_VARIABLES",
    "MIN_PROTOCOL_VERSION",
    "ConnectStage",
    "Telemetry",
    "TelemetrySample",
    "TimestampUnwrapper",
    "Toc",
    "TocCache",
    "Vehicle",
    "VehicleConnection",
    "connect_all",
    "open_telemetry",
]
