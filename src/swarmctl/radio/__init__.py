"""IO for the Crazyradio dongles, the link layer over them, and the pure radio budget.

* the driver (``radio.crazyradio``): ``Crazyradio``, ``AsyncCrazyradio``, ``find_crazyradios``;
* the link layer: ``RadioLink``/``RadioTarget``/``open_radio`` (``radio.base``, the backend
  registry), ``RadioScheduler``/``open_scheduler`` (one owner task per dongle),
  ``VehicleLink`` (one vehicle's share), ``open_schedulers`` (``radio.setup``), the executors
  for lockstep runs (``InlineExecutor``, ``LoopClock``);
* ``radio.budget`` (with ``radio.broadcast_budget`` for onboard mode's mocap broadcasts): the
  radio load estimate behind ``config check``;
* ``radio.timing``: the dongles' timing model, shared by the budget and the simulated dongle;
* ``radio.frames``: the scheduler's mocap frames (``RadioScheduler.broadcast_frame``).

Every name is re-exported lazily: ``import swarmctl.radio`` (for the budget, say) loads
nothing else, and only the first use of a driver name loads pyusb (design.md lesson 2 and the
lazy backend registry of its package layout).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from swarmctl.radio.base import (
        Ack,
        RadioInfo,
        RadioLink,
        RadioStatistics,
        RadioTarget,
        open_radio,
        radio_backend,
    )
    from swarmctl.radio.crazyradio import (
        UDEV_RULE,
        AsyncCrazyradio,
        Crazyradio,
        CrazyradioInfo,
        CrazyradioStatistics,
        find_crazyradios,
        open_crazyradio,
    )
    from swarmctl.radio.executors import InlineExecutor, LoopClock
    from swarmctl.radio.link import LinkConfig, LinkState, LinkStatistics, Priority, VehicleLink
    from swarmctl.radio.scan import ScanHit, ScanProgress, scan_channels
    from swarmctl.radio.scheduler import RadioScheduler, SchedulerStatistics, open_scheduler
    from swarmctl.radio.setup import open_schedulers, vehicle_targets
    from swarmctl.radio.stopping import StopReport
    from swarmctl.radio.streams import PacketStream, reply_to

#: Public name → the module that defines it.
_HOMES = {
    **dict.fromkeys(
        ("UDEV_RULE", "AsyncCrazyradio", "Crazyradio", "CrazyradioInfo", "CrazyradioStatistics",
         "find_crazyradios", "open_crazyradio"),
        "swarmctl.radio.crazyradio",
    ),
    **dict.fromkeys(
        ("Ack", "RadioInfo", "RadioLink", "RadioStatistics", "RadioTarget", "open_radio",
         "radio_backend"),
        "swarmctl.radio.base",
    ),
    **dict.fromkeys(("InlineExecutor", "LoopClock"), "swarmctl.radio.executors"),
    **dict.fromkeys(
        ("LinkConfig", "LinkState", "LinkStatistics", "Priority", "VehicleLink"),
        "swarmctl.radio.link",
    ),
    **dict.fromkeys(("ScanHit", "ScanProgress", "scan_channels"), "swarmctl.radio.scan"),
    **dict.fromkeys(
        ("RadioScheduler", "SchedulerStatistics", "open_scheduler"), "swarmctl.radio.scheduler"
    ),
    **dict.fromkeys(
        ("open_schedulers", "vehicle_targets"), "swarmctl.radio.setup",
    ),
    "StopReport": "swarmctl.radio.stopping",
    **dict.fromkeys(("PacketStream", "reply_to"), "swarmctl.radio.streams"),
}  # fmt: skip

__all__ = [
    "UDEV_RULE",
    "Ack",
    "AsyncCrazyradio",
    "Crazyradio",
    "CrazyradioInfo",
    "CrazyradioStatistics",
    "InlineExecutor",
    "LinkConfig",
    "LinkState",
    "LinkStatistics",
    "LoopClock",
    "PacketStream",
    "Priority",
    "RadioInfo",
    "RadioLink",
    "RadioScheduler",
    "RadioStatistics",
    "RadioTarget",
    "ScanHit",
    "ScanProgress",
    "SchedulerStatistics",
    "StopReport",
    "VehicleLink",
    "find_crazyradios",
    "open_crazyradio",
    "open_radio",
    "open_scheduler",
    "open_schedulers",
    "radio_backend",
    "reply_to",
    "scan_channels",
    "vehicle_targets",
]


def __getattr__(name: str) -> Any:
    """Import a name's module on its first use (PEP 562)."""
    home = _HOMES.get(name)
    if home is not None:
        return getattr(importlib.import_module(home), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
