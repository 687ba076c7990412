"""IO for the Crazyradio dongles, and the pure radio budget estimate (``radio.budget``).

The driver names are re-exported lazily: ``import swarmctl.radio`` (for the budget, say) does
not load pyusb; the first use of ``swarmctl.radio.Crazyradio`` does (design.md lesson 2 and the
lazy backend registry of its package layout).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from swarmctl.radio.crazyradio import (
        UDEV_RULE,
        AsyncCrazyradio,
        Crazyradio,
        CrazyradioInfo,
        CrazyradioStatistics,
        find_crazyradios,
        open_crazyradio,
    )

__all__ = [
    "UDEV_RULE",
    "AsyncCrazyradio",
    "Crazyradio",
    "CrazyradioInfo",
    "CrazyradioStatistics",
    "find_crazyradios",
    "open_crazyradio",
]

_DRIVER_NAMES = frozenset(__all__)


def __getattr__(name: str) -> Any:
    """Import the Crazyradio driver on first use of one of its names (PEP 562)."""
    if name in _DRIVER_NAMES:
        return getattr(importlib.import_module("swarmctl.radio.crazyradio"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
