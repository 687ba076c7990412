"""The Crazyradio driver: pyusb underneath, one worker thread per dongle above (crtp.md §1).

``find_crazyradios`` lists dongles; ``Crazyradio`` is the blocking driver; ``AsyncCrazyradio``
and ``open_crazyradio`` run it on one single-worker executor per dongle (design.md lesson 8).
Any pyusb backend object may be passed as ``backend`` — that is how a simulated dongle is
plugged in, nothing is ever patched (design.md lessons 6-7). This
package is the only importer of ``usb`` and ``libusb_package`` (design.md lesson 2).
"""

from swarmctl.radio.crazyradio._usb import UDEV_RULE, CrazyradioInfo, find_crazyradios
from swarmctl.radio.crazyradio.aio import AsyncCrazyradio, open_crazyradio
from swarmctl.radio.crazyradio.driver import (
    DEFAULT_TIMEOUT_MS,
    DRAIN_TIMEOUT_MS,
    Crazyradio,
    CrazyradioStatistics,
)

__all__ = [
    "DEFAULT_TIMEOUT_MS",
    "DRAIN_TIMEOUT_MS",
    "UDEV_RULE",
    "AsyncCrazyradio",
    "Crazyradio",
    "CrazyradioInfo",
    "CrazyradioStatistics",
    "find_crazyradios",
    "open_crazyradio",
]
