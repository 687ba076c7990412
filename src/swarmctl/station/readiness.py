"""Whether a vehicle could take off now, and if not, what it waits for: the table's ``ready``.

The operator's question before pressing ``t`` is "will every vehicle go?". The answer takes two
rules that live apart: the station's (connected, telemetry flowing, yaw synced, mocap fresh —
``VehicleRuntime.not_ready_reason``) and the flight machine's own take-off checks (battery,
geofence, link). A vehicle is shown ``ready`` only when both would accept a take-off, so the
screen never says ``ready`` about a vehicle that ``t`` would then refuse.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from swarmctl.flight.states import FlightState, Takeoff

if TYPE_CHECKING:
    from swarmctl.flight.machine import FlightMachine
    from swarmctl.station.vehicles import VehicleRuntime

__all__ = ["readiness"]

_TAKEOFF = Takeoff()


def readiness(
    vehicle: VehicleRuntime,
    machine: FlightMachine,
    state: FlightState,
    mocap_fresh: bool,
    now: float,
) -> tuple[bool, str]:
    """``(ready, waits_for)``: ready to take off at ``now``, else what it is waiting for.

    ``waits_for`` is the connect step while connecting (``TOC 40/152``), then the first rule
    that fails (``yaw sync``, ``cannot take off, the battery is low`` …); empty in the air.
    """
    reason = vehicle.not_ready_reason(mocap_fresh)
    if reason is not None:
        return False, reason
    if state is not FlightState.GROUNDED:
        return False, ""
    refusal = machine.refusal(_TAKEOFF, now)
    return refusal is None, refusal or ""
