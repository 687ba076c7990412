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

from swarmctl.alerts import AlertLimiter
from swarmctl.control.kernel import OUT_OUTPUT, OUT_TERMS
from swarmctl.flight.gestures import GestureDetector, HandPose, gesture_event
from swarmctl.flight.machine import AIRBORNE
from swarmctl.flight.pilot import SwarmPilot
from swarmctl.flight.states import (
    EmergencyStop,
    FlightEvent,
    FlightState,
    LevelDescendSetpoint,
    PoseSample,
    PositionSetpoint,
    StateChanged,
)
from swarmctl.model import Alert, VehicleSnapshot
from swarmctl.protocol import Rpyt, rpyt_packet, to_packet
from swarmctl.radio.budget import estimate_budget
from swarmctl.radio.link import LinkState
from swarmctl.radio.saturation import SaturationWatch, watch_dongles
from swarmctl.recording.records import EventKind, EventRecord, TickRows
from swarmctl.station.readiness import readiness
from swarmctl.station.timing import LoopTimer
from swarmctl.station.vehicles import LinkHealth, link_health

if TYPE_CHECKING:
    import asyncio
    from collections.abc import Sequence

    from swarmctl.config.schema import StationConfig
    from swarmctl.flight.pilot import PilotTick
    from swarmctl.flight.states import Action
    from swarmctl.mocap.bodies import BodyPose
    from swarmctl.mocap.client import VrpnClient
    from swarmctl.model import Vec3
    from swarmctl.recording.records import Record
    from swarmctl.station.vehicles import VehicleRuntime
    from swarmctl.vehicle.telemetry import TelemetrySample

__all__ = ["ControlLoop"]

#: One telemetry sample's battery voltage, roll, pitch and yaw (None where not logged).
_Telemetry = tuple[float | None, float | None, float | None, float | None]

#: Alerts kept for the UI.
ALERT_HISTORY = 50
_STOP_PACKET = to_packet(Rpyt.from_host(0.0, 0.0, 0.0, 0))
#: Setpoints flown with the controller's RPYT command.
_FLOWN = frozenset((PositionSetpoint, LevelDescendSetpoint))
_LOST = LinkState.LOST  # an Enum member looked up on its class costs ~0.1 µs every time
#: The PID terms' columns in ``PilotTick.packed`` (x_p … yaw_d, in the log's order).
_TERMS = slice(OUT_TERMS, OUT_OUTPUT)
_DEGREES = 180.0 / math.pi
_NO_POSE: tuple[None, ...] = (None,) * 4
_NO_SETPOINT: tuple[None, ...] = (None,) * 4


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
        """What the operator is shown: repeats coalesced (``swarmctl.alerts``); the CSV gets all."""
        self.shown = AlertLimiter()
        self.saturation: SaturationWatch | None = None
        gesture = config.flight.gesture
        self.leader_body = gesture.body if gesture is not None else None
        self.gestures = GestureDetector(gesture) if gesture is not None else None
        self.gesture_events: list[FlightEvent] = []
        self.last_tick: PilotTick | None = None
        self.last_tick_t = math.nan
        self._bodies = tuple(v.config.body for v in self.vehicles)
        self._last_seq = [-1] * len(self.vehicles)
        self._misses = [0] * len(self.vehicles)
        self._link_stats: list[LinkHealth | None] = [None] * len(self.vehicles)
        self._telemetry_seen: list[TelemetrySample | None] = [None] * len(self.vehicles)
        self._telemetry_values: list[_Telemetry | None] = [None] * len(self.vehicles)

    # -- alerts and events ------------------------------------------------------------------

    def alert(self, now: float, level: str, text: str, vehicle: str | None = None) -> None:
        """Show an alert to the operator and put it on the flight's timeline."""
        self.show(Alert(t_s=now, level=level, text=text, vehicle=vehicle))

    def show(self, alert: Alert, key: str | None = None) -> None:
        """Record ``alert`` on the timeline; show it unless it repeats (``AlertLimiter``)."""
        self.records.put_nowait(EventRecord.from_alert(alert))
        shown = self.shown.offer(alert, key)
        if shown is not None:
            self.alerts.append(shown)

    def flush_alerts(self, now: float) -> None:
        """Show the count of every repeat still held back (at the end of the flight)."""
        self.alerts.extend(self.shown.due(now, final=True))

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
                self.show(action)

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
        """Refresh what is shown of each vehicle's link (read ~10 Hz: it costs a percentile)."""
        lost = self.config.flight.link_lost_after
        for i, vehicle in enumerate(self.vehicles):
            counters = vehicle.link.engine.counters
            self._link_stats[i] = link_health(counters)
            lost_now = vehicle.link.state is LinkState.LOST
            self._misses[i] = lost if lost_now else counters.consecutive_failures
        self._watch_saturation(self.last_tick_t)

    def _watch_saturation(self, now: float) -> None:
        """Saturated dongles, with their cause (``radio.saturation``); due alert summaries."""
        if math.isnan(now):
            return
        if self.saturation is None:
            counters = {v.name: v.link.engine.counters for v in self.vehicles}
            self.saturation = watch_dongles(estimate_budget(self.config), counters)
        if self.saturation.due(now):
            timing = self.timer.snapshot()
            for dongle, text in self.saturation.check(now, timing.ticks, timing.late_ticks):
                self.show(Alert(now, "warning", text), key=f"saturated {dongle}")
        self.alerts.extend(self.shown.due(now))

    def _gesture(self, now: float, leader_pose: BodyPose | None) -> None:
        if self.gestures is None:
            return
        hand = (
            None if leader_pose is None else HandPose(leader_pose.position, leader_pose.quaternion)
        )
        gesture = self.gestures.update(hand)
        if gesture is None or leader_pose is None:
            return
        self.event(now, EventKind.COMMAND, f"gesture {gesture.name}")
        # The station applies it like a swarm-wide key: the readiness rule and the follow
        # toggle must see gestures too.
        self.gesture_events.append(gesture_event(gesture, leader_pose.position))

    def take_gesture_events(self) -> list[FlightEvent]:
        """The swarm-wide events the leader's gestures asked for since the last call."""
        events, self.gesture_events = self.gesture_events, []
        return events

    # -- the tick ---------------------------------------------------------------------------

    def tick(self, now: float, deadline: float) -> PilotTick:
        """Run one control tick at ``now`` (aimed at ``deadline``) and send the setpoints.

        Each body's newest pose, each vehicle's telemetry sample and the controller's arrays
        are read once per tick and reused for the setpoint, the yaw check and the record: the
        tick runs 100 times a second for the whole swarm, and ``tools/bench/bench_station.py``
        measured repeated look-ups and numpy scalar reads as most of its cost.
        """
        started = time.perf_counter()
        mocap_latest = self.mocap.latest
        leader_pose = None if self.leader_body is None else mocap_latest(self.leader_body)
        self._gesture(now, leader_pose)
        poses = [mocap_latest(body) for body in self._bodies]
        telemetry = self._telemetry()
        vbat = [None if values is None else values[0] for values in telemetry]
        result = self.pilot.tick(
            now,
            self._fresh_samples(poses),
            consecutive_misses=self._misses,
            vbat_v=vbat,
            leader=None if leader_pose is None else leader_pose.position,
        )
        period = now - self.last_tick_t
        # The controller's whole output block as plain floats in one conversion: commands
        # first, then the PID terms in flight-log order (``PilotTick.packed``).
        outputs = result.packed.tolist()
        commands = [(o[0], o[1], o[2], int(o[3])) for o in outputs]
        actions, states, setpoints = result.actions, result.states, result.setpoints
        airborne = AIRBORNE
        for i, vehicle in enumerate(self.vehicles):
            if actions[i]:
                self.carry_out(now, i, actions[i])
            pose, readings = poses[i], telemetry[i]
            if pose is not None and readings is not None:
                self._yaw_check(now, i, states[i] in airborne, pose.yaw_rad, readings)
            flown = type(setpoints[i]) in _FLOWN
            packet = rpyt_packet(*commands[i]) if flown else _STOP_PACKET
            link = vehicle.link
            if link.state is not _LOST:
                link.set_setpoint(packet)
        compute_s = time.perf_counter() - started
        self.timer.record(now, deadline, now + compute_s)
        self._record(now, result, period, compute_s, poses, telemetry, commands, outputs)
        self.last_tick, self.last_tick_t = result, now
        return result

    def _telemetry(self) -> list[_Telemetry | None]:
        """Each vehicle's ``(vbat, roll, pitch, yaw)`` from its newest telemetry sample.

        Read once per sample, not once per tick: telemetry comes at 10 Hz, and each reading is a
        look-up and a conversion (``TelemetrySample`` properties).
        """
        seen, values = self._telemetry_seen, self._telemetry_values
        for i, vehicle in enumerate(self.vehicles):
            sample = vehicle.sample
            if sample is not seen[i]:
                seen[i] = sample
                values[i] = (
                    None
                    if sample is None
                    else (sample.vbat_v, sample.roll_deg, sample.pitch_deg, sample.yaw_deg)
                )
        return values

    def _fresh_samples(self, poses: Sequence[BodyPose | None]) -> list[PoseSample | None]:
        """Poses not seen by an earlier tick, as the pilot's samples (None: nothing new)."""
        samples: list[PoseSample | None] = []
        last_seq = self._last_seq
        for i, pose in enumerate(poses):
            if pose is None or pose.sequence == last_seq[i]:
                samples.append(None)
                continue
            last_seq[i] = pose.sequence
            samples.append(PoseSample(pose.position, pose.yaw_rad, pose.received_at))
        return samples

    def _yaw_check(
        self, now: float, index: int, airborne: bool, mocap_yaw_rad: float, readings: _Telemetry
    ) -> None:
        vehicle = self.vehicles[index]
        if vehicle.sync_yaw(now, mocap_yaw_rad, airborne, readings[3]):
            self.alert(
                now,
                "error",
                "its own yaw and the mocap yaw disagree: wrong rigid body? emergency stop",
                vehicle.name,
            )
            self.carry_out(now, index, self.pilot.handle(index, EmergencyStop(), now))

    def _record(
        self,
        now: float,
        result: PilotTick,
        period: float,
        compute_s: float,
        poses: Sequence[BodyPose | None],
        telemetry: Sequence[_Telemetry | None],
        commands: Sequence[tuple[float, float, float, int]],
        outputs: Sequence[Sequence[float]],
    ) -> None:
        per_vehicle_us = compute_s * 1e6 / max(1, len(self.vehicles))
        period_ms = None if math.isnan(period) else period * 1e3
        states, setpoints = result.states, result.setpoints
        rows = []
        sp: tuple[float | None, ...]
        for i, vehicle in enumerate(self.vehicles):
            pose = poses[i]
            setpoint = setpoints[i]
            readings = telemetry[i]
            link = self._link_stats[i]
            if type(setpoint) is PositionSetpoint:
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
            # In TICK_COLUMNS order (tests/station/test_control_loop.py reads them back by name).
            rows.append(
                (
                    now, vehicle.name, states[i]._name_,  # Enum.name is a slow property
                    *measured,  # x_m, y_m, z_m, yaw_deg
                    *sp,  # sp_x_m, sp_y_m, sp_z_m, sp_yaw_deg
                    *commands[i],  # roll_cmd_deg, pitch_cmd_deg, yawrate_cmd_dps, thrust_cmd
                    vbat,
                    None if link is None else link.ack_rate,
                    None if link is None else link.latency_p95_ms,
                    age_ms,
                    *outputs[i][_TERMS],  # x_p_deg, x_i_deg, x_d_deg, … yaw_d_dps
                    cf_roll, cf_pitch, cf_yaw, vehicle.yaw_offset_deg,
                    period_ms, per_vehicle_us,
                    None, None,  # link_acked, link_retries: not known at the tick
                    seq,
                    None,  # mocap_skipped
                )
            )  # fmt: skip
        self.records.put_nowait(TickRows(tuple(rows)))

    # -- snapshots --------------------------------------------------------------------------

    def vehicle_snapshots(self, now: float) -> tuple[VehicleSnapshot, ...]:
        """What the operator sees of every vehicle (built ~10 Hz, not every tick)."""
        tick = self.last_tick
        stats = {s.name: s for s in self.mocap.snapshot(now)}
        snaps = []
        for i, vehicle in enumerate(self.vehicles):
            link = self._link_stats[i] or link_health(vehicle.link.engine.counters)
            body = stats.get(vehicle.config.body)
            pose = None if body is None else body.pose
            state = FlightState.GROUNDED if tick is None else tick.states[i]
            setpoint = None if tick is None else tick.setpoints[i]
            target = setpoint.target if isinstance(setpoint, PositionSetpoint) else None
            command = (0.0, 0.0, 0.0, 0) if tick is None else tick.command(i)
            fresh = self.mocap_fresh(i, now)
            ready, waits_for = readiness(vehicle, self.pilot.machines[i], state, fresh, now)
            error = None
            if target is not None and pose is not None:
                error = math.dist(target, pose.position)
            snaps.append(
                VehicleSnapshot(
                    name=vehicle.name,
                    state=state.name,
                    link=vehicle.link_state,
                    progress=waits_for,
                    ready=ready,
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
