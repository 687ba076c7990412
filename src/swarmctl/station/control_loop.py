"""One control tick: newest poses → flight machines → PID → one setpoint per vehicle → record.

``ControlLoop.tick(now)`` is the body of the station's 100 Hz loop (the seed's Fig. 4.4 main
loop, per swarm instead of per vehicle). It reads only the newest pose per body — never a
backlog — hands each vehicle's RPYT setpoint to its link (newest wins there too), and turns the
machines' actions into records and alerts. The loop itself (waiting for mocap frames, the timer
fallback) lives in ``station.py``.
"""

from __future__ import annotations

import math
import time
from collections import deque
from typing import TYPE_CHECKING

from swarmctl.flight.gestures import GestureDetector, HandPose, gesture_event
from swarmctl.flight.machine import AIRBORNE
from swarmctl.flight.pilot import SwarmPilot
from swarmctl.flight.states import (
    EmergencyStop,
    FlightState,
    LevelDescendSetpoint,
    PoseSample,
    PositionSetpoint,
    StateChanged,
)
from swarmctl.model import Alert, VehicleSnapshot
from swarmctl.protocol import Rpyt, to_packet
from swarmctl.radio.link import LinkState
from swarmctl.recording.records import EventKind, EventRecord, TickRecord
from swarmctl.station.timing import LoopTimer

if TYPE_CHECKING:
    import asyncio
    from collections.abc import Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.flight.pilot import PilotTick
    from swarmctl.flight.states import Action
    from swarmctl.mocap.client import VrpnClient
    from swarmctl.model import Vec3
    from swarmctl.radio.link_stats import LinkStatistics
    from swarmctl.recording.records import Record
    from swarmctl.station.vehicles import VehicleRuntime

__all__ = ["ControlLoop"]

#: Alerts kept for the UI.
ALERT_HISTORY = 50
_STOP_PACKET = to_packet(Rpyt.from_host(0.0, 0.0, 0.0, 0))


class ControlLoop:
    """The per-tick work of the station, and the state it leaves for snapshots."""

    def __init__(
        self,
        config: StationConfig,
        vehicles: Sequence[VehicleRuntime],
        mocap: VrpnClient,
        records: asyncio.Queue[Record | None],
    ) -> None:
        self.config = config
        self.vehicles = tuple(vehicles)
        self.mocap = mocap
        self.records = records
        self.pilot = SwarmPilot(
            [v.name for v in vehicles], [v.config.gains for v in vehicles], config.flight
        )
        self.timer = LoopTimer(1.0 / config.mocap.rate_hz)
        self.alerts: deque[Alert] = deque(maxlen=ALERT_HISTORY)
        gesture = config.flight.gesture
        self.leader_body = gesture.body if gesture is not None else None
        self.gestures = GestureDetector(gesture) if gesture is not None else None
        self.last_tick: PilotTick | None = None
        self.last_tick_t = math.nan
        self._last_seq = [-1] * len(self.vehicles)
        self._misses = [0] * len(self.vehicles)
        self._link_stats: list[LinkStatistics | None] = [None] * len(self.vehicles)

    # -- alerts and events ------------------------------------------------------------------

    def alert(self, now: float, level: str, text: str, vehicle: str | None = None) -> None:
        """Show an alert to the operator and put it on the flight's timeline."""
        alert = Alert(t_s=now, level=level, text=text, vehicle=vehicle)
        self.alerts.append(alert)
        self.records.put_nowait(EventRecord.from_alert(alert))

    def event(self, now: float, kind: EventKind, text: str, vehicle: str | None = None) -> None:
        """Put an event on the flight's timeline."""
        self.records.put_nowait(EventRecord(t_s=now, vehicle=vehicle, kind=kind, text=text))

    def carry_out(self, now: float, index: int | None, actions: Sequence[Action]) -> None:
        """Record what a machine decided (state changes, alerts); stops go out as setpoints."""
        name = None if index is None else self.vehicles[index].name
        for action in actions:
            if isinstance(action, StateChanged):
                text = f"{action.old.name} -> {action.new.name} ({action.cause})"
                self.event(now, EventKind.STATE, text, name)
            elif isinstance(action, Alert):
                self.alerts.append(action)
                self.records.put_nowait(EventRecord.from_alert(action))

    # -- inputs -----------------------------------------------------------------------------

    def leader(self) -> Vec3 | None:
        """The leader body's position, if one is configured and tracked."""
        if self.leader_body is None:
            return None
        pose = self.mocap.latest(self.leader_body)
        return None if pose is None else pose.position

    def mocap_fresh(self, index: int, now: float) -> bool:
        """True when vehicle ``index``'s body has a pose younger than the hold threshold."""
        pose = self.mocap.latest(self.vehicles[index].config.body)
        return pose is not None and now - pose.received_at <= self.config.flight.mocap_hold_after_s

    def refresh_link_statistics(self) -> None:
        """Refresh each vehicle's link statistics (read ~10 Hz: they cost percentiles)."""
        lost = self.config.flight.link_lost_after
        for i, vehicle in enumerate(self.vehicles):
            stats = vehicle.link.statistics()
            self._link_stats[i] = stats
            lost_now = vehicle.link.state is LinkState.LOST
            self._misses[i] = lost if lost_now else stats.consecutive_failures

    def _poses(self) -> list[PoseSample | None]:
        poses: list[PoseSample | None] = []
        for i, vehicle in enumerate(self.vehicles):
            pose = self.mocap.latest(vehicle.config.body)
            if pose is None or pose.sequence == self._last_seq[i]:
                poses.append(None)
                continue
            self._last_seq[i] = pose.sequence
            poses.append(PoseSample(pose.position, pose.yaw_rad, pose.received_at))
        return poses

    def _gesture(self, now: float, leader: Vec3 | None) -> None:
        if self.gestures is None or self.leader_body is None:
            return
        body = self.mocap.latest(self.leader_body)
        hand = None if body is None else HandPose(body.position, body.quaternion)
        gesture = self.gestures.update(hand)
        if gesture is None or leader is None:
            return
        self.event(now, EventKind.COMMAND, f"gesture {gesture.name}")
        event = gesture_event(gesture, leader)
        for index, actions in self.pilot.broadcast(event, now).items():
            self.carry_out(now, index, actions)

    # -- the tick ---------------------------------------------------------------------------

    def tick(self, now: float, deadline: float) -> PilotTick:
        """Run one control tick at ``now`` (aimed at ``deadline``) and send the setpoints."""
        started = time.perf_counter()
        leader = self.leader()
        self._gesture(now, leader)
        vbat = [v.vbat_v for v in self.vehicles]
        result = self.pilot.tick(
            now, self._poses(), consecutive_misses=self._misses, vbat_v=vbat, leader=leader
        )
        period = now - self.last_tick_t
        for i, vehicle in enumerate(self.vehicles):
            self.carry_out(now, i, result.actions[i])
            self._yaw_check(now, i, result.states[i])
            setpoint = result.setpoints[i]
            if isinstance(setpoint, PositionSetpoint | LevelDescendSetpoint):
                roll, pitch, yawrate, thrust = result.command(i)
                packet = to_packet(Rpyt.from_host(roll, pitch, yawrate, thrust))
            else:
                packet = _STOP_PACKET
            if vehicle.link.state is not LinkState.LOST:
                vehicle.link.set_setpoint(packet)
        compute_s = time.perf_counter() - started
        self.timer.record(now, deadline, now + compute_s)
        self._record(now, result, period, compute_s)
        self.last_tick, self.last_tick_t = result, now
        return result

    def _yaw_check(self, now: float, index: int, state: FlightState) -> None:
        vehicle = self.vehicles[index]
        pose = self.mocap.latest(vehicle.config.body)
        airborne = state in AIRBORNE
        if vehicle.sync_yaw(now, None if pose is None else pose.yaw_rad, airborne):
            self.alert(
                now,
                "error",
                "its own yaw and the mocap yaw disagree: wrong rigid body? emergency stop",
                vehicle.name,
            )
            self.carry_out(now, index, self.pilot.handle(index, EmergencyStop(), now))

    def _record(self, now: float, result: PilotTick, period: float, compute_s: float) -> None:
        terms = result.control.terms
        per_vehicle_us = compute_s * 1e6 / max(1, len(self.vehicles))
        for i, vehicle in enumerate(self.vehicles):
            pose = self.mocap.latest(vehicle.config.body)
            setpoint = result.setpoints[i]
            target = setpoint.target if isinstance(setpoint, PositionSetpoint) else None
            sample = vehicle.sample
            link = self._link_stats[i]
            roll, pitch, yawrate, thrust = result.command(i)
            self.records.put_nowait(
                TickRecord(
                    t_s=now,
                    vehicle=vehicle.name,
                    state=result.states[i].name,
                    x_m=None if pose is None else pose.position[0],
                    y_m=None if pose is None else pose.position[1],
                    z_m=None if pose is None else pose.position[2],
                    yaw_deg=None if pose is None else math.degrees(pose.yaw_rad),
                    sp_x_m=None if target is None else target[0],
                    sp_y_m=None if target is None else target[1],
                    sp_z_m=None if target is None else target[2],
                    sp_yaw_deg=setpoint.yaw_deg if isinstance(setpoint, PositionSetpoint) else None,
                    roll_cmd_deg=roll,
                    pitch_cmd_deg=pitch,
                    yawrate_cmd_dps=yawrate,
                    thrust_cmd=thrust,
                    vbat_V=vehicle.vbat_v,
                    ack_rate=None if link is None else link.ack_rate,
                    latency_ms=None if link is None else link.latency_p95_ms,
                    mocap_age_ms=None if pose is None else (now - pose.received_at) * 1e3,
                    x_p_deg=float(terms.p[i, 0]),
                    x_i_deg=float(terms.i[i, 0]),
                    x_d_deg=float(terms.d[i, 0]),
                    y_p_deg=float(terms.p[i, 1]),
                    y_i_deg=float(terms.i[i, 1]),
                    y_d_deg=float(terms.d[i, 1]),
                    z_p_counts=float(terms.p[i, 2]),
                    z_i_counts=float(terms.i[i, 2]),
                    z_d_counts=float(terms.d[i, 2]),
                    yaw_p_dps=float(terms.p[i, 3]),
                    yaw_i_dps=float(terms.i[i, 3]),
                    yaw_d_dps=float(terms.d[i, 3]),
                    cf_roll_deg=None if sample is None else sample.roll_deg,
                    cf_pitch_deg=None if sample is None else sample.pitch_deg,
                    cf_yaw_deg=None if sample is None else sample.yaw_deg,
                    yaw_offset_deg=vehicle.yaw_offset_deg,
                    tick_period_ms=None if math.isnan(period) else period * 1e3,
                    compute_us=per_vehicle_us,
                    mocap_seq=None if pose is None else pose.sequence,
                )
            )

    # -- snapshots --------------------------------------------------------------------------

    def vehicle_snapshots(self, now: float) -> tuple[VehicleSnapshot, ...]:
        """What the operator sees of every vehicle (built ~10 Hz, not every tick)."""
        tick = self.last_tick
        stats = {s.name: s for s in self.mocap.snapshot(now)}
        snaps = []
        for i, vehicle in enumerate(self.vehicles):
            link = self._link_stats[i] or vehicle.link.statistics()
            body = stats.get(vehicle.config.body)
            pose = None if body is None else body.pose
            state = FlightState.GROUNDED if tick is None else tick.states[i]
            setpoint = None if tick is None else tick.setpoints[i]
            target = setpoint.target if isinstance(setpoint, PositionSetpoint) else None
            command = (0.0, 0.0, 0.0, 0) if tick is None else tick.command(i)
            error = None
            if target is not None and pose is not None:
                error = math.dist(target, pose.position)
            snaps.append(
                VehicleSnapshot(
                    name=vehicle.name,
                    state=state.name,
                    link=vehicle.link_state,
                    progress=vehicle.progress,
                    position=None if pose is None else pose.position,
                    yaw_deg=None if pose is None else math.degrees(pose.yaw_rad),
                    setpoint=target,
                    sp_yaw_deg=setpoint.yaw_deg if isinstance(setpoint, PositionSetpoint) else None,
                    error_m=error,
                    roll_cmd_deg=command[0],
                    pitch_cmd_deg=command[1],
                    yawrate_cmd_dps=command[2],
                    thrust_cmd=command[3],
                    vbat_v=vehicle.vbat_v,
                    ack_rate=link.ack_rate,
                    latency_p95_ms=link.latency_p95_ms,
                    mocap_age_ms=None if body is None else body.age_ms,
                    mocap_rate_hz=None if body is None else body.rate_hz,
                    yaw_offset_deg=vehicle.yaw_offset_deg,
                )
            )
        return tuple(snaps)
