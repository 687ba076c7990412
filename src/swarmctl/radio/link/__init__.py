"""The link layer: one vehicle's share of a dongle, and what it is made of.

* ``vehicle_link``: :class:`VehicleLink`, what a link's users (the connect sequence, telemetry,
  the station) call — setpoints, queued sends, requests, downlink streams;
* ``engine``: the per-link state machine the dongle's ``RadioScheduler`` drives (queues,
  safelink, connect/lost, downlink routing);
* ``config``: the vocabulary shared by both and by the scheduler — :class:`LinkState`,
  :class:`Priority`, job kinds and :class:`LinkConfig`;
* ``stats``: :class:`LinkCounters` (the hot-path counters) and their frozen snapshot
  :class:`LinkStatistics`.

The scheduler itself (``radio.scheduler``) and the downlink streams (``radio.streams``) sit
beside this package: the first owns a dongle and many links, the second is shared with users.
"""

from __future__ import annotations

from swarmctl.radio.link.config import ONBOARD_KEEPALIVE_S, LinkConfig, LinkState, Priority
from swarmctl.radio.link.stats import LinkCounters, LinkStatistics
from swarmctl.radio.link.vehicle_link import VehicleLink

__all__ = [
    "ONBOARD_KEEPALIVE_S",
    "LinkConfig",
    "LinkCounters",
    "LinkState",
    "LinkStatistics",
    "Priority",
    "VehicleLink",
]
