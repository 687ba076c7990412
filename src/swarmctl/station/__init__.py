"""The station runtime: the IO shell of a flight around the swarm core (``swarmctl.core``)."""

from swarmctl.station.handle import StationHandle
from swarmctl.station.station import Backends, Station, StationResult, UiRunner

__all__ = ["Backends", "Station", "StationHandle", "StationResult", "UiRunner"]
