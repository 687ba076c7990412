"""What the core knows of one vehicle: its link, its telemetry, its yaw sync, and "ready to fly".

A vehicle is ready to fly only when it is connected, its telemetry flows, its firmware's
supervisor lets the motors run (not locked by an e-stop), its mocap body is fresh and the seed's
yaw sync is done (the offset between its own yaw and the mocap yaw, which also catches a rigid
body assigned to the wrong vehicle). The station shell reports the link and the telemetry as
events; the yaw sync runs on every control tick.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from swarmctl.control.yaw_sync import YawDisagreement, yaw_offset_deg
from swarmctl.flight.states import FlightState, TakeoffRequested
from swarmctl.protocol import SupervisorFlag

if TYPE_CHECKING:
    from swarmctl.config.schema import VehicleConfig
    from swarmctl.core.events import Telemetry
    from swarmctl.flight.machine import FlightMachine
    from swarmctl.model import Vec3

__all__ = ["VehicleView", "readiness"]

_TAKEOFF = TakeoffRequested()


class VehicleView:
    """One vehicle's link, telemetry and yaw sync as the core last heard of them."""

    __slots__ = (
        "ack_rate",
        "body",
        "config",
        "estimate",
        "latency_p95_ms",
        "link",
        "misses",
        "name",
        "supervisor_info",
        "target",
        "telemetry",
        "waiting",
        "yaw_check",
        "yaw_offset_deg",
    )

    def __init__(self, config: VehicleConfig) -> None:
        self.config = config
        self.name = config.name
        self.body = config.body
        self.link = "connecting"
        """``connecting``, ``ready`` or ``lost``, for the operator."""
        self.waiting = "radio"
        """What the connection still waits for; empty once it is up."""
        self.telemetry: Telemetry | None = None
        self.supervisor_info: int | None = None
        """The newest sample's ``supervisor.info`` (None: not logged, or no telemetry)."""
        self.estimate: Vec3 | None = None
        """Its own position estimate (``stateEstimate``), where logged."""
        self.target: Vec3 | None = None
        """Where its own controller aims (``ctrltarget``), where logged."""
        self.ack_rate: float | None = None
        self.latency_p95_ms: float | None = None
        self.misses = 0
        self.yaw_offset_deg: float | None = None
        self.yaw_check: YawDisagreement | None = None

    @property
    def vbat_v(self) -> float | None:
        """The newest battery voltage."""
        return None if self.telemetry is None else self.telemetry[0]

    @property
    def progress(self) -> str:
        """What the vehicle is waiting for, while it is not ready to fly (empty: nothing)."""
        if self.waiting:
            return self.waiting
        if self.telemetry is None:
            return "telemetry"
        if self.yaw_offset_deg is None:
            return "yaw sync"
        return ""

    def not_ready_reason(self, mocap_fresh: bool) -> str | None:
        """None when the vehicle may take off; else what it is still waiting for."""
        reason = self.progress
        if reason:
            return reason
        info = self.supervisor_info
        if info is not None and info & SupervisorFlag.IS_LOCKED:
            return "its supervisor is locked (emergency stop): power-cycle it"
        if info is not None and not info & SupervisorFlag.CAN_FLY:
            # A grounded Crazyflie that heard an e-stop stays in PreFlChecksNotPassed until it
            # reboots, without the locked bit; tumbled or on the charger looks the same.
            return (
                "its supervisor does not let the motors run (tumbled, charging, or an "
                "emergency stop: power-cycle it)"
            )
        if not mocap_fresh:
            return f"mocap body {self.body!r} is not fresh"
        return None

    def sync_yaw(
        self, now: float, mocap_yaw_rad: float | None, airborne: bool, reported: float | None
    ) -> bool:
        """Do the seed's yaw sync while grounded; in flight, check it still holds.

        ``reported`` is the yaw of the newest telemetry sample (degrees; None if not known).
        Returns True when, in flight, the vehicle's yaw and the mocap yaw disagree for longer
        than the check tolerates (a mis-assigned body or a broken gyro).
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


def readiness(
    vehicle: VehicleView,
    machine: FlightMachine,
    state: FlightState,
    mocap_fresh: bool,
    now: float,
) -> tuple[bool, str]:
    """``(ready, waits_for)``: whether a take-off would be accepted at ``now``, else why not.

    The operator's question before pressing ``t`` is "will every vehicle go?". The answer takes
    two rules: the core's (connected, telemetry flowing, yaw synced, mocap fresh) and the flight
    machine's own take-off checks (battery, geofence, link). A vehicle is shown ``ready`` only
    when both would accept a take-off, so the screen never says ``ready`` about a vehicle that
    ``t`` would then refuse. ``waits_for`` is the connect step while connecting (``TOC
    40/152``), then the first rule that fails (``yaw sync``, ``cannot take off, the battery is
    low`` …); empty in the air. ``state`` is the one the operator sees (the last tick's).
    """
    reason = vehicle.not_ready_reason(mocap_fresh)
    if reason is not None:
        return False, reason
    if state is not FlightState.GROUNDED:
        return False, ""
    refusal = machine.refusal(_TAKEOFF, now)
    return refusal is None, refusal or ""
