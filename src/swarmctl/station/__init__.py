"""The station runtime: the root TaskGroup of a flight and its per-tick work."""

from swarmctl.station.station import Backends, Station, StationResult, UiRunner

__all__ = ["Backends", "Station", "StationResult", "UiRunner"]
