"""What the core writes down: one tick's log rows, and what the operator sees of each vehicle."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from swarmctl.control.kernel import OUT_OUTPUT, OUT_TERMS
from swarmctl.core.vehicles import readiness
from swarmctl.flight.states import FlightState, PositionLoopSetpoint
from swarmctl.model import VehicleSnapshot
from swarmctl.recording.records import TickRows

if TYPE_CHECKING:
    from collections.abc import Sequence

    from swarmctl.core.vehicles import VehicleView
    from swarmctl.flight.machine import FlightMachine
    from swarmctl.flight.pilot import PilotTick
    from swarmctl.mocap.bodies import BodyPose, BodyStatistics
    from swarmctl.model import Vec3

__all__ = ["tick_rows", "vehicle_snapshots"]

#: The PID terms' columns in ``PilotTick.packed`` (x_p … yaw_d, in the log's order).
_TERMS = slice(OUT_TERMS, OUT_OUTPUT)
_DEGREES = 180.0 / math.pi
_NO_POSE: tuple[None, ...] = (None,) * 4
_NO_SETPOINT: tuple[None, ...] = (None,) * 4
_NO_TERMS: tuple[None, ...] = (None,) * (OUT_OUTPUT - OUT_TERMS)
_NO_VECTOR: tuple[None, ...] = (None,) * 3


def tick_rows(
    now: float,
    vehicles: Sequence[VehicleView],
    result: PilotTick,
    period: float,
    compute_s: float,
    poses: Sequence[BodyPose | None],
    commands: Sequence[tuple[float, float, float, int]],
    outputs: Sequence[Sequence[float]],
    goals: Sequence[tuple[Vec3, float | None] | None] | None = None,
) -> TickRows:
    """One row per vehicle of the tick at ``now``, in ``TICK_COLUMNS`` order.

    ``period`` is the time since the previous tick (nan for the first), ``compute_s`` the
    tick's own work; ``commands`` and ``outputs`` are the controller's block as plain numbers.
    ``goals`` (onboard mode) replaces the setpoint by what each vehicle was commanded to, and
    the PID terms by empty cells: the vehicles run their own controllers.
    """
    per_vehicle_us = compute_s * 1e6 / max(1, len(vehicles))
    period_ms = None if math.isnan(period) else period * 1e3
    states, setpoints = result.states, result.setpoints
    rows = []
    sp: tuple[float | None, ...]
    for i, vehicle in enumerate(vehicles):
        pose = poses[i]
        setpoint = setpoints[i]
        readings = vehicle.telemetry
        terms: Sequence[float | None] = outputs[i][_TERMS]
        if goals is not None:
            # The vehicle planner's position and yaw at ``now`` (the ground replica).
            goal = goals[i]
            sp = _NO_SETPOINT if goal is None else (*goal[0], goal[1])
            terms = _NO_TERMS
        elif type(setpoint) is PositionLoopSetpoint:
            sp = (*setpoint.target, setpoint.yaw_deg)
        else:
            sp = _NO_SETPOINT
        if pose is None:
            measured: tuple[float | None, ...] = _NO_POSE
            age_ms = seq = None
        else:
            measured = (*pose.position, pose.yaw_rad * _DEGREES)
            age_ms = (now - pose.received_at) * 1e3
            seq = pose.sequence
        if readings is None:
            vbat = cf_roll = cf_pitch = cf_yaw = None
        else:
            vbat, cf_roll, cf_pitch, cf_yaw = readings
        # In TICK_COLUMNS order (tests/core/test_rows.py reads them back by name).
        rows.append(
            (
                now, vehicle.name, states[i]._name_,  # Enum.name is a slow property
                *measured,  # x_m, y_m, z_m, yaw_deg
                *sp,  # sp_x_m, sp_y_m, sp_z_m, sp_yaw_deg
                *commands[i],  # roll_cmd_deg, pitch_cmd_deg, yawrate_cmd_dps, thrust_cmd
                vbat,
                vehicle.ack_rate,
                vehicle.latency_p95_ms,
                age_ms,
                *terms,  # x_p_deg, x_i_deg, x_d_deg, … yaw_d_dps
                cf_roll, cf_pitch, cf_yaw, vehicle.yaw_offset_deg,
                period_ms, per_vehicle_us,
                None, None,  # link_acked, link_retries: not known at the tick
                seq,
                None,  # mocap_skipped
                *(vehicle.estimate or _NO_VECTOR),  # est_x_m, est_y_m, est_z_m
                *(vehicle.target or _NO_VECTOR),  # ctrl_x_m, ctrl_y_m, ctrl_z_m
            )
        )  # fmt: skip
    return TickRows(tuple(rows))


def vehicle_snapshots(
    vehicles: Sequence[VehicleView],
    machines: Sequence[FlightMachine],
    tick: PilotTick | None,
    bodies: Sequence[BodyStatistics],
    fresh: Sequence[bool],
    now: float,
) -> tuple[VehicleSnapshot, ...]:
    """What the operator sees of every vehicle (built ~10 Hz, not every tick).

    ``fresh[i]``: vehicle ``i``'s body has a pose young enough to take off on.
    """
    stats = {s.name: s for s in bodies}
    snaps = []
    for i, vehicle in enumerate(vehicles):
        body = stats.get(vehicle.body)
        pose = None if body is None else body.pose
        state = FlightState.GROUNDED if tick is None else tick.states[i]
        setpoint = None if tick is None else tick.setpoints[i]
        flown = setpoint if isinstance(setpoint, PositionLoopSetpoint) else None
        target = None if flown is None else flown.target
        command = (0.0, 0.0, 0.0, 0) if tick is None else tick.command(i)
        ready, waits_for = readiness(vehicle, machines[i], state, fresh[i], now)
        error = None
        if target is not None and pose is not None:
            error = math.dist(target, pose.position)
        snaps.append(
            VehicleSnapshot(
                name=vehicle.name,
                state=state.name,
                link=vehicle.link,
                progress=waits_for,
                ready=ready,
                position=None if pose is None else pose.position,
                yaw_deg=None if pose is None else math.degrees(pose.yaw_rad),
                setpoint=target,
                sp_yaw_deg=None if flown is None else flown.yaw_deg,
                error_m=error,
                roll_cmd_deg=command[0],
                pitch_cmd_deg=command[1],
                yawrate_cmd_dps=command[2],
                thrust_cmd=command[3],
                vbat_v=vehicle.vbat_v,
                ack_rate=vehicle.ack_rate,
                latency_p95_ms=vehicle.latency_p95_ms,
                mocap_age_ms=None if body is None else body.age_ms,
                mocap_rate_hz=None if body is None else body.rate_hz,
                yaw_offset_deg=vehicle.yaw_offset_deg,
            )
        )
    return tuple(snaps)
