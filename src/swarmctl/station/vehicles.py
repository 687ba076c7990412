"""Per-vehicle runtime: connect, telemetry, yaw sync — and the rule for "ready to fly".

One ``VehicleRuntime`` task per vehicle lives under the station's TaskGroup. It runs the connect
sequence over the vehicle's link (safelink, protocol version, TOCs from the cache), starts the
telemetry log block, then keeps the newest sample. A vehicle is ready to fly only when it is
connected, its telemetry flows, its mocap body is fresh and the seed's yaw sync is done (the
offset between its own yaw and the mocap yaw, which also catches a rigid body assigned to the
wrong vehicle). A connect failure is reported and retried; it never stops the other vehicles.
"""

from __future__ import annotations

import asyncio
import logging
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.control.yaw_sync import YawDisagreement, yaw_offset_deg
from swarmctl.errors import SwarmctlError
from swarmctl.radio.link import LinkState
from swarmctl.vehicle.connect import VehicleConnection
from swarmctl.vehicle.telemetry import open_telemetry

if TYPE_CHECKING:
    from swarmctl.config.schema import VehicleConfig
    from swarmctl.radio.link import LinkCounters, VehicleLink
    from swarmctl.vehicle.telemetry import Telemetry, TelemetrySample
    from swarmctl.vehicle.toc_cache import TocCache

__all__ = ["LinkHealth", "VehicleRuntime", "link_health"]

_log = logging.getLogger("swarmctl.station")

#: Telemetry block period: 10 Hz is plenty for battery, yaw sync and the UI.
TELEMETRY_PERIOD_MS = 100
#: Pause between connect attempts after a failure.
RECONNECT_DELAY_S = 1.0


@dataclass(frozen=True, slots=True)
class LinkHealth:
    """What the station shows and logs of a link: ``LinkStatistics.ack_rate`` and
    ``latency_p95_ms``, with the same values."""

    ack_rate: float | None
    latency_p95_ms: float | None


def link_health(counters: LinkCounters) -> LinkHealth:
    """The ack rate and p95 transaction latency of ``counters``, as ``counters.snapshot`` has them.

    Only these two are shown (and logged) ~10 times a second, so the station reads them without
    a whole ``LinkStatistics`` snapshot.
    """
    return LinkHealth(counters.ack_rate(), counters.latency_p95_ms())


class VehicleRuntime:
    """One vehicle's connection state as the station sees it."""

    def __init__(self, index: int, config: VehicleConfig, link: VehicleLink) -> None:
        self.index = index
        self.config = config
        self.name = config.name
        self.link = link
        self.connection: VehicleConnection | None = None
        self.telemetry: Telemetry | None = None
        self.yaw_offset_deg: float | None = None
        self.yaw_check: YawDisagreement | None = None
        self.problems: asyncio.Queue[str] = asyncio.Queue()
        """Why connect attempts failed, one line each, for the operator's alerts."""

    # -- what the control loop reads ----------------------------------------------------------

    @property
    def sample(self) -> TelemetrySample | None:
        """The newest telemetry sample, if telemetry runs."""
        return None if self.telemetry is None else self.telemetry.latest

    @property
    def vbat_v(self) -> float | None:
        """The newest battery voltage."""
        sample = self.sample
        return None if sample is None else sample.vbat_v

    @property
    def link_state(self) -> str:
        """``connecting``, ``ready`` or ``lost`` for the operator."""
        if self.link.state is LinkState.LOST:
            return "lost"
        if self.telemetry is not None and self.link.state is LinkState.READY:
            return "ready"
        return "connecting"

    @property
    def progress(self) -> str:
        """What the vehicle is waiting for, while it is not ready to fly."""
        if self.link.state is LinkState.LOST:
            return f"link lost: {self.link.lost_reason or 'no acks'}"
        if self.connection is None or not self.connection.ready:
            return "radio" if self.connection is None else self.connection.progress
        if self.sample is None:
            return "telemetry"
        if self.yaw_offset_deg is None:
            return "yaw sync"
        return ""

    def not_ready_reason(self, mocap_fresh: bool) -> str | None:
        """None when the vehicle may take off; else what it is still waiting for."""
        reason = self.progress
        if reason:
            return reason
        if not mocap_fresh:
            return f"mocap body {self.config.body!r} is not fresh"
        return None

    def sync_yaw(
        self, now: float, mocap_yaw_rad: float | None, airborne: bool, reported: float | None
    ) -> bool:
        """Do the seed's yaw sync while grounded; in flight, check it still holds.

        ``reported`` is the yaw of the newest telemetry sample (degrees; None if not known),
        which the control tick has already read. Returns True when, in flight, the vehicle's
        yaw and the mocap yaw disagree for longer than the check tolerates (a mis-assigned
        body or a broken gyro).
        """
        if reported is None or mocap_yaw_rad is None or not math.isfinite(reported):
            return False
        if not airborne:
            # Re-synced every grounded tick: update the one check rather than rebuild it.
            self.yaw_offset_deg = yaw_offset_deg(reported, mocap_yaw_rad)
            if self.yaw_check is None:
                self.yaw_check = YawDisagreement(offset_deg=self.yaw_offset_deg)
            else:
                self.yaw_check.resync(self.yaw_offset_deg)
            return False
        if self.yaw_check is None:
            return False
        return self.yaw_check.update(now, reported, mocap_yaw_rad)

    # -- the task ---------------------------------------------------------------------------------

    async def run(self, cache: TocCache) -> None:
        """Connect, start telemetry and keep it running; reconnect after a failure.

        Returns (without raising) once the link's scheduler has ended for good — its dongle
        was unplugged: that vehicle cannot come back, but the vehicles on the other dongles
        must keep flying, and an error escaping this task would end the whole flight.
        """
        while True:
            try:
                await self._session(cache)
                await asyncio.sleep(RECONNECT_DELAY_S)
                if self.link.state is not LinkState.READY:
                    await self.link.wait_ready()
            except SwarmctlError as exc:
                self.telemetry = None
                _log.warning("%s: %s", self.name, exc)
                self.problems.put_nowait(str(exc))
                if self.link.engine.closed is not None:
                    return
                await asyncio.sleep(RECONNECT_DELAY_S)

    async def _session(self, cache: TocCache) -> None:
        self.connection = VehicleConnection(self.link, cache)
        vehicle = await self.connection.connect()
        async with open_telemetry(vehicle, period_ms=TELEMETRY_PERIOD_MS) as telemetry:
            self.telemetry = telemetry
            await telemetry.wait_first_sample()
            await self.link.wait_state(LinkState.LOST)
        self.telemetry = None
