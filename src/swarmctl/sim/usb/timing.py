"""The simulated dongle's timing model, which lives in ``swarmctl.radio.timing``.

The budget estimate and the simulator share one model; this name stays for the simulator's
own users (``SimDongleSpec(timing=...)``, tests).
"""

from __future__ import annotations

from swarmctl.radio.timing import (
    CR2_TIMING,
    PA_TIMING,
    DongleTiming,
    datasheet_max_ack_bytes,
    on_air_s,
    timing_for,
)

__all__ = [
    "CR2_TIMING",
    "PA_TIMING",
    "DongleTiming",
    "datasheet_max_ack_bytes",
    "on_air_s",
    "timing_for",
]
