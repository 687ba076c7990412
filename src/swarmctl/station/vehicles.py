"""Per-vehicle runtime: connect and telemetry, and what the swarm core hears of them.

One ``VehicleRuntime`` task per vehicle lives under the station's TaskGroup. It runs the connect
sequence over the vehicle's link (safelink, protocol version, TOCs from the cache), starts the
telemetry log block, then keeps the newest sample. The station reports the link's state, its
counters and each new sample to the swarm core, which holds the rule for "ready to fly"
(core/vehicles.py). A connect failure is reported and retried; it never stops the other
vehicles.
"""

from __future__ import annotations

import asyncio
import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING

from swarmctl.core.events import LinkReading, LinkStatus, TelemetryReading
from swarmctl.errors import EncodeError, ProtocolError, SwarmctlError
from swarmctl.radio.link import LinkState
from swarmctl.vehicle.connect import VehicleConnection
from swarmctl.vehicle.telemetry import DEFAULT_VARIABLES, ONBOARD_VARIABLES, open_telemetry
from swarmctl.vehicle.watchdog import arm_watchdog

if TYPE_CHECKING:
    from collections.abc import Mapping

    from swarmctl.config.schema import VehicleConfig
    from swarmctl.radio.link import LinkCounters, VehicleLink
    from swarmctl.vehicle.connect import Vehicle
    from swarmctl.vehicle.telemetry import Telemetry, TelemetrySample
    from swarmctl.vehicle.toc_cache import TocCache

__all__ = ["LinkHealth", "VehicleRuntime", "link_health"]

_log = logging.getLogger("swarmctl.station")

#: Telemetry block period: 10 Hz is plenty for battery, yaw sync and the UI.
TELEMETRY_PERIOD_MS = 100
#: Onboard mode: 2.5 Hz. The mocap broadcasts take most of a dongle's air time, and downlink
#: comes only with polls: a 17-vehicle PA polls each vehicle about 4 times a second
#: (``swarmctl config check``), so a faster block would fill the vehicle's send queue and
#: crowd out the replies a trajectory upload waits for.
ONBOARD_TELEMETRY_PERIOD_MS = 400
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
    """One vehicle's connection and telemetry tasks, and what the swarm core is told of them."""

    def __init__(
        self,
        index: int,
        config: VehicleConfig,
        link: VehicleLink,
        *,
        onboard: bool = False,
        firmware_params: Mapping[str, float] | None = None,
    ) -> None:
        self.index = index
        self.firmware_params = dict(firmware_params or {})
        """``control.firmware_params``: written once connected, before telemetry starts (so
        the vehicle is not ready to fly until they are all confirmed)."""
        self.onboard = onboard
        """Onboard mode: log the vehicle's own estimate and target too, and keep its e-stop
        watchdog armed (``vehicle.watchdog``) while connected."""
        self.watchdog_armed = False
        self.config = config
        self.name = config.name
        self.link = link
        self.connection: VehicleConnection | None = None
        self.vehicle: Vehicle | None = None
        """The connected vehicle while a session runs (its param access, its protocol)."""
        self.telemetry: Telemetry | None = None
        self.problems: asyncio.Queue[str] = asyncio.Queue()
        """Why connect attempts failed, one line each, for the operator's alerts."""
        self._reported: TelemetrySample | None = None
        self._told: LinkStatus | None = None

    @property
    def sample(self) -> TelemetrySample | None:
        """The newest telemetry sample, if telemetry runs."""
        return None if self.telemetry is None else self.telemetry.latest

    def new_telemetry(self) -> TelemetryReading | None:
        """The newest telemetry sample if the core has not been told of it yet, else None.

        Asked every control tick; a sample comes at 10 Hz, and each reading is a look-up and a
        conversion (``TelemetrySample`` properties), done once per sample.
        """
        sample = self.sample
        if sample is self._reported:
            return None
        self._reported = sample
        if sample is None:
            return TelemetryReading(self.index, None)
        values = (sample.vbat_v, sample.roll_deg, sample.pitch_deg, sample.yaw_deg)
        return TelemetryReading(
            self.index, values, sample.supervisor_info, sample.estimate, sample.target
        )

    def status_change(self) -> LinkStatus | None:
        """The link status if the core has not been told of it yet, else None."""
        status = self.status()
        if status == self._told:
            return None
        self._told = status
        return status

    def status(self) -> LinkStatus:
        """The link as the operator sees it: ``connecting``, ``ready`` or ``lost``, and what
        the connection still waits for (empty once it is up)."""
        state = self.link.state
        if state is LinkState.LOST:
            return LinkStatus(
                self.index, "lost", f"link lost: {self.link.lost_reason or 'no acks'}"
            )
        link = "ready" if self.telemetry is not None and state is LinkState.READY else "connecting"
        connection = self.connection
        if connection is None:
            return LinkStatus(self.index, link, "radio")
        return LinkStatus(self.index, link, "" if connection.ready else connection.progress)

    def reading(self, lost_after: int) -> LinkReading:
        """The link's ack rate, p95 latency and missed acks in a row (``lost_after`` if lost)."""
        counters = self.link.engine.counters
        health = link_health(counters)
        lost = self.link.state is LinkState.LOST
        misses = lost_after if lost else counters.consecutive_failures
        return LinkReading(self.index, health.ack_rate, health.latency_p95_ms, misses)

    async def _write_params(self, vehicle: Vehicle) -> None:
        """Write ``firmware_params``, each confirmed by the vehicle's echo.

        Raises:
            ProtocolError: naming the parameter, for one the vehicle does not have or a value
                its type cannot hold (the vehicle then stays grounded: the connect is retried).
        """
        for name, value in self.firmware_params.items():
            typed: int | float = int(value) if float(value).is_integer() else value
            try:
                await vehicle.write_param(name, typed)
            except EncodeError as exc:
                raise ProtocolError(f"{self.name}: control.firmware_params {name}: {exc}") from exc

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
        await self._write_params(vehicle)
        self.vehicle = vehicle
        variables = ONBOARD_VARIABLES if self.onboard else DEFAULT_VARIABLES
        period = ONBOARD_TELEMETRY_PERIOD_MS if self.onboard else TELEMETRY_PERIOD_MS
        async with open_telemetry(vehicle, variables, period_ms=period) as telemetry:
            self.telemetry = telemetry
            await telemetry.wait_first_sample()
            if self.onboard:
                self.watchdog_armed = await arm_watchdog(vehicle)
            await self.link.wait_state(LinkState.LOST)
        self.telemetry = None
        self.vehicle = None
